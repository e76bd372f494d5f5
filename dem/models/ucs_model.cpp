#include "dem/models/ucs_model.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include <filesystem>
#include <sstream>

#include "dem/locality.hpp"
#include "dem/models/failure_diagnostics.hpp"
#include "dem/models/tension_model.hpp"
#include "dem/models/ucs_recorder.hpp"
#include "dem/platen_loading.hpp"
#include "dem/vtk.hpp"
#include "uq/statistics/families.hpp"

namespace rdea::dem {

using nlohmann::json;

namespace {

// The most points of an output curve (max_strain / strain_step): five curves of 8-byte values each.
constexpr double kMaxCurvePoints = 1e6;

}  // namespace

uq::ComponentInfo UcsModel::info() {
  uq::ComponentInfo info = lab_test_info(
      "dem.ucs",
      "Uniaxial compression of a bonded sphere packing (parallel bonds, frictional contacts, rigid platens) "
      "with random-field micro-properties: the paper's random discrete element analysis.");
  auto& d = info.params;
  declare_material_params(d);
  // Loading and run control
  d.add("strain_rate", uq::ParamType::number).with_unit("1/s").above(0).with_default(1.0).with_doc("Axial strain rate of the platens.");
  d.add("ramp_strain", uq::ParamType::number).with_unit("1").at_least(0).with_default(0.0)
      .with_doc("Axial strain over which the platen speed ramps up from zero.");
  d.add("elastic_rate_factor", uq::ParamType::number).with_unit("1").at_least(1).at_most(100).with_default(1.0)
      .with_doc("Load this many times faster than strain_rate until the first bond breaks, then slow down to "
                "strain_rate linearly over one elastic wave transit. Until a bond breaks the sample is linear elastic "
                "and its state depends on the rate only through inertia, but slowing down launches a wave: where the "
                "first break falls inside the modulus range (random fields) E comes out ~1 % low at 4 "
                "(docs/accuracy-cost.md 'Loading protocol').");
  d.add("glue_band", uq::ParamType::number).with_unit("1").at_least(0).at_most(10).with_default(0.0)
      .with_doc("Glue the particles whose surface lies within glue_band x the largest radius of a platen at the start "
                "to it (docs/theory.md 'Glued platens': a normal spring stress-free at the particle's initial gap, "
                "pushing and pulling, no shear): the whole end layer is seated from the first step, as a rough end "
                "ground flat or capped would be, instead of the few particles that stick out furthest. 0: contact "
                "only, frictionless (the paper's).");
  declare_glue_ends_param(d);
  d.add("platen_friction", uq::ParamType::number).with_unit("1").at_least(0).at_most(10).with_default(0.0)
      .with_doc("Coulomb friction coefficient of the particle-platen contacts, glued or not (docs/theory.md "
                "'Frictional platens': a tangential spring k_t = k_n / (2 (1 + poisson)) per touching particle, "
                "sliding at platen_friction x its normal platen force; the slip is booked as friction in the energy "
                "balance). Restrains the ends' lateral expansion as a steel platen does. 0: frictionless (the paper's).");
  d.add("end_trim", uq::ParamType::number).with_unit("1").at_least(0).at_most(20).with_default(0.0)
      .with_doc("Cut away the particles within end_trim x the largest radius of the generated box's top and bottom "
                "faces before loading (as dem.tension's end_trim): the layers next to the box walls are the loosest. "
                "The specimen gets shorter by 2 end_trim r_max (raise aspect to keep its slenderness). 0: the box.");
  declare_time_step_params(d);
  d.add("stop_fraction", uq::ParamType::number).with_unit("1").at_least(0).below(1).with_default(0.6)
      .with_doc("Stop once past the peak the stress falls below this fraction of the UCS (0: never; run to max_strain).");
  d.add("max_strain", uq::ParamType::number).with_unit("1").above(0).at_most(0.5).with_default(0.02).with_doc("Stop at this axial strain at the latest.");
  d.add("strain_step", uq::ParamType::number).with_unit("1").above(0).with_default(5e-5).with_doc("Spacing of the output strain grid of the curves.");
  d.add("modulus_method", uq::ParamType::string).one_of({"average", "tangent", "strain"}).with_default("average")
      .with_doc("How E is read off the curve (ISRM): 'average' — least-squares slope of the rising branch between "
                "modulus_stress_range × UCS; 'tangent' — slope at tangent_level × UCS (points within ±0.05 UCS of it); "
                "'strain' — slope from 0 up to modulus_strain (depends on the rock: near the peak of a stiff one).");
  d.add("modulus_stress_range", uq::ParamType::number_list).with_unit("1").with_default(json::array({0.1, 0.5}))
      .with_doc("[lower, upper] stress levels as fractions of the UCS for modulus_method 'average' (ISRM: the "
                "linear part; 10-50 % by default).");
  d.add("tangent_level", uq::ParamType::number).with_unit("1").above(0.05).below(0.95).with_default(0.5)
      .with_doc("Stress level / UCS of the tangent modulus (ISRM: 50 %).");
  d.add("modulus_strain", uq::ParamType::number).with_unit("1").above(0).with_default(0.003)
      .with_doc("Strain limit of modulus_method 'strain'; also the strain before which the stop rule waits "
                "(chatter at the first contacts must not end a run).");
  d.add("onset_damage", uq::ParamType::number).with_unit("1").above(0).below(1).with_default(0.002)
      .with_doc("Damage onset: the strain where the broken-bond ratio first reaches this value.");
  d.add("damage_zone_bounds", uq::ParamType::number_list).with_unit("1").optional()
      .with_doc("[lower, upper] of α for a 2-parameter Beta fit of the damage zone's α (absent: no fit outputs). "
                "A value on a bound or less than 1e-3 of the width outside it widens that bound to 1e-3 beyond it "
                "(bounds written with few digits); farther out the realization fails with the reason.");
  d.add("store_alpha", uq::ParamType::boolean).with_default(true)
      .with_doc("Store α of every particle and of the damage zone per realization (series).");
  declare_energy_param(d);
  d.add("max_strain_per_transit", uq::ParamType::number).with_unit("1").above(0).with_default(1e-3)
      .with_doc("A realization whose platens strain the sample by more than this during one elastic wave transit "
                "(strain_rate × height / √(E/ρ)) fails: its loading is dynamic, not a UCS test (1 /s on the paper's "
                "sample: 1.1e-4).");
  declare_gauge_params(d);
  declare_output_and_thread_params(d);
  d.check([](const json& p, const std::string& path, const uq::ResolveContext& study, uq::Diagnostics& diag) {
    check_specimen_params(p, path, study, diag);
    check_gauge_params(p, path, diag);
    check_glue_ends(p, path, diag);
    if (p.at("modulus_strain").get<double>() >= p.at("max_strain").get<double>()) {
      diag.error(uq::pointer_append(path, "modulus_strain"), "must be below max_strain");
    }
    if (const double points = p.at("max_strain").get<double>() / p.at("strain_step").get<double>(); points > kMaxCurvePoints) {
      std::ostringstream m;
      m.precision(3);
      m << "gives " << points << " curve points up to max_strain; at most " << static_cast<long>(kMaxCurvePoints)
        << " (each curve is held in memory): raise strain_step or lower max_strain";
      diag.error(uq::pointer_append(path, "strain_step"), m.str());
    }
    if (p.at("strain_step").get<double>() * 5 > p.at("modulus_strain").get<double>()) {
      diag.error(uq::pointer_append(path, "strain_step"), "must be at most modulus_strain / 5 (E needs points to fit)");
    }
    {
      const auto r = p.at("modulus_stress_range").get<std::vector<double>>();
      if (r.size() != 2 || !(r[0] >= 0 && r[0] < r[1] && r[1] <= 1)) {
        diag.error(uq::pointer_append(path, "modulus_stress_range"), "must be [lower, upper] with 0 <= lower < upper <= 1");
      }
    }
    if (!p.at("damage_zone_bounds").is_null()) {
      const auto b = p.at("damage_zone_bounds").get<std::vector<double>>();
      if (b.size() != 2 || !(b[0] < b[1])) {
        diag.error(uq::pointer_append(path, "damage_zone_bounds"), "must be [lower, upper] with lower < upper");
      }
    }
  });
  info.outputs = {
      {"ucs", uq::OutputKind::scalar, "Pa", "uniaxial compressive strength: the peak axial stress"},
      {"strain_at_ucs", uq::OutputKind::scalar, "1", "axial strain at the peak"},
      {"young_modulus", uq::OutputKind::scalar, "Pa", "Young's modulus E by modulus_method (default: ISRM average slope, 10-50 % of UCS)"},
      {"onset_strain", uq::OutputKind::scalar, "1", "strain where the damage ratio first reaches onset_damage"},
      {"initiation_ratio", uq::OutputKind::scalar, "1", "stress at damage onset / UCS (fracture initiation)"},
      {"damage_ratio", uq::OutputKind::scalar, "1", "broken / initial bonds when the run stopped"},
      {"weak_share_all", uq::OutputKind::scalar, "1", "share of weak particles (alpha <= 1) among all particles"},
      {"weak_share_onset", uq::OutputKind::scalar, "1", "share of weak particles among dispersed particles at damage onset"},
      {"weak_share_final", uq::OutputKind::scalar, "1", "share of weak particles among dispersed particles at the end"},
      {"damage_zone_alpha_mean", uq::OutputKind::scalar, "1", "mean alpha of the dispersed particles at the end"},
      {"alpha_mean", uq::OutputKind::scalar, "1",
       "mean alpha over the particles (the coefficient scaling E); its expectation is the field marginal's mean exactly, "
       "so it serves as a control variate (1 for the uniform sample)"},
      {"fragments", uq::OutputKind::scalar, "1", "bond-connected clusters at the end (single particles included)"},
      {"largest_fragment", uq::OutputKind::scalar, "1", "particles in the largest cluster / all particles"},
      {"energy_residual", uq::OutputKind::scalar, "1", "|energy balance residual| / platen work at the end"},
      {"stop_strain", uq::OutputKind::scalar, "1", "axial strain when the run stopped"},
      {"damage_zone_beta_a", uq::OutputKind::scalar, "1", "Beta fit of the damage zone's alpha: shape a (with damage_zone_bounds)"},
      {"damage_zone_beta_b", uq::OutputKind::scalar, "1", "Beta fit of the damage zone's alpha: shape b (with damage_zone_bounds)"},
      {"stress", uq::OutputKind::series, "Pa", "axial stress at strains 0, strain_step, 2 strain_step, ... up to the stop", "axial strain", "strain_step"},
      {"damage", uq::OutputKind::series, "1", "damage ratio on the same strain grid", "axial strain", "strain_step"},
      {"dispersed_weak_pct", uq::OutputKind::series, "%", "dispersed weak particles, percent of all particles, on the grid", "axial strain", "strain_step"},
      {"dispersed_strong_pct", uq::OutputKind::series, "%", "dispersed strong particles, percent of all particles, on the grid", "axial strain", "strain_step"},
      {"alpha", uq::OutputKind::series, "1", "alpha of every particle (store_alpha)"},
      {"damage_zone_alpha", uq::OutputKind::series, "1", "alpha of the dispersed particles at the end (store_alpha)"},
      {"section_x", uq::OutputKind::series, "m", "x of the particles in the mid-plane slab |y - y_mid| < r_max"},
      {"section_z", uq::OutputKind::series, "m", "z of the slab particles"},
      {"section_alpha", uq::OutputKind::series, "1", "alpha of the slab particles"},
      {"section_dispersed", uq::OutputKind::series, "1", "1 where a slab particle lost a bond by the end"},
  };
  for (auto& spec : failure_outputs()) info.outputs.push_back(std::move(spec));
  for (auto& spec : break_log_outputs("axial strain")) info.outputs.push_back(std::move(spec));
  for (auto& spec : gauge_outputs("", "axial stress")) info.outputs.push_back(std::move(spec));
  return info;
}

namespace {

std::vector<uq::OutputSpec> outputs_of(const json& p) {
  auto specs = UcsModel::info().outputs;
  std::vector<uq::OutputSpec> kept;
  for (auto& s : specs) {
    if (p.at("damage_zone_bounds").is_null() && s.name.rfind("damage_zone_beta", 0) == 0) continue;
    if (!p.at("store_alpha").get<bool>() && (s.name == "alpha" || s.name == "damage_zone_alpha")) continue;
    kept.push_back(s);
  }
  return kept;
}

}  // namespace

UcsModel::UcsModel(const uq::BuildContext& context)
    : LabTestModel(outputs_of(context.params),
                   trim_ends(make_packing(context.params, context.params.at("aspect").get<double>()),
                             context.params.at("end_trim").get<double>()),
                   context) {
  const json& p = context.params;
  packing_porosity_ = std::isfinite(packing_.porosity()) ? packing_.porosity() : -1.0;  // -1: no box
  loading_ = LabTestLoading::from(p);
  loading_.configure_platens(scene_);
  glue_end_layers(p);
  scene_.platens.friction = p.at("platen_friction").get<double>();
  stop_fraction_ = p.at("stop_fraction").get<double>();
  max_strain_ = p.at("max_strain").get<double>();
  strain_step_ = p.at("strain_step").get<double>();
  modulus_strain_ = p.at("modulus_strain").get<double>();
  const std::string method = p.at("modulus_method").get<std::string>();
  const auto range = p.at("modulus_stress_range").get<std::vector<double>>();
  const double level = p.at("tangent_level").get<double>();
  modulus_ = method == "strain"    ? ModulusRule{ModulusRule::Kind::strain, 0.0, 0.0, modulus_strain_}
             : method == "tangent" ? ModulusRule{ModulusRule::Kind::stress, level - 0.05, level + 0.05, modulus_strain_}
                                   : ModulusRule{ModulusRule::Kind::stress, range[0], range[1], modulus_strain_};
  onset_damage_ = p.at("onset_damage").get<double>();
  if (!p.at("damage_zone_bounds").is_null()) {
    const auto b = p.at("damage_zone_bounds").get<std::vector<double>>();
    beta_bounds_ = std::pair{b[0], b[1]};
  }
  store_alpha_ = p.at("store_alpha").get<bool>();
  // Fragments of a stable run stay near the sample; a particle a sample size beyond its box is an
  // instability, and stops the realization (Simulation::check_finite).
  const Vec3 size = packing_.box.size();
  scene_.domain_lo = packing_.box.lo - size;
  scene_.domain_hi = packing_.box.hi + size;
  double ylo = 1e300, yhi = -1e300, rmax = 0;
  for (std::size_t i = 0; i < packing_.centre.size(); ++i) {
    ylo = std::min(ylo, packing_.centre[i].y());
    yhi = std::max(yhi, packing_.centre[i].y());
    rmax = std::max(rmax, packing_.radius[i]);
  }
  section_y_ = 0.5 * (ylo + yhi);
  section_half_ = rmax;
  config_.check_time_step(packing_, scene_);  // validate refuses what run would
  check_predicted_steps(loading_.prediction(max_strain_, loading_.strain_rate));
  gauges_ = GaugeLayout(packing_.centre, packing_.radius, GaugeSpec::from(p));
}

void UcsModel::evaluate_impl(const uq::SampleInput& input, uq::Outputs& out) const { run(input, out, 1.0, nullptr); }

uq::CostSample UcsModel::measure_cost(const uq::SampleInput& input) const {
  // The same realization loaded kCostProbeSpeedup × faster: the same strain path at the same
  // time step in 1/k of the steps (UCS and the stop strain change by a few % at most, docs/accuracy-cost.md
  // "Strain rate"), so the full run costs setup + k × the stepping measured here.
  uq::Outputs out;
  RunCost cost;
  const auto t0 = std::chrono::steady_clock::now();
  run(input, out, kCostProbeSpeedup, &cost);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  uq::CostSample c;
  const double stepping = std::max(0.0, wall - cost.setup_s);
  c.record_bytes = cost.record_bytes;
  c.largest_series_bytes = cost.largest_series_bytes;
  // Steps after the first break at cost.speedup × the rate, those before it at
  // cost.elastic_rate × the realization's elastic rate.
  const double predicted = cost.speedup * static_cast<double>(cost.steps - cost.elastic_steps) +
                           cost.elastic_rate * static_cast<double>(cost.elastic_steps);
  c.seconds = cost.setup_s + stepping * predicted / static_cast<double>(std::max<std::uint64_t>(cost.steps, 1));
  c.detail = {{"predicted_steps", predicted},
              {"probe_steps", static_cast<double>(cost.steps)},
              {"probe_elastic_steps", static_cast<double>(cost.elastic_steps)},
              {"probe_speedup", cost.speedup},
              {"probe_stop_strain", cost.stop_strain},
              {"setup_s", cost.setup_s}};
  std::ostringstream speed;
  speed.precision(3);
  speed << cost.speedup;
  c.method = "the sample loaded " + speed.str() + "x faster (" +
             std::to_string(cost.steps) + " steps to strain " + std::to_string(cost.stop_strain) + " in " +
             std::to_string(wall).substr(0, 5) + " s), stepping scaled to " + std::to_string(static_cast<long>(predicted)) +
             " steps";
  return c;
}

void UcsModel::run(const uq::SampleInput& input, uq::Outputs& out, double rate_factor, RunCost* cost) const {
  // The experiment seam (dem/experiment.hpp): the specimen, the platen loading, the recorder.
  const auto start = std::chrono::steady_clock::now();
  Simulation sim = config_.specimen(packing_, input, scene_);
  if (cost != nullptr) cost->setup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Particles& P = sim.particles();

  PlatenLoading protocol(sim, loading_.spec(rate_factor, kCostProbePerTransit), config_.material(input).density);
  out.diagnostic("strain_per_transit", protocol.strain_per_transit());
  UcsRecorder recorder(P.alpha, sim.bonds().size(), {strain_step_, modulus_strain_, stop_fraction_, max_strain_, onset_damage_});
  recorder.attach_gauges(gauges_, sim);
  const std::uint64_t max_steps = loading_.max_steps(max_strain_, protocol.base_rate(), sim.time_step());
  run_test(sim, protocol, recorder, max_steps, "max_strain", input.progress);
  const double residual = checked_energy_residual(sim, config_.max_energy_residual);

  if (cost != nullptr) {
    cost->steps = sim.steps();
    cost->elastic_steps = protocol.elastic_steps() > 0 ? protocol.elastic_steps() : sim.steps();
    cost->elastic_rate = protocol.elastic_factor() * protocol.speedup() / loading_.elastic_rate_factor;
    cost->speedup = protocol.speedup();
    cost->stop_strain = sim.boundary<Platens>().state().strain();
    // Scalars and diagnostics stay in memory per realization (about 42 + 28 values: 12 of them the
    // gauges' thresholds, 11 the failure diagnostics); curves go to series.bin.
    cost->record_bytes = 8.0 * 70.0 + uq::kRecordOverheadBytes;
    cost->largest_series_bytes = 8.0 * static_cast<double>(recorder.longest_series(store_alpha_));
  }
  const std::size_t n = P.size();
  const std::size_t n_broken = sim.bonds().n_broken;
  if (config_.vtk_dir && rate_factor == 1.0) {
    std::filesystem::create_directories(*config_.vtk_dir);
    const std::string stem = *config_.vtk_dir + "/sample_" + std::to_string(input.index);
    std::vector<double> flag(n);
    for (std::size_t i = 0; i < n; ++i) flag[i] = recorder.breaks().dispersed()[i] != 0U ? 1.0 : 0.0;
    write_particles_vtu(stem + "_particles.vtu", P, {{"dispersed", flag}});
    write_bonds_vtu(stem + "_broken_bonds.vtu", P, sim.bonds(), true);
  }
  recorder.write(sim, packing_.centre, residual, {modulus_, beta_bounds_, store_alpha_, section_y_, section_half_}, out);
  write_diagnostics(sim, protocol.elastic_steps(), out);
  // The realization's own memory: the scene plus its field values and output curves (the packing
  // is shared by all realizations of the study).
  const double series_bytes = 8.0 * static_cast<double>(n) * (store_alpha_ ? 2.0 : 0.0) + 8.0 * 5.0 * static_cast<double>(n_broken);
  out.diagnostic("memory_mb", (static_cast<double>(sim.memory_bytes()) +
                               8.0 * static_cast<double>(n) * 3.0 + series_bytes) / (1024.0 * 1024.0));
}

void UcsModel::write_diagnostics(const Simulation& sim, std::uint64_t elastic_steps, uq::Outputs& out) const {
  out.diagnostic("packing_porosity", packing_porosity_);
  out.diagnostic("packing_coordination", packing_.mean_coordination());
  out.diagnostic("time_step", sim.time_step());
  out.diagnostic("critical_time_step", sim.critical_time_step());
  out.diagnostic("steps", static_cast<double>(sim.steps()));
  out.diagnostic("elastic_steps", static_cast<double>(elastic_steps > 0 ? elastic_steps : sim.steps()));
  out.diagnostic("bonds", static_cast<double>(sim.bonds().size()));
  out.diagnostic("contacts_final", static_cast<double>(sim.active_contacts()));
  out.diagnostic("neighbour_rebuilds", static_cast<double>(sim.neighbour_rebuilds()));
  out.diagnostic("neighbour_partial_updates", static_cast<double>(sim.neighbour_partial_updates()));
  out.diagnostic("threads", static_cast<double>(sim.options().threads));
  if (const std::size_t glued = sim.boundary<Platens>().glued(); glued > 0) {  // glue_band > 0
    out.diagnostic("glued_particles", static_cast<double>(glued));
  }
  if (scene_.platens.friction > 0.0) {
    out.diagnostic("platen_friction_dissipated", sim.boundary<Platens>().friction_dissipated());
  }
  if (const ThreadTuner* tuner = sim.thread_tuner()) {
    out.diagnostic("multi_thread_share", tuner->multi_share());
    out.diagnostic("thread_probes_skipped", tuner->skipped_probes());
  }
}

}  // namespace rdea::dem
