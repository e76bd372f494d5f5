#include "dem/models/failure_diagnostics.hpp"
#include "dem/models/triaxial_model.hpp"

#include <sstream>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>

#include "dem/models/crack_thresholds.hpp"
#include "dem/platens.hpp"
#include "dem/models/triaxial_recorder.hpp"
#include "dem/models/ucs_recorder.hpp"

namespace rdea::dem {

using nlohmann::json;

uq::ComponentInfo TriaxialModel::info() {
  uq::ComponentInfo info = lab_test_info(
      "dem.triaxial",
      "Confined compression of a bonded sphere packing between platens inside four servo-controlled frictionless "
      "walls, with random-field micro-properties: peak axial stress at a confining stress, E, Poisson's ratio, "
      "volumetric strain, dilatancy onset and the bulk modulus of the hydrostatic stage.");
  auto& d = info.params;
  declare_material_params(d);
  d.add("confining_stress", uq::ParamType::number).with_unit("Pa").at_least(0).at_most(1e9).with_default(1e6)
      .with_doc("sigma_3: the stress the side walls hold on the specimen (0: they only follow it, a UCS test in a "
                "frictionless box).");
  d.add("confining_rate", uq::ParamType::number).with_unit("1/s").above(0).with_default(2.0)
      .with_doc("The servo target of the hydrostatic stage rises at this x the particles' mean E per second "
                "(sigma_3 is reached after sigma_3 / (E confining_rate)).");
  d.add("settle_tolerance", uq::ParamType::number).with_unit("1").above(0).at_most(0.1).with_default(2e-3)
      .with_doc("The hydrostatic stage ends once all six faces have carried sigma_3 within this fraction for two "
                "elastic wave transits (it fails after 200).");
  d.add("servo_gain", uq::ParamType::number).with_unit("1").above(0).at_most(1).with_default(0.9)
      .with_doc("Share of a face's stress error its servo would remove in one step against a rigid specimen.");
  d.add("servo_integral_transits", uq::ParamType::number).with_unit("1").at_least(0).with_default(0.2)
      .with_doc("Time constant of the servo's integral term in elastic wave transits (0: proportional only, which "
                "lags behind a dilating specimen).");
  d.add("strain_rate", uq::ParamType::number).with_unit("1/s").above(0).with_default(1.0)
      .with_doc("Axial strain rate of the platens after the hydrostatic stage.");
  d.add("platen_friction", uq::ParamType::number).with_unit("1").at_least(0).at_most(10).with_default(0.0)
      .with_doc("Coulomb friction coefficient of the particle-platen contacts (as dem.ucs's platen_friction; the "
                "side walls stay frictionless). 0: frictionless.");
  d.add("glue_band", uq::ParamType::number).with_unit("1").at_least(0).at_most(10).with_default(0.0)
      .with_doc("Glue the particles whose surface lies within glue_band x the largest radius of a platen at the start "
                "to it, as dem.ucs's glue_band (docs/theory.md 'Glued platens'): with the same glue_band and "
                "platen_friction, the sigma_3 = 0 point of an envelope is dem.ucs's specimen end condition, as a "
                "laboratory series uses one set of platens. The side walls are never glued. 0: contact only.");
  declare_glue_ends_param(d);
  declare_elastic_rate_param(d);
  declare_time_step_params(d);
  declare_run_control(d, 0.8, "Stop once past the peak the deviator stress falls below this fraction of its peak (0: run to max_strain).",
                      0.03, "Stop at this axial strain (from the end of the hydrostatic stage) at the latest.", 5e-5, "axial strain");
  d.add("modulus_stress_range", uq::ParamType::number_list).with_unit("1").with_default(json::array({0.1, 0.5}))
      .with_doc("[lower, upper] deviator levels as fractions of its peak between which E and Poisson's ratio are the "
                "least-squares slopes of the rising branch.");
  declare_energy_param(d);
  d.add("max_strain_per_transit", uq::ParamType::number).with_unit("1").above(0).with_default(1e-3)
      .with_doc("A realization whose platens strain it by more than this during one elastic wave transit fails (its "
                "loading is dynamic); the servos move no face faster either.");
  declare_gauge_params(d);
  declare_output_and_thread_params(d);
  d.check([](const json& p, const std::string& path, const uq::ResolveContext& study, uq::Diagnostics& diag) {
    check_specimen_params(p, path, study, diag);
    check_gauge_params(p, path, diag);
    check_curve_params(p, path, diag);
    check_glue_ends(p, path, diag);
  });
  info.outputs = {
      {"peak_stress", uq::OutputKind::scalar, "Pa", "sigma_1 at the peak: the largest axial stress (platen force / the walls' cross-section)"},
      {"peak_deviator", uq::OutputKind::scalar, "Pa", "sigma_1 - sigma_3 at the peak"},
      {"strain_at_peak", uq::OutputKind::scalar, "1", "axial strain at the peak"},
      {"young_modulus", uq::OutputKind::scalar, "Pa", "slope of deviator against axial strain between modulus_stress_range x its peak"},
      {"poisson_ratio", uq::OutputKind::scalar, "1", "- slope of lateral against axial strain over the same points"},
      {"volumetric_strain_at_peak", uq::OutputKind::scalar, "1", "1 - V / V0 at the peak (compaction +)"},
      {"dilatancy_strain", uq::OutputKind::scalar, "1", "axial strain where the volume is least before the peak: the onset of dilatancy"},
      {"dilatancy_ratio", uq::OutputKind::scalar, "1", "deviator there / its peak"},
      {"bulk_modulus", uq::OutputKind::scalar, "Pa", "sigma_3 / the volumetric strain of the hydrostatic stage (0 at sigma_3 = 0)"},
      {"confinement_error", uq::OutputKind::scalar, "1",
       "largest |wall stress - sigma_3| / sigma_3 over the walls and the strain_step intervals from the start of axial "
       "loading to the peak, each wall's stress averaged over the interval's steps (at sigma_3 = 0: largest wall "
       "stress / peak deviator)"},
      {"confinement_error_step", uq::OutputKind::scalar, "1",
       "the same of single steps' wall stresses, which jump when a bond next to a wall breaks"},
      {"damage_ratio", uq::OutputKind::scalar, "1", "broken / initial bonds when the run stopped"},
      {"alpha_mean", uq::OutputKind::scalar, "1", "mean alpha over the particles (a control variate)"},
      {"energy_residual", uq::OutputKind::scalar, "1", "|energy balance residual| / (|platen work| + |wall work|) at the end"},
      {"stop_strain", uq::OutputKind::scalar, "1", "axial strain when the run stopped"},
      {"deviator_stress", uq::OutputKind::series, "Pa", "sigma_1 - sigma_3 at axial strains 0, strain_step, 2 strain_step, ... up to the stop", "axial strain", "strain_step"},
      {"volumetric_strain", uq::OutputKind::series, "1", "1 - V / V0 on the same grid (V0: after the hydrostatic stage)", "axial strain", "strain_step"},
      {"lateral_strain", uq::OutputKind::series, "1", "1 - W / W0, mean of x and y, on the same grid (expansion -)", "axial strain", "strain_step"},
      {"lateral_stress", uq::OutputKind::series, "Pa", "mean stress of the four walls over each grid interval", "axial strain", "strain_step"},
      {"damage", uq::OutputKind::series, "1", "damage ratio on the same grid", "axial strain", "strain_step"},
  };
  for (auto& spec : failure_outputs()) info.outputs.push_back(std::move(spec));
  for (auto& spec : break_log_outputs("axial strain")) info.outputs.push_back(std::move(spec));
  for (auto& spec : gauge_outputs("gauge_", "deviator stress")) info.outputs.push_back(std::move(spec));
  return info;
}

TriaxialModel::TriaxialModel(const uq::BuildContext& context)
    : LabTestModel(info().outputs, make_packing(context.params, context.params.at("aspect").get<double>()), context) {
  const json& p = context.params;
  scene_.platens.enabled = true;
  scene_.platens.strain_rate = p.at("strain_rate").get<double>();
  scene_.platens.friction = p.at("platen_friction").get<double>();
  glue_end_layers(p);
  scene_.side_walls = true;
  const Vec3 size = packing_.box.size();
  scene_.domain_lo = packing_.box.lo - size;
  scene_.domain_hi = packing_.box.hi + size;
  loading_.confining_stress = p.at("confining_stress").get<double>();
  loading_.settle_tolerance = p.at("settle_tolerance").get<double>();
  loading_.servo_gain = p.at("servo_gain").get<double>();
  loading_.servo_integral_transits = p.at("servo_integral_transits").get<double>();
  loading_.axial.strain_rate = scene_.platens.strain_rate;
  loading_.axial.elastic_rate_factor = p.at("elastic_rate_factor").get<double>();
  loading_.axial.max_strain_per_transit = p.at("max_strain_per_transit").get<double>();
  confining_rate_ = p.at("confining_rate").get<double>();
  const auto range = p.at("modulus_stress_range").get<std::vector<double>>();
  modulus_ = ModulusRule{ModulusRule::Kind::stress, range[0], range[1], 0.0};
  run_ = RunControl::from(p);
  config_.check_time_step(packing_, scene_);  // validate refuses what run would
  // At the mean material: the transit over the packing's height at √(E/ρ) (TriaxialLoading).
  const Material& m = config_.nominal_material();
  check_confinement(m);  // before the step prediction: an impossible σ₃ is the first thing to say
  check_predicted_steps(prediction(loading_.confining_stress / (m.young * confining_rate_),
                                   packing_.box.size().z() / std::sqrt(m.young / m.density)));
  gauges_ = GaugeLayout(packing_.centre, packing_.radius, GaugeSpec::from(p));
}

void TriaxialModel::check_confinement(const Material& m) const {
  // The hydrostatic stage compacts the specimen by ε_v = σ₃ / K. K = E / (3 (1 − 2ν)) is the bulk
  // modulus of the particles' own material, stiffer than any packing of them (bonds and pores
  // soften it), so σ₃ / K is a lower bound of ε_v: beyond the pore space the spheres would have to
  // overlap by more than their own volume, and the "test" measures the contact law's overlap.
  const double bulk = m.young / (3.0 * (1.0 - 2.0 * m.bond.poisson));
  const double strain = loading_.confining_stress / bulk;
  const double pores = packing_.porosity();
  if (!(strain > pores)) return;
  std::ostringstream msg;
  msg.precision(3);
  msg << "sigma_3 = " << loading_.confining_stress << " Pa compacts the specimen hydrostatically by a volumetric "
      << "strain of at least sigma_3 / K = " << strain << " (K = E / (3 (1 - 2 nu)) = " << bulk
      << " Pa, the particles' own bulk modulus; a bonded packing is softer), more than its pore space (porosity "
      << pores << "): the spheres would overlap by more than their volume. At most " << pores * bulk
      << " Pa is allowed with this material; lower confining_stress (or raise young_modulus)";
  throw uq::InputError("/model/confining_stress", msg.str());
}

StepPrediction TriaxialModel::prediction(double confining_time, double transit) const {
  // The ramp of the servo target, the settling (it fails after max_settle_transits; 10 more
  // transits cover the hold of settle_transits), the axial loading to max_strain (its elastic
  // phase only goes faster). The settling's steps are set by the particles across the height.
  return {{{"confining_rate", confining_time},
           {"particles", (loading_.max_settle_transits + 10.0) * transit},
           {"strain_rate", run_.max_strain / loading_.axial.strain_rate}}};
}

void TriaxialModel::evaluate_impl(const uq::SampleInput& input, uq::Outputs& out) const {
  Simulation sim = config_.specimen(packing_, input, scene_);
  const Particles& P = sim.particles();
  const std::size_t n = P.size();
  TriaxialLoadingSpec loading = loading_;
  const double young_mean = std::accumulate(P.young.begin(), P.young.end(), 0.0) / static_cast<double>(n);
  loading.confining_time = loading.confining_stress / (young_mean * confining_rate_);
  TriaxialLoading protocol(sim, loading, config_.material(input).density);
  const double s3 = loading.confining_stress;
  TriaxialRecorder rec(protocol, P.alpha, sim.bonds().size(), {s3, run_.strain_step, 3e-3, run_.stop_fraction, run_.max_strain});
  rec.attach_gauges(gauges_);
  run_test(sim, protocol, rec, prediction(loading.confining_time, protocol.transit()).bound(sim.time_step()), "max_strain",
           input.progress);
  const double residual = checked_energy_residual(sim, config_.max_energy_residual);
  const std::vector<double>& q = rec.deviator();
  const double peak = rec.peak_deviator(), peak_strain = rec.peak_strain();
  const auto peak_k = std::min(q.size() - 1, static_cast<std::size_t>(std::lround(peak_strain / run_.strain_step)));
  const std::vector<double>& vol = rec.volumetric();
  const auto least = static_cast<std::size_t>(std::max_element(vol.begin(), vol.begin() + static_cast<std::ptrdiff_t>(peak_k) + 1) - vol.begin());
  out.set("peak_stress", s3 + peak);
  out.set("peak_deviator", peak);
  out.set("strain_at_peak", peak_strain);
  const double young = fit_modulus(q, run_.strain_step, peak, peak_strain, modulus_);
  out.set("young_modulus", young);
  // fit_modulus has refused fewer than 3 points
  out.set("poisson_ratio", poisson_ratio_fit(q, rec.lateral(), run_.strain_step, peak, peak_strain, modulus_).value_or(0.0));
  out.set("volumetric_strain_at_peak", vol[peak_k]);
  out.set("dilatancy_strain", static_cast<double>(least) * run_.strain_step);
  out.set("dilatancy_ratio", peak > 0 ? q[least] / peak : 0.0);
  out.set("bulk_modulus", s3 > 0 ? s3 / protocol.hydrostatic_strain() : 0.0);
  out.set("confinement_error", rec.confinement_error());
  out.set("confinement_error_step", rec.confinement_error_step());
  out.set("damage_ratio", static_cast<double>(sim.bonds().n_broken) / static_cast<double>(sim.bonds().size()));
  out.set("alpha_mean", std::accumulate(P.alpha.begin(), P.alpha.end(), 0.0) / static_cast<double>(n));
  out.set("energy_residual", residual);
  out.set("stop_strain", rec.strain());
  out.set_series("deviator_stress", q);
  out.set_series("volumetric_strain", vol);
  out.set_series("lateral_strain", rec.lateral());
  out.set_series("lateral_stress", rec.lateral_stress());
  out.set_series("damage", rec.damage());
  if (const GaugeTrack* gauges = rec.gauges()) {
    write_gauge_outputs(*gauges, {q, run_.strain_step, peak, peak_strain, young, modulus_}, rec.breaks(), "gauge_", out);
  }
  write_failure_diagnostics({packing_.centre, P.radius, sim.bonds()}, rec.breaks(), peak_strain, out);
  write_break_log(rec.breaks(), out);
  out.diagnostic("hydrostatic_steps", static_cast<double>(protocol.confining_steps()));
  out.diagnostic("strain_per_transit", protocol.platen_loading().strain_per_transit());
  if (const std::size_t glued = sim.boundary<Platens>().glued(); glued > 0) {  // glue_band > 0
    out.diagnostic("glued_particles", static_cast<double>(glued));
  }
  write_run_diagnostics(sim, out);
}

}  // namespace rdea::dem
