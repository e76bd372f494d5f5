#include "dem/models/specimen_params.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>

#include "dem/locality.hpp"
#include "uq/core/diagnostics.hpp"

namespace rdea::dem {

using nlohmann::json;

namespace {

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

/// A .geo packing scaled to metres and checked for what a wrong unit or a broken file gives: radii
/// outside [kMinRadius, kMaxRadius] or spheres outside the file's bounding box.
void scale_geo_packing(Packing& packing, const std::string& file, std::optional<double> given) {
  const double scale = given.value_or(1.0);
  for (auto& c : packing.centre) c *= scale;
  for (auto& r : packing.radius) r *= scale;
  packing.box.lo *= scale;
  packing.box.hi *= scale;
  const auto [lo, hi] = std::minmax_element(packing.radius.begin(), packing.radius.end());
  // Without a scale, only radii a laboratory specimen has are taken as metres.
  const double low = given ? kMinRadius : 1e-5, high = given ? kMaxRadius : 0.1;
  if (lo != packing.radius.end() && (*lo < low || *hi > high)) {
    std::ostringstream m;
    m << "'" << file << "' has radii " << *lo << " to " << *hi << " m";
    if (given) {
      m << " with packing_scale " << scale << " m per unit, outside [" << low << ", " << high << "] m";
    } else {
      m << " read as metres, not a laboratory specimen's (" << low << " to " << high
        << " m): if the file is in millimetres, set packing_scale 0.001; if these are metres, set packing_scale 1";
    }
    m << " (set packing_scale to the file's length unit in metres)";
    throw uq::InputError("/model/packing_scale", m.str());
  }
  const Vec3 slack = 1e-9 * packing.box.size();
  for (std::size_t i = 0; i < packing.centre.size(); ++i) {
    const Vec3& c = packing.centre[i];
    if ((c.array() < (packing.box.lo - slack).array()).any() || (c.array() > (packing.box.hi + slack).array()).any()) {
      std::ostringstream m;
      m << "'" << file << "': sphere " << i << " (0-based, in file order) has its centre (" << c.x() << ", " << c.y()
        << ", " << c.z() << ") outside the file's BoundingBox";
      throw uq::InputError("/model/packing_file", m.str());
    }
  }
}

/// The connections of a .geo as bonds: there must be some, each between near neighbours.
void check_geo_connections(const Packing& packing, const std::string& file) {
  if (packing.bonds.empty()) {
    throw uq::InputError("/model/packing_file", "'" + file + "' has no connections, and with packing_bonds 'file' its "
                                                "connections are the bonds: add them, or set packing_bonds 'gap' to bond "
                                                "the pairs within bond_gap");
  }
  for (const auto& [i, j] : packing.bonds) {
    const double gap = (packing.centre[j] - packing.centre[i]).norm() - packing.radius[i] - packing.radius[j];
    const double smaller = std::min(packing.radius[i], packing.radius[j]);
    if (gap > 0.5 * smaller) {
      std::ostringstream m;
      m << "'" << file << "': the connection between spheres " << i << " and " << j << " (0-based) spans a gap of "
        << gap / smaller << " of the smaller radius (at most 0.5): not a bond between neighbours";
      throw uq::InputError("/model/packing_file", m.str());
    }
  }
}

}  // namespace

void declare_packing_params(uq::ParamDecl& d, const std::string& particles_doc, bool with_aspect) {
  d.add("particles", uq::ParamType::integer).at_least(2).at_most(2e6).with_default(4000)
      .with_doc(particles_doc);
  d.add("radius_min", uq::ParamType::number).with_unit("m").at_least(kMinRadius).at_most(kMaxRadius).with_default(0.75e-3)
      .with_doc("Smallest particle radius.");
  d.add("radius_max", uq::ParamType::number).with_unit("m").at_least(kMinRadius).at_most(kMaxRadius).with_default(1.5e-3)
      .with_doc("Largest particle radius (radii uniform in between).");
  if (with_aspect) {
    d.add("aspect", uq::ParamType::number).with_unit("1").above(0).with_default(2.0).with_doc("Sample height / width (square cross-section).");
  }
  d.add("porosity", uq::ParamType::number).with_unit("1").at_least(kMinPorosity).below(kMaxPorosity).with_default(0.42)
      .with_doc("Target porosity of the generated packing's box.");
  d.add("packing_seed", uq::ParamType::integer).at_least(0).with_default(1)
      .with_doc("Seed of the packing (the same for every realization: only the fields vary).");
  d.add("bond_gap", uq::ParamType::number).with_unit("1").at_least(0).with_default(0.05)
      .with_doc("Neighbours closer than bond_gap × min(r1, r2) of touching are bonded.");
  d.add("packing_file", uq::ParamType::string).optional()
      .with_doc("Read this ESyS-Particle/GenGeo .geo packing (its connections are the bonds) instead of generating one.");
  d.add("packing_scale", uq::ParamType::number).with_unit("m").above(0).optional()
      .with_doc("Metres per length unit of packing_file: GenGeo files are often in millimetres (0.001) or arbitrary "
                "units. Unset, the file is read in metres only if its radii look like a laboratory specimen's "
                "(1e-5 to 0.1 m), else it is refused; set (1 for metres) it is trusted within [1e-7, 10] m.");
  d.add("packing_bonds", uq::ParamType::string).one_of({"file", "gap"}).with_default("file")
      .with_doc("Bonds of packing_file: 'file' its connections (a file without any, or with a connection between "
                "spheres more than half the smaller radius apart, is refused); 'gap' the pairs within bond_gap, "
                "ignoring its connections.");
  d.add("carve_margin", uq::ParamType::number).with_unit("1").at_least(0).at_most(50).with_default(0.0)
      .with_doc("Carve the specimen from a larger packing: generate the box carve_margin x the largest radius larger on "
                "every side (with as many more spheres as that volume holds at the porosity) and keep the spheres whose "
                "centres lie in the specimen's box, with the bonds among them, so that its ends and sides cut through "
                "bulk material instead of lying against the generator's walls, where the layers are looser and less "
                "bonded (docs/theory.md 'Specimen preparation'). With packing_file the file's box is shrunk by the "
                "margin instead. The specimen then holds about `particles` spheres (the count varies by a few per "
                "cent) and is denser than `porosity`, which is the larger box's. 0: the generated box itself (the "
                "paper's).");
  d.add("cache_dir", uq::ParamType::string).with_default("cache/packings")
      .with_doc("Where generated packings are kept, keyed by their parameters, and reused.");
}

void declare_material_params(uq::ParamDecl& d) {
  // Material
  d.add("density", uq::ParamType::number).with_unit("kg/m^3").above(0).with_default(2650.0).with_doc("Particle density.");
  d.add("young_modulus", uq::ParamType::number).with_unit("Pa").above(0).with_default(3.1e9).with_doc("Mean particle Young's modulus E.");
  d.add("bond_strength", uq::ParamType::number).with_unit("Pa").above(0).with_default(13e6).with_doc("Mean bond strength (cohesion) c; of a flat joint, its elements' cohesion.");
  d.add("friction", uq::ParamType::number).with_unit("1").at_least(0).with_default(0.577).with_doc("Mean friction coefficient μ.");
  d.add("alpha_field", uq::ParamType::string).optional()
      .with_doc("Field of the material coefficient α scaling E, c and μ (the paper). Absent: α = 1, the uniform sample.");
  d.add("young_field", uq::ParamType::string).optional().with_doc("Separate field scaling E (overrides alpha_field for E).");
  d.add("strength_field", uq::ParamType::string).optional().with_doc("Separate field scaling c.");
  d.add("friction_field", uq::ParamType::string).optional().with_doc("Separate field scaling μ.");
  d.add("poisson", uq::ParamType::number).with_unit("1").above(-1).below(0.5).with_default(0.25).with_doc("Particle Poisson ratio ν: G = E/(2(1+ν)).");
  d.add("tan_phi", uq::ParamType::number).with_unit("1").above(0).with_default(0.5)
      .with_doc("tan φ of the bond: tensile strength c/tanφ, bending strength I c/(R tanφ); of a flat joint, the "
                "elements' tensile strength c/tanφ.");
  d.add("from_parameters", uq::ParamType::object).with_default(json::object())
      .with_doc("Micro-parameters taken per sample from the study's /parameters: {model key: parameter name}, keys "
                "among young_modulus, bond_strength, friction, tan_phi, poisson, radius_multiplier, bending_factor, "
                "density (e.g. a Sobol' study of the micro-parameters). The value replaces the key's own.");
  // Bond conventions (docs/theory.md explains each default)
  d.add("rest_length", uq::ParamType::string).one_of({"initial", "sum_radii"}).with_default("initial")
      .with_doc("Stress-free length of a bond: the initial distance (the paper) or r1 + r2 (ESyS code).");
  d.add("bond_radius", uq::ParamType::string).one_of({"half_distance", "mean_radius", "min_radius"})
      .with_default("half_distance").with_doc("Bond radius R: L/2 (ESyS default), (r1+r2)/2 or min(r1, r2).");
  d.add("radius_multiplier", uq::ParamType::number).with_unit("1").above(0).with_default(kDefaultRadiusMultiplier)
      .with_doc("Factor on the bond radius.");
  d.add("bending_factor", uq::ParamType::number).with_unit("1").above(0).with_default(kDefaultBendingFactor)
      .with_doc("M_b = factor × k_b θ_b: 0.5 as ESyS, 1 for the Euler-Bernoulli beam.");
  d.add("bond_model", uq::ParamType::string).one_of({"parallel", "flat_joint"}).with_default("parallel")
      .with_doc("Bond law: 'parallel', the rotational parallel bond (the paper's, ESyS'); 'flat_joint', Potyondy's flat "
                "joint (PFC): each bond a disc of radius fj_radius_multiplier x min(r1, r2) split into "
                "fj_elements_radial x fj_elements_angular elements that break one by one, in tension at "
                "bond_strength/tan_phi or in shear at bond_strength - sigma tan(fj_friction_angle), and once broken "
                "carry compression and friction (the particles' friction), so that a damaged bond still resists "
                "bending (docs/theory.md 'Flat joint'). With flat_joint, bond_radius and radius_multiplier set only the "
                "contacts' radius and bending_factor is refused; with parallel, the fj_ keys are refused.");
  d.add("fj_elements_radial", uq::ParamType::integer).at_least(1).at_most(8).with_default(2)
      .with_doc("Flat joint: rings of equal width of the interface disc (PFC fj_nr; its default 2).");
  d.add("fj_elements_angular", uq::ParamType::integer).at_least(3).at_most(16).with_default(4)
      .with_doc("Flat joint: sectors of the interface disc (PFC fj_nal; its default 4). At most 64 elements in all.");
  d.add("fj_radius_multiplier", uq::ParamType::number).with_unit("1").above(0).at_most(2).with_default(1.0)
      .with_doc("Flat joint: interface radius R = factor x min(r1, r2) (PFC fj_rmul; its default 1).");
  d.add("fj_friction_angle", uq::ParamType::number).with_unit("deg").at_least(0).below(90).with_default(0.0)
      .with_doc("Flat joint: friction angle phi_b of the bonded elements' shear strength c - sigma tan(phi_b), sigma "
                "tension-positive (PFC fj_fa; its default 0).");
  d.add("fj_slit_fraction", uq::ParamType::number).with_unit("1").at_least(0).below(1).with_default(0.0)
      .with_doc("Flat joint: share of the bonded pairs installed slit (PFC fj_mtype 3): every element unbonded with "
                "zero gap, carrying compression and friction only (they lower the tensile strength more than the "
                "UCS). Which pairs: a hash of the pair and packing_seed, the same in every realization.");
  d.add("fj_gapped_fraction", uq::ParamType::number).with_unit("1").at_least(0).below(1).with_default(0.0)
      .with_doc("Flat joint: share of the bonded pairs installed gapped (PFC fj_mtype 2): every element unbonded and the "
                "faces fj_gap_ratio x R apart, so the joint carries nothing until that gap closes, then compression and "
                "friction. The pairs: the next share of the same hash after the slit ones (fj_slit_fraction + "
                "fj_gapped_fraction < 1; the slit pairs do not change with it).");
  d.add("fj_gap_ratio", uq::ParamType::number).with_unit("1").above(0).at_most(1).with_default(0.01)
      .with_doc("Flat joint: a gapped joint's initial surface gap g_o / R (PFC fj_gap0 = g_o).");
  d.add("stiffness_rule", uq::ParamType::string).one_of({"mean", "harmonic", "geometric", "min"})
      .with_default("harmonic").with_doc("How a bond or contact takes E from its two particles (harmonic: half-bonds in series).");
  d.add("strength_rule", uq::ParamType::string).one_of({"mean", "harmonic", "geometric", "min"})
      .with_default("min").with_doc("How a bond takes c from its two particles (min: the weaker end fails).");
  // Contacts and damping
  d.add("contact_friction", uq::ParamType::boolean).with_default(true).with_doc("Coulomb friction at contacts (off: normal springs only).");
  d.add("rotate_shear_history", uq::ParamType::boolean).with_default(true)
      .with_doc("Turn stored contact shear forces into the current tangent plane (off: ESyS's default).");
  d.add("rotation", uq::ParamType::boolean).with_default(true).with_doc("Particle rotations (off: translations only).");
  d.add("damping", uq::ParamType::string).one_of({"none", "viscous", "local"}).with_default("viscous")
      .with_doc("viscous: F = -ν m v (ESyS LinDamping); local: Cundall's non-viscous damping.");
  d.add("damping_coefficient", uq::ParamType::number).with_unit("1/s or 1").at_least(0).with_default(0.01)
      .with_doc("ν [1/s] for viscous (the paper: 0.01), λ in [0, 1) for local.");
}

void declare_time_step_params(uq::ParamDecl& d) {
  d.add("time_step", uq::ParamType::number).with_unit("s").above(0).optional()
      .with_doc("Fixed time step (the paper: 2e-7); refused if above the realization's stability limit. Absent: safety × limit.");
  d.add("time_step_safety", uq::ParamType::number).with_unit("1").above(0).at_most(1).with_default(0.5)
      .with_doc("Automatic step as a fraction of the stability limit (contacts that form later add stiffness).");
}

void declare_energy_param(uq::ParamDecl& d) {
  d.add("max_energy_residual", uq::ParamType::number).with_unit("1").above(0).with_default(0.05)
      .with_doc("A realization whose energy balance residual exceeds this fraction of the platen work fails (numerically unsound).");
}

void declare_output_and_thread_params(uq::ParamDecl& d) {
  d.add("vtk_dir", uq::ParamType::string).optional()
      .with_doc("Write ParaView files of each realization's final state here: sample_K_particles.vtu, sample_K_broken_bonds.vtu. "
                "A relative path is inside the study's output directory (each design point of a sweep has its own).");
  d.add("threads", uq::ParamType::integer).at_least(0).at_most(256).with_default(0)
      .with_doc("OpenMP threads inside one realization (results identical for any count). 0: automatic — the "
                "cores the runner leaves to the realization (execution.samples_at_once 0: more than 1 only when fewer "
                "realizations than cores are left to run), each step on those threads or on one, whichever measured "
                "faster (dem/thread_tuner.hpp: threads that share their cores with other work can be far slower). "
                "A number ≥ 1: at most that many, each step on them or on one in the same way (results are "
                "bitwise the same either way).");
}

void check_specimen_params(const json& p, const std::string& path, const uq::ResolveContext& study, uq::Diagnostics& diag) {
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
  // Keys of the other bond law are refused, not ignored (a study that sets them means that law).
  const bool flat = p.at("bond_model").get<std::string>() == "flat_joint";
  if (!flat) {
    const std::vector<std::pair<const char*, double>> fj_defaults{
        {"fj_elements_radial", 2}, {"fj_elements_angular", 4}, {"fj_radius_multiplier", 1.0}, {"fj_friction_angle", 0.0},
        {"fj_slit_fraction", 0.0}, {"fj_gapped_fraction", 0.0}, {"fj_gap_ratio", 0.01}};
    for (const auto& [key, value] : fj_defaults) {
      if (p.at(key).get<double>() != value) {
        diag.error(uq::pointer_append(path, key),
                   "applies to the flat joint only, and bond_model is 'parallel': set bond_model 'flat_joint' or remove it");
      }
    }
  } else if (p.at("bending_factor").get<double>() != kDefaultBendingFactor) {
    diag.error(uq::pointer_append(path, "bending_factor"),
               "applies to the parallel bond only, and bond_model is 'flat_joint' (its bending comes from its elements): "
               "remove it or set bond_model 'parallel'");
  }
  if (p.at("fj_slit_fraction").get<double>() + p.at("fj_gapped_fraction").get<double>() >= 1.0) {
    diag.error(uq::pointer_append(path, "fj_gapped_fraction"),
               "with fj_slit_fraction leaves no bonded joint: fj_slit_fraction + fj_gapped_fraction must be below 1");
  }
  if (p.at("fj_elements_radial").get<int>() * p.at("fj_elements_angular").get<int>() > 64) {
    diag.error(uq::pointer_append(path, "fj_elements_angular"),
               "gives more than 64 flat-joint elements with fj_elements_radial: lower one of them");
  }
  if (p.at("damping").get<std::string>() == "local" && p.at("damping_coefficient").get<double>() >= 1) {
    diag.error(uq::pointer_append(path, "damping_coefficient"), "must be below 1 for local damping");
  }
  if (!p.at("packing_file").is_null()) {
    // Found at validation, before any output is created (`rdea validate` reports it too).
    const std::string file = p.at("packing_file").get<std::string>();
    std::error_code ec;
    const auto status = std::filesystem::status(file, ec);
    if (!std::filesystem::exists(status)) {
      diag.error(uq::pointer_append(path, "packing_file"),
                 "no such file '" + file + "' (relative paths are from the working directory)");
    } else if (!std::filesystem::is_regular_file(status)) {
      // A directory, /dev/zero, a FIFO: said as what it is (it was "no such file").
      const std::string what = std::filesystem::is_directory(status) ? "a directory" : "a device, FIFO or socket";
      diag.error(uq::pointer_append(path, "packing_file"),
                 "'" + file + "' is not a regular file (it is " + what + "): give the path of a .geo file");
    }
  }
}

void check_curve_params(const json& p, const std::string& path, uq::Diagnostics& diag) {
    const auto r = p.at("modulus_stress_range").get<std::vector<double>>();
    if (r.size() != 2 || !(r[0] >= 0 && r[0] < r[1] && r[1] <= 1)) {
      diag.error(uq::pointer_append(path, "modulus_stress_range"), "must be [lower, upper] with 0 <= lower < upper <= 1");
    }
    check_curve_grid(p, path, diag);
}

void check_curve_grid(const json& p, const std::string& path, uq::Diagnostics& diag) {
  if (p.at("max_strain").get<double>() / p.at("strain_step").get<double>() > 1e6) {
    diag.error(uq::pointer_append(path, "strain_step"), "gives more than 1e6 curve points up to max_strain: raise it");
  }
}

namespace {

// A packing that cannot be made from what the study asks for is bad input (exit 2 at validate and
// run), located at the key to change; I/O and cache trouble stay runtime errors.
Packing input_packing(const json& p, double aspect);

/// The spec of the box a specimen of `spec` is carved from: `margin` [m] more on every side, the same
/// radii, porosity and seed, and the spheres that volume holds (the box's width from the expected
/// sphere volume N · 4/3 π E[r³] / (1 − n), E[r³] = (r_max⁴ − r_min⁴)/(4 (r_max − r_min)) for radii
/// uniform in [r_min, r_max]; the generator sizes its box by the drawn radii, within ±0.5 % of it
/// at 6,000 spheres). Its particles and aspect differ from `spec`'s, so it has its own cache key.
PackingSpec enlarged_spec(const PackingSpec& spec, double margin) {
  const double r3 = spec.r_max > spec.r_min
                        ? (std::pow(spec.r_max, 4) - std::pow(spec.r_min, 4)) / (4.0 * (spec.r_max - spec.r_min))
                        : std::pow(spec.r_min, 3);
  const double volume =
      static_cast<double>(spec.particles) * 4.0 / 3.0 * std::numbers::pi * r3 / (1.0 - spec.porosity);
  const double width = std::cbrt(volume / spec.aspect), height = spec.aspect * width;
  const double big_width = width + 2.0 * margin, big_height = height + 2.0 * margin;
  PackingSpec big = spec;
  big.particles = static_cast<std::size_t>(
      std::llround(static_cast<double>(spec.particles) * big_width * big_width * big_height / (width * width * height)));
  big.aspect = big_height / big_width;
  return big;
}

/// The specimen carved from `packing` with `margin` [m] cut off every face (carve(); the packing
/// itself at 0).
Packing carve_specimen(Packing packing, double margin) {
  if (!(margin > 0.0)) return packing;
  Box keep = packing.box;
  keep.lo.array() += margin;
  keep.hi.array() -= margin;
  if (!(keep.volume() > 0.0)) {
    std::ostringstream m;
    m << "carving " << margin * 1e3 << " mm off every face of a box " << packing.box.size().x() * 1e3 << " x "
      << packing.box.size().y() * 1e3 << " x " << packing.box.size().z() * 1e3 << " mm leaves nothing: lower carve_margin";
    throw uq::InputError("/model/carve_margin", m.str());
  }
  Packing carved = carve(packing, keep);
  if (carved.centre.size() < 2 || carved.bonds.empty()) {
    throw uq::InputError("/model/carve_margin", "the carved specimen holds " + std::to_string(carved.centre.size()) +
                                                    " particles and " + std::to_string(carved.bonds.size()) +
                                                    " bonds: lower carve_margin or use more particles");
  }
  return carved;
}

}  // namespace

Packing make_packing(const json& p, double aspect) {
  Packing packing;
  const bool from_file = !p.at("packing_file").is_null();
  try {
    packing = input_packing(p, aspect);
  } catch (const uq::InputError&) {
    throw;
  } catch (const PackingError& e) {
    throw uq::InputError("/model/porosity", e.what());
  } catch (const std::invalid_argument& e) {
    throw uq::InputError(from_file ? "/model/packing_file" : "/model", e.what());
  } catch (const std::runtime_error& e) {
    if (!from_file) throw;  // the cache's I/O
    throw uq::InputError("/model/packing_file", e.what());  // unreadable or malformed (GeoFormatError)
  }
  reorder_for_locality(packing);
  return packing;
}

namespace {

Packing input_packing(const json& p, double aspect) {
  Packing packing;
  double margin = 0.0;  // carved off every face [m]
  if (!p.at("packing_file").is_null()) {
    const std::string file = p.at("packing_file").get<std::string>();
    packing = read_geo(file);
    scale_geo_packing(packing, file,
                      p.at("packing_scale").is_null() ? std::nullopt : std::optional(p.at("packing_scale").get<double>()));
    check_overlaps(packing, 0.5, file);
    if (p.at("packing_bonds").get<std::string>() == "gap") {
      packing.bonds = find_neighbour_pairs(packing, p.at("bond_gap").get<double>());
    } else {
      check_geo_connections(packing, file);
    }
    const auto r_max = std::max_element(packing.radius.begin(), packing.radius.end());
    if (r_max != packing.radius.end()) margin = p.at("carve_margin").get<double>() * *r_max;
  } else {
    PackingSpec spec;
    spec.particles = p.at("particles").get<std::size_t>();
    spec.r_min = p.at("radius_min").get<double>();
    spec.r_max = p.at("radius_max").get<double>();
    spec.aspect = aspect;
    spec.porosity = p.at("porosity").get<double>();
    spec.seed = p.at("packing_seed").get<std::uint64_t>();
    spec.bond_gap = p.at("bond_gap").get<double>();
    margin = p.at("carve_margin").get<double>() * spec.r_max;
    if (margin > 0.0) spec = enlarged_spec(spec, margin);
    packing = load_or_generate(spec, p.at("cache_dir").get<std::string>());
  }
  return carve_specimen(std::move(packing), margin);
}

}  // namespace

SpecimenConfig::SpecimenConfig(const uq::BuildContext& context) {
  const json& p = context.params;
  material_.density = p.at("density").get<double>();
  material_.young = p.at("young_modulus").get<double>();
  material_.strength = p.at("bond_strength").get<double>();
  material_.friction = p.at("friction").get<double>();
  const auto alpha = optional_string(p, "alpha_field");
  young_field_ = p.at("young_field").is_null() ? alpha : optional_string(p, "young_field");
  strength_field_ = p.at("strength_field").is_null() ? alpha : optional_string(p, "strength_field");
  friction_field_ = p.at("friction_field").is_null() ? alpha : optional_string(p, "friction_field");
  BondOptions& bond = material_.bond;
  bond.poisson = p.at("poisson").get<double>();
  bond.tan_phi = p.at("tan_phi").get<double>();
  bond.rest_length = parse_rest_length(p.at("rest_length").get<std::string>());
  bond.radius = parse_bond_radius(p.at("bond_radius").get<std::string>());
  bond.radius_multiplier = p.at("radius_multiplier").get<double>();
  bond.bending_factor = p.at("bending_factor").get<double>();
  bond.stiffness_rule = parse_pair_rule(p.at("stiffness_rule").get<std::string>());
  bond.strength_rule = parse_pair_rule(p.at("strength_rule").get<std::string>());
  bond.model = parse_bond_model(p.at("bond_model").get<std::string>());
  bond.flat_joint.radial = p.at("fj_elements_radial").get<int>();
  bond.flat_joint.angular = p.at("fj_elements_angular").get<int>();
  bond.flat_joint.radius_multiplier = p.at("fj_radius_multiplier").get<double>();
  bond.flat_joint.friction_angle_deg = p.at("fj_friction_angle").get<double>();
  bond.flat_joint.slit_fraction = p.at("fj_slit_fraction").get<double>();
  bond.flat_joint.slit_seed = p.at("packing_seed").get<std::uint64_t>();
  bond.flat_joint.gapped_fraction = p.at("fj_gapped_fraction").get<double>();
  bond.flat_joint.gap_ratio = p.at("fj_gap_ratio").get<double>();
  scene.rotation = p.at("rotation").get<bool>();
  scene.contacts.enabled = true;
  scene.contacts.friction = p.at("contact_friction").get<bool>();
  scene.contacts.rotate_history = p.at("rotate_shear_history").get<bool>();
  scene.contacts.poisson = bond.poisson;
  scene.contacts.radius = bond.radius == BondRadius::min_radius ? BondRadius::min_radius : BondRadius::half_distance;
  scene.contacts.radius_multiplier = bond.radius_multiplier;
  scene.contacts.stiffness_rule = bond.stiffness_rule;
  scene.damping.type = parse_damping(p.at("damping").get<std::string>());
  scene.damping.coefficient = p.at("damping_coefficient").get<double>();
  scene.threads = p.at("threads").get<int>();
  // An explicit count is the most a realization uses: on cores other work keeps busy, T threads
  // can be many times slower than one (issue 43: 2 threads 7-9x), and the tuner keeps the faster.
  scene.adapt_threads = scene.threads > 1;
  if (!p.at("time_step").is_null()) time_step = p.at("time_step").get<double>();
  time_step_safety = p.at("time_step_safety").get<double>();
  max_energy_residual = p.at("max_energy_residual").get<double>();
  if (!p.at("vtk_dir").is_null()) {
    // Relative to the study's output directory, so that the design points of a sweep keep their own.
    const std::filesystem::path vtk = p.at("vtk_dir").get<std::string>();
    const std::string& out = context.study.output_dir;
    vtk_dir = (vtk.is_relative() && !out.empty() ? std::filesystem::path(out) / vtk : vtk).string();
  }
  const auto& names = context.study.parameter_names;
  for (const auto& [key, name] : p.at("from_parameters").items()) {
    const auto at = std::find(names.begin(), names.end(), name.get<std::string>());
    bindings_.push_back({key, static_cast<std::size_t>(at - names.begin())});
  }
}

Material SpecimenConfig::material(const uq::SampleInput& input) const {
  Material m = material_;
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

MaterialFields SpecimenConfig::fields(const uq::SampleInput& input) const {
  const auto field = [&](const std::optional<std::string>& name) {
    if (!name) return std::vector<double>{};
    const auto v = input.fields->at(*name);
    return std::vector<double>(v.begin(), v.end());
  };
  return {field(young_field_), field(strength_field_), field(friction_field_)};
}

void SpecimenConfig::check_time_step(const Packing& packing, const SceneOptions& s) const {
  if (!time_step) return;
  for (const auto& [key, index] : bindings_) {
    if (key == "young_modulus" || key == "density" || key == "poisson" || key == "radius_multiplier" ||
        key == "bending_factor") {
      return;  // each sample has its own limit
    }
  }
  double limit = 0.0;
  try {
    limit = make_specimen(packing, material_, MaterialFields{}, s, 1, std::nullopt, 1.0).critical_time_step();
  } catch (const std::exception&) {
    return;  // a specimen that cannot be made fails each realization with its reason
  }
  if (*time_step > limit) {
    std::ostringstream e;
    e.precision(4);
    e << "time step " << *time_step << " s exceeds the stability limit " << limit
      << " s of the uniform sample (its stiffest bond and lightest particle at the mean material); "
         "run would refuse it: use at most that, or leave time_step out for time_step_safety x each realization's limit";
    throw uq::InputError("/model/time_step", e.str());
  }
}

Simulation SpecimenConfig::specimen(const Packing& packing, const uq::SampleInput& input, const SceneOptions& s) const {
  return make_specimen(packing, material(input), fields(input), s, input.threads, time_step, time_step_safety);
}

}  // namespace rdea::dem
