#pragma once
/// Uniform-grid binning of points for neighbour search (linked cells as a counting sort).
///
/// The box is cut into nx × ny × nz cells whose edges are at least `cell_size` long, so every pair
/// of points closer than `cell_size` lies in the same cell or in one of the 26 adjacent ones.
/// Points are sorted by cell with a stable counting sort into two flat arrays (`cell_start`,
/// `cell_particles`): O(N + cells) time, no per-cell containers, and no allocation when `build` is
/// called again with the same point count and box. There is no periodicity.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace rdea::dem {

/// An axis-aligned box [m].
struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();  ///< lower corner [m]
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();  ///< upper corner [m]
  /// Edge lengths hi − lo [m].
  [[nodiscard]] Eigen::Vector3d size() const { return hi - lo; }
  /// Volume [m³]; 0 for an empty or inverted box.
  [[nodiscard]] double volume() const {
    const Eigen::Vector3d s = size();
    return s.x() > 0 && s.y() > 0 && s.z() > 0 ? s.x() * s.y() * s.z() : 0.0;
  }
};

class CellList {
 public:
  /// Bins the points into cells of edge ≥ `cell_size` [m] over `box`. Points outside the box (or
  /// with non-finite coordinates) go to the nearest edge cell, which keeps the pair search complete
  /// for them at the cost of more candidates. The cell count is capped at min(4N + 64, 2³¹) (by enlarging
  /// the cells) so that a tiny `cell_size` cannot exhaust memory. Throws std::invalid_argument if
  /// `cell_size` is not a positive finite number or there are ≥ 2³² points.
  void build(const std::vector<Eigen::Vector3d>& x, const Box& box, double cell_size) {
    if (!(cell_size > 0) || !std::isfinite(cell_size)) {
      throw std::invalid_argument("CellList::build: cell_size must be a positive finite length [m], got " +
                                  std::to_string(cell_size));
    }
    if (x.size() >= std::size_t{0xffffffffu}) {
      throw std::invalid_argument("CellList::build: at most 2^32 - 1 points are supported");
    }
    const auto n_points = static_cast<std::uint32_t>(x.size());
    const double max_cells = std::min(4.0 * static_cast<double>(n_points) + 64.0, 2147483648.0);
    const Eigen::Vector3d extent = box.size();
    double edge_target = cell_size;
    for (;;) {
      double total = 1.0;
      for (int d = 0; d < 3; ++d) {
        const double along = extent[d] / edge_target;  // NaN or ≤ 0 for degenerate boxes: one cell
        // floor() keeps every cell edge ≥ edge_target; 2²⁰ per axis bounds the integer conversion.
        dims_[d] = along >= 1.0 ? static_cast<int>(std::min(std::floor(along), 1048576.0)) : 1;
        total *= dims_[d];
      }
      if (total <= max_cells) break;
      edge_target *= 1.25;  // coarser grid, still complete: every edge stays ≥ cell_size
    }
    for (int d = 0; d < 3; ++d) {
      lo_[d] = box.lo[d];
      inv_edge_[d] = extent[d] > 0 && std::isfinite(extent[d]) ? dims_[d] / extent[d] : 0.0;
    }
    const std::size_t n_cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];

    // Stable counting sort: count, prefix-sum, scatter in index order. Within a cell the points
    // stay in increasing index order, which makes every pair (i, j) come out with i < j.
    cell_of_.resize(n_points);
    cell_start_.assign(n_cells + 1, 0);
    for (std::uint32_t i = 0; i < n_points; ++i) {
      const std::uint32_t c = cell_index(x[i]);
      cell_of_[i] = c;
      ++cell_start_[c + 1];
    }
    for (std::size_t c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
    cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
    cell_particles_.resize(n_points);
    for (std::uint32_t i = 0; i < n_points; ++i) cell_particles_[cursor_[cell_of_[i]]++] = i;
  }

