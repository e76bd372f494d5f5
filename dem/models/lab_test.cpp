#include "dem/models/lab_test.hpp"

#include <utility>

#include <cmath>
#include <string>
#include <stdexcept>
#include <algorithm>
#include <chrono>
#include <limits>
#include <optional>
#include <sstream>

#include "dem/boundary.hpp"
#include "dem/specimen.hpp"
#include "uq/core/diagnostics.hpp"

namespace rdea::dem {

LabTestModel::LabTestModel(std::vector<uq::OutputSpec> outputs, Packing packing, const uq::BuildContext& context)
    : uq::Model(std::move(outputs)), packing_(std::move(packing)), config_(context) {
  for (const auto& c : packing_.centre) points_.push_back({c.x(), c.y(), c.z()});
  scene_ = config_.scene;
  if (context.params.contains("max_strain") && context.params.contains("strain_step")) {
    curve_bytes_ = 8.0 * (context.params.at("max_strain").get<double>() / context.params.at("strain_step").get<double>() + 1.0);
  }
  packing_key_ = context.params.contains("packing_file") && !context.params.at("packing_file").is_null() ? "packing_file"
                                                                                                        : "porosity";
}

uq::CostSample LabTestModel::measure_cost(const uq::SampleInput& input) const {
  const double steps = predicted_steps_;
  if (!(steps > 4.0 * static_cast<double>(kEstimateProbeSteps))) return uq::Model::measure_cost(input);
  // Wall time of the realization stopped after `cap` steps (or its end, if sooner).
  const auto timed = [&](std::uint64_t cap, bool& finished) {
    uq::SampleProgress board;
    board.set_halt_flag(input.progress != nullptr ? input.progress->halt_flag() : nullptr);
    board.set_step_cap(cap);
    uq::SampleInput probe = input;
    probe.progress = &board;
    const auto t0 = std::chrono::steady_clock::now();
    finished = false;
    try {
      const uq::Evaluation e = evaluate(probe);
      if (!e.ok) throw std::runtime_error("cost probe of sample " + std::to_string(input.index) + " failed: " + e.error);
      finished = true;
    } catch (const uq::SampleHalted&) {
      if (input.progress != nullptr && input.progress->halt_flag() != nullptr && input.progress->halt_flag()->load()) throw;
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  bool short_done = false, long_done = false;
  const double t1 = timed(kEstimateProbeSteps, short_done);
  if (short_done) return uq::Model::measure_cost(input);  // ended within the probe: time it whole
  const double t2 = timed(2 * kEstimateProbeSteps, long_done);
  const double per_step = std::max(t2 - t1, 0.0) / static_cast<double>(kEstimateProbeSteps);
  const double setup = std::max(t1 - per_step * static_cast<double>(kEstimateProbeSteps), 0.0);
  uq::CostSample c;
  c.seconds = setup + per_step * steps;
  std::size_t scalars = 0, series = 0;
  for (const auto& spec : outputs()) (spec.kind == uq::OutputKind::scalar ? scalars : series) += 1;
  c.record_bytes = 8.0 * static_cast<double>(scalars + 16) + uq::kRecordOverheadBytes;  // + ~16 diagnostics
  c.largest_series_bytes = series > 0 ? curve_bytes_ : 0.0;
  c.detail = {{"predicted_steps", steps},
              {"probe_steps", static_cast<double>(kEstimateProbeSteps)},
              {"seconds_per_step", per_step},
              {"setup_s", setup}};
  std::ostringstream m;
  m.precision(3);
  m << "timed over " << kEstimateProbeSteps << " and " << 2 * kEstimateProbeSteps << " steps (" << per_step * 1e3
    << " ms per step), scaled to the " << steps << " steps predicted at most (the step bound's prediction: an upper bound)";
  c.method = m.str();
  return c;
}

void LabTestModel::glue_end_layers(const nlohmann::json& params) {
  const double band = params.at("glue_band").get<double>();
  if (band > 0.0) scene_.platens.glue_band = band * *std::max_element(packing_.radius.begin(), packing_.radius.end());
  if (const std::string ends = params.at("glue_ends").get<std::string>(); ends != "both") {
    scene_.platens.glue_ends = ends == "bottom" ? PlatenOptions::GlueEnds::bottom : PlatenOptions::GlueEnds::top;
  }
}

void LabTestModel::check_bonded_solid() const {
  try {
    (void)make_specimen(packing_, config_.nominal_material(), MaterialFields{}, scene_, 1, std::nullopt, 1.0);
  } catch (const NotBondedSolid& e) {
    throw uq::InputError(uq::pointer_append("/model", packing_key_),
                         std::string(e.what()) + "; every realization would fail on it (a denser packing: lower "
                                                 "porosity, or raise bond_gap)");
  } catch (const std::exception&) {
    // Anything else (a material a sample's fields could still make valid) is each realization's.
  }
}

uq::ComponentInfo lab_test_info(const std::string& name, const std::string& summary, const std::string& particles_doc,
                                bool with_aspect) {
  uq::ComponentInfo info(uq::Kind::model, name, summary);
  declare_packing_params(info.params, particles_doc, with_aspect);
  return info;
}

RunControl RunControl::from(const nlohmann::json& params) {
  return {params.at("stop_fraction").get<double>(), params.at("max_strain").get<double>(),
          params.at("strain_step").get<double>()};
}

void declare_run_control(uq::ParamDecl& d, double stop, const std::string& stop_doc, double max,
                         const std::string& max_doc, double step, const std::string& load) {
  d.add("stop_fraction", uq::ParamType::number).with_unit("1").at_least(0).below(1).with_default(stop).with_doc(stop_doc);
  d.add("max_strain", uq::ParamType::number).with_unit("1").above(0).at_most(0.2).with_default(max).with_doc(max_doc);
  d.add("strain_step", uq::ParamType::number).with_unit("1").above(0).with_default(step)
      .with_doc("Spacing of the output grid of " + load + ".");
}

void declare_elastic_rate_param(uq::ParamDecl& d) {
  d.add("elastic_rate_factor", uq::ParamType::number).with_unit("1").at_least(1).at_most(100).with_default(1.0)
      .with_doc("Load this many times faster until the first bond breaks, then slow down to strain_rate over one "
                "elastic wave transit (as dem.ucs).");
}

void declare_glue_ends_param(uq::ParamDecl& d) {
  d.add("glue_ends", uq::ParamType::string).one_of({"both", "bottom", "top"}).with_default("both")
      .with_doc("Which end layers glue_band glues: both, or only the bottom or only the top one (the other end meets "
                "its platen by contact only).");
}

void check_glue_ends(const nlohmann::json& params, const std::string& path, uq::Diagnostics& diag) {
  if (params.at("glue_ends").get<std::string>() != "both" && params.at("glue_band").get<double>() == 0.0) {
    diag.error(uq::pointer_append(path, "glue_ends"), "chooses the glued ends of glue_band, which is 0 (nothing is glued)");
  }
}

LabTestLoading LabTestLoading::from(const nlohmann::json& params, double sign) {
  LabTestLoading l;
  l.strain_rate = sign * params.at("strain_rate").get<double>();
  l.ramp_strain = params.at("ramp_strain").get<double>();
  l.elastic_rate_factor = params.at("elastic_rate_factor").get<double>();
  l.max_strain_per_transit = params.at("max_strain_per_transit").get<double>();
  return l;
}

void LabTestLoading::configure_platens(SceneOptions& scene) const {
  scene.platens.enabled = true;
  scene.platens.strain_rate = strain_rate;
  scene.platens.ramp_time = ramp_time();
}

double LabTestLoading::ramp_time() const { return LoadingRamp::time_for(ramp_strain, std::abs(strain_rate)); }

PlatenLoadingSpec LabTestLoading::spec(double rate_factor, double probe_per_transit) const {
  PlatenLoadingSpec s;
  s.strain_rate = strain_rate;
  s.ramp_time = ramp_time();
  s.elastic_rate_factor = elastic_rate_factor;
  s.max_strain_per_transit = max_strain_per_transit;
  s.rate_factor = rate_factor;
  s.probe_per_transit = probe_per_transit;
  return s;
}

StepPrediction LabTestLoading::prediction(double max_strain, double base_rate) const {
  return {{{"strain_rate", (max_strain + 2.0 * ramp_strain) / std::abs(base_rate)}}};
}

std::uint64_t LabTestLoading::max_steps(double max_strain, double base_rate, double dt) const {
  return prediction(max_strain, base_rate).bound(dt);
}

double StepPrediction::seconds() const {
  double t = 0.0;
  for (const auto& term : terms) t += term.seconds;
  return t;
}

std::uint64_t StepPrediction::bound(double dt) const {
  const double steps = kStepBoundFactor * seconds() / dt;
  // NaN or beyond 2^63: no bound to represent (validate has refused such a study).
  if (!(steps < 9.2e18)) return std::numeric_limits<std::uint64_t>::max();
  return static_cast<std::uint64_t>(steps);
}

namespace {

/// The uniform sample's time step with `material`: time_step, or time_step_safety × its limit;
/// nullopt where the specimen cannot be made (each realization then fails with its reason).
// time_step_safety × the stability limit of the uniform sample of `material` (none where it
// cannot be made or has no limit).
std::optional<double> stable_time_step(const SpecimenConfig& config, const Packing& packing, const SceneOptions& scene,
                                       const Material& material) {
  try {
    const double limit = make_specimen(packing, material, MaterialFields{}, scene, 1, std::nullopt, 1.0).critical_time_step();
    if (!(limit > 0.0) || !std::isfinite(limit)) return std::nullopt;
    return config.time_step_safety * limit;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// The uniform sample's step: the fixed time_step, else its stable one.
std::optional<double> uniform_time_step(const SpecimenConfig& config, const Packing& packing, const SceneOptions& scene,
                                        const Material& material) {
  if (config.time_step) return config.time_step;
  return stable_time_step(config, packing, scene, material);
}

std::string fixed(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

}  // namespace

void LabTestModel::check_predicted_steps(const StepPrediction& prediction) {
  check_bonded_solid();
  const Material& material = config_.nominal_material();
  const auto dt = uniform_time_step(config_, packing_, scene_, material);
  if (!dt) return;
  const double seconds = prediction.seconds();
  const double steps = seconds / *dt;
  predicted_steps_ = std::isfinite(steps) ? steps : 0.0;
  if (!(steps > kMaxPredictedSteps) && std::isfinite(steps)) return;
  // Which input drives it: the stiffness (radius_multiplier, bending_factor), a fixed time_step,
  // or the largest term of the simulated time.
  std::string key;
  double key_dt = *dt;
  const auto try_default = [&](const std::string& name, auto set) {
    Material m = material;
    if (!set(m)) return;
    const auto d = uniform_time_step(config_, packing_, scene_, m);
    if (d && *d > key_dt && !(seconds / *d > kMaxPredictedSteps)) {
      key = name;
      key_dt = *d;
    }
  };
  if (config_.time_step) {
    const auto stable = stable_time_step(config_, packing_, scene_, material);
    if (stable && !(seconds / *stable > kMaxPredictedSteps)) key = "time_step";
  } else {
    // The declared defaults (specimen_params.hpp).
    try_default("radius_multiplier", [](Material& m) {
      if (m.bond.radius_multiplier == kDefaultRadiusMultiplier) return false;
      m.bond.radius_multiplier = kDefaultRadiusMultiplier;
      return true;
    });
    try_default("bending_factor", [](Material& m) {
      if (m.bond.bending_factor == kDefaultBendingFactor) return false;
      m.bond.bending_factor = kDefaultBendingFactor;
      return true;
    });
  }
  const StepPrediction::Term* largest = nullptr;
  for (const auto& term : prediction.terms) {
    if (largest == nullptr || term.seconds > largest->seconds) largest = &term;
  }
  if (key.empty() && largest != nullptr) key = largest->key;
  std::ostringstream m;
  m << "predicts " << fixed(steps) << " steps per realization (" << fixed(seconds) << " s simulated";
  for (const auto& term : prediction.terms) m << "; " << term.key << ": " << fixed(term.seconds) << " s";
  m << "; time step " << fixed(*dt) << " s of the uniform sample), over the limit of " << fixed(kMaxPredictedSteps)
    << " steps (docs/reliability.md \"Step bound\"): ";
  if (key == "radius_multiplier" || key == "bending_factor") {
    m << key << " stiffens the bonds so that the stable time step is tiny; lower it";
  } else if (key == "time_step") {
    m << "raise time_step or leave it out";
  } else if (key == "strain_rate" || key == "confining_rate") {
    m << "raise " << key;
  } else {
    m << "fewer particles or a faster loading";
  }
  throw uq::InputError(uq::pointer_append("/model", key), m.str());
}

}  // namespace rdea::dem
