#include "uq/bayes/bayesian.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace rdea::uq {

using nlohmann::json;

namespace {

ParamDecl make_bayesian_decl() {
  ParamDecl d;
  d.add("parameters", ParamType::object_list)
      .with_min_items(1)
      .with_doc(
          "Free parameters with their uniform priors: [{\"pointer\": \"/fields/strength/marginal/cov\", "
          "\"lower\": 0.02, \"upper\": 0.4}, ...] (see /bayesian/parameters/N).");
  d.add("data", ParamType::object_list)
      .with_min_items(1)
      .with_doc(
          "The measured values: [{\"output\": \"ucs\", \"values\": [..], \"family\": \"lognormal\"}, ...] "
          "(see /bayesian/data/N).");
  d.add("paired", ParamType::boolean)
      .with_default(false)
      .with_doc(
          "The data's outputs were measured on the same specimens: value i of every /bayesian/data entry is "
          "specimen i (equal lengths, 2 to 6 outputs). The likelihood is then multivariate normal over "
          "realizations, with the outputs' correlation emulated too (Fisher z): the UCS and E of one "
          "specimen are not independent data.");
  d.add("design", ParamType::object)
      .with_default(json::object())
      .with_doc("Where the study is run to train the emulators (see /bayesian/design).");
  d.add("mcmc", ParamType::object)
      .with_default(json::object())
      .with_doc("The posterior's sampler (see /bayesian/mcmc).");
  d.add("emulator", ParamType::string)
      .one_of({"kriging", "pce"})
      .with_default("kriging")
      .with_doc(
          "What stands in for the model between its design points: 'kriging' (a Gaussian process per "
          "quantity, with its own prediction variance) or 'pce' (a sparse polynomial chaos by LARS, its "
          "leave-one-out error as the prediction variance; smooth responses, many design points).");
  d.add("emulator_max_degree", ParamType::integer)
      .at_least(1)
      .at_most(20)
      .with_default(6)
      .with_doc("'pce': the highest total degree the sparse chaos tries.");
  d.add("credible_level", ParamType::number)
      .with_unit("1")
      .above(0)
      .below(1)
      .with_default(0.9)
      .with_doc(
          "Level of the equal-tailed credible intervals of the parameters and of the posterior predictive "
          "interval.");
  d.add("check", ParamType::boolean)
      .with_default(true)
      .with_doc(
          "After the posterior: run the study once more at the posterior median, with a seed the design did "
          "not use, and test its realizations against the data (two-sample Kolmogorov-Smirnov) in DIR/check: "
          "the simulator's own posterior predictive check, which does not trust the emulators.");
  return d;
}

ParamDecl make_bayesian_parameter_decl() {
  ParamDecl d;
  d.add("pointer", ParamType::string)
      .with_doc(
          "JSON pointer to a number of the study, e.g. /model/bond_strength, /fields/alpha/marginal/cov or "
          "/fields/alpha/kernel/theta.");
  d.add("lower", ParamType::number).with_unit("as the parameter").with_doc("Lower bound of the prior.");
  d.add("upper", ParamType::number)
      .with_unit("as the parameter")
      .with_doc("Upper bound of the prior (> lower).");
  d.add("scale", ParamType::string)
      .one_of({"linear", "log"})
      .with_default("linear")
      .with_doc(
          "The prior: 'linear' — uniform on [lower, upper]; 'log' — uniform in the logarithm (log-uniform; "
          "for moduli, strengths and lengths that span orders of magnitude; needs lower > 0).");
  return d;
}

ParamDecl make_bayesian_data_decl() {
  ParamDecl d;
  d.add("output", ParamType::string)
      .with_doc("A scalar output of the model the values were measured as.");
  d.add("values", ParamType::number_list)
      .with_unit("as the output")
      .with_min_items(2)
      .with_doc(
          "The measured values, one per specimen (at least 2: their spread is what the field's COV and theta "
          "are inferred from).");
  d.add("family", ParamType::string)
      .one_of({"normal", "lognormal"})
      .with_default("normal")
      .with_doc(
          "The distribution over realizations the synthetic likelihood assumes at each parameter point, with "
          "the simulated realizations' mean and std (of the logarithm for 'lognormal', which needs positive "
          "values).");
  return d;
}

ParamDecl make_bayesian_design_decl() {
  ParamDecl d;
  d.add("points", ParamType::integer)
      .at_least(3)
      .at_most(2000)
      .optional()
      .with_doc(
          "Design points of the first round, a maximin Latin hypercube over the priors' box (absent: 10 per "
          "free parameter). Each is a whole study of the study's own realizations.");
  d.add("rounds", ParamType::integer)
      .at_least(1)
      .at_most(20)
      .with_default(2)
      .with_doc(
          "Rounds of design: after each round's posterior, the next round adds refine_points points spread "
          "over it (maximin among its draws), so the emulators are sharp where the posterior is.");
  d.add("refine_points", ParamType::integer)
      .at_least(1)
      .at_most(2000)
      .optional()
      .with_doc("Points added per round after the first (absent: 5 per free parameter).");
  d.add("vary", ParamType::object_list)
      .with_default(json::array())
      .with_doc(
          "Change sets (JSON pointer -> value) cycled over the design points: point k gets set k mod K, e.g. "
          "[{\"/model/packing_seed\": 1}, {\"/model/packing_seed\": 2}, {\"/model/packing_seed\": 3}], so "
          "that the packing-to-packing scatter of real specimens is in the design's noise instead of one "
          "packing's offset in every point. Every point also draws its own realizations (/seed = the study's "
          "seed + 1 + its index).");
  d.add("min_sample_share", ParamType::number)
      .with_unit("1")
      .above(0)
      .at_most(1)
      .with_default(0.9)
      .with_doc(
          "A design point whose study finished fewer than this share of its realizations is left out of the "
          "emulators (and said so): the survivors' mean and std are biased where failures depend on the "
          "parameters.");
  return d;
}

ParamDecl make_bayesian_mcmc_decl() {
  ParamDecl d;
  d.add("chains", ParamType::integer)
      .at_least(2)
      .at_most(64)
      .with_default(4)
      .with_doc(
          "Independent chains (at least 2: split-R-hat compares them), started at the design points of "
          "highest posterior.");
  d.add("steps", ParamType::integer)
      .at_least(100)
      .at_most(10000000)
      .with_default(20000)
      .with_doc(
          "Steps per chain, burn-in included (adaptive Metropolis on the emulated posterior: microseconds "
          "per step).");
  d.add("burn_in", ParamType::number)
      .with_unit("1")
      .above(0)
      .below(1)
      .with_default(0.5)
      .with_doc(
          "Share of each chain's steps discarded; the proposal adapts during it (Haario et al. 2001) and is "
          "frozen after.");
  return d;
}

/// The free parameters, each resolved and checked; their pointers go into `pointers`.
void resolve_bayes_parameters(json& b, const json& resolved, const ResolveContext& context,
                              Diagnostics& diagnostics) {
  std::set<std::string> pointers;
  for (std::size_t i = 0; i < b["parameters"].size(); ++i) {
    const std::string path = pointer_append("/bayesian/parameters", i);
    const std::size_t n0 = diagnostics.size();
    json p = bayesian_parameter_decl().resolve(b["parameters"][i], path, context, diagnostics, {});
    if (diagnostics.size() == n0) {
      const double lo = p["lower"].get<double>(), hi = p["upper"].get<double>();
      if (!(lo < hi))
        diagnostics.error(pointer_append(path, "upper"),
                          "must be above lower (" + describe_value(p["lower"]) + ")");
      if (p["scale"] == "log" && !(lo > 0))
        diagnostics.error(pointer_append(path, "lower"), "must be > 0 for scale 'log'");
      (void)study_value_at(resolved, p["pointer"].get<std::string>(), pointer_append(path, "pointer"),
                           diagnostics);
      if (!pointers.insert(p["pointer"].get<std::string>()).second) {
        diagnostics.error(pointer_append(path, "pointer"), "names the same value as an earlier parameter");
      }
    }
    b["parameters"][i] = p;
  }
}

void resolve_bayes_data(json& b, const ResolveContext& context, Diagnostics& diagnostics) {
  std::set<std::string> seen;
  for (std::size_t i = 0; i < b["data"].size(); ++i) {
    const std::string path = pointer_append("/bayesian/data", i);
    const std::size_t n0 = diagnostics.size();
    json d = bayesian_data_decl().resolve(b["data"][i], path, context, diagnostics, {});
    if (diagnostics.size() == n0) {
      const std::string name = d["output"].get<std::string>();
      if (!seen.insert(name).second) {
        diagnostics.error(pointer_append(path, "output"),
                          "has data already (/bayesian/data lists each output once)");
      }
      if (d["family"] == "lognormal") {
        const auto v = d["values"].get<std::vector<double>>();
        for (std::size_t k = 0; k < v.size(); ++k) {
          if (!(v[k] > 0)) {
            diagnostics.error(pointer_append(pointer_append(path, "values"), k),
                              "must be > 0 for family 'lognormal'");
            break;
          }
        }
      }
    }
    b["data"][i] = d;
  }
}

/// Each design point estimates a mean and a std from the study's realizations: at least 5 of them.
/// /bayesian/design/vary: each change set names values of the study that are neither free
/// parameters nor /seed (which every design point sets itself).
void check_vary(const json& b, const json& resolved, Diagnostics& diagnostics) {
  std::set<std::string> pointers = {"/seed"};
  for (const auto& p : b["parameters"]) {
    if (p.contains("pointer") && p["pointer"].is_string()) pointers.insert(p["pointer"].get<std::string>());
  }
  for (std::size_t k = 0; k < b["design"]["vary"].size(); ++k) {
    const std::string path = pointer_append("/bayesian/design/vary", k);
    const json& changes = b["design"]["vary"][k];
    if (changes.empty()) diagnostics.error(path, "must change at least one value (e.g. /model/packing_seed)");
    for (auto it = changes.begin(); it != changes.end(); ++it) {
      if (pointers.count(it.key()) != 0) {
        diagnostics.error(pointer_append(path, it.key()),
                          "is a free parameter or /seed, which each design point sets itself");
      } else {
        (void)study_value_at(resolved, it.key(), pointer_append(path, it.key()), diagnostics, true);
      }
    }
  }
}

void check_realizations(const json& resolved, Diagnostics& diagnostics) {
  const bool random =
      (resolved.contains("fields") && resolved["fields"].is_object() && !resolved["fields"].empty()) ||
      (resolved.contains("parameters") && resolved["parameters"].is_object() &&
       !resolved["parameters"].empty());
  if (!random) {
    diagnostics.error("/bayesian",
                      "the study has no random fields or input distributions: every realization is the same "
                      "specimen, so the data's spread cannot be matched (add /fields)");
  }
  if (resolved.contains("sampler") && resolved["sampler"].contains("samples") &&
      resolved["sampler"]["samples"].is_number() && resolved["sampler"]["samples"].get<double>() < 5) {
    diagnostics.error("/sampler/samples",
                      "a Bayesian calibration estimates each design point's mean and std from its "
                      "realizations: at least 5 (20 or more for a std within ~15 %)");
  }
}

}  // namespace

