#pragma once
/// Helpers for random-field tests: build kernels, generators and marginals from JSON through the
/// registry, and empirical moments over many realizations.

#include <cmath>
#include <memory>
#include <vector>

#include <Eigen/Dense>

#include "apps/components.hpp"
#include "uq/core/field.hpp"

namespace rdea::test {

inline const uq::Registry& registry() {
  static const uq::Registry r = app::make_registry();
  return r;
}

template <class Make>
auto build(uq::Kind kind, const nlohmann::json& spec, Make make) {
  uq::Diagnostics d;
  const nlohmann::json resolved = registry().resolve(kind, spec, "/test", {}, d);
  d.throw_if_any();
  return make(resolved);
}

inline std::unique_ptr<uq::CorrelationKernel> kernel(const nlohmann::json& spec) {
  return build(uq::Kind::kernel, spec, [](const nlohmann::json& r) { return registry().make_kernel(r, "/k", {}); });
}
inline std::unique_ptr<uq::FieldGenerator> generator(const nlohmann::json& spec) {
  return build(uq::Kind::field_generator, spec,
               [](const nlohmann::json& r) { return registry().make_field_generator(r, "/g", {}); });
}
inline std::unique_ptr<uq::Distribution> distribution(const nlohmann::json& spec) {
  return build(uq::Kind::distribution, spec,
               [](const nlohmann::json& r) { return registry().make_distribution(r, "/d", {}); });
}

/// Jittered lattice: nx × ny × nz points at spacing h with a fixed pseudo-random offset of up to
/// ±0.3 h per coordinate, so no point sits on a generator's grid.
inline std::vector<uq::Point3> jittered_points(int nx, int ny, int nz, double h, std::uint64_t seed = 1) {
  uq::Stream s(seed, 0, uq::StreamPurpose::model);
  std::vector<uq::Point3> p;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      for (int k = 0; k < nz; ++k) {
        p.push_back({h * (i + 0.6 * (s.uniform() - 0.5)), h * (j + 0.6 * (s.uniform() - 0.5)),
                     h * (k + 0.6 * (s.uniform() - 0.5))});
      }
    }
  }
  return p;
}

/// Empirical mean vector and covariance (divisor R) of R realizations of `gen` at the prepared
/// points; realization r draws from the stream (seed, r).
struct Moments {
  Eigen::VectorXd mean;
  Eigen::MatrixXd cov;
};
inline Moments realize_moments(const uq::FieldGenerator& gen, std::size_t n_points, std::size_t realizations,
                               std::uint64_t seed = 7) {
  Eigen::MatrixXd samples(static_cast<Eigen::Index>(realizations), static_cast<Eigen::Index>(n_points));
  std::vector<double> g(n_points);
  uq::FieldReport report;
  for (std::size_t r = 0; r < realizations; ++r) {
    uq::Stream stream(seed, r, uq::StreamPurpose::fields);
    gen.generate(stream, g, report);
    for (std::size_t p = 0; p < n_points; ++p) samples(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(p)) = g[p];
  }
  Moments m;
  m.mean = samples.colwise().mean();
  const Eigen::MatrixXd centred = samples.rowwise() - m.mean.transpose();
  m.cov = centred.transpose() * centred / static_cast<double>(realizations);
  return m;
}

/// The kernel's correlation matrix at the points.
inline Eigen::MatrixXd kernel_matrix(const uq::CorrelationKernel& k, const std::vector<uq::Point3>& p) {
  const auto n = static_cast<Eigen::Index>(p.size());
  Eigen::MatrixXd r(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) r(i, j) = k.correlation(p[static_cast<std::size_t>(i)], p[static_cast<std::size_t>(j)]);
  }
  return r;
}

/// Largest |Ĉ_ij − ρ_ij| in units of the sampling sd √((1 + ρ²)/R) of a Gaussian covariance
/// estimate: below ~5 for an exact generator over a few thousand entries.
inline double max_standardized_error(const Eigen::MatrixXd& empirical, const Eigen::MatrixXd& exact, std::size_t r) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < exact.rows(); ++i) {
    for (Eigen::Index j = 0; j <= i; ++j) {
      const double sd = std::sqrt((1.0 + exact(i, j) * exact(i, j)) / static_cast<double>(r));
      worst = std::max(worst, std::abs(empirical(i, j) - exact(i, j)) / sd);
    }
  }
  return worst;
}

/// Largest |Ĉ_ij − ρ_ij| (absolute).
inline double max_abs_error(const Eigen::MatrixXd& empirical, const Eigen::MatrixXd& exact) {
  return (empirical - exact).cwiseAbs().maxCoeff();
}

}  // namespace rdea::test
