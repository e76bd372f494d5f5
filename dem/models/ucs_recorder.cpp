#include "dem/models/ucs_recorder.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <string>

#include "dem/models/failure_diagnostics.hpp"
#include "uq/statistics/families.hpp"
#include "uq/core/diagnostics.hpp"

namespace rdea::dem {

UcsRecorder::UcsRecorder(const std::vector<double>& alpha, std::size_t bonds, const UcsRecording& spec)
    : alpha_(alpha), spec_(spec), n_bonds_(static_cast<double>(bonds)), pct_(100.0 / static_cast<double>(alpha.size())),
      log_(alpha) {}

bool UcsRecorder::observe(const Simulation& sim) {
  const double strain = spec_.sign * sim.boundary<Platens>().state().strain();
  const double s = spec_.sign * sim.boundary<Platens>().state().stress();
  if (!std::isfinite(s)) throw NumericalFailure("the platen stress became non-finite at strain " + uq::format_g(strain));
  if (s > peak_) {
    peak_ = s;
    peak_strain_ = strain;
  }
  log_.absorb(sim, strain);
  const double dratio = static_cast<double>(sim.bonds().n_broken) / n_bonds_;
  const auto weak = static_cast<double>(log_.dispersed_weak()), strong = static_cast<double>(log_.dispersed_strong());
  if (onset_strain_ < 0 && dratio >= spec_.onset_damage) {
    onset_strain_ = strain;
    onset_stress_ = s;
    weak_share_onset_ = weak / (weak + strong);
  }
  // Record every grid strain crossed in this step (stress interpolated linearly).
  while (static_cast<double>(stress_.size()) * spec_.strain_step <= strain) {
    const double e = static_cast<double>(stress_.size()) * spec_.strain_step;
    const double w = strain > prev_strain_ ? (e - prev_strain_) / (strain - prev_strain_) : 1.0;
    stress_.push_back(prev_stress_ + w * (s - prev_stress_));
    damage_.push_back(dratio);
    weak_pct_.push_back(pct_ * weak);
    strong_pct_.push_back(pct_ * strong);
    if (gauges_) gauges_->sample(sim, log_.at.size());
  }
  const bool on_grid = stress_.size() > recorded_;
  recorded_ = stress_.size();
  prev_strain_ = strain;
  prev_stress_ = s;
  // Not before modulus_strain: stress chatter at the first contacts must not end a run.
  stopping_ = stopping_ ||
              (spec_.stop_fraction > 0 && strain > spec_.modulus_strain && strain > peak_strain_ &&
               s < spec_.stop_fraction * peak_) ||
              strain >= spec_.max_strain;
  return stopping_ && on_grid;
}

std::string UcsRecorder::status(const Simulation& sim) const {
  std::ostringstream m;
  m.precision(3);
  m << "strain " << 100.0 * prev_strain_ << " %, " << prev_stress_ / 1e6 << " MPa (peak " << peak_ / 1e6 << "), "
    << sim.bonds().n_broken << " bonds broken";
  return m.str();
}

std::pair<double, double> beta_fit_bounds(const std::vector<double>& zone, std::pair<double, double> bounds) {
  if (zone.empty()) return bounds;
  const double tol = kBetaBoundsTolerance * (bounds.second - bounds.first);
  const auto [lo, hi] = std::minmax_element(zone.begin(), zone.end());
  if (*lo <= bounds.first && *lo > bounds.first - tol) bounds.first = *lo - tol;
  if (*hi >= bounds.second && *hi < bounds.second + tol) bounds.second = *hi + tol;
  return bounds;
}

std::vector<uq::OutputSpec> end_state_outputs() {
  return {
      {"damage_ratio", uq::OutputKind::scalar, "1", "broken / initial bonds when the run stopped"},
      {"fragments", uq::OutputKind::scalar, "1", "bond-connected clusters at the end (single particles included)"},
      {"largest_fragment", uq::OutputKind::scalar, "1", "particles in the largest cluster / all particles"},
      {"alpha_mean", uq::OutputKind::scalar, "1", "mean alpha over the particles (a control variate)"},
  };
}

void write_end_state(const Simulation& sim, uq::Outputs& out) {
  const std::vector<double>& alpha = sim.particles().alpha;
  const auto n = static_cast<double>(alpha.size());
  const Fragments frag = fragments(alpha.size(), sim.bonds());
  out.set("damage_ratio", static_cast<double>(sim.bonds().n_broken) / static_cast<double>(sim.bonds().size()));
  out.set("fragments", static_cast<double>(frag.count));
  out.set("largest_fragment", static_cast<double>(frag.largest) / n);
  out.set("alpha_mean", std::accumulate(alpha.begin(), alpha.end(), 0.0) / n);
}

void write_run_diagnostics(const Simulation& sim, uq::Outputs& out) {
  out.diagnostic("time_step", sim.time_step());
  out.diagnostic("steps", static_cast<double>(sim.steps()));
  out.diagnostic("bonds", static_cast<double>(sim.bonds().size()));
  out.diagnostic("threads", static_cast<double>(sim.options().threads));
  out.diagnostic("ejected_particles", static_cast<double>(sim.ejected_particles()));
}

std::size_t UcsRecorder::longest_series(bool store_alpha) const {
  return std::max({stress_.size(), log_.x.size(), store_alpha ? alpha_.size() : std::size_t{0}});
}

void UcsRecorder::write(const Simulation& sim, const std::vector<Vec3>& centres, double residual,
                        const UcsOutputOptions& o, uq::Outputs& out) {
  const std::size_t n = alpha_.size();
  const double young = fit_modulus(stress_, spec_.strain_step, peak_, peak_strain_, o.modulus);
  const std::vector<std::uint8_t>& dispersed = log_.dispersed();
  std::vector<double> zone;
  for (std::size_t i = 0; i < n; ++i) {
    if (dispersed[i] != 0U) zone.push_back(alpha_[i]);
  }
  const double zone_mean = zone.empty() ? 0.0 : std::accumulate(zone.begin(), zone.end(), 0.0) / static_cast<double>(zone.size());
  const Fragments frag = fragments(n, sim.bonds());
  const std::size_t dweak = log_.dispersed_weak();
  const double dispersed_all = static_cast<double>(dweak + log_.dispersed_strong());
  std::size_t n_weak = 0;
  for (double a : alpha_) n_weak += a <= 1.0 ? 1 : 0;

  out.set("ucs", peak_);
  out.set("strain_at_ucs", peak_strain_);
  out.set("young_modulus", young);
  out.set("onset_strain", onset_strain_ >= 0 ? onset_strain_ : sim.boundary<Platens>().state().strain());
  out.set("initiation_ratio", onset_strain_ >= 0 ? onset_stress_ / peak_ : 1.0);
  out.set("damage_ratio", static_cast<double>(sim.bonds().n_broken) / n_bonds_);
  out.set("weak_share_all", static_cast<double>(n_weak) / static_cast<double>(n));
  out.set("weak_share_onset", weak_share_onset_);
  out.set("weak_share_final", dispersed_all > 0 ? static_cast<double>(dweak) / dispersed_all : 0.0);
  out.set("damage_zone_alpha_mean", zone_mean);
  out.set("alpha_mean", std::accumulate(alpha_.begin(), alpha_.end(), 0.0) / static_cast<double>(n));
  out.set("fragments", static_cast<double>(frag.count));
  out.set("largest_fragment", static_cast<double>(frag.largest) / static_cast<double>(n));
  out.set("energy_residual", residual);
  out.set("stop_strain", sim.boundary<Platens>().state().strain());
  if (o.beta_bounds) {
    std::string why;
    const auto fit = zone.size() >= 3 ? uq::fit_family("beta", zone, beta_fit_bounds(zone, *o.beta_bounds), why) : nullptr;
    if (!fit) {
      throw std::runtime_error("Beta fit of the damage zone's alpha failed" +
                               (zone.size() < 3 ? std::string(": fewer than 3 dispersed particles") : ": " + why));
    }
    const auto params = fit->parameters();
    out.set("damage_zone_beta_a", params.at("a").get<double>());
    out.set("damage_zone_beta_b", params.at("b").get<double>());
  }
  if (gauges_) {
    write_gauge_outputs(*gauges_, {stress_, spec_.strain_step, peak_, peak_strain_, young, o.modulus}, log_, "", out);
  }
  out.set_series("stress", std::move(stress_));
  out.set_series("damage", std::move(damage_));
  out.set_series("dispersed_weak_pct", std::move(weak_pct_));
  out.set_series("dispersed_strong_pct", std::move(strong_pct_));
  if (o.store_alpha) {
    out.set_series("alpha", alpha_);
    out.set_series("damage_zone_alpha", std::move(zone));
  }
  std::vector<double> sx, sz, sa, sd;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::abs(centres[i].y() - o.section_y) >= o.section_half) continue;
    sx.push_back(centres[i].x());
    sz.push_back(centres[i].z());
    sa.push_back(alpha_[i]);
    sd.push_back(dispersed[i] != 0U ? 1.0 : 0.0);
  }
  out.set_series("section_x", std::move(sx));
  out.set_series("section_z", std::move(sz));
  out.set_series("section_alpha", std::move(sa));
  out.set_series("section_dispersed", std::move(sd));
  write_failure_diagnostics({centres, sim.particles().radius, sim.bonds()}, log_, peak_strain_, out);
  write_break_log(log_, out);
}

std::vector<uq::OutputSpec> break_log_outputs(const std::string& load) {
  return {
      {"break_strain", uq::OutputKind::series, "1", load + " at which each bond broke, in breaking order"},
      {"break_x", uq::OutputKind::series, "m", "x of each broken bond's midpoint"},
      {"break_y", uq::OutputKind::series, "m", "y of each broken bond's midpoint"},
      {"break_z", uq::OutputKind::series, "m", "z of each broken bond's midpoint"},
      {"break_mode", uq::OutputKind::series, "1", "largest term of each break: 0 tension, 1 shear, 2 bending, 3 twisting"},
  };
}

void write_break_log(BreakLog& log, uq::Outputs& out) {
  out.set_series("break_strain", std::move(log.at));
  out.set_series("break_x", std::move(log.x));
  out.set_series("break_y", std::move(log.y));
  out.set_series("break_z", std::move(log.z));
  out.set_series("break_mode", std::move(log.mode));
}

}  // namespace rdea::dem