  /// Calls f(i, j) exactly once for every unordered pair i < j of points in the same or adjacent
  /// (26-neighbour) cells. The order is fixed by the cell layout and the point indices (cells in
  /// x-fastest order, then a half stencil of 13 neighbour cells), never by threads. Callers filter
  /// by distance. Cost: O(N · points per 27 cells / 2).
  template <class F>
  void for_each_candidate_pair(F&& f) const {
    const int nx = dims_[0];
    const int ny = dims_[1];
    const int nz = dims_[2];
    if (cell_start_.empty()) return;
    // Half stencil: the 13 neighbours that come "after" a cell, so each cell pair is visited once.
    static constexpr std::array<std::array<int, 3>, 13> kForward = {{{1, 0, 0},
                                                                     {-1, 1, 0},
                                                                     {0, 1, 0},
                                                                     {1, 1, 0},
                                                                     {-1, -1, 1},
                                                                     {0, -1, 1},
                                                                     {1, -1, 1},
                                                                     {-1, 0, 1},
                                                                     {0, 0, 1},
                                                                     {1, 0, 1},
                                                                     {-1, 1, 1},
                                                                     {0, 1, 1},
                                                                     {1, 1, 1}}};
    const std::uint32_t* cp = cell_particles_.data();
    const std::uint32_t* cs = cell_start_.data();
    for (int cz = 0; cz < nz; ++cz) {
      for (int cy = 0; cy < ny; ++cy) {
        for (int cx = 0; cx < nx; ++cx) {
          const std::size_t c = (static_cast<std::size_t>(cz) * ny + cy) * nx + cx;
          const std::uint32_t begin = cs[c];
          const std::uint32_t end = cs[c + 1];
          if (begin == end) continue;
          for (std::uint32_t a = begin; a < end; ++a) {
            for (std::uint32_t b = a + 1; b < end; ++b) f(cp[a], cp[b]);  // cp[a] < cp[b]: stable sort
          }
          for (const auto& o : kForward) {
            const int mx = cx + o[0];
            const int my = cy + o[1];
            const int mz = cz + o[2];
            if (mx < 0 || mx >= nx || my < 0 || my >= ny || mz >= nz) continue;
            const std::size_t m = (static_cast<std::size_t>(mz) * ny + my) * nx + mx;
            const std::uint32_t mbegin = cs[m];
            const std::uint32_t mend = cs[m + 1];
            for (std::uint32_t a = begin; a < end; ++a) {
              const std::uint32_t i = cp[a];
              for (std::uint32_t b = mbegin; b < mend; ++b) {
                const std::uint32_t j = cp[b];
                f(std::min(i, j), std::max(i, j));  // branch-free: the order of i, j is random
              }
            }
          }
        }
      }
    }
  }

  /// Cells per axis of the last build.
  [[nodiscard]] std::array<int, 3> dims() const { return dims_; }
  /// Offsets into cell_particles(): cell c holds cell_particles()[cell_start()[c] .. cell_start()[c+1]).
  [[nodiscard]] const std::vector<std::uint32_t>& cell_start() const { return cell_start_; }
  /// Point indices sorted by cell (increasing index within a cell).
  [[nodiscard]] const std::vector<std::uint32_t>& cell_particles() const { return cell_particles_; }

 private:
  [[nodiscard]] std::uint32_t cell_index(const Eigen::Vector3d& p) const {
    std::array<int, 3> idx{};
    for (int d = 0; d < 3; ++d) {
      const double t = (p[d] - lo_[d]) * inv_edge_[d];
      // !(t > 0) also catches NaN; the comparison before the cast keeps it defined.
      idx[d] = !(t > 0) ? 0 : (t >= dims_[d] ? dims_[d] - 1 : static_cast<int>(t));
    }
    return static_cast<std::uint32_t>((static_cast<std::size_t>(idx[2]) * dims_[1] + idx[1]) * dims_[0] +
                                      idx[0]);
  }

  std::array<int, 3> dims_{1, 1, 1};
  std::array<double, 3> lo_{};
  std::array<double, 3> inv_edge_{};  ///< cells per metre along each axis [1/m]
  std::vector<std::uint32_t> cell_of_;
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::uint32_t> cursor_;
  std::vector<std::uint32_t> cell_particles_;
};

}  // namespace rdea::dem
