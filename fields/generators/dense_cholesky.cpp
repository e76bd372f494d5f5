#include "fields/generators/dense_cholesky.hpp"

#include <cmath>

#include "uq/core/diagnostics.hpp"

namespace rdea::fields {

JitteredCholesky factor_correlation(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel,
                                    const std::string& what) {
  const auto n = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixXd r(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    r(i, i) = 1.0;
    for (Eigen::Index j = 0; j < i; ++j) {
      const double rho = kernel.correlation(points[static_cast<std::size_t>(i)], points[static_cast<std::size_t>(j)]);
      r(i, j) = rho;
      r(j, i) = rho;
    }
  }
  // λmax by a few power iterations from the all-ones vector (exact for a constant matrix).
  Eigen::VectorXd v = Eigen::VectorXd::Ones(n) / std::sqrt(static_cast<double>(std::max<Eigen::Index>(n, 1)));
  double lambda = 1.0;
  for (int it = 0; it < 20 && n > 0; ++it) {
    Eigen::VectorXd w = r.selfadjointView<Eigen::Lower>() * v;
    lambda = w.norm();
    if (!(lambda > 0)) break;
    v = w / lambda;
  }
  JitteredCholesky out;
  out.lambda_max = lambda;
  double jitter = 0.0;
  for (int attempt = 0; attempt < 11; ++attempt) {
    out.attempts = attempt + 1;
    Eigen::LLT<Eigen::MatrixXd> llt;
    if (jitter == 0.0) {
      llt.compute(r);
    } else {
      Eigen::MatrixXd shifted = r;
      shifted.diagonal().array() += jitter;
      llt.compute(shifted);
    }
    if (llt.info() == Eigen::Success) {
      out.lower = llt.matrixL();
      out.jitter = jitter;
      return out;
    }
    jitter = jitter == 0.0 ? 1e-13 * lambda : jitter * 10.0;
  }
  throw uq::InputError("", what + ": the correlation matrix of " + std::to_string(n) +
                               " points is not positive definite even with a diagonal jitter of 1e-4 x lambda_max; "
                               "points may coincide or the kernel may not be a valid correlation function");
}

}  // namespace rdea::fields
