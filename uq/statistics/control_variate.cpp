#include "uq/statistics/control_variate.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace rdea::uq {

using nlohmann::json;

ControlVariateEstimate control_variate_mean(std::span<const double> x_all, std::span<const double> y_all,
                                            double control_mean, double level) {
  std::vector<double> x, y;
  for (std::size_t i = 0; i < x_all.size() && i < y_all.size(); ++i) {
    if (!std::isnan(x_all[i]) && !std::isnan(y_all[i])) {
      x.push_back(x_all[i]);
      y.push_back(y_all[i]);
    }
  }
  ControlVariateEstimate e;
  e.n = x.size();
  e.plain_half_width = e.half_width = INFINITY;
  if (e.n == 0) {
    e.plain_mean = e.estimate = NAN;
    return e;
  }
  const double n = static_cast<double>(e.n);
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < e.n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  e.control_sample_mean = mx;
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < e.n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
    syy += (y[i] - my) * (y[i] - my);
  }
  e.plain_mean = e.estimate = my;
  if (e.n >= 2) {
    e.plain_half_width = gsl_cdf_tdist_Qinv((1 - level) / 2, n - 1) * std::sqrt(syy / (n - 1) / n);
  }
  e.control_varies = sxx > 0;
  const auto plain = [&] {  // the plain mean and its interval
    e.estimate = my;
    e.slope = 0.0;
    e.se = e.n >= 2 ? std::sqrt(syy / (n - 1) / n) : INFINITY;
    e.half_width = e.plain_half_width;
  };
  if (e.n >= 2) {
    // The control's own mean against the typed control_mean, in its standard errors.
    const double se_x = std::sqrt(sxx / (n - 1) / n);
    const double gap = mx - control_mean;
    e.control_z = se_x > 0 ? gap / se_x : (gap == 0 ? 0.0 : std::copysign(INFINITY, gap));
    // 1e-6 two-sided: a false alarm in one study of a million when control_mean is right.
    e.control_mean_implausible = std::abs(e.control_z) > gsl_cdf_tdist_Qinv(0.5e-6, n - 1);
  }
  if (!e.control_varies) {  // nothing to regress on
    plain();
    return e;
  }
  e.slope = sxy / sxx;
  e.correlation = syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
  e.estimate = my - e.slope * (mx - control_mean);
  double sse = 0;  // summed directly: syy − b·sxy cancels when the fit is close
  for (std::size_t i = 0; i < e.n; ++i) {
    const double r = y[i] - my - e.slope * (x[i] - mx);
    sse += r * r;
  }
  // y an exact line in x (1 − r² below 1e-12; rounding leaves ~1e-30 of S_yy): nothing is left to
  // estimate the error from, and the estimate is control_mean mapped through the line.
  if (syy > 0 && e.n >= 3 && !(sse > 1e-12 * syy)) {
    e.degenerate = true;
    plain();
    return e;
  }
  if (e.n >= 3) {
    const double s2 = sse / (n - 2);
    e.se = std::sqrt(s2 * (1.0 / n + (mx - control_mean) * (mx - control_mean) / sxx));
    e.half_width = gsl_cdf_tdist_Qinv((1 - level) / 2, n - 2) * e.se;
  } else {
    e.se = INFINITY;
  }
  return e;
}

std::string control_variate_warning(const ControlVariateEstimate& e, double control_mean) {
  char buffer[512];
  std::string out;
  if (e.degenerate) {
    std::snprintf(buffer, sizeof buffer,
                  "degenerate: the output is an exact linear function of the control (correlation %.12g; e.g. the "
                  "control is the output itself), so the regression would return control_mean mapped through the line "
                  "with a zero-width interval; the plain mean and its interval are given instead; choose a control "
                  "that is correlated with the output but not a function of it",
                  e.correlation);
    out = buffer;
  } else if (!e.control_varies && e.n >= 2) {
    out = "the control does not vary over the samples: the plain mean and its interval";
  }
  if (e.control_mean_implausible) {
    std::snprintf(buffer, sizeof buffer,
                  "control_mean %.6g is %.3g standard errors from the control's sample mean %.6g over %zu samples "
                  "(a correct control_mean is that far with probability below 1e-6): check control_mean — a wrong one "
                  "biases the estimate by slope x the difference",
                  control_mean, std::abs(e.control_z), e.control_sample_mean, e.n);
    out += (out.empty() ? "" : "; ") + std::string(buffer);
  }
  return out;
}

ComponentInfo ControlVariateStatistic::info() {
  ComponentInfo info(Kind::statistic, "control_variate",
                     "Means of outputs sharpened by a control variate whose mean is known exactly (regression estimator, t interval).");
  info.params.add("outputs", ParamType::string_list).with_min_items(1).with_doc(
      "The outputs (or parameters) whose means are wanted.");
  info.params.add("control", ParamType::string).with_doc(
      "An output or parameter correlated with them whose expectation is known, e.g. dem.ucs 'alpha_mean' (the field's "
      "marginal mean).");
  info.params.add("control_mean", ParamType::number).with_unit("as the control").with_doc(
      "The exact expectation of the control.");
  info.params.add("level", ParamType::number).with_unit("1").above(0).below(1).with_default(0.95).with_doc(
      "Confidence level of the intervals.");
  return info;
}

std::vector<std::string> ControlVariateStatistic::variables() const {
  std::vector<std::string> v{control_};
  v.insert(v.end(), outputs_.begin(), outputs_.end());
  return v;
}

json ControlVariateStatistic::compute_variables(const std::vector<std::pair<std::string, std::vector<double>>>& columns) const {
  const auto find = [&](const std::string& wanted) -> const std::vector<double>* {
    for (const auto& [name, column] : columns) {
      if (name == wanted) return &column;
    }
    return nullptr;
  };
  json out = {{"control", control_}, {"control_mean", control_mean_}, {"level", level_}};
  const std::vector<double>* cx = find(control_);
  json per = json::object();
  for (const auto& output : outputs_) {
    const std::vector<double>* cy = find(output);
    if (cx == nullptr || cy == nullptr) {
      per[output] = {{"error", "variable not found"}};
      continue;
    }
    const auto e = control_variate_mean(*cx, *cy, control_mean_, level_);
    const auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
    json r;
    r["n"] = e.n;
    r["estimate"] = finite(e.estimate);
    r["se"] = finite(e.se);
    r["ci"] = std::isfinite(e.half_width) ? json{e.estimate - e.half_width, e.estimate + e.half_width} : json(nullptr);
    r["plain_mean"] = finite(e.plain_mean);
    r["plain_ci"] = std::isfinite(e.plain_half_width)
                        ? json{e.plain_mean - e.plain_half_width, e.plain_mean + e.plain_half_width}
                        : json(nullptr);
    r["slope"] = finite(e.slope);
    r["correlation"] = finite(e.correlation);
    // (plain interval / this one)²: how many times fewer samples the same precision needs.
    r["variance_reduction"] = std::isfinite(e.half_width) && e.half_width > 0 && std::isfinite(e.plain_half_width)
                                  ? json((e.plain_half_width / e.half_width) * (e.plain_half_width / e.half_width))
                                  : json(nullptr);
    r["degenerate"] = e.degenerate;
    r["control_z"] = finite(e.control_z);
    if (const std::string w = control_variate_warning(e, control_mean_); !w.empty()) r["warning"] = w;
    per[output] = r;
  }
  out["outputs"] = per;
  return out;
}

}  // namespace rdea::uq
