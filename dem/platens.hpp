#pragma once
/// Rigid frictionless platens normal to z that close on a specimen at a strain rate: the loading of
/// the axial tests. The production step (Simulation) and the reference integrator move them by the
/// same speed law; the force pass, the lists of particles near them (Verlet scheme) and the work
/// they do live here too. docs/theory.md ("Platens and loading").

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "dem/cell_list.hpp"
#include "dem/particles.hpp"
#include "dem/types.hpp"

namespace rdea::dem {

/// The particles' extent with their radii: where rigid walls touching the specimen start [m].
Box surface_extent(const Particles& p);
/// Each particle's normal spring against a rigid wall, π E R² / r with R = radius_multiplier × r:
/// the wall is the particle's mirror image, so the whole spring is the particle's half [N/m].
std::vector<double> wall_stiffness(const Particles& p, double radius_multiplier);

struct PlatenOptions {
  bool enabled = false;
  double strain_rate = 1.0;  ///< axial strain rate ε̇ [1/s]; each platen moves at ½ ε̇ H₀ (negative: apart)
  double ramp_time = 0.0;    ///< platen speed ramps linearly from 0 over this time [s]
  /// Particles whose surface lies within this of a platen at the start are glued to it [m]: their
  /// platen spring is stress-free at their initial gap and pulls as well as pushes, so the load
  /// spreads over the whole glued layer (loading jaws; bonded end caps). 0: contact only.
  double glue_band = 0.0;
  /// Only particles whose centre lies within this of the platens' mid-line x = x_mid (the middle of
  /// the specimen's x extent) are glued: with a glue band, the jaws of a disc test [m].
  double glue_halfwidth = std::numeric_limits<double>::infinity();
};

struct PlatenState {
  double z_bottom = 0.0, z_top = 0.0;  ///< platen positions [m]
  double height0 = 0.0;                ///< initial separation H₀ [m]
  double area = 0.0;                   ///< loaded cross-section of the sample [m²]
  double force_bottom = 0.0;           ///< force of the bottom platen on the particles, +z [N]
  double force_top = 0.0;              ///< force of the top platen on the particles, −z positive [N]
  /// Σ of the normal stiffness of the particles touching the bottom and the top platen at the last
  /// force pass (a servo's gain) [N/m].
  double stiffness_bottom = 0.0, stiffness_top = 0.0;
  [[nodiscard]] double stress() const { return 0.5 * (force_bottom + force_top) / area; }  ///< axial, compression + [Pa]
  [[nodiscard]] double strain() const { return 1.0 - (z_top - z_bottom) / height0; }       ///< axial, shortening + [-]
};

class Platens {
 public:
  Platens() = default;
  /// Platens touching the lowest and the highest particle, over the particles' x–y extent. Each
  /// particle meets them through a normal spring π E R² / r (R = radius_multiplier × r): a rigid
  /// wall is the particle's mirror image, so the whole spring is the particle's half.
  Platens(const Particles& p, const PlatenOptions& options, double radius_multiplier);

  [[nodiscard]] const PlatenState& state() const { return s_; }
  [[nodiscard]] const PlatenOptions& options() const { return opt_; }
  /// Strain rate [1/s] and the time its initial ramp takes [s], from the next move on.
  void set_rate(double strain_rate, double ramp_time) {
    opt_.strain_rate = strain_rate;
    opt_.ramp_time = ramp_time;
  }
  void set_rate(double strain_rate) { opt_.strain_rate = strain_rate; }

  /// Each platen's speed at time t: ½ ε̇ H₀ · min(1, t / ramp) [m/s].
  [[nodiscard]] double speed(double t) const {
    const double ramp = opt_.ramp_time > 0.0 ? std::min(1.0, t / opt_.ramp_time) : 1.0;
    return 0.5 * opt_.strain_rate * s_.height0 * ramp;
  }
  /// Each platen's travel from t = 0 to t at the current rate, the integral of speed() [m].
  [[nodiscard]] double travel(double t) const;

  /// The production step: both platens move by speed(t_mid) · dt (t_mid: the step's midpoint,
  /// which integrates the ramp exactly except over the step where it ends). The state before is
  /// kept for the work of the move (add_work).
  void move(double t_mid, double dt);
  /// The reference integrator: places the platens at a travel s from the positions zb0, zt0 they
  /// had at t = 0, and sets the travel since the last listing.
  void place(double zb0, double zt0, double s, double travel_since_list) {
    s_.z_bottom = zb0 + s;
    s_.z_top = zt0 - s;
    travel_since_list_ = travel_since_list;
  }
  /// Adds the platens' forces on the listed particles to p.f; sets the forces and the contact energy.
  void apply(Particles& p);
  /// Trapezoidal work of the platen forces over the last move, once apply() has the new forces.
  void add_work() {
    work_ += 0.5 * (fb_old_ + s_.force_bottom) * (s_.z_bottom - zb_old_) +
             0.5 * (ft_old_ + s_.force_top) * (zt_old_ - s_.z_top);
  }

  /// Lists the particles within `skin` of either platen and restarts the travel since listing.
  void list_near(const Particles& p, double skin);
  /// Lists particle i near both platens (a particle that moved far: being listed is always safe,
  /// apply() checks the overlap). Glued particles are never listed.
  void list_near_both(std::uint32_t i);
  /// Particles glued to the bottom and the top platen (PlatenOptions::glue_band).
  [[nodiscard]] std::size_t glued() const { return glued_bottom_.size() + glued_top_.size(); }
  /// Platen travel since the last list_near, either way [m]: the Verlet criterion subtracts it from its skin.
  [[nodiscard]] double travel_since_list() const { return travel_since_list_; }

  /// Particle i's normal stiffness against a platen [N/m].
  [[nodiscard]] double stiffness(std::size_t i) const { return k_[i]; }
  [[nodiscard]] double max_stiffness() const;
  /// Work done by the platens on the particles so far [J] (the reference integrator sets it).
  [[nodiscard]] double work() const { return work_; }
  void set_work(double w) { work_ = w; }
  /// Elastic energy of the particle–platen contacts at the last apply() [J].
  [[nodiscard]] double energy() const { return energy_; }
  [[nodiscard]] std::size_t memory_bytes() const;

 private:
  PlatenOptions opt_;
  PlatenState s_;
  double travel_since_list_ = 0.0;
  double work_ = 0.0;
  double energy_ = 0.0;
  double fb_old_ = 0.0, ft_old_ = 0.0, zb_old_ = 0.0, zt_old_ = 0.0;  // before the last move
  std::vector<std::uint32_t> near_bottom_, near_top_;
  std::vector<double> k_;  // particle–platen normal stiffness [N/m]
  // Glued particles and the gap (particle surface to platen) at which their spring is stress-free.
  std::vector<std::uint32_t> glued_bottom_, glued_top_;
  std::vector<double> rest_bottom_, rest_top_;
  std::vector<std::uint8_t> is_glued_;
};

}  // namespace rdea::dem
