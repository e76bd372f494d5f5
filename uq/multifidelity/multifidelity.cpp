#include "uq/multifidelity/multifidelity.hpp"

#include "uq/core/driver.hpp"

#include <algorithm>
#include <map>
#include <string>

#include "uq/core/model.hpp"
#include "uq/core/sampler.hpp"

namespace rdea::uq {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

ParamDecl make_multifidelity_decl() {
  ParamDecl d;
  d.add("estimator", ParamType::string).one_of({"mfmc", "mlmc"}).with_default("mfmc").with_doc(
      "'mfmc': multi-fidelity Monte Carlo (Peherstorfer, Willcox & Gunzburger 2016), every level on the first N_k "
      "germs of one seed, weighted by its correlation with the finest; 'mlmc': multilevel Monte Carlo (Giles), the "
      "coarsest level plus the differences of neighbouring levels, each on germs of its own.");
  d.add("levels", ParamType::object_list).with_min_items(2).with_doc(
      "The levels, coarsest first; the last is the model whose means are estimated. Each: {\"set\": {\"/model/KEY\": "
      "value, ...}, \"cost_s\": seconds per sample} (see /multifidelity/levels/N).");
  d.add("pilot_samples", ParamType::integer).at_least(3).at_most(100000).with_default(20).with_doc(
      "Samples run at every level (in every run of MLMC) first, to estimate costs, variances and correlations; they "
      "are reused by the estimator.");
  d.add("target", ParamType::object).with_doc(
      "What the sample counts are chosen for: {\"output\": NAME, and one of \"equivalent_samples\": N (the variance "
      "of N plain samples of the finest level), \"relative_half_width\": h (of the interval, relative to the mean), "
      "\"budget_s\": seconds of model evaluations, pilot included} (see /multifidelity/target).");
  d.add("level", ParamType::number).with_unit("1").above(0).below(1).with_default(0.95).with_doc(
      "Confidence of the intervals (Student t: N_0 - 1 degrees of freedom for mfmc, Welch-Satterthwaite's for mlmc).");
  d.add("max_samples", ParamType::integer).at_least(3).at_most(10000000).with_default(100000).with_doc(
      "The most samples any run gets: a weak correlation cannot ask for an unbounded number.");
  d.add("max_failed_share", ParamType::number).with_unit("1").at_least(0).below(1).with_default(0.05).with_doc(
      "An output's estimate is refused (an error in its row of the table and summary.json, with each run's losses) "
      "when a run it uses lost more than this share of its samples to failures: the estimators need every level's "
      "value of a germ, and the germs left over bias the mean wherever failures depend on the inputs. Every "
      "estimate lists what each run lost (summary.json outputs/NAME/lost).");
  return d;
}

ParamDecl make_level_decl() {
  ParamDecl d;
  d.add("set", ParamType::object).with_default(json::object()).with_doc(
      "JSON pointer under /model -> value, applied to the study for this level (e.g. {\"/model/particles\": 3925, "
      "\"/model/time_step\": 5.3e-7}); {} for the study's own model.");
  d.add("cost_s", ParamType::number).with_unit("s").above(0).optional().with_doc(
      "Cost of one sample of this level, if known; else the mean wall time of its pilot samples (then the sample "
      "counts depend on this machine's speed; DIR/allocation.json keeps them for a resume).");
  return d;
}

ParamDecl make_multifidelity_target_decl() {
  ParamDecl d;
  d.add("output", ParamType::string).with_doc("Scalar output of the finest level.");
  d.add("equivalent_samples", ParamType::integer).at_least(2).at_most(100000000).optional().with_doc(
      "Aim at the variance of this many plain Monte Carlo samples of the finest level.");
  d.add("relative_half_width", ParamType::number).with_unit("1").above(0).below(1).optional().with_doc(
      "Aim at an interval of half-width h x |mean| (mean and variance from the pilot).");
  d.add("budget_s", ParamType::number).with_unit("s").above(0).optional().with_doc(
      "Spend this many seconds of model evaluations (summed over samples, pilot included).");
  return d;
}

// An optional key is resolved to null when absent.
bool given_key(const json& object, const char* key) { return object.contains(key) && !object[key].is_null(); }

std::string level_dir(std::size_t level, bool coarse = false) {
  return "level_" + std::to_string(level) + (coarse ? "_coarse" : "");
}

}  // namespace

const ParamDecl& multifidelity_decl() {
  static const ParamDecl d = make_multifidelity_decl();
  return d;
}
const ParamDecl& multifidelity_level_decl() {
  static const ParamDecl d = make_level_decl();
  return d;
}
const ParamDecl& multifidelity_target_decl() {
  static const ParamDecl d = make_multifidelity_target_decl();
  return d;
}