const ParamDecl& bayesian_decl() {
  static const ParamDecl d = make_bayesian_decl();
  return d;
}
const ParamDecl& bayesian_parameter_decl() {
  static const ParamDecl d = make_bayesian_parameter_decl();
  return d;
}
const ParamDecl& bayesian_data_decl() {
  static const ParamDecl d = make_bayesian_data_decl();
  return d;
}
const ParamDecl& bayesian_design_decl() {
  static const ParamDecl d = make_bayesian_design_decl();
  return d;
}
const ParamDecl& bayesian_mcmc_decl() {
  static const ParamDecl d = make_bayesian_mcmc_decl();
  return d;
}

void resolve_bayesian(json& resolved, const ResolveContext& context, Diagnostics& diagnostics) {
  const std::size_t before = diagnostics.size();
  json b = bayesian_decl().resolve(resolved["bayesian"], "/bayesian", context, diagnostics, {});
  if (diagnostics.size() != before) {
    resolved["bayesian"] = b;
    return;
  }
  if (resolved.contains("sweep")) {
    diagnostics.error("/sweep", "a Bayesian calibration runs its own design of studies; remove /sweep");
  }
  if (resolved.contains("calibration")) {
    diagnostics.error("/calibration",
                      "a study is either a calibration to targets (/calibration) or a Bayesian calibration "
                      "to data (/bayesian), not both");
  }
  resolve_bayes_parameters(b, resolved, context, diagnostics);
  resolve_bayes_data(b, context, diagnostics);
  b["design"] = bayesian_design_decl().resolve(b["design"], "/bayesian/design", context, diagnostics, {});
  b["mcmc"] = bayesian_mcmc_decl().resolve(b["mcmc"], "/bayesian/mcmc", context, diagnostics, {});
  const double d = static_cast<double>(b["parameters"].size());
  if (b["design"].is_object() && b["design"].contains("points") && b["design"]["points"].is_null()) {
    b["design"]["points"] = static_cast<int>(std::max(10.0 * d, d + 3.0));
  }
  if (b["design"].is_object() && b["design"].contains("refine_points") &&
      b["design"]["refine_points"].is_null()) {
    b["design"]["refine_points"] = static_cast<int>(5.0 * d);
  }
  check_realizations(resolved, diagnostics);
  if (b["paired"] == true) {
    if (b["data"].size() < 2 || b["data"].size() > 6) {
      diagnostics.error("/bayesian/paired",
                        "pairs 2 to 6 outputs; /bayesian/data has " + std::to_string(b["data"].size()));
    }
    for (std::size_t i = 1; i < b["data"].size(); ++i) {
      if (b["data"][i].contains("values") && b["data"][0].contains("values") &&
          b["data"][i]["values"].size() != b["data"][0]["values"].size()) {
        diagnostics.error(pointer_append(pointer_append("/bayesian/data", i), "values"),
                          "has " + std::to_string(b["data"][i]["values"].size()) +
                              "values; paired data need one per specimen, as /bayesian/data/0 (" +
                              std::to_string(b["data"][0]["values"].size()) + ")");
      }
    }
  }
  if (b["design"].is_object() && b["design"].contains("vary")) check_vary(b, resolved, diagnostics);
  resolved["bayesian"] = b;
}

}  // namespace rdea::uq

namespace rdea::uq {

void check_bayesian_outputs(const Study& study, Diagnostics& diagnostics) {
  const std::vector<std::string> scalars = study.model->scalar_names();
  const json& data = study.resolved["bayesian"]["data"];
  for (std::size_t i = 0; i < data.size(); ++i) {
    const std::string name = data[i]["output"].get<std::string>();
    if (std::find(scalars.begin(), scalars.end(), name) == scalars.end()) {
      diagnostics.error(pointer_append(pointer_append("/bayesian/data", i), "output"),
                        "model '" + study.resolved["model"]["type"].get<std::string>() +
                            "' has no scalar output '" + name + "'" + did_you_mean(name, scalars) +
                            "; its scalar outputs: " + join(scalars));
    }
  }
}

}  // namespace rdea::uq
