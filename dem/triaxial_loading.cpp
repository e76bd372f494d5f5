#include "dem/triaxial_loading.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rdea::dem {

namespace {
double height(const Simulation& sim) {
  const PlatenState& p = sim.boundary<Platens>().state();
  return p.z_top - p.z_bottom;
}
}  // namespace

double wall_stress(const Simulation& sim, int k) {
  const SideWallState& w = sim.boundary<SideWalls>().state();
  const double other = k < 2 ? w.width_y() : w.width_x();
  return w.force[static_cast<std::size_t>(k)] / (height(sim) * other);
}

double axial_stress(const Simulation& sim) {
  const SideWallState& w = sim.boundary<SideWalls>().state();
  const PlatenState& p = sim.boundary<Platens>().state();
  return 0.5 * (p.force_bottom + p.force_top) / (w.width_x() * w.width_y());
}

TriaxialLoading::TriaxialLoading(Simulation& sim, const TriaxialLoadingSpec& spec, double density)
    : spec_(spec), density_(density) {
  if (sim.find_boundary<Platens>() == nullptr || sim.find_boundary<SideWalls>() == nullptr) {
    throw std::invalid_argument("a triaxial test needs platens and side walls in its scene");
  }
  if (!(spec.confining_stress >= 0.0) || !std::isfinite(spec.confining_stress)) {
    throw std::invalid_argument("the confining stress must be finite and >= 0");
  }
  const Particles& P = sim.particles();
  double young_sum = 0.0;
  for (double e : P.young) young_sum += e;
  transit_ = sim.boundary<Platens>().state().height0 / std::sqrt(young_sum / static_cast<double>(P.size()) / density);
  v_limit_ = spec.axial.max_strain_per_transit / transit_;
  const SideWallState& w = sim.boundary<SideWalls>().state();
  volume0_ = height(sim) * w.width_x() * w.width_y();
  ramp_end_ = spec.confining_time;
  if (spec.confining_stress == 0.0) {
    begin_axial(sim);
  } else {
    sim.boundary<Platens>().set_rate(0.0, 0.0);  // the servo moves the platens from the first step on
  }
}

double TriaxialLoading::servo_speed(double error, double integral, double area, double stiffness, double limit,
                                    double dt) const {
  // A face touching nothing closes at the limit (a positive error: it must find the specimen).
  if (!(stiffness > 0.0)) return error > 0.0 ? limit : 0.0;
  const double it = spec_.servo_integral_transits * transit_;
  const double drive = error + (it > 0.0 ? integral / it : 0.0);
  return std::clamp(spec_.servo_gain * drive * area / (stiffness * dt), -limit, limit);
}

void TriaxialLoading::servo_walls(Simulation& sim, double target) {
  const SideWallState& w = sim.boundary<SideWalls>().state();
  const double dt = sim.time_step(), h = height(sim);
  for (int k = 0; k < kSideWalls; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double width = k < 2 ? w.width_x() : w.width_y();
    const double error = target - wall_stress(sim, k);
    const double limit = 0.5 * v_limit_ * width;
    const double v = servo_speed(error, integral_[i], h * (k < 2 ? w.width_y() : w.width_x()),
                                 w.contact_stiffness[i], limit, dt);
    if (std::abs(v) < limit) integral_[i] += error * dt;  // no wind-up while the speed is at its limit
    sim.boundary<SideWalls>().set_speed(k, v);
  }
}

void TriaxialLoading::servo_platens(Simulation& sim, double target) {
  const SideWallState& w = sim.boundary<SideWalls>().state();
  const PlatenState& p = sim.boundary<Platens>().state();
  const double dt = sim.time_step();
  const double error = target - axial_stress(sim);
  const double limit = 0.5 * v_limit_ * height(sim);
  // Both platens move together: the mean platen force changes by the mean of their stiffnesses.
  const double v = servo_speed(error, integral_[4], w.width_x() * w.width_y(),
                               0.5 * (p.stiffness_bottom + p.stiffness_top), limit, dt);
  if (std::abs(v) < limit) integral_[4] += error * dt;
  sim.boundary<Platens>().set_rate(2.0 * v / p.height0);  // each platen moves at ½ ε̇ H₀
}

void TriaxialLoading::begin_axial(Simulation& sim) {
  const SideWallState& w = sim.boundary<SideWalls>().state();
  h0_ = height(sim);
  wx0_ = w.width_x();
  wy0_ = w.width_y();
  hydrostatic_strain_ = 1.0 - h0_ * wx0_ * wy0_ / volume0_;
  integral_[4] = 0.0;
  axial_.emplace(sim, spec_.axial, density_);
}

void TriaxialLoading::after_step(Simulation& sim) {
  const double s3 = spec_.confining_stress;
  if (axial_) {
    servo_walls(sim, s3);
    axial_->after_step(sim);
    return;
  }
  ++confining_steps_;
  const double t = sim.time();
  const double target = spec_.confining_time > 0.0 ? s3 * std::min(1.0, t / spec_.confining_time) : s3;
  servo_walls(sim, target);
  servo_platens(sim, target);
  if (t < ramp_end_) return;
  bool settled = std::abs(axial_stress(sim) - s3) <= spec_.settle_tolerance * s3;
  for (int k = 0; k < kSideWalls && settled; ++k) {
    settled = std::abs(wall_stress(sim, k) - s3) <= spec_.settle_tolerance * s3;
  }
  if (!settled) {
    settled_since_ = -1.0;
  } else if (settled_since_ < 0.0) {
    settled_since_ = t;
  }
  if (settled_since_ >= 0.0 && t - settled_since_ >= spec_.settle_transits * transit_) {
    begin_axial(sim);
  } else if (t - ramp_end_ > spec_.max_settle_transits * transit_) {
    std::ostringstream m;
    m.precision(4);
    m << "the confinement did not settle: " << spec_.max_settle_transits
      << " wave transits after the ramp to " << s3 << " Pa the face stresses are";
    m << " " << axial_stress(sim);
    for (int k = 0; k < kSideWalls; ++k) m << ", " << wall_stress(sim, k);
    m << " Pa (settle_tolerance " << spec_.settle_tolerance << ")";
    throw NumericalFailure(m.str());
  }
}

}  // namespace rdea::dem
