#pragma once
/// A regular grid over the points' bounding box and trilinear interpolation from it, with the
/// variance loss of interpolation undone point by point (shared by the grid generators).

#include <array>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "uq/core/field.hpp"

namespace rdea::fields {

struct Grid {
  std::array<double, 3> origin{};      ///< first node [m]
  std::array<double, 3> spacing{};     ///< node spacing [m] (1 on an axis with a single node)
  std::array<std::size_t, 3> n{1, 1, 1};  ///< nodes per axis; node (i, j, k) is at (i·n[1] + j)·n[2] + k
  [[nodiscard]] std::size_t size() const { return n[0] * n[1] * n[2]; }
};

/// A grid covering the points with spacing ≤ θ_k / points_per_theta on each axis (fewer nodes
/// where θ exceeds the extent, but two per axis with an extent); throws InputError naming `what`
/// and the limit's key `max_key` if it would exceed max_nodes, or if the kernel is white along one
/// axis but not the others.
Grid grid_for(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel, double points_per_theta,
              std::size_t max_nodes, const std::string& what, const std::string& max_key);

/// Trilinear weights of each point on its grid cell, and 1/σ_p with σ_p² = Σ_ab w_a w_b ρ(x_a − x_b) the
/// variance of the interpolated value of a unit-variance grid field: g_p = (Σ_a w_a G_a) / σ_p.
class GridInterpolation {
 public:
  void prepare(const Grid& grid, std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel);
  /// out_p from the grid values `grid_values` (layout of Grid).
  void apply(std::span<const double> grid_values, std::span<double> out) const;
  /// Covariance (row-major n × n) of the interpolated field, given the covariance of grid values.
  [[nodiscard]] std::vector<double> implied_covariance(
      const std::function<double(std::size_t, std::size_t)>& grid_covariance) const;
  /// Smallest σ_p² (the worst variance loss before correction), for the report.
  [[nodiscard]] double min_variance() const { return min_variance_; }

 private:
  std::vector<std::array<std::size_t, 8>> corner_;
  std::vector<std::array<double, 8>> weight_;  ///< already divided by σ_p
  double min_variance_ = 1.0;
};

}  // namespace rdea::fields
