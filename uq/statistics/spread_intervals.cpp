#include "uq/statistics/spread_intervals.hpp"

#include <algorithm>
#include <cmath>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_statistics_double.h>

#include "uq/statistics/descriptive.hpp"

namespace rdea::uq {

namespace {

/// The central moments m₂, m₃, m₄ (divisor n); about the mean scaled by the largest deviation, so
/// that values near ±1e308 do not overflow (the ratios below are scale-free).
struct CentralMoments {
  double m2 = 0.0, m3 = 0.0, m4 = 0.0;
};
CentralMoments central_moments(std::span<const double> x, double mean) {
  double scale = 0.0;
  for (const double v : x) scale = std::max(scale, std::abs(v - mean));
  CentralMoments m;
  if (!(scale > 0.0) || !std::isfinite(scale)) return m;
  for (const double v : x) {
    const double d = (v - mean) / scale, d2 = d * d;
    m.m2 += d2;
    m.m3 += d2 * d;
    m.m4 += d2 * d2;
  }
  const double n = static_cast<double>(x.size());
  m.m2 /= n;
  m.m3 /= n;
  m.m4 /= n;
  return m;
}

double z_of(double level) { return gsl_cdf_ugaussian_Pinv(1.0 - (1.0 - level) / 2.0); }

}  // namespace

std::optional<double> adjusted_skewness(std::span<const double> x, double mean) {
  const double n = static_cast<double>(x.size());
  if (x.size() < 3) return std::nullopt;
  const CentralMoments m = central_moments(x, mean);
  if (!(m.m2 > 0.0)) return std::nullopt;
  const double g1 = m.m3 / std::pow(m.m2, 1.5);
  return g1 * std::sqrt(n * (n - 1.0)) / (n - 2.0);
}

std::optional<double> adjusted_excess_kurtosis(std::span<const double> x, double mean) {
  const double n = static_cast<double>(x.size());
  if (x.size() < 4) return std::nullopt;
  const CentralMoments m = central_moments(x, mean);
  if (!(m.m2 > 0.0)) return std::nullopt;
  const double g2 = m.m4 / (m.m2 * m.m2) - 3.0;
  return ((n + 1.0) * g2 + 6.0) * (n - 1.0) / ((n - 2.0) * (n - 3.0));
}

std::array<double, 2> chi2_std_interval(std::size_t n, double sd, double level) {
  const double dof = static_cast<double>(n - 1), alpha = 1.0 - level;
  return {sd * std::sqrt(dof / gsl_cdf_chisq_Qinv(alpha / 2.0, dof)),
          sd * std::sqrt(dof / gsl_cdf_chisq_Pinv(alpha / 2.0, dof))};
}

std::optional<std::array<double, 2>> bonett_std_interval(std::span<const double> x, double mean, double sd,
                                                         double level) {
  const std::size_t count = x.size();
  if (count < 5 || !(sd > 0.0) || !std::isfinite(sd)) return std::nullopt;
  const double n = static_cast<double>(count);
  std::vector<double> sorted(x.begin(), x.end());
  std::sort(sorted.begin(), sorted.end());
  const double trimmed = gsl_stats_trmean_from_sorted_data(1.0 / (2.0 * std::sqrt(n - 4.0)), sorted.data(), 1, count);
  // γ̂₄ on deviations scaled by sd (scale-free, and no overflow near 1e308).
  double num = 0.0, den = 0.0;
  for (const double v : x) {
    const double t = (v - trimmed) / sd, d = (v - mean) / sd;
    num += t * t * t * t;
    den += d * d;
  }
  const double kurtosis = n * num / (den * den);
  const double z = z_of(level), c = n / (n - z);
  // γ̂₄ ≥ (n−3)/n up to rounding for any data (a two-point sample is the least-kurtic).
  const double se = c * std::sqrt(std::max(kurtosis - (n - 3.0) / n, 0.0) / (n - 1.0));
  const double centre = std::log(c) + 2.0 * std::log(sd);
  return std::array<double, 2>{std::exp(0.5 * (centre - z * se)), std::exp(0.5 * (centre + z * se))};
}

std::optional<std::array<double, 2>> cov_delta_interval(std::span<const double> x, double mean, double sd,
                                                        double level) {
  if (x.size() < 4 || mean == 0.0 || !(sd > 0.0) || !std::isfinite(sd)) return std::nullopt;
  const auto g1 = adjusted_skewness(x, mean);
  const auto g2 = adjusted_excess_kurtosis(x, mean);
  if (!g1 || !g2) return std::nullopt;
  const double n = static_cast<double>(x.size());
  const double c = sd / std::abs(mean);
  const double sign = mean > 0.0 ? 1.0 : -1.0;
  // The bracket is Var(s²)/(4σ⁴) + Var(x̄)/x̄² − Cov/(x̄σ²), ≥ 0 in the population; a sample's
  // G₁, G₂ can make it slightly negative for tiny n: then no interval.
  const double bracket = c * c - sign * *g1 * c + (*g2 + 2.0) / 4.0;
  if (!(bracket > 0.0) || !std::isfinite(c)) return std::nullopt;
  const double rel = z_of(level) * std::sqrt(bracket / n);  // z se / ĉ
  return std::array<double, 2>{c * std::exp(-rel), c * std::exp(rel)};
}

std::optional<std::array<double, 2>> bca_interval(std::span<const double> sorted_replicates, double theta,
                                                  std::span<const double> jackknife, double level) {
  const std::size_t B = sorted_replicates.size();
  if (B < 2 || jackknife.size() < 2 || !std::isfinite(theta)) return std::nullopt;
  const auto below = static_cast<double>(std::lower_bound(sorted_replicates.begin(), sorted_replicates.end(), theta) -
                                         sorted_replicates.begin());
  const auto ties = static_cast<double>(std::upper_bound(sorted_replicates.begin(), sorted_replicates.end(), theta) -
                                        sorted_replicates.begin()) - below;
  const double share = (below + 0.5 * ties) / static_cast<double>(B);
  if (!(share > 0.0 && share < 1.0)) return std::nullopt;
  const double z0 = gsl_cdf_ugaussian_Pinv(share);
  double jmean = 0.0;
  for (const double v : jackknife) jmean += v;
  jmean /= static_cast<double>(jackknife.size());
  double s2 = 0.0, s3 = 0.0;
  for (const double v : jackknife) {
    const double d = jmean - v;
    s2 += d * d;
    s3 += d * d * d;
  }
  const double a = s2 > 0.0 ? s3 / (6.0 * std::pow(s2, 1.5)) : 0.0;
  const double alpha = 1.0 - level;
  std::array<double, 2> out{};
  for (int side = 0; side < 2; ++side) {
    const double zq = gsl_cdf_ugaussian_Pinv(side == 0 ? alpha / 2.0 : 1.0 - alpha / 2.0);
    const double w = z0 + zq;
    const double p = gsl_cdf_ugaussian_P(z0 + w / (1.0 - a * w));
    if (!std::isfinite(p)) return std::nullopt;
    out[static_cast<std::size_t>(side)] = quantile_sorted(sorted_replicates, std::clamp(p, 0.0, 1.0));
  }
  return out;
}

}  // namespace rdea::uq
