#pragma once

#include <array>

#include <Eigen/Dense>

#include "fields/generators/grid_interpolation.hpp"
#include "uq/core/field.hpp"
#include "uq/core/registry.hpp"

namespace rdea::fields {

/// Exact sampling on a grid for separable kernels: the grid covariance is Rx ⊗ Ry ⊗ Rz, so
/// G = (Ax ⊗ Ay ⊗ Az) ξ with A_k = V_k Λ_k^½ from each 1-D eigen-decomposition (negative
/// round-off eigenvalues set to 0 and reported). Cost per realization O(N (nx + ny + nz)) for
/// N grid nodes, then trilinear interpolation to the points. Stays exact for θ much larger than
/// the sample, where circulant embedding would need huge padding.
class KroneckerGenerator final : public uq::FieldGenerator {
 public:
  KroneckerGenerator(double points_per_theta, std::size_t max_grid_nodes)
      : points_per_theta_(points_per_theta), max_grid_nodes_(max_grid_nodes) {}
  static uq::ComponentInfo info();

  void check(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel) const override;
  void prepare(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel,
               uq::FieldReport& report) override;
  void generate(uq::Stream& stream, std::span<double> out, uq::FieldReport& report) const override;
  [[nodiscard]] std::vector<double> implied_covariance() const override;

 private:
  /// The grid at `points`, after refusing a kernel that is not separable (check() and prepare()).
  [[nodiscard]] Grid checked_grid(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel) const;
  double points_per_theta_;
  std::size_t max_grid_nodes_;
  Grid grid_;
  std::array<Eigen::MatrixXd, 3> factor_;  ///< A_k, n_k × n_k
  GridInterpolation interpolation_;
};

}  // namespace rdea::fields
