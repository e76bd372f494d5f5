#include "dem/models/ucs_model.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include <filesystem>
#include <sstream>

#include "dem/locality.hpp"
#include "dem/models/ucs_recorder.hpp"
#include "dem/platen_loading.hpp"
#include "dem/specimen.hpp"
#include "dem/vtk.hpp"
#include "uq/statistics/families.hpp"

namespace rdea::dem {

using nlohmann::json;

namespace {

// The most points of an output curve (max_strain / strain_step): five curves of 8-byte values each.
constexpr double kMaxCurvePoints = 1e6;

// Micro-parameters a sample may take from the study's /parameters (from_parameters).
const std::vector<std::string>& bindable_keys() {
  static const std::vector<std::string> keys{"young_modulus", "bond_strength", "friction", "tan_phi",
                                             "poisson", "radius_multiplier", "bending_factor", "density"};
  return keys;
}

std::optional<std::string> optional_string(const json& p, const char* key) {
  if (p.at(key).is_null()) return std::nullopt;
  return p.at(key).get<std::string>();
}

}  // namespace

uq::ComponentInfo UcsModel::info() {
  uq::ComponentInfo info;
  info.kind = uq::Kind::model;
  info.name = "dem.ucs";
  info.summary =
      "Uniaxial compression of a bonded sphere packing (parallel bonds, frictional contacts, rigid platens) "
      "with random-field micro-properties: the paper's random discrete element analysis.";
  auto& d = info.params;
  // Packing
  d.add("particles", uq::ParamType::integer).with_unit("1").at_least(2).at_most(2e6).with_default(4000)
      .with_doc("Number of spheres of the generated packing (ignored with packing_file).");
  d.add("radius_min", uq::ParamType::number).with_unit("m").above(0).with_default(0.75e-3).with_doc("Smallest particle radius.");
  d.add("radius_max", uq::ParamType::number).with_unit("m").above(0).with_default(1.5e-3).with_doc("Largest particle radius (radii uniform in between).");
  d.add("aspect", uq::ParamType::number).with_unit("1").above(0).with_default(2.0).with_doc("Sample height / width (square cross-section).");
  d.add("porosity", uq::ParamType::number).with_unit("1").at_least(kMinPorosity).below(kMaxPorosity).with_default(0.42)
      .with_doc("Target porosity of the generated packing's box.");
  d.add("packing_seed", uq::ParamType::integer).with_unit("1").at_least(0).with_default(1)
      .with_doc("Seed of the packing (the same for every realization: only the fields vary).");
  d.add("bond_gap", uq::ParamType::number).with_unit("1").at_least(0).with_default(0.05)
      .with_doc("Neighbours closer than bond_gap × min(r1, r2) of touching are bonded.");
  d.add("packing_file", uq::ParamType::string).with_unit("").optional()
      .with_doc("Read this ESyS-Particle/GenGeo .geo packing (its connections are the bonds) instead of generating one.");
  d.add("cache_dir", uq::ParamType::string).with_unit("").with_default("cache/packings")
      .with_doc("Where generated packings are kept, keyed by their parameters, and reused.");
  // Material
  d.add("density", uq::ParamType::number).with_unit("kg/m^3").above(0).with_default(2650.0).with_doc("Particle density.");
  d.add("young_modulus", uq::ParamType::number).with_unit("Pa").above(0).with_default(3.1e9).with_doc("Mean particle Young's modulus E.");
  d.add("bond_strength", uq::ParamType::number).with_unit("Pa").above(0).with_default(13e6).with_doc("Mean bond strength (cohesion) c.");
  d.add("friction", uq::ParamType::number).with_unit("1").at_least(0).with_default(0.577).with_doc("Mean friction coefficient μ.");
  d.add("alpha_field", uq::ParamType::string).with_unit("").optional()
      .with_doc("Field of the material coefficient α scaling E, c and μ (the paper). Absent: α = 1, the uniform sample.");
  d.add("young_field", uq::ParamType::string).with_unit("").optional().with_doc("Separate field scaling E (overrides alpha_field for E).");
  d.add("strength_field", uq::ParamType::string).with_unit("").optional().with_doc("Separate field scaling c.");
  d.add("friction_field", uq::ParamType::string).with_unit("").optional().with_doc("Separate field scaling μ.");
  d.add("poisson", uq::ParamType::number).with_unit("1").above(-1).below(0.5).with_default(0.25).with_doc("Particle Poisson ratio ν: G = E/(2(1+ν)).");
  d.add("tan_phi", uq::ParamType::number).with_unit("1").above(0).with_default(0.5)
      .with_doc("tan φ of the bond: tensile strength c/tanφ, bending strength I c/(R tanφ).");
  d.add("from_parameters", uq::ParamType::object).with_unit("").with_default(json::object())
      .with_doc("Micro-parameters taken per sample from the study's /parameters: {model key: parameter name}, keys "
                "among young_modulus, bond_strength, friction, tan_phi, poisson, radius_multiplier, bending_factor, "
                "density (e.g. a Sobol' study of the micro-parameters). The value replaces the key's own.");
  // Bond conventions (docs/theory.md explains each default)
  d.add("rest_length", uq::ParamType::string).with_unit("").one_of({"initial", "sum_radii"}).with_default("initial")
      .with_doc("Stress-free length of a bond: the initial distance (the paper) or r1 + r2 (ESyS code).");
  d.add("bond_radius", uq::ParamType::string).with_unit("").one_of({"half_distance", "mean_radius", "min_radius"})
      .with_default("half_distance").with_doc("Bond radius R: L/2 (ESyS default), (r1+r2)/2 or min(r1, r2).");
  d.add("radius_multiplier", uq::ParamType::number).with_unit("1").above(0).with_default(1.0).with_doc("Factor on the bond radius.");
  d.add("bending_factor", uq::ParamType::number).with_unit("1").above(0).with_default(0.5)
      .with_doc("M_b = factor × k_b θ_b: 0.5 as ESyS, 1 for the Euler-Bernoulli beam.");
  d.add("stiffness_rule", uq::ParamType::string).with_unit("").one_of({"mean", "harmonic", "geometric", "min"})
      .with_default("harmonic").with_doc("How a bond or contact takes E from its two particles (harmonic: half-bonds in series).");
  d.add("strength_rule", uq::ParamType::string).with_unit("").one_of({"mean", "harmonic", "geometric", "min"})
      .with_default("min").with_doc("How a bond takes c from its two particles (min: the weaker end fails).");
  // Contacts and damping
  d.add("contact_friction", uq::ParamType::boolean).with_unit("").with_default(true).with_doc("Coulomb friction at contacts (off: normal springs only).");
  d.add("rotate_shear_history", uq::ParamType::boolean).with_unit("").with_default(true)
      .with_doc("Turn stored contact shear forces into the current tangent plane (off: ESyS's default).");
  d.add("rotation", uq::ParamType::boolean).with_unit("").with_default(true).with_doc("Particle rotations (off: translations only).");
  d.add("damping", uq::ParamType::string).with_unit("").one_of({"none", "viscous", "local"}).with_default("viscous")
      .with_doc("viscous: F = -ν m v (ESyS LinDamping); local: Cundall's non-viscous damping.");
  d.add("damping_coefficient", uq::ParamType::number).with_unit("1/s or 1").at_least(0).with_default(0.01)
      .with_doc("ν [1/s] for viscous (the paper: 0.01), λ in [0, 1) for local.");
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
  d.add("time_step", uq::ParamType::number).with_unit("s").above(0).optional()
      .with_doc("Fixed time step (the paper: 2e-7); refused if above the realization's stability limit. Absent: safety × limit.");
  d.add("time_step_safety", uq::ParamType::number).with_unit("1").above(0).at_most(1).with_default(0.5)
      .with_doc("Automatic step as a fraction of the stability limit (contacts that form later add stiffness).");
  d.add("stop_fraction", uq::ParamType::number).with_unit("1").at_least(0).below(1).with_default(0.6)
      .with_doc("Stop once past the peak the stress falls below this fraction of the UCS (0: never; run to max_strain).");
  d.add("max_strain", uq::ParamType::number).with_unit("1").above(0).at_most(0.5).with_default(0.02).with_doc("Stop at this axial strain at the latest.");
  d.add("strain_step", uq::ParamType::number).with_unit("1").above(0).with_default(5e-5).with_doc("Spacing of the output strain grid of the curves.");
  d.add("modulus_method", uq::ParamType::string).with_unit("").one_of({"average", "tangent", "strain"}).with_default("average")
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
      .with_doc("[lower, upper] of α for a 2-parameter Beta fit of the damage zone's α (absent: no fit outputs).");
  d.add("store_alpha", uq::ParamType::boolean).with_unit("").with_default(true)
      .with_doc("Store α of every particle and of the damage zone per realization (series).");
  d.add("max_energy_residual", uq::ParamType::number).with_unit("1").above(0).with_default(0.05)
      .with_doc("A realization whose energy balance residual exceeds this fraction of the platen work fails (numerically unsound).");
  d.add("max_strain_per_transit", uq::ParamType::number).with_unit("1").above(0).with_default(1e-3)
      .with_doc("A realization whose platens strain the sample by more than this during one elastic wave transit "
                "(strain_rate × height / √(E/ρ)) fails: its loading is dynamic, not a UCS test (1 /s on the paper's "
                "sample: 1.1e-4).");
  d.add("vtk_dir", uq::ParamType::string).with_unit("").optional()
      .with_doc("Write ParaView files of each realization's final state here: sample_K_particles.vtu, sample_K_broken_bonds.vtu.");
  d.add("threads", uq::ParamType::integer).with_unit("1").at_least(0).at_most(256).with_default(0)
      .with_doc("OpenMP threads inside one realization (results identical for any count). 0: automatic — the "
                "cores the runner leaves to the realization (execution.threads 0: more than 1 only when fewer "
                "realizations than cores are left to run), each step on those threads or on one, whichever measured "
                "faster (dem/thread_tuner.hpp: threads that share their cores with other work can be far slower). "
                "A number ≥ 1: exactly that many.");
  d.check([](const json& p, const std::string& path, const uq::ResolveContext& study, uq::Diagnostics& diag) {
    if (p.at("radius_min").get<double>() > p.at("radius_max").get<double>()) {
      diag.error(uq::pointer_append(path, "radius_max"), "must be >= radius_min");
    }
    for (const char* key : {"alpha_field", "young_field", "strength_field", "friction_field"}) {
      if (p.at(key).is_null()) continue;
      const auto name = p.at(key).get<std::string>();
      if (std::find(study.field_names.begin(), study.field_names.end(), name) == study.field_names.end()) {
        diag.error(uq::pointer_append(path, key), "names field '" + name + "', which /fields does not define" +
                                                      uq::did_you_mean(name, study.field_names) +
                                                      (study.field_names.empty() ? "" : "; defined: " + uq::join(study.field_names)));
      }
    }
    for (const auto& f : study.field_names) {
      bool used = false;
      for (const char* key : {"alpha_field", "young_field", "strength_field", "friction_field"}) {
        used = used || (!p.at(key).is_null() && p.at(key).get<std::string>() == f);
      }
      if (!used) diag.error("/fields/" + f, "is not used by the model: name it in /model/alpha_field (or young_field, ...)");
    }
    for (const auto& [key, name] : p.at("from_parameters").items()) {
      const std::string where = uq::pointer_append(uq::pointer_append(path, "from_parameters"), key);
      if (std::find(bindable_keys().begin(), bindable_keys().end(), key) == bindable_keys().end()) {
        diag.error(where, "cannot be taken from a parameter; allowed: " + uq::join(bindable_keys()));
      } else if (!name.is_string()) {
        diag.error(where, "must be the name of a parameter (a string)");
      } else if (std::find(study.parameter_names.begin(), study.parameter_names.end(), name.get<std::string>()) ==
                 study.parameter_names.end()) {
        diag.error(where, "no parameter named '" + name.get<std::string>() + "' in /parameters" +
                              uq::did_you_mean(name.get<std::string>(), study.parameter_names) +
                              (study.parameter_names.empty() ? "" : "; defined: " + uq::join(study.parameter_names)));
      }
    }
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
    if (p.at("damping").get<std::string>() == "local" && p.at("damping_coefficient").get<double>() >= 1) {
      diag.error(uq::pointer_append(path, "damping_coefficient"), "must be below 1 for local damping");
    }
    if (!p.at("damage_zone_bounds").is_null()) {
      const auto b = p.at("damage_zone_bounds").get<std::vector<double>>();
      if (b.size() != 2 || !(b[0] < b[1])) {
        diag.error(uq::pointer_append(path, "damage_zone_bounds"), "must be [lower, upper] with lower < upper");
      }
    }
    if (!p.at("packing_file").is_null()) {
      // Found at validation, before any output is created (`rdea validate` reports it too).
      const std::string file = p.at("packing_file").get<std::string>();
      std::error_code ec;
      if (!std::filesystem::is_regular_file(file, ec)) {
        diag.error(uq::pointer_append(path, "packing_file"),
                   "no such file '" + file + "' (relative paths are from the working directory)");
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
      {"stress", uq::OutputKind::series, "Pa", "axial stress at strains 0, strain_step, 2 strain_step, ... up to the stop"},
      {"damage", uq::OutputKind::series, "1", "damage ratio on the same strain grid"},
      {"dispersed_weak_pct", uq::OutputKind::series, "%", "dispersed weak particles, percent of all particles, on the grid"},
      {"dispersed_strong_pct", uq::OutputKind::series, "%", "dispersed strong particles, percent of all particles, on the grid"},
      {"alpha", uq::OutputKind::series, "1", "alpha of every particle (store_alpha)"},
      {"damage_zone_alpha", uq::OutputKind::series, "1", "alpha of the dispersed particles at the end (store_alpha)"},
      {"section_x", uq::OutputKind::series, "m", "x of the particles in the mid-plane slab |y - y_mid| < r_max"},
      {"section_z", uq::OutputKind::series, "m", "z of the slab particles"},
      {"section_alpha", uq::OutputKind::series, "1", "alpha of the slab particles"},
      {"section_dispersed", uq::OutputKind::series, "1", "1 where a slab particle lost a bond by the end"},
      {"break_strain", uq::OutputKind::series, "1", "axial strain at which each bond broke, in breaking order"},
      {"break_x", uq::OutputKind::series, "m", "x of each broken bond's midpoint"},
      {"break_y", uq::OutputKind::series, "m", "y of each broken bond's midpoint"},
      {"break_z", uq::OutputKind::series, "m", "z of each broken bond's midpoint"},
      {"break_mode", uq::OutputKind::series, "1", "largest term of each break: 0 tension, 1 shear, 2 bending, 3 twisting"},
  };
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

Packing make_packing(const json& p) {
  Packing packing;
  if (!p.at("packing_file").is_null()) {
    packing = read_geo(p.at("packing_file").get<std::string>());
    check_overlaps(packing, 0.5, p.at("packing_file").get<std::string>());
    if (packing.bonds.empty()) {
      packing.bonds = find_neighbour_pairs(packing, p.at("bond_gap").get<double>());
    }
  } else {
    PackingSpec spec;
    spec.particles = p.at("particles").get<std::size_t>();
    spec.r_min = p.at("radius_min").get<double>();
    spec.r_max = p.at("radius_max").get<double>();
    spec.aspect = p.at("aspect").get<double>();
    spec.porosity = p.at("porosity").get<double>();
    spec.seed = p.at("packing_seed").get<std::uint64_t>();
    spec.bond_gap = p.at("bond_gap").get<double>();
    packing = load_or_generate(spec, p.at("cache_dir").get<std::string>());
  }
  reorder_for_locality(packing);
  return packing;
}

}  // namespace

UcsModel::UcsModel(const uq::BuildContext& context)
    : uq::Model(outputs_of(context.params)), packing_(make_packing(context.params)) {
  const json& p = context.params;
  packing_porosity_ = std::isfinite(packing_.porosity()) ? packing_.porosity() : -1.0;  // -1: no box
  for (std::size_t i = 0; i < packing_.centre.size(); ++i) {
    points_.push_back({packing_.centre[i].x(), packing_.centre[i].y(), packing_.centre[i].z()});
  }
  density_ = p.at("density").get<double>();
  young_ = p.at("young_modulus").get<double>();
  strength_ = p.at("bond_strength").get<double>();
  friction_ = p.at("friction").get<double>();
  const auto alpha = optional_string(p, "alpha_field");
  young_field_ = p.at("young_field").is_null() ? alpha : optional_string(p, "young_field");
  strength_field_ = p.at("strength_field").is_null() ? alpha : optional_string(p, "strength_field");
  friction_field_ = p.at("friction_field").is_null() ? alpha : optional_string(p, "friction_field");
  bond_.poisson = p.at("poisson").get<double>();
  bond_.tan_phi = p.at("tan_phi").get<double>();
  bond_.rest_length = parse_rest_length(p.at("rest_length").get<std::string>());
  bond_.radius = parse_bond_radius(p.at("bond_radius").get<std::string>());
  bond_.radius_multiplier = p.at("radius_multiplier").get<double>();
  bond_.bending_factor = p.at("bending_factor").get<double>();
  bond_.stiffness_rule = parse_pair_rule(p.at("stiffness_rule").get<std::string>());
  bond_.strength_rule = parse_pair_rule(p.at("strength_rule").get<std::string>());
  scene_.rotation = p.at("rotation").get<bool>();
  scene_.contacts.enabled = true;
  scene_.contacts.friction = p.at("contact_friction").get<bool>();
  scene_.contacts.rotate_history = p.at("rotate_shear_history").get<bool>();
  scene_.contacts.poisson = bond_.poisson;
  scene_.contacts.radius = bond_.radius == BondRadius::min_radius ? BondRadius::min_radius : BondRadius::half_distance;
  scene_.contacts.radius_multiplier = bond_.radius_multiplier;
  scene_.contacts.stiffness_rule = bond_.stiffness_rule;
  scene_.damping.type = parse_damping(p.at("damping").get<std::string>());
  scene_.damping.coefficient = p.at("damping_coefficient").get<double>();
  scene_.platens.enabled = true;
  scene_.platens.strain_rate = p.at("strain_rate").get<double>();
  ramp_strain_ = p.at("ramp_strain").get<double>();
  scene_.platens.ramp_time = ramp_strain_ > 0 ? 2.0 * ramp_strain_ / scene_.platens.strain_rate : 0.0;
  scene_.threads = p.at("threads").get<int>();
  if (!p.at("time_step").is_null()) time_step_ = p.at("time_step").get<double>();
  safety_ = p.at("time_step_safety").get<double>();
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
  max_energy_residual_ = p.at("max_energy_residual").get<double>();
  max_strain_per_transit_ = p.at("max_strain_per_transit").get<double>();
  elastic_rate_factor_ = p.at("elastic_rate_factor").get<double>();
  const auto& names = context.study.parameter_names;
  for (const auto& [key, name] : p.at("from_parameters").items()) {
    const auto at = std::find(names.begin(), names.end(), name.get<std::string>());
    bindings_.push_back({key, static_cast<std::size_t>(at - names.begin())});
  }
  // Fragments of a stable run stay near the sample; a particle a sample size beyond its box is an
  // instability, and stops the realization (Simulation::check_finite).
  const Vec3 size = packing_.box.size();
  scene_.domain_lo = packing_.box.lo - size;
  scene_.domain_hi = packing_.box.hi + size;
  if (!p.at("vtk_dir").is_null()) vtk_dir_ = p.at("vtk_dir").get<std::string>();
  double ylo = 1e300, yhi = -1e300, rmax = 0;
  for (std::size_t i = 0; i < packing_.centre.size(); ++i) {
    ylo = std::min(ylo, packing_.centre[i].y());
    yhi = std::max(yhi, packing_.centre[i].y());
    rmax = std::max(rmax, packing_.radius[i]);
  }
  section_y_ = 0.5 * (ylo + yhi);
  section_half_ = rmax;
}

void UcsModel::evaluate_impl(const uq::SampleInput& input, uq::Outputs& out) const { run(input, out, 1.0, nullptr); }

uq::CostSample UcsModel::calibrate(const uq::SampleInput& input) const {
  // The same realization loaded kCalibrationSpeedup × faster: the same strain path at the same
  // time step in 1/k of the steps (UCS and the stop strain change by a few % at most, docs/accuracy-cost.md
  // "Strain rate"), so the full run costs setup + k × the stepping measured here.
  uq::Outputs out;
  RunCost cost;
  const auto t0 = std::chrono::steady_clock::now();
  run(input, out, kCalibrationSpeedup, &cost);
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
              {"calibration_steps", static_cast<double>(cost.steps)},
              {"calibration_elastic_steps", static_cast<double>(cost.elastic_steps)},
              {"calibration_speedup", cost.speedup},
              {"calibration_stop_strain", cost.stop_strain},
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

Material UcsModel::material(const uq::SampleInput& input) const {
  Material m{density_, young_, strength_, friction_, bond_};
  for (const auto& [key, index] : bindings_) {
    const double v = index < input.parameters.size() ? input.parameters[index] : NAN;
    const bool ok = key == "poisson" ? (v > -1.0 && v < 0.5) : key == "friction" ? v >= 0.0 : v > 0.0;
    if (!ok || !std::isfinite(v)) {
      std::ostringstream e;
      e.precision(17);
      e << "/model/from_parameters/" << key << ": the sample's value " << v << " is outside what " << key
        << " allows (" << (key == "poisson" ? "(-1, 0.5)" : key == "friction" ? ">= 0" : "> 0") << ")";
      throw std::runtime_error(e.str());
    }
    if (key == "young_modulus") m.young = v;
    else if (key == "bond_strength") m.strength = v;
    else if (key == "friction") m.friction = v;
    else if (key == "tan_phi") m.bond.tan_phi = v;
    else if (key == "poisson") m.bond.poisson = v;
    else if (key == "radius_multiplier") m.bond.radius_multiplier = v;
    else if (key == "bending_factor") m.bond.bending_factor = v;
    else if (key == "density") m.density = v;
  }
  return m;
}

void UcsModel::run(const uq::SampleInput& input, uq::Outputs& out, double rate_factor, RunCost* cost) const {
  // The experiment seam (dem/experiment.hpp): the specimen, the platen loading, the recorder.
  const auto start = std::chrono::steady_clock::now();
  const Material mat = material(input);
  const auto field = [&](const std::optional<std::string>& name) {
    if (!name) return std::vector<double>{};
    const auto v = input.fields->at(*name);
    return std::vector<double>(v.begin(), v.end());
  };
  Simulation sim = make_specimen(packing_, mat, {field(young_field_), field(strength_field_), field(friction_field_)},
                                 scene_, input.threads, time_step_, safety_);
  if (cost != nullptr) cost->setup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Particles& P = sim.particles();

  PlatenLoadingSpec loading;
  loading.strain_rate = scene_.platens.strain_rate;
  loading.ramp_time = scene_.platens.ramp_time;
  loading.elastic_rate_factor = elastic_rate_factor_;
  loading.max_strain_per_transit = max_strain_per_transit_;
  loading.rate_factor = rate_factor;
  loading.calibration_per_transit = kCalibrationPerTransit;
  PlatenLoading protocol(sim, loading, mat.density);
  out.diagnostic("strain_per_transit", protocol.strain_per_transit());
  UcsRecorder recorder(P.alpha, sim.bonds().size(), {strain_step_, modulus_strain_, stop_fraction_, max_strain_, onset_damage_});
  const double base_rate = protocol.base_rate();
  const auto max_steps = static_cast<std::uint64_t>(
      10.0 * (max_strain_ / base_rate + 2.0 * ramp_strain_ / base_rate) / sim.time_step());
  run_test(sim, protocol, recorder, max_steps, "max_strain");
  const double residual = checked_energy_residual(sim, max_energy_residual_);

  if (cost != nullptr) {
    cost->steps = sim.steps();
    cost->elastic_steps = protocol.elastic_steps() > 0 ? protocol.elastic_steps() : sim.steps();
    cost->elastic_rate = protocol.elastic_factor() * protocol.speedup() / elastic_rate_factor_;
    cost->speedup = protocol.speedup();
    cost->stop_strain = sim.platens().strain();
    // Scalars and diagnostics stay in memory per realization (about 20 + 25 values); curves go to series.bin.
    cost->record_bytes = 8.0 * 45.0 + uq::kRecordOverheadBytes;
    cost->largest_series_bytes = 8.0 * static_cast<double>(recorder.longest_series(store_alpha_));
  }
  const std::size_t n = P.size();
  const std::size_t n_broken = sim.bonds().n_broken;
  if (vtk_dir_ && rate_factor == 1.0) {
    std::filesystem::create_directories(*vtk_dir_);
    const std::string stem = *vtk_dir_ + "/sample_" + std::to_string(input.index);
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
  if (const ThreadTuner* tuner = sim.thread_tuner()) {
    out.diagnostic("multi_thread_share", tuner->multi_share());
    out.diagnostic("thread_probes_skipped", tuner->skipped_probes());
  }
}

}  // namespace rdea::dem
