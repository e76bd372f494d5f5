#include "dem/models/failure_diagnostics.hpp"
#include "dem/models/tension_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>

#include "dem/models/ucs_recorder.hpp"
#include "dem/platen_loading.hpp"
#include "uq/core/diagnostics.hpp"

namespace rdea::dem {

using nlohmann::json;

uq::ComponentInfo TensionModel::info() {
  uq::ComponentInfo info = lab_test_info(
      "dem.tension",
      "Direct tension of a bonded sphere packing through end platens glued to its end layers, with random-field "
      "micro-properties: tensile strength, strain at it and Young's modulus in tension.");
  auto& d = info.params;
  d.add("end_trim", uq::ParamType::number).with_unit("1").at_least(0).with_default(4.0)
      .with_doc("Cut away the particles within end_trim x the largest radius of the packing's top and bottom faces "
                "before gluing: the layers a generated packing has next to its box walls are looser (coordination "
                "4.7-4.9 within 2.5 diameters of the faces against 5.9 inside, paper-size packing), and a sample "
                "pulled through them broke there (7 of 8 paper-size realizations untrimmed, 1 of 8 at 4). 0: the "
                "dem.ucs prism itself.");
  d.add("grip_band", uq::ParamType::number).with_unit("1").above(0).with_default(1.0)
      .with_doc("Particles whose surface lies within grip_band x the largest radius of an end face are glued to its "
                "platen (the bonded end caps the sample is pulled by).");
  declare_material_params(d);
  d.add("strain_rate", uq::ParamType::number).with_unit("1/s").above(0).with_default(1.0)
      .with_doc("Axial extension rate of the platens.");
  d.add("ramp_strain", uq::ParamType::number).with_unit("1").at_least(0).with_default(2e-4)
      .with_doc("Extension over which the platen speed ramps up from zero. Glued ends take the whole sample from the "
                "first step: a sudden start rings its axial mode (about 1.5 % of the stress on the paper's sample at "
                "1 /s); a ramp over a few of its periods does not.");
  declare_elastic_rate_param(d);
  declare_time_step_params(d);
  declare_run_control(d, 0.3, "Stop once past the peak the tensile stress falls below this fraction of the peak (0: run to max_strain).",
                      0.01, "Stop at this axial extension at the latest.", 1e-5, "axial extension");
  d.add("modulus_stress_range", uq::ParamType::number_list).with_unit("1").with_default(json::array({0.1, 0.5}))
      .with_doc("[lower, upper] tensile stress levels as fractions of the tensile strength between which E is the "
                "least-squares slope of the rising branch.");
  declare_energy_param(d);
  d.add("max_strain_per_transit", uq::ParamType::number).with_unit("1").above(0).with_default(1e-3)
      .with_doc("A realization whose platens extend the sample by more than this during one elastic wave transit fails: "
                "its loading is dynamic.");
  declare_output_and_thread_params(d);
  d.check([](const json& p, const std::string& path, const uq::ResolveContext& study, uq::Diagnostics& diag) {
    check_specimen_params(p, path, study, diag);
    check_curve_params(p, path, diag);
  });
  info.outputs = {
      {"tensile_strength", uq::OutputKind::scalar, "Pa", "the peak tensile stress: platen force / the sample's cross-section"},
      {"strain_at_peak", uq::OutputKind::scalar, "1", "axial extension at the peak"},
      {"young_modulus", uq::OutputKind::scalar, "Pa", "slope of the rising branch between modulus_stress_range x the peak"},
      {"end_break_share", uq::OutputKind::scalar, "1",
       "share of the broken bonds within 15 % of the sample's height of an end face: near 1 the sample failed at a "
       "grip, and tensile_strength is the end zone's, not the bulk's"},
      {"energy_residual", uq::OutputKind::scalar, "1", "|energy balance residual| / |platen work| at the end"},
      {"stop_strain", uq::OutputKind::scalar, "1", "axial extension when the run stopped"},
      {"stress", uq::OutputKind::series, "Pa", "tensile stress at extensions 0, strain_step, 2 strain_step, ... up to the stop", "axial extension", "strain_step"},
      {"damage", uq::OutputKind::series, "1", "damage ratio on the same grid", "axial extension", "strain_step"},
  };
  for (auto& spec : end_state_outputs()) info.outputs.push_back(std::move(spec));
  for (auto& spec : failure_outputs()) info.outputs.push_back(std::move(spec));
  for (auto& spec : break_log_outputs("axial extension")) info.outputs.push_back(std::move(spec));
  return info;
}

Packing trim_ends(const Packing& packing, double trim) {
  if (trim <= 0.0) return packing;
  const double r_max = *std::max_element(packing.radius.begin(), packing.radius.end());
  const double lo = packing.box.lo.z() + trim * r_max, hi = packing.box.hi.z() - trim * r_max;
  Packing cut;
  std::vector<std::int64_t> index(packing.centre.size(), -1);
  for (std::size_t i = 0; i < packing.centre.size(); ++i) {
    const double z = packing.centre[i].z(), r = packing.radius[i];
    if (z - r < lo || z + r > hi) continue;
    index[i] = static_cast<std::int64_t>(cut.centre.size());
    cut.centre.push_back(packing.centre[i]);
    cut.radius.push_back(r);
  }
  for (const auto& [i, j] : packing.bonds) {
    if (index[i] >= 0 && index[j] >= 0) cut.bonds.push_back({static_cast<std::uint32_t>(index[i]), static_cast<std::uint32_t>(index[j])});
  }
  if (cut.centre.size() < 2 || cut.bonds.empty()) {
    throw std::runtime_error("/model/end_trim: cutting " + uq::format_g(trim) + " x the largest radius off both ends leaves " +
                             std::to_string(cut.centre.size()) + " particles and " + std::to_string(cut.bonds.size()) +
                             " bonds; lower end_trim or use more particles");
  }
  cut.box = packing.box;
  cut.box.lo.z() = lo;
  cut.box.hi.z() = hi;
  return cut;
}

TensionModel::TensionModel(const uq::BuildContext& context)
    : LabTestModel(info().outputs,
                   trim_ends(make_packing(context.params, context.params.at("aspect").get<double>()),
                             context.params.at("end_trim").get<double>()),
                   context) {
  const json& p = context.params;
  loading_ = LabTestLoading::from(p, -1.0);  // the platens move apart
  loading_.configure_platens(scene_);
  scene_.platens.glue_band =
      p.at("grip_band").get<double>() * *std::max_element(packing_.radius.begin(), packing_.radius.end());
  const Vec3 size = packing_.box.size();
  scene_.domain_lo = packing_.box.lo - size;
  scene_.domain_hi = packing_.box.hi + size;
  const auto range = p.at("modulus_stress_range").get<std::vector<double>>();
  modulus_ = ModulusRule{ModulusRule::Kind::stress, range[0], range[1], 0.0};
  run_ = RunControl::from(p);
  config_.check_time_step(packing_, scene_);  // validate refuses what run would
  check_predicted_steps(loading_.prediction(run_.max_strain, loading_.strain_rate));
}

void TensionModel::evaluate_impl(const uq::SampleInput& input, uq::Outputs& out) const {
  Simulation sim = config_.specimen(packing_, input, scene_);
  PlatenLoading protocol(sim, loading_.spec(), config_.material(input).density);
  const Particles& P = sim.particles();
  // The UCS recorder with extension and tension positive; its stop rule waits 10 grid steps.
  UcsRecorder rec(P.alpha, sim.bonds().size(), {run_.strain_step, 10 * run_.strain_step, run_.stop_fraction, run_.max_strain, 2e-3, -1.0});
  run_test(sim, protocol, rec, loading_.max_steps(run_.max_strain, protocol.base_rate(), sim.time_step()), "max_strain",
           input.progress);
  const double residual = checked_energy_residual(sim, config_.max_energy_residual);
  out.set("tensile_strength", rec.peak());
  out.set("strain_at_peak", rec.peak_strain());
  out.set("young_modulus", fit_modulus(rec.stress(), run_.strain_step, rec.peak(), rec.peak_strain(), modulus_));
  const BreakLog& broken = rec.breaks();
  const double lo = packing_.box.lo.z(), height = packing_.box.size().z();
  std::size_t at_ends = 0;
  for (double z : broken.z) at_ends += (z - lo < 0.15 * height || lo + height - z < 0.15 * height) ? 1 : 0;
  out.set("end_break_share", broken.z.empty() ? 0.0 : static_cast<double>(at_ends) / static_cast<double>(broken.z.size()));
  write_end_state(sim, out);
  out.set("energy_residual", residual);
  out.set("stop_strain", -sim.boundary<Platens>().state().strain());
  out.set_series("stress", rec.stress());
  out.set_series("damage", rec.damage());
  write_failure_diagnostics({packing_.centre, P.radius, sim.bonds()}, rec.breaks(), rec.peak_strain(), out);
  write_break_log(rec.breaks(), out);
  out.diagnostic("glued_particles", static_cast<double>(sim.boundary<Platens>().glued()));
  out.diagnostic("strain_per_transit", protocol.strain_per_transit());
  write_run_diagnostics(sim, out);
}

}  // namespace rdea::dem
