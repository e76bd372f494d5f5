#include "dem/models/triaxial_recorder.hpp"
#include "uq/core/diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace rdea::dem {

TriaxialRecorder::TriaxialRecorder(const TriaxialLoading& loading, const std::vector<double>& alpha,
                                   std::size_t bonds, const TriaxialRecording& spec)
    : loading_(loading), spec_(spec), n_bonds_(static_cast<double>(bonds)), log_(alpha) {}

TriaxialRecorder::Point TriaxialRecorder::measure(const Simulation& sim) const {
  const SideWallState& w = sim.boundary<SideWalls>().state();
  const PlatenState& platens = sim.boundary<Platens>().state();
  const double h = platens.z_top - platens.z_bottom;
  Point p;
  p.axial = 1.0 - h / loading_.height0();
  p.deviator = axial_stress(sim) - spec_.confining_stress;
  p.volumetric = 1.0 - h * w.width_x() * w.width_y() / (loading_.height0() * loading_.width_x0() * loading_.width_y0());
  p.lateral = 1.0 - 0.5 * (w.width_x() / loading_.width_x0() + w.width_y() / loading_.width_y0());
  return p;
}

double TriaxialRecorder::relative(double error) const {
  const double scale = spec_.confining_stress > 0.0 ? spec_.confining_stress : std::max(peak_, 1e-300);
  return error / scale;
}

std::string TriaxialRecorder::status(const Simulation& sim) const {
  std::ostringstream m;
  m.precision(3);
  if (!loading_.axial()) {
    m << "hydrostatic stage to " << spec_.confining_stress / 1e6 << " MPa, t " << sim.time() * 1e3 << " ms";
  } else {
    m << "axial strain " << 100.0 * static_cast<double>(deviator_.size() - 1) * spec_.strain_step << " %, deviator "
      << deviator_.back() / 1e6 << " MPa (peak " << peak_ / 1e6 << "), " << sim.bonds().n_broken << " bonds broken";
  }
  return m.str();
}

bool TriaxialRecorder::observe(const Simulation& sim) {
  if (!loading_.axial()) return false;
  double error = 0.0;
  for (int k = 0; k < kSideWalls; ++k) {
    const double s = wall_stress(sim, k);
    wall_sum_[static_cast<std::size_t>(k)] += s;
    error = std::max(error, std::abs(s - spec_.confining_stress));
  }
  interval_steps_ += 1.0;
  if (!started_) {  // the first step of axial loading: the grid's origin is its start
    started_ = true;
    lateral_stress_.push_back(0.25 * (wall_sum_[0] + wall_sum_[1] + wall_sum_[2] + wall_sum_[3]));
    if (layout_ != nullptr) gauges_.emplace(*layout_, sim);
  }
  const Point now = measure(sim);
  if (!std::isfinite(now.deviator) || !std::isfinite(now.volumetric)) {
    throw NumericalFailure("the triaxial stresses became non-finite at axial strain " + uq::format_g(now.axial));
  }
  step_error_ = std::max(step_error_, error);
  if (now.deviator > peak_) {
    peak_ = now.deviator;
    peak_strain_ = now.axial;
    wall_error_at_peak_ = wall_error_;
    step_error_at_peak_ = step_error_;
  }
  log_.absorb(sim, now.axial);
  const double dratio = static_cast<double>(sim.bonds().n_broken) / n_bonds_;
  // A grid strain crossed: the walls' mean stresses over the interval since the last one.
  double lateral = lateral_stress_.back();
  if (static_cast<double>(deviator_.size()) * spec_.strain_step <= now.axial) {
    lateral = 0.0;
    for (double& sum : wall_sum_) {
      const double mean = sum / interval_steps_;
      lateral += 0.25 * mean;
      wall_error_ = std::max(wall_error_, std::abs(mean - spec_.confining_stress));
      sum = 0.0;
    }
    interval_steps_ = 0.0;
  }
  // Every grid strain crossed in this step, interpolated linearly between the steps.
  while (static_cast<double>(deviator_.size()) * spec_.strain_step <= now.axial) {
    const double e = static_cast<double>(deviator_.size()) * spec_.strain_step;
    const double t = now.axial > prev_.axial ? (e - prev_.axial) / (now.axial - prev_.axial) : 1.0;
    deviator_.push_back(prev_.deviator + t * (now.deviator - prev_.deviator));
    volumetric_.push_back(prev_.volumetric + t * (now.volumetric - prev_.volumetric));
    lateral_.push_back(prev_.lateral + t * (now.lateral - prev_.lateral));
    lateral_stress_.push_back(lateral);
    damage_.push_back(dratio);
    if (gauges_) gauges_->sample(sim, log_.at.size());
  }
  const bool on_grid = deviator_.size() > recorded_;
  recorded_ = deviator_.size();
  prev_ = now;
  stopping_ = stopping_ ||
              (spec_.stop_fraction > 0 && now.axial > spec_.min_strain && now.axial > peak_strain_ &&
               now.deviator < spec_.stop_fraction * peak_) ||
              now.axial >= spec_.max_strain;
  return stopping_ && on_grid;
}

}  // namespace rdea::dem
