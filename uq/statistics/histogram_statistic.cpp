#include "uq/statistics/histogram_statistic.hpp"

#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "uq/statistics/descriptive.hpp"

namespace rdea::uq {

using nlohmann::json;

ComponentInfo HistogramStatistic::info() {
  ComponentInfo info(Kind::statistic, "histogram",
                     "Histogram (Freedman-Diaconis bins) and Gaussian kernel density estimate (Silverman bandwidth).");
  info.params.add("bins", ParamType::integer).at_least(0).at_most(10000).with_default(0).with_doc(
      "Number of bins (0: Freedman-Diaconis, at most 200).");
  info.params.add("kde_points", ParamType::integer).at_least(0).at_most(10000).with_default(128).with_doc(
      "Points of the density estimate's grid (0: no KDE).");
  return info;
}

json HistogramStatistic::compute(std::span<const double> values) const {
  const std::size_t n = values.size();
  if (n < 2) return {{"histogram", {{"note", "fewer than 2 values"}}}};
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  const double lo = sorted.front(), hi = sorted.back();
  const double iqr = quantile_sorted(sorted, 0.75) - quantile_sorted(sorted, 0.25);
  const double nd = static_cast<double>(n);
  std::size_t bins = bins_;
  std::string rule = "given";
  if (bins == 0) {
    rule = "freedman-diaconis";
    const double width = 2.0 * iqr / std::cbrt(nd);
    bins = (width > 0 && hi > lo) ? static_cast<std::size_t>(std::ceil((hi - lo) / width)) : 1;
    bins = std::clamp<std::size_t>(bins, 1, 200);
  }
  const double span = hi > lo ? hi - lo : 1.0;
  std::vector<double> edges(bins + 1);
  for (std::size_t i = 0; i <= bins; ++i) edges[i] = lo + span * static_cast<double>(i) / static_cast<double>(bins);
  std::vector<std::size_t> counts(bins, 0);
  for (const double v : sorted) {
    const auto b = std::min(bins - 1, static_cast<std::size_t>((v - lo) / span * static_cast<double>(bins)));
    ++counts[b];
  }
  std::vector<double> density(bins);
  for (std::size_t i = 0; i < bins; ++i) density[i] = static_cast<double>(counts[i]) / (nd * span / static_cast<double>(bins));
  json out = {{"histogram", {{"edges", edges}, {"counts", counts}, {"density", density}, {"rule", rule}}}};
  if (kde_points_ > 0) {
    const double sd = gsl_stats_sd(sorted.data(), 1, n);
    const double spread = iqr > 0 ? std::min(sd, iqr / 1.34) : sd;
    const double h = 0.9 * spread * std::pow(nd, -0.2);
    if (h > 0) {
      std::vector<double> x(kde_points_), f(kde_points_);
      const double a = lo - 3 * h, b = hi + 3 * h;
      for (std::size_t i = 0; i < kde_points_; ++i) {
        x[i] = kde_points_ == 1 ? 0.5 * (a + b) : a + (b - a) * static_cast<double>(i) / static_cast<double>(kde_points_ - 1);
        double s = 0.0;
        for (const double v : sorted) {
          const double z = (x[i] - v) / h;
          s += std::exp(-0.5 * z * z);
        }
        f[i] = s / (nd * h * std::sqrt(2 * M_PI));
      }
      out["kde"] = {{"bandwidth", h}, {"x", x}, {"density", f}};
    }
  }
  return out;
}

}  // namespace rdea::uq
