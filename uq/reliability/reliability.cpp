#include "uq/reliability/reliability.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "uq/core/driver.hpp"
#include "uq/study/study.hpp"

namespace rdea::uq {

using json = nlohmann::json;

namespace {

ParamDecl make_reliability_decl() {
  ParamDecl d;
  d.add("method", ParamType::string).one_of({"subset", "importance", "form", "sorm"}).with_default("subset")
      .with_doc("subset: subset simulation over every germ (parameters and fields); form / sorm: the design point and "
                "FORM's (SORM's) probability in the germ's standard-normal space (parameters and the fields' normals), "
                "for smooth models with few germ coordinates; importance: importance sampling around a design point (FORM's, or design_point).");
  d.add("output", ParamType::string).with_doc("The scalar output whose value defines failure.");
  d.add("failure", ParamType::string).one_of({"below", "above"}).with_default("below")
      .with_doc("Failure is the output below the threshold (a strength), or above it (a load effect).");
  d.add("threshold", ParamType::number).with_doc(
      "The failure threshold, in the output's unit (e.g. 6e6 for a UCS of 6 MPa): g = output - threshold for "
      "'below', threshold - output for 'above'; failure is g <= 0.");
  d.add("level", ParamType::number).with_unit("1").above(0).below(1).with_default(0.95).with_doc(
      "Confidence level of the probability's interval.");
  d.add("samples_per_level", ParamType::integer).at_least(20).at_most(10000000).with_default(1000)
      .with_doc("subset: N, the samples of each level (level 0 is a plain Monte Carlo study of N samples).");
  d.add("p0", ParamType::number).with_unit("1").at_least(0.01).at_most(0.5).with_default(0.1).with_doc(
      "subset: the conditional probability of each intermediate level.");
  d.add("max_levels", ParamType::integer).at_least(1).at_most(50).with_default(10).with_doc(
      "subset: the last level uses the failure threshold whatever its samples (its estimate may then have few hits).");
  d.add("target_acceptance", ParamType::number).with_unit("1").above(0).below(1).with_default(0.44).with_doc(
      "subset: the chains' acceptance rate that the proposal spread is tuned towards (Papaioannou et al. 2015).");
  d.add("initial_spread", ParamType::number).with_unit("1").above(0).at_most(1).with_default(0.6).with_doc(
      "subset: sigma of each level's first conditional-sampling step (rho = sqrt(1 - sigma^2)).");
  d.add("samples", ParamType::integer).at_least(10).at_most(100000000).with_default(1000).with_doc(
      "importance: the number of samples around the design point.");
  d.add("design_point", ParamType::number_list).with_unit("1").optional().with_doc(
      "importance: the centre, one standard-normal coordinate per parameter in /parameters order, then each field's "
      "normals in /fields order (null: FORM's).");
  d.add("max_dimension", ParamType::integer).at_least(1).at_most(100000).with_default(200).with_doc(
      "form, sorm, importance without design_point: refuse a germ of more coordinates (parameters plus every normal "
      "the fields draw: a gradient costs that many realizations plus one); use subset beyond.");
  d.add("gradient_step", ParamType::number).with_unit("1").above(0).at_most(0.5).with_default(1e-3).with_doc(
      "form, sorm, importance without design_point: the forward-difference step of the gradient, in u. g's own "
      "noise (an ODE's tolerance) divided by this step is the gradient's error: tighten the model's tolerance or "
      "widen the step.");
  d.add("hessian_step", ParamType::number).with_unit("1").above(0).at_most(1).with_default(1e-3).with_doc(
      "sorm: the central-difference step of the curvatures, in u.");
  d.add("max_iterations", ParamType::integer).at_least(1).at_most(10000).with_default(100).with_doc(
      "form, sorm: iterations of the improved HL-RF search.");
  d.add("tolerance", ParamType::number).with_unit("1").above(0).below(1).with_default(1e-3).with_doc(
      "form, sorm: on the HL-RF step (relative to |u|) and on |g| relative to g at the start (FERUM's e1 = e2 = 1e-3).");
  return d;
}

void check_germs(const json& resolved, const json& r, Diagnostics& diagnostics) {
  require_own_stream_germs(resolved,
                           "a reliability study needs 'mc': its germs are combinations of plain samples' own streams, "
                           "which lhs, sobol and the designs do not have",
                           "a reliability study needs 'random': a stratified germ is not a sum of samples' germs",
                           diagnostics);
  const bool has_fields = resolved.contains("fields") && resolved["fields"].is_object() && !resolved["fields"].empty();
  const std::string method = r["method"].get<std::string>();
  const bool needs_point = method != "subset";
  const std::size_t dim = resolved.contains("parameters") && resolved["parameters"].is_object() ? resolved["parameters"].size() : 0;
  if (needs_point && dim == 0 && !has_fields) {
    diagnostics.error("/reliability/method", "'" + method + "' works in the standard-normal space of the study's "
                                             "parameters and fields, and the study has neither");
  }
  // With fields the germ's size is known once they are prepared: run_reliability checks it.
  if (!has_fields && !r["design_point"].is_null() && r["design_point"].size() != dim) {
    diagnostics.error("/reliability/design_point", "has " + std::to_string(r["design_point"].size()) +
                                                   " coordinates; the study has " + std::to_string(dim) + " parameters");
  }
}

}  // namespace

const ParamDecl& reliability_decl() {
  static const ParamDecl d = make_reliability_decl();
  return d;
}

void resolve_reliability(json& resolved, Diagnostics& diagnostics) {
  const std::size_t before = diagnostics.size();
  json r = reliability_decl().resolve(resolved["reliability"], "/reliability", ResolveContext{}, diagnostics, {});
  resolved["reliability"] = r;
  if (diagnostics.size() != before) return;
  refuse_sections(resolved, {"sweep", "convergence", "calibration", "multifidelity", "bayesian"},
                  "a reliability study runs its own batches of samples", diagnostics);
  check_germs(resolved, r, diagnostics);
}

void check_reliability_output(const Study& study, Diagnostics& diagnostics) {
  const std::vector<std::string> scalars = study.model->scalar_names();
  const std::string name = study.resolved["reliability"]["output"].get<std::string>();
  if (std::find(scalars.begin(), scalars.end(), name) == scalars.end()) {
    diagnostics.error("/reliability/output", "model '" + study.resolved["model"]["type"].get<std::string>() +
                                                 "' has no scalar output '" + name + "'" + did_you_mean(name, scalars) +
                                                 "; its scalar outputs: " + join(scalars));
  }
}

}  // namespace rdea::uq