void resolve_multifidelity(json& resolved, Diagnostics& diagnostics) {
  const std::size_t before = diagnostics.size();
  json m = multifidelity_decl().resolve(resolved["multifidelity"], "/multifidelity", ResolveContext{}, diagnostics, {});
  if (diagnostics.size() != before) {
    resolved["multifidelity"] = m;
    return;
  }
  refuse_sections(resolved, {"sweep", "convergence", "calibration"},
                  "a multi-fidelity study chooses its own sample counts and runs one study per level", diagnostics);
  require_own_stream_germs(resolved,
                           "a multi-fidelity study needs 'mc': its levels draw sample i's inputs from sample i's own "
                           "stream, whatever the sample count (lhs and sobol depend on it)",
                           "a multi-fidelity study needs 'random': a stratified germ depends on the sample count, which "
                           "differs between levels",
                           diagnostics);
  for (std::size_t k = 0; k < m["levels"].size(); ++k) {
    const std::string path = pointer_append("/multifidelity/levels", k);
    const std::size_t n0 = diagnostics.size();
    json level = multifidelity_level_decl().resolve(m["levels"][k], path, ResolveContext{}, diagnostics, {});
    if (diagnostics.size() == n0) {
      for (const auto& [pointer, value] : level["set"].items()) {
        const std::string where = pointer_append(pointer_append(path, "set"), pointer);
        if (pointer.rfind("/model/", 0) != 0 || pointer == "/model/type") {
          diagnostics.error(where, "a level may set values under /model only (not /model/type): the fields, "
                                   "parameters and seed must be the same at every level so they share the germ");
          continue;
        }
        json::json_pointer target;
        try {
          target = json::json_pointer(pointer);
        } catch (const json::exception&) {
          diagnostics.error(where, "is not a valid JSON pointer");
          continue;
        }
        if (!resolved.contains(target.parent_pointer())) diagnostics.error(where, "names no object of the study");
      }
    }
    m["levels"][k] = level;
  }
  const std::string tpath = "/multifidelity/target";
  const std::size_t n0 = diagnostics.size();
  json target = multifidelity_target_decl().resolve(m["target"], tpath, ResolveContext{}, diagnostics, {});
  if (diagnostics.size() == n0) {
    int given = 0;
    for (const char* key : {"equivalent_samples", "relative_half_width", "budget_s"}) given += given_key(target, key) ? 1 : 0;
    if (given != 1) {
      diagnostics.error(tpath, "give exactly one of equivalent_samples, relative_half_width and budget_s (" +
                                   std::to_string(given) + " given)");
    }
  }
  m["target"] = target;
  resolved["multifidelity"] = m;
}

