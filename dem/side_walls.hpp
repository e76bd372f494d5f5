#pragma once
/// Four rigid frictionless walls normal to x and y around a specimen: the lateral confinement of a
/// triaxial test. A loading protocol sets each wall's speed every step (a servo holding a stress,
/// triaxial_loading.hpp); the walls keep their positions, the lists of particles near them
/// (Verlet scheme, as the platens), their forces, their contact energy and the work they do.
/// docs/theory.md ("Triaxial compression").

#include <array>
#include <cstdint>
#include <vector>

#include "dem/boundary.hpp"
#include "dem/particles.hpp"

namespace rdea::dem {

/// Walls 0 and 1 bound x from below and above, 2 and 3 bound y.
inline constexpr int kSideWalls = 4;

struct SideWallState {
  std::array<double, kSideWalls> position{};  ///< x_lo, x_hi, y_lo, y_hi [m]
  std::array<double, kSideWalls> force{};     ///< force of each wall on the particles, inward positive [N]
  /// Σ of the normal stiffness of the particles touching each wall at the last force pass [N/m].
  std::array<double, kSideWalls> contact_stiffness{};
  [[nodiscard]] double width_x() const { return position[1] - position[0]; }
  [[nodiscard]] double width_y() const { return position[3] - position[2]; }
};

class SideWalls final : public RigidBoundary {
 public:
  SideWalls() = default;
  /// Walls touching the particles' extent in x and y. Particle i meets a wall through the same
  /// normal spring π E R² / r as a platen (R = radius_multiplier × r: the wall is its mirror image).
  SideWalls(const Particles& p, double radius_multiplier);

  [[nodiscard]] const SideWallState& state() const { return s_; }
  /// Wall k moves inward (toward the specimen) at `speed` from the next move on [m/s] (a servo).
  void set_speed(int k, double speed) { speed_[static_cast<std::size_t>(k)] = speed; }
  [[nodiscard]] double speed(int k) const { return speed_[static_cast<std::size_t>(k)]; }

  /// Every wall moves by its speed × dt (t_mid unused: a protocol sets the speeds); the state
  /// before is kept for the work (add_work).
  void move(double t_mid, double dt) override;
  /// Adds the walls' forces on the listed particles to p.f; sets the forces, stiffnesses, energy.
  void apply(Particles& p) override;
  /// Trapezoidal work of the wall forces over the last move, once apply() has the new forces.
  void add_work() override;

  /// Lists the particles within `skin` of each wall and restarts the travel since listing.
  void list_near(const Particles& p, double skin) override;
  /// Lists particle i near every wall (a particle that moved far; apply() checks the overlap).
  void list_mover(std::uint32_t i) override;
  // travel_since_list(): the largest travel of a wall since the last list_near, either way.
  void report_work(EnergyReport& e) const override;
  [[nodiscard]] std::size_t memory_bytes() const override;
  [[nodiscard]] std::string reference_refusal() const override {
    return "side walls are not supported (a servo sets their speed step by step)";
  }

 private:
  SideWallState s_;
  std::array<double, kSideWalls> speed_{};
  std::array<double, kSideWalls> old_position_{}, old_force_{}, travel_{};
  std::array<std::vector<std::uint32_t>, kSideWalls> near_;
};

}  // namespace rdea::dem
