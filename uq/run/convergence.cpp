#include "uq/run/convergence.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>

#include "uq/statistics/control_variate.hpp"
#include "uq/statistics/percentiles_statistic.hpp"

namespace rdea::uq {

using nlohmann::json;

namespace {

ParamDecl make_decl() {
  ParamDecl d;
  d.add("targets", ParamType::object_list).with_min_items(1).with_doc(
      "Statistics whose confidence-interval half-width must fall below a tolerance: [{\"output\", \"statistic\", \"half_width\", ...}].");
  d.add("min_samples", ParamType::integer).at_least(2).at_most(1e9).with_default(100).with_doc(
      "Samples run before the first check.");
  d.add("batch", ParamType::integer).at_least(1).at_most(1e9).with_default(50).with_doc(
      "Samples added between checks.");
  d.add("confidence", ParamType::number).with_unit("1").above(0).below(1).with_default(0.95).with_doc(
      "Confidence level of the intervals.");
  return d;
}

ParamDecl make_convergence_target_decl() {
  ParamDecl d;
  d.add("output", ParamType::string).with_doc("A scalar output of the model.");
  d.add("statistic", ParamType::string).one_of({"mean", "percentile"}).with_default("mean").with_doc(
      "The mean (t interval) or a percentile (order-statistic interval).");
  d.add("level", ParamType::number).with_unit("%").above(0).below(100).with_default(50.0).with_doc(
      "Percentile level, for statistic 'percentile'.");
  d.add("half_width", ParamType::number).with_unit("as the output, or 1 if relative").above(0).with_doc(
      "Tolerance on the interval's half-width.");
  d.add("relative", ParamType::boolean).with_default(true).with_doc(
      "Tolerance relative to |estimate| (true) or absolute (false).");
  d.add("control", ParamType::string).optional().with_doc(
      "For statistic 'mean': a scalar output whose expectation is known exactly (control_mean); the mean is then the "
      "control-variate estimate and its interval (the control_variate statistic), often several times narrower.");
  d.add("control_mean", ParamType::number).with_unit("as the control").optional().with_doc(
      "The control's exact expectation (with control).");
  d.check([](const nlohmann::json& v, const std::string& path, const ResolveContext&, Diagnostics& diagnostics) {
    const bool control = v.contains("control") && !v["control"].is_null();
    const bool mean = v.contains("control_mean") && !v["control_mean"].is_null();
    if (control && !mean) diagnostics.error(path + "/control_mean", "required with control");
    if (mean && !control) diagnostics.error(path + "/control", "control_mean is given without a control output");
    if (control && v.value("statistic", std::string("mean")) != "mean") {
      diagnostics.error(path + "/control", "a control variate sharpens statistic 'mean' only");
    }
  });
  return d;
}

}  // namespace

const ParamDecl& convergence_decl() {
  static const ParamDecl d = make_decl();
  return d;
}
const ParamDecl& convergence_target_decl() {
  static const ParamDecl d = make_convergence_target_decl();
  return d;
}

ConvergenceSettings convergence_settings(const json& resolved) {
  ConvergenceSettings s;
  if (!resolved.contains("convergence") || resolved["convergence"].is_null()) return s;
  const json& c = resolved["convergence"];
  s.min_samples = c["min_samples"].get<std::size_t>();
  s.batch = c["batch"].get<std::size_t>();
  s.confidence = c["confidence"].get<double>();
  for (const auto& t : c["targets"]) {
    ConvergenceTarget target{t["output"].get<std::string>(), t["statistic"].get<std::string>(), t["level"].get<double>(),
                             t["half_width"].get<double>(), t["relative"].get<bool>(), "", 0.0};
    if (t.contains("control") && !t["control"].is_null()) {
      target.control = t["control"].get<std::string>();
      target.control_mean = t["control_mean"].get<double>();
    }
    s.targets.push_back(target);
  }
  return s;
}

json check_convergence(const ConvergenceSettings& settings, const std::vector<std::string>& scalar_outputs,
                       const std::vector<SampleRecord>& records, std::size_t boundary) {
  json entry = {{"n", boundary}};
  json targets = json::array();
  bool all = true;
  for (const auto& t : settings.targets) {
    const auto column = [&](const std::string& name) {
      const auto k = static_cast<std::size_t>(std::find(scalar_outputs.begin(), scalar_outputs.end(), name) -
                                              scalar_outputs.begin());
      std::vector<double> v;
      for (std::size_t i = 0; i < boundary && i < records.size(); ++i) {
        if (records[i].status == SampleStatus::done) v.push_back(records[i].scalars[k]);
      }
      return v;
    };
    std::vector<double> v = column(t.output);
    json r = {{"output", t.output}, {"statistic", t.statistic}, {"n_done", v.size()}};
    double estimate = NAN, half = INFINITY;
    if (!t.control.empty()) {
      const auto e = control_variate_mean(column(t.control), v, t.control_mean, settings.confidence);
      // A degenerate control (the output a line in it) gives the plain mean's interval, so the study
      // cannot stop on the zero width the regression would claim.
      estimate = e.estimate;
      half = e.half_width;
      r["control"] = t.control;
      r["degenerate"] = e.degenerate;
      if (const std::string w = control_variate_warning(e, t.control_mean); !w.empty()) r["warning"] = w;
    } else if (v.size() >= 2) {
      if (t.statistic == "mean") {
        estimate = gsl_stats_mean(v.data(), 1, v.size());
        const double sd = gsl_stats_sd_m(v.data(), 1, v.size(), estimate);
        half = gsl_cdf_tdist_Qinv((1 - settings.confidence) / 2, static_cast<double>(v.size() - 1)) * sd /
               std::sqrt(static_cast<double>(v.size()));
      } else {
        std::sort(v.begin(), v.end());
        estimate = gsl_stats_quantile_from_sorted_data(v.data(), 1, v.size(), t.level / 100.0);
        const auto [lo, hi] = order_statistic_ranks(v.size(), t.level / 100.0, settings.confidence);
        if (lo > 0) half = 0.5 * (v[hi - 1] - v[lo - 1]);
      }
    }
    const double tolerance = t.relative ? t.half_width * std::abs(estimate) : t.half_width;
    const bool met = std::isfinite(half) && half <= tolerance;
    r["estimate"] = std::isfinite(estimate) ? json(estimate) : json(nullptr);
    r["half_width"] = std::isfinite(half) ? json(half) : json(nullptr);
    r["tolerance"] = std::isfinite(tolerance) ? json(tolerance) : json(nullptr);
    r["met"] = met;
    all = all && met;
    targets.push_back(r);
  }
  entry["targets"] = targets;
  entry["met"] = all;
  return entry;
}

}  // namespace rdea::uq
