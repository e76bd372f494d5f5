#include "fields/generators/kronecker_generator.hpp"

#include <cmath>

#include "uq/core/diagnostics.hpp"

namespace rdea::fields {

uq::ComponentInfo KroneckerGenerator::info() {
  uq::ComponentInfo info(uq::Kind::field_generator, "kronecker",
                         "Exact on a grid for separable kernels (squared exponential) via 1-D factors, then trilinear interpolation.");
  info.params.add("points_per_theta", uq::ParamType::number)
      .with_unit("1")
      .at_least(1)
      .at_most(64)
      .with_default(12.0)
      .with_doc("Grid nodes per scale of fluctuation along each axis (interpolation error falls as this grows; at 6 the "
                "spatial average's COV is ~4 % high, at 12 within 1.5 %: docs/accuracy-cost.md).");
  info.params.add("max_grid_nodes", uq::ParamType::integer)
      .at_least(1)
      .at_most(1e9)
      .with_default(1 << 24)
      .with_doc("Refuse grids with more nodes than this.");
  return info;
}

Grid KroneckerGenerator::checked_grid(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel) const {
  if (!kernel.separable()) {
    throw uq::InputError("", "generator 'kronecker' needs a separable kernel (squared_exponential); '" + kernel.name() +
                                 "' is not: use 'mlem', 'fft' or 'cholesky'");
  }
  return grid_for(points, kernel, points_per_theta_, max_grid_nodes_, "generator 'kronecker'", "max_grid_nodes");
}

void KroneckerGenerator::check(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel) const {
  (void)checked_grid(points, kernel);
}

void KroneckerGenerator::prepare(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel,
                                 uq::FieldReport& report) {
  grid_ = checked_grid(points, kernel);
  double clipped = 0.0;
  for (int k = 0; k < 3; ++k) {
    const auto n = static_cast<Eigen::Index>(grid_.n[k]);
    Eigen::MatrixXd r(n, n);
    for (Eigen::Index a = 0; a < n; ++a) {
      for (Eigen::Index b = 0; b < n; ++b) {
        const double d = static_cast<double>(a - b) * grid_.spacing[k];
        r(a, b) = kernel.correlation(k == 0 ? d : 0.0, k == 1 ? d : 0.0, k == 2 ? d : 0.0);
      }
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(r);
    Eigen::VectorXd lambda = eig.eigenvalues();
    for (Eigen::Index i = 0; i < n; ++i) {
      if (lambda[i] < 0.0) {
        clipped = std::max(clipped, -lambda[i]);
        lambda[i] = 0.0;
      }
    }
    factor_[static_cast<std::size_t>(k)] = eig.eigenvectors() * lambda.cwiseSqrt().asDiagonal();
  }
  interpolation_.prepare(grid_, points, kernel);
  report.emplace_back("grid_nodes", static_cast<double>(grid_.size()));
  report.emplace_back("grid_nx", static_cast<double>(grid_.n[0]));
  report.emplace_back("grid_ny", static_cast<double>(grid_.n[1]));
  report.emplace_back("grid_nz", static_cast<double>(grid_.n[2]));
  report.emplace_back("clipped_eigenvalue_max", clipped);
  report.emplace_back("interpolation_min_variance", interpolation_.min_variance());
}

void KroneckerGenerator::generate(uq::Stream& stream, std::span<double> out, uq::FieldReport&) const {
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const auto nx = static_cast<Eigen::Index>(grid_.n[0]);
  const auto ny = static_cast<Eigen::Index>(grid_.n[1]);
  const auto nz = static_cast<Eigen::Index>(grid_.n[2]);
  std::vector<double> a(grid_.size()), b(grid_.size());
  for (double& v : a) v = stream.normal();
  // Mode products, z fastest in memory: G = ξ ×z Az ×y Ay ×x Ax.
  {  // along z: (nx·ny) × nz rows times Azᵀ
    Eigen::Map<RowMatrix> in(a.data(), nx * ny, nz), res(b.data(), nx * ny, nz);
    res.noalias() = in * factor_[2].transpose();
  }
  for (Eigen::Index i = 0; i < nx; ++i) {  // along y: each x-slab (ny × nz) from the left by Ay
    Eigen::Map<RowMatrix> in(b.data() + i * ny * nz, ny, nz), res(a.data() + i * ny * nz, ny, nz);
    res.noalias() = factor_[1] * in;
  }
  {  // along x: nx × (ny·nz) from the left by Ax
    Eigen::Map<RowMatrix> in(a.data(), nx, ny * nz), res(b.data(), nx, ny * nz);
    res.noalias() = factor_[0] * in;
  }
  interpolation_.apply(b, out);
}

std::vector<double> KroneckerGenerator::implied_covariance() const {
  // Grid covariance Π_k (A_k A_kᵀ)[a_k, b_k] of nodes a, b.
  std::array<Eigen::MatrixXd, 3> s;
  for (std::size_t k = 0; k < 3; ++k) s[k] = factor_[k] * factor_[k].transpose();
  const auto ny = grid_.n[1], nz = grid_.n[2];
  return interpolation_.implied_covariance([&](std::size_t a, std::size_t b) {
    const auto ax = static_cast<Eigen::Index>(a / (ny * nz)), bx = static_cast<Eigen::Index>(b / (ny * nz));
    const auto ay = static_cast<Eigen::Index>((a / nz) % ny), by = static_cast<Eigen::Index>((b / nz) % ny);
    const auto az = static_cast<Eigen::Index>(a % nz), bz = static_cast<Eigen::Index>(b % nz);
    return s[0](ax, bx) * s[1](ay, by) * s[2](az, bz);
  });
}

}  // namespace rdea::fields
