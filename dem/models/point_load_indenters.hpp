#pragma once
/// The loading points of dem.point_load: two rigid spheres (the ISRM point-load platens' spherical
/// tips, radius R_t) on the specimen's vertical axis, closing at a ramped speed (LoadingRamp) —
/// a Boundary (dem/boundary.hpp), the example of a test bringing its own. docs/theory.md
/// ("Point-load test").

#include <array>
#include <cstdint>
#include <vector>

#include "dem/boundary.hpp"

namespace rdea::dem {

struct PointIndenterState : ClosingState {
  // z_bottom, z_top: the tips' centres; height0: the initial distance of the loading points.
  /// Closure of the loading points / their initial distance (shortening +) [-].
  [[nodiscard]] double strain(double tip_radius) const { return 1.0 - (z_top - z_bottom - 2.0 * tip_radius) / height0; }
  [[nodiscard]] double force() const { return 0.5 * (force_bottom + force_top); }  ///< P [N]
};

/// Two rigid spheres closing along z (ClosingPair: the move, its work, the reference's closed
/// form); here their contact law and near lists.
class PointIndenters final : public ClosingPair<PointIndenterState> {
 public:
  /// Tips of radius `tip_radius` [m] touching the lowest and the highest particle surface on the
  /// vertical line through the middle of the particles' x–y extent, each closing at ½ ε̇ H₀ over a
  /// ramp (ε̇ [1/s], ramp_time [s]). Particle i meets a tip through π E R²/r (R = radius_multiplier
  /// × r): the tip is rigid, the spring the particle's own half, as a platen's.
  PointIndenters(const Particles& p, double tip_radius, double strain_rate, double ramp_time,
                 double radius_multiplier);

  [[nodiscard]] double tip_radius() const { return tip_; }
  [[nodiscard]] double strain() const { return s_.strain(tip_); }

  void apply(Particles& p) override;
  void list_near(const Particles& p, double skin) override;
  void list_mover(std::uint32_t i) override;
  [[nodiscard]] std::size_t memory_bytes() const override;

 private:
  double tip_ = 0.0;
  double x_ = 0.0, y_ = 0.0;  // the loading axis [m]
  std::array<std::vector<std::uint32_t>, 2> near_;  // bottom, top
};

}  // namespace rdea::dem
