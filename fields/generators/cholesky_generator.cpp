#include "fields/generators/cholesky_generator.hpp"

#include <cmath>

#include "fields/generators/dense_cholesky.hpp"

namespace rdea::fields {

uq::ComponentInfo CholeskyGenerator::info() {
  uq::ComponentInfo info(uq::Kind::field_generator, "cholesky",
                         "Exact: dense Cholesky factor of the correlation matrix at the points (adaptive, reported jitter).");
  info.params.add("max_points", uq::ParamType::integer)
      .at_least(1)
      .at_most(60000)
      .with_default(12000)
      .with_doc("Refuse more points than this (memory 8 n^2 bytes: 12000 points = 1.2 GB).");
  return info;
}

void CholeskyGenerator::check(std::span<const uq::Point3> points, const uq::CorrelationKernel&) const {
  if (points.size() > max_points_) {
    const double gb = 8.0 * static_cast<double>(points.size()) * static_cast<double>(points.size()) / 1e9;
    throw uq::InputError("", "generator 'cholesky': " + std::to_string(points.size()) + " points exceed max_points = " +
                                 std::to_string(max_points_) + " (its matrix would take " + std::to_string(gb) +
                                 " GB); use 'mlem', 'kronecker' (squared exponential) or 'auto'");
  }
}

void CholeskyGenerator::prepare(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel,
                                uq::FieldReport& report) {
  check(points, kernel);
  const JitteredCholesky f = factor_correlation(points, kernel, "generator 'cholesky'");
  lower_ = f.lower;
  scale_ = 1.0 / std::sqrt(1.0 + f.jitter);
  report.emplace_back("points", static_cast<double>(points.size()));
  report.emplace_back("jitter", f.jitter);
  report.emplace_back("lambda_max", f.lambda_max);
}

void CholeskyGenerator::generate(uq::Stream& stream, std::span<double> out, uq::FieldReport&) const {
  const auto n = lower_.rows();
  Eigen::VectorXd z(n);
  for (Eigen::Index i = 0; i < n; ++i) z[i] = stream.normal();
  Eigen::Map<Eigen::VectorXd> g(out.data(), n);
  g.noalias() = lower_.triangularView<Eigen::Lower>() * z;
  g *= scale_;
}

std::vector<double> CholeskyGenerator::implied_covariance() const {
  const auto n = lower_.rows();
  std::vector<double> out(static_cast<std::size_t>(n * n));
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> c(out.data(), n, n);
  c.noalias() = scale_ * scale_ * lower_ * lower_.transpose();
  return out;
}

}  // namespace rdea::fields
