#include "uq/calibration/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>


namespace rdea::uq {

using nlohmann::json;

namespace {

ParamDecl make_calibration_decl() {
  ParamDecl d;
  d.add("parameters", ParamType::object_list).with_min_items(1).with_doc(
      "Free parameters: [{\"pointer\": \"/model/bond_strength\", \"lower\": .., \"upper\": .., \"scale\": \"log\"}, ...] "
      "(see /calibration/parameters/N).");
  d.add("targets", ParamType::object_list).with_min_items(1).with_doc(
      "What the outputs must meet: [{\"output\": \"ucs\", \"value\": 11.9e6, \"tolerance\": 0.02}, ...] "
      "(see /calibration/targets/N).");
  d.add("sample", ParamType::string).one_of({"uniform", "realizations"}).with_doc(
      "What is calibrated, a choice every calibration states: 'uniform' — the uniform sample (no random fields or "
      "input distributions: every evaluation's sample is the one deterministic specimen of traditional DEM); "
      "'realizations' — the mean (or another statistic) over the study's random realizations, at least 2 "
      "samples of its fields or input distributions, so that the lab value is the mean realization's, as in the "
      "paper's framework. The uniform sample of a random-field rock is not its mean: a heterogeneous specimen is "
      "weaker (docs/calibration.md 'Noise').");
  d.add("pool", ParamType::object_list).with_default(json::array()).with_doc(
      "Run every evaluation once per member, each a set of JSON pointer -> value changes (e.g. "
      "[{\"/model/packing_seed\": 1, \"/seed\": 1}, {\"/model/packing_seed\": 2, \"/seed\": 2}, ...]), and score "
      "the targets on the members' samples pooled: the mean over K packings x realizations, the same K every "
      "evaluation (common random numbers). The member means give each mean its noise (standard error, K - 1 "
      "degrees of freedom), shown beside every evaluation and used by the stop rule. Empty: one run, whose noise "
      "is its own samples' scatter (one packing's realizations; none for a single sample).");
  d.add("stop", ParamType::string).one_of({"equivalence", "point"}).with_default("equivalence")
      .with_doc("When a target is met: 'equivalence' — an equivalence test (two one-sided t-tests at 5 %) shows "
                "the mean within tolerance of the target: |y - value| + t_0.95(dof) noise_se <= tolerance |value| "
                "(a target without a noise estimate, e.g. a std or one sample, by the point rule); 'point' — "
                "|y - value| <= tolerance |value| of the evaluation's own statistic, its noise ignored (to match "
                "a sample statistic exactly). A tolerance below the noise's margin is flagged: such a target cannot "
                "be confirmed.");
  d.add("method", ParamType::object).with_default(json::object()).with_doc(
      "The optimiser (see /calibration/method).");
  d.add("max_evaluations", ParamType::integer).at_least(1).at_most(100000).with_default(25).with_doc(
      "Budget of the search: evaluations (each a whole study run); the uncertainty evaluations come on top.");
  d.add("max_wall_s", ParamType::number).with_unit("s").above(0).optional().with_doc(
      "Budget of the search in wall time, summed over all sessions of a resumed calibration.");
  d.add("uncertainty", ParamType::object).optional().with_doc(
      "After the search: the parameters' uncertainty from replicates at the optimum (see /calibration/uncertainty).");
  d.add("min_sample_share", ParamType::number).with_unit("1").above(0).at_most(1).with_default(0.9).with_doc(
      "A target is met only when its statistic was computed on at least this share of the samples its study run "
      "evaluated: the survivors of many failures give a biased statistic wherever failures depend on the inputs. "
      "The counts are in calibration.json (best/targets/N/samples_used) and each evaluation's line.");
  d.add("write", ParamType::string_list).with_default(json::array()).with_doc(
      "Study files to write again with the calibrated values set at the pointers, into DIR/calibrated/ "
      "(e.g. [\"studies/paper.json\"]); the calibrated study itself is always DIR/calibrated_study.json.");
  return d;
}

ParamDecl make_parameter_decl() {
  ParamDecl d;
  d.add("pointer", ParamType::string).with_doc(
      "JSON pointer to a number of the study, e.g. /model/bond_strength or /fields/alpha/marginal/cov.");
  d.add("lower", ParamType::number).with_unit("as the parameter").with_doc("Lower bound.");
  d.add("upper", ParamType::number).with_unit("as the parameter").with_doc("Upper bound (> lower).");
  d.add("scale", ParamType::string).one_of({"linear", "log"}).with_default("linear").with_doc(
      "How the optimiser sees the range: 'log' for parameters spanning orders of magnitude or acting by "
      "ratio (moduli, strengths; needs lower > 0).");
  d.add("start", ParamType::number).with_unit("as the parameter").optional().with_doc(
      "Starting value (absent: the study's own value at the pointer, which must then lie inside the bounds).");
  return d;
}

ParamDecl make_calibration_target_decl() {
  ParamDecl d;
  d.add("output", ParamType::string).with_doc("A scalar output of the model.");
  d.add("statistic", ParamType::string).one_of({"mean", "std", "cov", "min", "max", "p50"})
      .with_default("mean").with_doc(
          "Statistic of the output over the evaluation's samples (one sample: mean = its value).");
  d.add("value", ParamType::number).with_unit("as the output").with_doc("Target value (not 0: tolerances are relative).");
  d.add("tolerance", ParamType::number).with_unit("1").above(0).with_default(0.01).with_doc(
      "Met when |y - value| <= tolerance |value|; the search stops once every target is met.");
  d.add("weight", ParamType::number).with_unit("1").above(0).with_default(1.0).with_doc(
      "Weight of this target's squared error (in tolerances) in the objective.");
  d.add("with", ParamType::object).with_default(json::object()).with_doc(
      "Values (JSON pointer -> value) this target's study run sets, so one calibration can fit several tests of "
      "the same specimen: e.g. {\"/model/type\": \"dem.tension\"} measures this target in direct tension while "
      "others measure UCS and E in compression. Every evaluation runs the study once per distinct 'with' (in "
      "DIR/eval_KKK/run_J when there is more than one), each with the calibrated parameters set.");
  d.add("confining_stresses", ParamType::number_list).with_unit("Pa").at_least(0).optional().with_doc(
      "A strength-envelope target: its test (a model with confining_stress, e.g. dem.triaxial through 'with') runs "
      "once per confining stress sigma_3 listed, the envelope is fitted to the mean peaks, and 'output' names a "
      "quantity of that envelope: friction_angle [deg], cohesion [Pa] or sigma_c [Pa] (Mohr-Coulomb "
      "sigma_1 = sigma_c + N_phi sigma_3), or m_i (Hoek-Brown, sigma_ci the mean peak at sigma_3 = 0 when listed, "
      "else fitted). At least two distinct values; targets with the same 'with', stresses and 'peak' share the runs "
      "(DIR/eval_KKK/.../s3_K).");
  d.add("peak", ParamType::string).with_default("peak_stress").with_doc(
      "With confining_stresses: the model's scalar output the envelope is fitted to.");
  d.add("error", ParamType::string).one_of({"auto", "log", "relative"}).with_default("auto").with_doc(
      "How the miss enters the objective: 'log' — ln(y / value) / tolerance (strengths and moduli follow power "
      "laws of the micro-parameters, so the objective is nearly quadratic in log-scaled parameters; below "
      "y = value / 10 it goes on as its tangent there, so any y gives a finite miss); 'relative' — "
      "(y - value) / (tolerance |value|); 'auto': log for a positive target, else relative.");
  return d;
}

ParamDecl make_method_decl() {
  ParamDecl d;
  d.add("type", ParamType::string).one_of({"auto", "bobyqa", "cobyla", "neldermead", "sbplx"})
      .with_default("auto").with_doc(
          "NLopt's derivative-free bounded local optimisers: 'bobyqa' (quadratic trust-region models, Powell; "
          "needs ≥ 2 parameters), 'cobyla' (linear models), 'neldermead', 'sbplx' (Rowan's subplex). 'auto': "
          "bobyqa with ≥ 2 parameters, cobyla with one.");
  d.add("initial_step", ParamType::number).with_unit("1").above(0).at_most(1).with_default(0.2).with_doc(
      "First step (trust-region radius) as a fraction of each parameter's scaled range: large enough that noise "
      "in the objective does not steer the first models.");
  d.add("xtol", ParamType::number).with_unit("1").above(0).with_default(1e-4).with_doc(
      "Stop when a step changes every scaled parameter by less than this (fraction of its range).");
  d.add("seed", ParamType::integer).at_least(0).with_default(1).with_doc(
      "NLopt's random seed (the local methods here are deterministic; set for reproducibility).");
  return d;
}

ParamDecl make_uncertainty_decl() {
  ParamDecl d;
  d.add("replicates", ParamType::object_list).with_default(json::array()).with_doc(
      "Replicate evaluations at the optimum, each a set of JSON pointer -> value changes that re-draw the noise "
      "(e.g. [{\"/model/packing_seed\": 2}, {\"/model/packing_seed\": 3}] or other /seed values). Their scatter "
      "of the outputs, mapped through the inverse Jacobian, is the parameters' covariance.");
  d.add("jacobian_step", ParamType::number).with_unit("1").above(0).at_most(0.5).with_default(0.05).with_doc(
      "Forward-difference step of the Jacobian at the optimum, as a fraction of each scaled range (large enough "
      "to rise above the model's noise).");
  return d;
}

void check_parameter(const json& resolved, json& p, const std::string& path, Diagnostics& diagnostics) {
  const double lo = p["lower"].get<double>(), hi = p["upper"].get<double>();
  if (!(lo < hi)) diagnostics.error(pointer_append(path, "upper"), "must be above lower (" + describe_value(p["lower"]) + ")");
  const bool log = p["scale"] == "log";
  if (log && !(lo > 0)) diagnostics.error(pointer_append(path, "lower"), "must be > 0 for scale 'log'");
  const auto current = study_value_at(resolved, p["pointer"].get<std::string>(), pointer_append(path, "pointer"), diagnostics);
  if (!p["start"].is_null()) {
    const double s = p["start"].get<double>();
    if (!(s >= lo && s <= hi)) diagnostics.error(pointer_append(path, "start"), "must lie within [lower, upper]");
  } else if (current && current->get<double>() >= lo && current->get<double>() <= hi) {
    p["start"] = *current;
  } else if (current && lo < hi) {
    // Moving the study's own value into the bounds unasked would calibrate from a start the user
    // never chose (issue 40: a 2.8 GPa start run as 3.13 GPa without a word).
    diagnostics.error(pointer_append(path, "start"), "is absent and the study's own value " + describe_value(*current) +
                                                         " at " + p["pointer"].get<std::string>() + " lies outside [" +
                                                         describe_value(p["lower"]) + ", " + describe_value(p["upper"]) +
                                                         "]: widen the bounds or give a start inside them");
  }
}

std::vector<std::string> scalar_outputs(const ComponentInfo& model) {
  std::vector<std::string> scalars;
  for (const auto& o : model.outputs) {
    if (o.kind == OutputKind::scalar) scalars.push_back(o.name);
  }
  return scalars;
}

/// A target with confining_stresses: an envelope quantity of a model that takes a confining stress.
void check_envelope_target(const json& t, const std::string& path, const ComponentInfo& model, Diagnostics& diagnostics) {
  const std::string name = t["output"].get<std::string>();
  const std::vector<std::string> quantities(std::begin(kEnvelopeOutputs), std::end(kEnvelopeOutputs));
  if (std::find(quantities.begin(), quantities.end(), name) == quantities.end()) {
    diagnostics.error(pointer_append(path, "output"), "with confining_stresses names an envelope quantity: " +
                                                          join(quantities) + did_you_mean(name, quantities));
  }
  if (t["statistic"] != "mean") {
    diagnostics.error(pointer_append(path, "statistic"), "must be 'mean' with confining_stresses (the envelope of the mean peaks)");
  }
  const auto& specs = model.params.specs();
  if (std::none_of(specs.begin(), specs.end(), [](const ParamSpec& p) { return p.key == "confining_stress"; })) {
    diagnostics.error(pointer_append(path, "confining_stresses"),
                      "model '" + model.name + "' takes no confining_stress (set 'with' {\"/model/type\": \"dem.triaxial\"})");
  }
  if (t["with"].contains("/model/confining_stress")) {
    diagnostics.error(pointer_append(pointer_append(path, "with"), "/model/confining_stress"),
                      "is set by confining_stresses, once per listed value");
  }
  const auto s3 = t["confining_stresses"].get<std::vector<double>>();
  const std::set<double> distinct(s3.begin(), s3.end());
  if (distinct.size() < 2 || distinct.size() != s3.size()) {
    diagnostics.error(pointer_append(path, "confining_stresses"), "needs at least two values, each once");
  } else if (name == "m_i" && *distinct.rbegin() <= 0) {
    diagnostics.error(pointer_append(path, "confining_stresses"), "m_i needs a confined point (sigma_3 > 0)");
  }
  const std::string peak = t["peak"].get<std::string>();
  const auto scalars = scalar_outputs(model);
  if (std::find(scalars.begin(), scalars.end(), peak) == scalars.end()) {
    diagnostics.error(pointer_append(path, "peak"), "model '" + model.name + "' has no scalar output '" + peak + "'" +
                                                        did_you_mean(peak, scalars));
  }
}

void check_target(const json& t, const std::string& path, const ComponentInfo* model, Diagnostics& diagnostics) {
  if (!(std::abs(t["value"].get<double>()) > 0)) {
    diagnostics.error(pointer_append(path, "value"), "must not be 0 (the tolerance is relative to it)");
  }
  if (model == nullptr) return;
  if (is_envelope_target(t)) {
    check_envelope_target(t, path, *model, diagnostics);
    return;
  }
  const std::string name = t["output"].get<std::string>();
  const auto scalars = scalar_outputs(*model);
  if (std::find(scalars.begin(), scalars.end(), name) == scalars.end()) {
    diagnostics.error(pointer_append(path, "output"), "model '" + model->name + "' has no scalar output '" + name + "'" +
                                                          did_you_mean(name, scalars) + "; its scalar outputs: " + join(scalars));
  }
}

/// The free parameters, each resolved and checked; their pointers go into `pointers`.
void resolve_parameters(json& c, const json& resolved, const ResolveContext& context, std::set<std::string>& pointers,
                        Diagnostics& diagnostics) {
  for (std::size_t i = 0; i < c["parameters"].size(); ++i) {
    const std::string path = pointer_append("/calibration/parameters", i);
    const std::size_t n0 = diagnostics.size();
    json p = calibration_parameter_decl().resolve(c["parameters"][i], path, context, diagnostics, {});
    if (diagnostics.size() == n0) {
      check_parameter(resolved, p, path, diagnostics);
      if (!pointers.insert(p["pointer"].get<std::string>()).second) {
        diagnostics.error(pointer_append(path, "pointer"), "names the same value as an earlier parameter");
      }
    }
    c["parameters"][i] = p;
  }
}

/// A target's 'with' values; returns the model its test runs (another one where it sets /model/type).
const ComponentInfo* check_with(const json& t, const std::string& path, const ComponentInfo* model,
                                const Registry& registry, const std::set<std::string>& pointers,
                                Diagnostics& diagnostics) {
  const ComponentInfo* target_model = model;
  for (const auto& [pointer, value] : t["with"].items()) {
    const std::string wpath = pointer_append(pointer_append(path, "with"), pointer);
    if (pointer.empty() || pointer[0] != '/') {
      diagnostics.error(wpath, "must be a JSON pointer such as /model/type");
    } else if (pointer.rfind("/calibration", 0) == 0 || pointer.rfind("/output", 0) == 0 ||
               pointer.rfind("/execution", 0) == 0 || pointer.rfind("/sweep", 0) == 0) {
      diagnostics.error(wpath, "cannot set /calibration, /output, /execution or /sweep");
    } else if (pointers.count(pointer) != 0) {
      diagnostics.error(wpath, "is a calibrated parameter; 'with' sets the other values of a target's test");
    } else if (pointer == "/model/type") {
      target_model = value.is_string() ? registry.find(Kind::model, value.get<std::string>()) : nullptr;
      if (target_model == nullptr) diagnostics.error(wpath, "names no model type (rdea describe lists them)");
    }
  }
  return target_model;
}

void resolve_targets(json& c, json& resolved, const Registry& registry, const ResolveContext& context,
                     const std::set<std::string>& pointers, Diagnostics& diagnostics) {
  const ComponentInfo* model =
      resolved.contains("model") && resolved["model"].contains("type") && resolved["model"]["type"].is_string()
          ? registry.find(Kind::model, resolved["model"]["type"].get<std::string>())
          : nullptr;
  for (std::size_t i = 0; i < c["targets"].size(); ++i) {
    const std::string path = pointer_append("/calibration/targets", i);
    const std::size_t n0 = diagnostics.size();
    json t = calibration_target_decl().resolve(c["targets"][i], path, context, diagnostics, {});
    if (diagnostics.size() == n0) {
      check_target(t, path, check_with(t, path, model, registry, pointers, diagnostics), diagnostics);
    }
    c["targets"][i] = t;
  }
}

/// The files of /calibration/write must exist and have distinct names (DIR/calibrated/NAME).
void check_write(json& c, Diagnostics& diagnostics) {
  std::map<std::string, std::size_t> written_as;  // DIR/calibrated/NAME: one file per basename
  for (std::size_t i = 0; i < c["write"].size(); ++i) {
    std::error_code ec;
    const std::string file = c["write"][i].get<std::string>();
    if (!std::filesystem::is_regular_file(file, ec)) {
      diagnostics.error(pointer_append("/calibration/write", i), "no such study file '" + file +
                                                                      "' (relative paths are from the working directory)");
    }
    const std::string name = std::filesystem::path(file).filename().string();
    if (const auto [at, fresh] = written_as.emplace(name, i); !fresh) {
      diagnostics.error(pointer_append("/calibration/write", i),
                        "'" + file + "' would be written as calibrated/" + name + ", as /calibration/write/" +
                            std::to_string(at->second) + " ('" + c["write"][at->second].get<std::string>() +
                            "') is: each file's name must differ (rename or copy one of them)");
    }
  }
}

/// /calibration/sample against the study: 'uniform' has nothing random, 'realizations' has.
void check_sample(const json& c, const json& resolved, Diagnostics& diagnostics) {
  const bool fields = resolved.contains("fields") && resolved["fields"].is_object() && !resolved["fields"].empty();
  const bool inputs = resolved.contains("parameters") && resolved["parameters"].is_object() && !resolved["parameters"].empty();
  const std::string sample = c["sample"].get<std::string>();
  if (sample == "uniform" && (fields || inputs)) {
    diagnostics.error("/calibration/sample", std::string("'uniform' calibrates the uniform sample, but the study has ") +
                                                 (fields ? "random fields (/fields)" : "input distributions (/parameters)") +
                                                 ": remove them, or calibrate their mean with 'realizations'");
  } else if (sample == "realizations" && !fields && !inputs) {
    diagnostics.error("/calibration/sample", "'realizations' calibrates a statistic over random realizations, but the "
                                             "study has no random fields or input distributions: every sample is the "
                                             "same specimen (use 'uniform')");
  } else if (sample == "realizations" && resolved.contains("sampler") && resolved["sampler"].contains("samples") &&
             resolved["sampler"]["samples"].is_number() && resolved["sampler"]["samples"].get<double>() < 2) {
    diagnostics.error("/sampler/samples", "'realizations' (/calibration/sample) needs at least 2 samples: one "
                                          "realization is not their mean");
  }
}

/// A change set (pointer -> value) of a pool member or a replicate (`what`): at least one change,
/// none of a calibrated parameter or of a pointer a pool member sets (`pool`; empty for the
/// members themselves), each naming a value of the study.
void check_change_set(const json& changes, const std::string& path, const std::string& what, const json& resolved,
                      const std::set<std::string>& pointers, const json& pool, Diagnostics& diagnostics) {
  if (changes.empty()) diagnostics.error(path, "must change at least one value (e.g. /model/packing_seed)");
  for (auto it = changes.begin(); it != changes.end(); ++it) {
    const std::string pointer = it.key();  // a named copy: clang's lambdas cannot capture a structured binding
    if (pointers.count(pointer) != 0) {
      diagnostics.error(pointer_append(path, pointer), "is a calibrated parameter; a " + what + " changes the noise only");
    } else if (std::any_of(pool.begin(), pool.end(), [&](const json& m) { return m.contains(pointer); })) {
      diagnostics.error(pointer_append(path, pointer), "is set by the /calibration/pool members; a " + what +
                                                           " must re-draw another value (e.g. /seed)");
    } else {
      (void)study_value_at(resolved, pointer, pointer_append(path, pointer), diagnostics, true);
    }
  }
}

/// /calibration/pool: each member changes values that are not calibrated; no p50 target (a median
/// does not pool from the members' summaries).
void check_pool(const json& c, const json& resolved, const std::set<std::string>& pointers, Diagnostics& diagnostics) {
  for (std::size_t k = 0; k < c["pool"].size(); ++k) {
    check_change_set(c["pool"][k], pointer_append("/calibration/pool", k), "pool member", resolved, pointers,
                     json::array(), diagnostics);
  }
  if (c["pool"].empty()) return;
  for (std::size_t i = 0; i < c["targets"].size(); ++i) {
    if (c["targets"][i].value("statistic", std::string()) == "p50") {
      diagnostics.error(pointer_append(pointer_append("/calibration/targets", i), "statistic"),
                        "p50 does not pool over /calibration/pool's members; use mean, std, cov, min or max");
    }
  }
}

/// /calibration/uncertainty: each replicate changes values of the study that are not calibrated.
json resolve_uncertainty(json& c, const json& resolved, const ResolveContext& context,
                         const std::set<std::string>& pointers, Diagnostics& diagnostics) {
  json u = calibration_uncertainty_decl().resolve(c["uncertainty"], "/calibration/uncertainty", context, diagnostics, {});
  if (u.contains("replicates")) {
    for (std::size_t r = 0; r < u["replicates"].size(); ++r) {
      check_change_set(u["replicates"][r], pointer_append("/calibration/uncertainty/replicates", r), "replicate",
                       resolved, pointers, c["pool"], diagnostics);
    }
  }
  return u;
}

}  // namespace

std::optional<json> study_value_at(const json& resolved, const std::string& pointer, const std::string& path,
                                   Diagnostics& diagnostics, bool any_type) {
  if (pointer.empty() || pointer[0] != '/') {
    diagnostics.error(path, "must be a JSON pointer such as /model/bond_strength");
    return std::nullopt;
  }
  for (const char* forbidden : {"/calibration", "/bayesian", "/output", "/execution", "/sweep"}) {
    if (pointer.rfind(forbidden, 0) == 0) {
      diagnostics.error(path, "cannot calibrate /calibration, /bayesian, /output, /execution or /sweep");
      return std::nullopt;
    }
  }
  json::json_pointer target;
  try {
    target = json::json_pointer(pointer);
  } catch (const json::exception&) {
    diagnostics.error(path, "'" + pointer + "' is not a valid JSON pointer");
    return std::nullopt;
  }
  if (!resolved.contains(target)) {
    diagnostics.error(path, "'" + pointer + "' names no value of the study (with its defaults filled in)");
    return std::nullopt;
  }
  if (!any_type && !resolved[target].is_number()) {
    diagnostics.error(path, "'" + pointer + "' names a " + std::string(resolved[target].type_name()) +
                                ", not a number; only numbers can be calibrated");
    return std::nullopt;
  }
  return resolved[target];
}

const ParamDecl& calibration_decl() {
  static const ParamDecl d = make_calibration_decl();
  return d;
}
const ParamDecl& calibration_parameter_decl() {
  static const ParamDecl d = make_parameter_decl();
  return d;
}
const ParamDecl& calibration_target_decl() {
  static const ParamDecl d = make_calibration_target_decl();
  return d;
}
const ParamDecl& calibration_method_decl() {
  static const ParamDecl d = make_method_decl();
  return d;
}
const ParamDecl& calibration_uncertainty_decl() {
  static const ParamDecl d = make_uncertainty_decl();
  return d;
}

void resolve_calibration(json& resolved, const Registry& registry, const ResolveContext& context, Diagnostics& diagnostics) {
  const std::size_t before = diagnostics.size();
  json c = calibration_decl().resolve(resolved["calibration"], "/calibration", context, diagnostics, {});
  if (diagnostics.size() != before) {
    resolved["calibration"] = c;
    return;
  }
  if (resolved.contains("sweep")) {
    diagnostics.error("/sweep", "a calibration runs one study per evaluation; remove /sweep (calibrate each design "
                                "point's study on its own)");
  }
  std::set<std::string> pointers;
  resolve_parameters(c, resolved, context, pointers, diagnostics);
  resolve_targets(c, resolved, registry, context, pointers, diagnostics);
  c["method"] = calibration_method_decl().resolve(c["method"], "/calibration/method", context, diagnostics, {});
  if (c["method"].contains("type") && c["method"]["type"] == "bobyqa" && c["parameters"].size() < 2) {
    diagnostics.error("/calibration/method/type", "bobyqa needs at least 2 free parameters; use cobyla or sbplx "
                                                  "(or auto) for one");
  }
  check_write(c, diagnostics);
  check_sample(c, resolved, diagnostics);
  check_pool(c, resolved, pointers, diagnostics);
  if (!c["uncertainty"].is_null()) c["uncertainty"] = resolve_uncertainty(c, resolved, context, pointers, diagnostics);
  resolved["calibration"] = c;
}

double FreeParameter::value(double z) const {
  z = std::clamp(z, 0.0, 1.0);
  if (log) return std::exp(std::log(lower) + z * (std::log(upper) - std::log(lower)));
  return lower + z * (upper - lower);
}

double FreeParameter::scaled(double x) const {
  if (log) return (std::log(x) - std::log(lower)) / (std::log(upper) - std::log(lower));
  return (x - lower) / (upper - lower);
}

FreeParameter FreeParameter::from_json(const json& entry) {
  return {entry.at("pointer").get<std::string>(), entry.at("lower").get<double>(), entry.at("upper").get<double>(),
          entry.at("scale") == "log"};
}

CalibrationOptions calibration_options_of(const RunOptions& options) {
  CalibrationOptions c;
  c.resume = options.resume;
  c.stop = options.stop;
  c.stop_now = options.stop_now;
  c.deadline = options.deadline;
  c.progress = options.progress;
  c.on_tick = options.on_tick;
  return c;
}

RunOptions study_run_options(const CalibrationOptions& options, bool resume) {
  RunOptions o;
  o.resume = resume;
  o.stop = options.stop;
  o.stop_now = options.stop_now;
  o.deadline = options.deadline;
  o.progress = options.progress;
  o.on_tick = options.on_tick;
  return o;
}

}  // namespace rdea::uq
