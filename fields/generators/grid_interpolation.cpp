#include "fields/generators/grid_interpolation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "uq/core/diagnostics.hpp"

namespace rdea::fields {

Grid grid_for(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel, double points_per_theta,
              std::size_t max_nodes, const std::string& what, const std::string& max_key) {
  std::array<double, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (const auto& p : points) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  }
  const auto theta = kernel.theta();
  Grid grid;
  double nodes = 1.0;
  for (int k = 0; k < 3; ++k) {
    const double extent = points.empty() ? 0.0 : hi[k] - lo[k];
    grid.origin[k] = points.empty() ? 0.0 : lo[k];
    if (extent == 0.0) {
      grid.n[k] = 1;
      grid.spacing[k] = 1.0;
      continue;
    }
    if (theta[k] == 0.0) {
      throw uq::InputError("", what + ": the kernel is uncorrelated along axis " + std::string(1, "xyz"[k]) +
                                   " (theta = 0) but not along the others; a grid cannot represent that: use "
                                   "'cholesky' or 'mlem'");
    }
    const double h = theta[k] / points_per_theta;
    // At least the two end nodes: a θ far above the extent (3e8 m over 1 cm) once gave one node and
    // an infinite spacing, and every sample failed.
    const double count = std::max(2.0, std::ceil(extent / h - 1e-9) + 1.0);
    nodes *= count;
    if (!(nodes <= static_cast<double>(max_nodes))) {  // counted in double: a θ of 1e-9 m overflows integers
      std::ostringstream m;
      m.precision(3);
      m << what << ": a grid of " << nodes << (k < 2 ? " or more" : "") << " nodes (spacing theta/" << points_per_theta
        << ") exceeds " << max_key << " = " << max_nodes << "; lower points_per_theta, raise " << max_key
        << ", or use 'mlem'";
      throw uq::InputError("", m.str());
    }
    grid.n[k] = static_cast<std::size_t>(count);
    grid.spacing[k] = extent / (count - 1.0);
  }
  return grid;
}

void GridInterpolation::prepare(const Grid& grid, std::span<const uq::Point3> points,
                                const uq::CorrelationKernel& kernel) {
  corner_.resize(points.size());
  weight_.resize(points.size());
  min_variance_ = 1.0;
  for (std::size_t p = 0; p < points.size(); ++p) {
    std::array<std::size_t, 3> base{};
    std::array<double, 3> frac{};
    for (int k = 0; k < 3; ++k) {
      if (grid.n[k] == 1) continue;
      const double s = (points[p][k] - grid.origin[k]) / grid.spacing[k];
      const auto cell = static_cast<std::size_t>(std::clamp(std::floor(s), 0.0, static_cast<double>(grid.n[k] - 2)));
      base[k] = cell;
      frac[k] = std::clamp(s - static_cast<double>(cell), 0.0, 1.0);
    }
    std::array<uq::Point3, 8> node{};
    for (int c = 0; c < 8; ++c) {
      std::array<std::size_t, 3> idx{};
      double w = 1.0;
      for (int k = 0; k < 3; ++k) {
        const int bit = (c >> k) & 1;
        const bool flat = grid.n[k] == 1;
        idx[k] = base[k] + (flat ? 0 : static_cast<std::size_t>(bit));
        w *= flat ? (bit == 0 ? 1.0 : 0.0) : (bit == 0 ? 1.0 - frac[k] : frac[k]);
        node[c][k] = grid.origin[k] + static_cast<double>(idx[k]) * grid.spacing[k];
      }
      corner_[p][c] = (idx[0] * grid.n[1] + idx[1]) * grid.n[2] + idx[2];
      weight_[p][c] = w;
    }
    double variance = 0.0;
    for (int a = 0; a < 8; ++a) {
      if (weight_[p][a] == 0.0) continue;
      for (int b = 0; b < 8; ++b) {
        if (weight_[p][b] != 0.0) variance += weight_[p][a] * weight_[p][b] * kernel.correlation(node[a], node[b]);
      }
    }
    min_variance_ = std::min(min_variance_, variance);
    const double scale = 1.0 / std::sqrt(variance);
    for (double& w : weight_[p]) w *= scale;
  }
}

void GridInterpolation::apply(std::span<const double> grid_values, std::span<double> out) const {
  for (std::size_t p = 0; p < out.size(); ++p) {
    double g = 0.0;
    for (int c = 0; c < 8; ++c) g += weight_[p][c] * grid_values[corner_[p][c]];
    out[p] = g;
  }
}

std::vector<double> GridInterpolation::implied_covariance(
    const std::function<double(std::size_t, std::size_t)>& grid_covariance) const {
  const std::size_t n = corner_.size();
  std::vector<double> out(n * n);
  for (std::size_t p = 0; p < n; ++p) {
    for (std::size_t q = 0; q <= p; ++q) {
      double v = 0.0;
      for (int a = 0; a < 8; ++a) {
        if (weight_[p][a] == 0.0) continue;
        for (int b = 0; b < 8; ++b) {
          if (weight_[q][b] != 0.0) v += weight_[p][a] * weight_[q][b] * grid_covariance(corner_[p][a], corner_[q][b]);
        }
      }
      out[p * n + q] = out[q * n + p] = v;
    }
  }
  return out;
}

}  // namespace rdea::fields
