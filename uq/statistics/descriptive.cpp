#include "uq/statistics/descriptive.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include <gsl/gsl_statistics_double.h>

namespace rdea::uq {

double quantile_sorted(std::span<const double> sorted, double p) {
  return gsl_stats_quantile_from_sorted_data(sorted.data(), 1, sorted.size(), p);
}

std::string level_key(double level) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, level);
  return std::string(buffer, result.ptr);
}

double sample_std(std::span<const double> values, double mean) {
  const std::size_t n = values.size();
  const double sd = gsl_stats_sd_m(values.data(), 1, n, mean);
  if (std::isfinite(sd)) return sd;
  double scale = 0.0;
  for (const double v : values) scale = std::max(scale, std::abs(v));
  if (!(scale > 0.0) || !std::isfinite(scale)) return sd;
  std::vector<double> scaled(values.begin(), values.end());
  for (double& v : scaled) v /= scale;
  return scale * gsl_stats_sd_m(scaled.data(), 1, n, mean / scale);
}

nlohmann::json describe(std::span<const double> values, const std::vector<double>& levels) {
  nlohmann::json out;
  const std::size_t n = values.size();
  out["n"] = n;
  if (n == 0) {
    for (const char* key : {"mean", "std", "cov", "min", "max"}) out[key] = nullptr;
    out["percentiles"] = nlohmann::json::object();
    return out;
  }
  // Two-pass (GSL) mean and variance: no cancellation for outputs with a large mean.
  const double mean = gsl_stats_mean(values.data(), 1, n);
  out["mean"] = mean;
  if (n >= 2) {
    const double sd = sample_std(values, mean);
    out["std"] = sd;
    out["cov"] = mean != 0.0 ? nlohmann::json(sd / std::abs(mean)) : nlohmann::json(nullptr);
  } else {
    out["std"] = nullptr;
    out["cov"] = nullptr;
  }
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  out["min"] = sorted.front();
  out["max"] = sorted.back();
  nlohmann::json percentiles = nlohmann::json::object();
  for (const double level : levels) percentiles[level_key(level)] = quantile_sorted(sorted, level / 100.0);
  out["percentiles"] = percentiles;
  return out;
}

}  // namespace rdea::uq
