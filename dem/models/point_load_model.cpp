#include "dem/models/point_load_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "dem/break_log.hpp"
#include "dem/experiment.hpp"
#include "dem/models/failure_diagnostics.hpp"
#include "dem/models/point_load_indenters.hpp"
#include "uq/core/diagnostics.hpp"
#include "dem/models/ucs_recorder.hpp"  // end_state_outputs, write_end_state, write_run_diagnostics

namespace rdea::dem {

using nlohmann::json;

uq::ComponentInfo PointLoadModel::info() {
  uq::ComponentInfo info = lab_test_info(
      "dem.point_load",
      "Point-load test (ISRM block test) of a bonded sphere packing between two rigid spherical tips on its axis, with "
      "random-field micro-properties: peak force, point-load index P / De^2 and its size-corrected Is(50). The "
      "example of a lab test added by its own files.");
  auto& d = info.params;
  d.add("tip_ratio", uq::ParamType::number).with_unit("1").above(0).at_most(1).with_default(0.1)
      .with_doc("Radius of the spherical loading tips / the specimen's height (ISRM: 5 mm tips on a 50 mm specimen).");
  declare_material_params(d);
  d.add("strain_rate", uq::ParamType::number).with_unit("1/s").above(0).with_default(1.0)
      .with_doc("Closure rate of the loading points / their initial distance D.");
  d.add("ramp_strain", uq::ParamType::number).with_unit("1").at_least(0).with_default(1e-4)
      .with_doc("Closure strain over which the tips' speed ramps up from zero.");
  declare_time_step_params(d);
  declare_run_control(d, 0.5,
                      "Stop once past the peak, with bonds broken, the force falls below this fraction of the peak (0: run "
                      "to max_strain).",
                      0.05, "Stop at this closure strain at the latest.", 1e-5, "closure strain");
  declare_energy_param(d);
  d.add("max_strain_per_transit", uq::ParamType::number).with_unit("1").above(0).with_default(1e-3)
      .with_doc("A realization whose tips close by more than this strain during one elastic wave transit fails: its "
                "loading is dynamic.");
  declare_output_and_thread_params(d);
  d.check([](const json& p, const std::string& path, const uq::ResolveContext& study, uq::Diagnostics& diag) {
    check_specimen_params(p, path, study, diag);
    check_curve_grid(p, path, diag);
  });
  info.outputs = {
      {"peak_force", uq::OutputKind::scalar, "N", "the peak force P between the tips"},
      {"point_load_index", uq::OutputKind::scalar, "Pa", "Is = P / De^2, De^2 = 4 W D / pi (W the smaller width, D the "
                                                         "initial distance of the loading points)"},
      {"point_load_index_50", uq::OutputKind::scalar, "Pa", "Is(50) = (De / 50 mm)^0.45 Is (ISRM size correction)"},
      {"equivalent_diameter", uq::OutputKind::scalar, "m", "De"},
      {"strain_at_peak", uq::OutputKind::scalar, "1", "closure / D at the peak"},
      {"energy_residual", uq::OutputKind::scalar, "1", "|energy balance residual| / |tip work| at the end"},
      {"stop_strain", uq::OutputKind::scalar, "1", "closure / D when the run stopped"},
      {"force", uq::OutputKind::series, "N", "P at closure strains 0, strain_step, ... up to the stop", "closure strain",
       "strain_step"},
  };
  for (auto& spec : end_state_outputs()) info.outputs.push_back(std::move(spec));
  for (auto& spec : failure_outputs()) info.outputs.push_back(std::move(spec));
  for (auto& spec : break_log_outputs("closure strain")) info.outputs.push_back(std::move(spec));
  return info;
}

PointLoadModel::PointLoadModel(const uq::BuildContext& context)
    : LabTestModel(info().outputs, make_packing(context.params, context.params.at("aspect").get<double>()), context) {
  const json& p = context.params;
  loading_ = {p.at("strain_rate").get<double>(), p.at("ramp_strain").get<double>(), 1.0,
              p.at("max_strain_per_transit").get<double>()};
  const Vec3 size = packing_.box.size();
  tip_radius_ = p.at("tip_ratio").get<double>() * size.z();
  width_ = std::min(size.x(), size.y());
  scene_.boundaries.push_back([tip = tip_radius_, rate = loading_.strain_rate, ramp = loading_.ramp_time()](
                                  const Particles& particles, double multiplier) -> std::unique_ptr<Boundary> {
    return std::make_unique<PointIndenters>(particles, tip, rate, ramp, multiplier);
  });
  scene_.domain_lo = packing_.box.lo - size;
  scene_.domain_hi = packing_.box.hi + size;
  run_ = RunControl::from(p);
  config_.check_time_step(packing_, scene_);  // validate refuses what run would
  check_predicted_steps(loading_.prediction(run_.max_strain, loading_.strain_rate));
}

namespace {

/// The tips close at their own ramped speed: nothing to set between steps.
class ConstantRate final : public LoadingProtocol {
 public:
  void after_step(Simulation& /*sim*/) override {}
};

/// P on the closure-strain grid (the first step at or past each point), its peak, the break log
/// and the stop: past the peak below stop_fraction × the peak once bonds broke (after 10 grid
/// points), or at max_strain.
class PointLoadRecorder final : public Recorder {
 public:
  /// `alpha`: the scene's field coefficients (they must outlive the recorder).
  PointLoadRecorder(const std::vector<double>& alpha, double step, double stop_fraction, double max_strain)
      : step_(step), stop_fraction_(stop_fraction), max_strain_(max_strain), log_(alpha) {}
  bool observe(const Simulation& sim) override {
    const PointIndenters& tips = sim.boundary<PointIndenters>();
    const double strain = tips.strain(), force = tips.state().force();
    while (strain >= static_cast<double>(force_.size()) * step_) force_.push_back(force);
    if (force > peak_) {
      peak_ = force;
      peak_strain_ = strain;
    }
    log_.absorb(sim, strain);
    // A drop counts once bonds broke: before, the force only rings (a tip rolling a loose particle).
    const bool dropped = stop_fraction_ > 0 && sim.bonds().n_broken > 0 && force_.size() > 10 && force < stop_fraction_ * peak_;
    return dropped || strain >= max_strain_;
  }
  [[nodiscard]] std::string status(const Simulation& sim) const override {
    std::ostringstream m;
    m.precision(3);
    m << "closure " << 100.0 * sim.boundary<PointIndenters>().strain() << " %, P " << peak_ << " N at peak";
    return m.str();
  }
  [[nodiscard]] const std::vector<double>& force() const { return force_; }
  [[nodiscard]] double peak() const { return peak_; }
  [[nodiscard]] double peak_strain() const { return peak_strain_; }
  [[nodiscard]] BreakLog& breaks() { return log_; }

