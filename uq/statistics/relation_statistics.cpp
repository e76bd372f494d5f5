#include "uq/statistics/relation_statistics.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace rdea::uq {

using nlohmann::json;

namespace {

const std::vector<double>* find_column(const std::vector<std::pair<std::string, std::vector<double>>>& columns,
                                       const std::string& name) {
  for (const auto& [n, c] : columns) {
    if (n == name) return &c;
  }
  return nullptr;
}

/// The samples where both a and b are known.
void pairwise(const std::vector<double>& a, const std::vector<double>& b, std::vector<double>& x, std::vector<double>& y) {
  x.clear();
  y.clear();
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!std::isnan(a[i]) && !std::isnan(b[i])) {
      x.push_back(a[i]);
      y.push_back(b[i]);
    }
  }
}

/// Mid-ranks (ties share the average rank).
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double mid = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = mid;
    i = j + 1;
  }
  return r;
}

json with_interval(double r, std::size_t n, double level, double variance_factor) {
  json out = {{"r", r}, {"n", n}};
  if (n > 3 && std::abs(r) < 1.0) {
    const double z = std::atanh(r), half = gsl_cdf_ugaussian_Qinv((1 - level) / 2) * std::sqrt(variance_factor / (static_cast<double>(n) - 3.0));
    out["ci"] = {std::tanh(z - half), std::tanh(z + half)};
  } else {
    out["ci"] = nullptr;
  }
  return out;
}

}  // namespace

ComponentInfo CorrelationStatistic::info() {
  ComponentInfo info(Kind::statistic, "correlation",
                     "Pearson and Spearman correlation between outputs and parameters, with Fisher-z intervals.");
  info.params.add("variables", ParamType::string_list).with_default(json::array()).with_doc(
      "Outputs and parameters to correlate (empty: all scalar outputs and parameters). At most 50000 pairs "
      "(316 variables): a study with more is refused at validation.");
  info.params.add("level", ParamType::number).with_unit("1").above(0).below(1).with_default(0.95).with_doc(
      "Confidence level of the intervals.");
  return info;
}

std::string CorrelationStatistic::size_problem(std::size_t n_variables) const {
  const std::size_t k = variables_.empty() ? n_variables : variables_.size();
  const std::size_t pairs = k < 2 ? 0 : k * (k - 1) / 2;
  if (pairs <= kMaxPairs) return {};
  std::size_t most = 2;  // the most variables whose pairs fit the limit
  while ((most + 1) * most / 2 <= kMaxPairs) ++most;
  return "correlation of " + std::to_string(k) + (variables_.empty() ? " variables (every scalar output and parameter)" : " variables") +
         " is " + std::to_string(pairs) + " pairs, above the limit of " + std::to_string(kMaxPairs) +
         " (each pair is two blocks of summary.json); list at most " + std::to_string(most) +
         " outputs and parameters in its \"variables\"";
}

json CorrelationStatistic::compute_variables(const std::vector<std::pair<std::string, std::vector<double>>>& columns) const {
  std::vector<std::string> names = variables_;
  if (names.empty()) {
    for (const auto& [n, c] : columns) names.push_back(n);
  }
  json pearson = json::object(), spearman = json::object();
  std::vector<double> x, y;
  for (std::size_t a = 0; a < names.size(); ++a) {
    for (std::size_t b = a + 1; b < names.size(); ++b) {
      const auto* ca = find_column(columns, names[a]);
      const auto* cb = find_column(columns, names[b]);
      if (ca == nullptr || cb == nullptr) continue;
      pairwise(*ca, *cb, x, y);
      const std::string key = names[a] + "|" + names[b];
      if (x.size() < 3) {
        pearson[key] = spearman[key] = {{"n", x.size()}, {"r", nullptr}};
        continue;
      }
      pearson[key] = with_interval(gsl_stats_correlation(x.data(), 1, y.data(), 1, x.size()), x.size(), level_, 1.0);
      const auto rx = ranks(x), ry = ranks(y);
      spearman[key] = with_interval(gsl_stats_correlation(rx.data(), 1, ry.data(), 1, rx.size()), x.size(), level_, 1.06);
    }
  }
  return {{"pearson", pearson}, {"spearman", spearman}, {"level", level_}};
}

ComponentInfo RegressionStatistic::info() {
  ComponentInfo info(Kind::statistic, "regression",
                     "Least-squares line y = intercept + slope x between two outputs or parameters, with t intervals and R^2.");
  info.params.add("x", ParamType::string).with_doc("Regressor: an output or parameter name.");
  info.params.add("y", ParamType::string).with_doc("Response: an output or parameter name.");
  info.params.add("level", ParamType::number).with_unit("1").above(0).below(1).with_default(0.95).with_doc(
      "Confidence level of the intervals.");
  return info;
}

json RegressionStatistic::compute_variables(const std::vector<std::pair<std::string, std::vector<double>>>& columns) const {
  const auto* cx = find_column(columns, x_);
  const auto* cy = find_column(columns, y_);
  if (cx == nullptr || cy == nullptr) return {{"error", "variable not found"}};
  std::vector<double> x, y;
  pairwise(*cx, *cy, x, y);
  const std::size_t n = x.size();
  json out = {{"x", x_}, {"y", y_}, {"n", n}, {"level", level_}};
  if (n < 3) {
    out["error"] = "fewer than 3 samples with both values";
    return out;
  }
  const double mx = gsl_stats_mean(x.data(), 1, n), my = gsl_stats_mean(y.data(), 1, n);
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (!(sxx > 0)) {
    out["error"] = "x does not vary";
    return out;
  }
  const double slope = sxy / sxx, intercept = my - slope * mx;
  const double sse = std::max(0.0, syy - slope * sxy);
  const double s2 = sse / static_cast<double>(n - 2);
  const double se_slope = std::sqrt(s2 / sxx);
  const double se_intercept = std::sqrt(s2 * (1.0 / static_cast<double>(n) + mx * mx / sxx));
  const double t = gsl_cdf_tdist_Qinv((1 - level_) / 2, static_cast<double>(n - 2));
  out["slope"] = {{"estimate", slope}, {"se", se_slope}, {"ci", {slope - t * se_slope, slope + t * se_slope}}};
  out["intercept"] = {{"estimate", intercept}, {"se", se_intercept}, {"ci", {intercept - t * se_intercept, intercept + t * se_intercept}}};
  out["r_squared"] = syy > 0 ? json(1.0 - sse / syy) : json(nullptr);
  out["residual_std"] = std::sqrt(s2);
  return out;
}

}  // namespace rdea::uq