namespace {

/// The estimator, its sample counts and its target from /multifidelity.
void read_options(Multifidelity& mf, const json& resolved) {
  const json& m = resolved["multifidelity"];
  mf.estimator = m["estimator"] == "mlmc" ? MfEstimator::mlmc : MfEstimator::mfmc;
  mf.pilot = m["pilot_samples"].get<std::size_t>();
  mf.max_samples = m["max_samples"].get<std::size_t>();
  mf.max_failed_share = m["max_failed_share"].get<double>();
  mf.level = m["level"].get<double>();
  mf.dir = resolved["output"]["dir"].get<std::string>();
  mf.name = resolved["name"].get<std::string>();
  const json& t = m["target"];
  mf.target.output = t["output"].get<std::string>();
  if (given_key(t, "equivalent_samples")) {
    mf.target = {mf.target.output, MfTargetKind::equivalent_samples, t["equivalent_samples"].get<double>()};
  } else if (given_key(t, "relative_half_width")) {
    mf.target = {mf.target.output, MfTargetKind::relative_half_width, t["relative_half_width"].get<double>()};
  } else {
    mf.target = {mf.target.output, MfTargetKind::budget_s, t["budget_s"].get<double>()};
  }
  if (mf.pilot > mf.max_samples) {
    throw InputError("/multifidelity/pilot_samples", "is above max_samples (" + std::to_string(mf.max_samples) + ")");
  }
}

/// Each level's set and cost, and the study runs: one per level (MFMC), or level 0 and then
/// levels l and l - 1 on a shared seed for each correction (MLMC).
void add_runs(Multifidelity& mf, const json& resolved) {
  const json& m = resolved["multifidelity"];
  json base = resolved;
  base.erase("multifidelity");
  base["output"]["figures"] = false;  // the level runs' figures would be of one level each
  const std::uint64_t seed = resolved["seed"].get<std::uint64_t>();
  auto document = [&](std::size_t level, std::uint64_t run_seed, const std::string& name) {
    json doc = base;
    for (const auto& [pointer, value] : m["levels"][level]["set"].items()) doc[json::json_pointer(pointer)] = value;
    doc["seed"] = run_seed;
    doc["name"] = mf.name + "/" + name;
    doc["output"]["dir"] = (fs::path(mf.dir) / name).string();
    doc["sampler"]["samples"] = mf.pilot;
    return doc;
  };
  const std::size_t levels = m["levels"].size();
  for (std::size_t k = 0; k < levels; ++k) {
    mf.sets.push_back(m["levels"][k]["set"]);
    mf.costs.push_back(given_key(m["levels"][k], "cost_s") ? std::optional<double>(m["levels"][k]["cost_s"].get<double>())
                                                         : std::nullopt);
  }
  if (mf.estimator == MfEstimator::mfmc) {
    for (std::size_t k = 0; k < levels; ++k) mf.runs.push_back({k, level_dir(k), document(k, seed, level_dir(k))});
  } else {
    mf.runs.push_back({0, level_dir(0), document(0, seed, level_dir(0))});
    for (std::size_t l = 1; l < levels; ++l) {
      mf.runs.push_back({l, level_dir(l), document(l, seed + l, level_dir(l))});
      mf.runs.push_back({l - 1, level_dir(l, true), document(l - 1, seed + l, level_dir(l, true))});
    }
  }
}

/// Builds each level once: its study must be valid, declare the target, and give its field
/// points. Returns each level's scalar outputs; `units` gets their units.
std::vector<std::vector<std::string>> build_levels(Multifidelity& mf, std::size_t levels, const Registry& registry,
                                                   const StudyOverrides& overrides,
                                                   std::map<std::string, std::string>& units) {
  Diagnostics diagnostics;
  std::map<Point3, std::uint32_t> seen;
  std::vector<std::vector<std::string>> scalars(levels);
  mf.rows.resize(levels);
  StudyOverrides level_overrides = overrides;
  level_overrides.out_dir.reset();
  level_overrides.samples.reset();
  for (std::size_t k = 0; k < levels; ++k) {
    const MfRun& run = *std::find_if(mf.runs.begin(), mf.runs.end(), [&](const MfRun& r) { return r.level == k; });
    try {
      const Study study = build_study(run.document, registry, level_overrides);
      for (const auto& o : study.model->outputs()) {
        if (o.kind != OutputKind::scalar) continue;
        scalars[k].push_back(o.name);
        units[o.name] = o.unit;
      }
      if (!study.fields.empty()) {
        for (const Point3& p : study.model->field_points()) {
          const auto [at, inserted] = seen.emplace(p, static_cast<std::uint32_t>(mf.points.size()));
          if (inserted) mf.points.push_back(p);
          mf.rows[k].push_back(at->second);
        }
      }
    } catch (const InputError& e) {
      for (const auto& issue : e.issues()) {
        diagnostics.error(issue.path, issue.message + " [in /multifidelity/levels/" + std::to_string(k) + "]");
      }
    }
  }
  diagnostics.throw_if_any();
  return scalars;
}

/// The scalar outputs every level has (in the last level's order); the target must be one.
void set_common_outputs(Multifidelity& mf, const std::vector<std::vector<std::string>>& scalars,
                        std::map<std::string, std::string>& units) {
  for (const auto& name : scalars.back()) {
    bool everywhere = true;
    for (const auto& s : scalars) everywhere = everywhere && std::find(s.begin(), s.end(), name) != s.end();
    if (!everywhere) continue;
    mf.outputs.push_back(name);
    mf.units.push_back(units[name]);
  }
  if (std::find(mf.outputs.begin(), mf.outputs.end(), mf.target.output) == mf.outputs.end()) {
    throw InputError("/multifidelity/target/output", "'" + mf.target.output + "' is not a scalar output of every level" +
                                                         did_you_mean(mf.target.output, mf.outputs) +
                                                         " (common scalar outputs: " + join(mf.outputs) + ")");
  }
}

}  // namespace

Multifidelity expand_multifidelity(const json& resolved, const Registry& registry, const StudyOverrides& overrides) {
  Multifidelity mf;
  read_options(mf, resolved);
  add_runs(mf, resolved);
  std::map<std::string, std::string> units;
  const auto scalars =
      build_levels(mf, resolved["multifidelity"]["levels"].size(), registry, overrides, units);
  set_common_outputs(mf, scalars, units);
  return mf;
}

Study build_run_study(const Multifidelity& mf, const MfRun& run, std::size_t samples, const Registry& registry) {
  json doc = run.document;
  doc["sampler"]["samples"] = samples;
  Study study = build_study(doc, registry);
  if (!study.fields.empty()) {
    study.shared_field_points = mf.points;
    study.shared_field_rows = mf.rows[run.level];
  }
  return study;
}

}  // namespace rdea::uq