 private:
  double step_, stop_fraction_, max_strain_;
  BreakLog log_;
  std::vector<double> force_;
  double peak_ = 0.0, peak_strain_ = 0.0;
};

}  // namespace

void PointLoadModel::evaluate_impl(const uq::SampleInput& input, uq::Outputs& out) const {
  Simulation sim = config_.specimen(packing_, input, scene_);
  const PointIndenters& tips = sim.boundary<PointIndenters>();
  const double D = tips.state().height0;
  // Quasi-static: the tips may close only a little while an elastic wave crosses the specimen.
  const Particles& P = sim.particles();
  double young = 0.0;
  for (double e : P.young) young += e;
  const double transit = D / std::sqrt(young / static_cast<double>(P.size()) / config_.material(input).density);
  if (loading_.strain_rate * transit > loading_.max_strain_per_transit) {
    throw std::runtime_error("the loading is dynamic: strain_rate x the wave transit " + uq::format_g(transit) +
                             " s exceeds max_strain_per_transit; lower strain_rate");
  }
  ConstantRate protocol;
  PointLoadRecorder rec(P.alpha, run_.strain_step, run_.stop_fraction, run_.max_strain);
  run_test(sim, protocol, rec, loading_.max_steps(run_.max_strain, loading_.strain_rate, sim.time_step()), "max_strain",
           input.progress);
  const double residual = checked_energy_residual(sim, config_.max_energy_residual);
  const double de2 = 4.0 * width_ * D / std::numbers::pi;  // ISRM block test: De² = 4 W D / π
  const double de = std::sqrt(de2);
  out.set("peak_force", rec.peak());
  out.set("point_load_index", rec.peak() / de2);
  out.set("point_load_index_50", std::pow(de / 0.05, 0.45) * rec.peak() / de2);
  out.set("equivalent_diameter", de);
  out.set("strain_at_peak", rec.peak_strain());
  out.set("energy_residual", residual);
  out.set("stop_strain", tips.strain());
  out.set_series("force", rec.force());
  write_end_state(sim, out);
  write_failure_diagnostics({packing_.centre, P.radius, sim.bonds()}, rec.breaks(), rec.peak_strain(), out);
  write_break_log(rec.breaks(), out);
  out.diagnostic("tip_radius", tips.tip_radius());
  out.diagnostic("loading_distance", D);
  write_run_diagnostics(sim, out);
}

}  // namespace rdea::dem
