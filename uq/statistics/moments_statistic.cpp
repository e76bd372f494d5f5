#include "uq/statistics/moments_statistic.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_statistics_double.h>

#include "uq/statistics/descriptive.hpp"
#include "uq/statistics/spread_intervals.hpp"
#include "uq/core/stream.hpp"

namespace rdea::uq {

namespace {

nlohmann::json interval_json(const std::optional<std::array<double, 2>>& ci) {
  return ci ? nlohmann::json::array({(*ci)[0], (*ci)[1]}) : nlohmann::json(nullptr);
}

nlohmann::json optional_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

}  // namespace

ComponentInfo MomentsStatistic::info() {
  ComponentInfo info(Kind::statistic, "moments",
                     "Mean, std, variance, adjusted skewness and excess kurtosis; t interval of the mean, Bonett's " "distribution-free (or chi-square) interval of the std, delta-method interval of the cov, BCa bootstrap.");
  info.params.add("level", ParamType::number)
      .with_unit("1")
      .above(0)
      .below(1)
      .with_default(0.95)
      .with_doc("Confidence level of the intervals.");
  info.params.add("std_interval", ParamType::string).one_of({"bonett", "chi2"}).with_default("bonett")
      .with_doc("Interval of the std: 'bonett' (Bonett 2006: from the sample's own kurtosis, no normality assumed; "
                "n >= 5, else chi2) or 'chi2' (exact for normal data only; at 95 % it covers 70-78 % on lognormal "
                "data of sigma_log 0.5: docs/theory.md 'Statistics').");
  info.params.add("bootstrap", ParamType::integer).at_least(0).at_most(100000).with_default(0).with_doc(
      "Bootstrap resamples for intervals of mean, std and cov (0: none).");
  info.params.add("bootstrap_interval", ParamType::string).one_of({"bca", "percentile"})
      .with_default("bca")
      .with_doc("Bootstrap interval: 'bca' (Efron's bias-corrected and accelerated, the jackknife giving the "
                "acceleration) or 'percentile' (the replicates' quantiles: too narrow for a skewed statistic).");
  info.params.add("seed", ParamType::integer).at_least(0).with_default(1).with_doc("Seed of the bootstrap.");
  return info;
}

MomentsOptions MomentsStatistic::options_from(const nlohmann::json& p) {
  MomentsOptions o;
  o.level = p.at("level").get<double>();
  o.std_interval = p.at("std_interval").get<std::string>() == "chi2" ? MomentsOptions::StdInterval::chi2
                                                                     : MomentsOptions::StdInterval::bonett;
  o.bootstrap = p.at("bootstrap").get<std::size_t>();
  o.bootstrap_interval = p.at("bootstrap_interval").get<std::string>() == "percentile"
                             ? MomentsOptions::BootstrapInterval::percentile
                             : MomentsOptions::BootstrapInterval::bca;
  o.seed = p.at("seed").get<std::uint64_t>();
  return o;
}

nlohmann::json MomentsStatistic::compute(std::span<const double> values) const {
  return {{"moments", moments(values)}};
}

nlohmann::json MomentsStatistic::moments(std::span<const double> values) const {
  const std::size_t n = values.size();
  nlohmann::json out;
  out["n"] = n;
  out["level"] = o_.level;
  if (n < 2) {
    out["note"] = "fewer than 2 successful samples: no moments";
    return out;
  }
  const double mean = gsl_stats_mean(values.data(), 1, n);
  const double sd = sample_std(values, mean);
  const double alpha = 1.0 - o_.level;
  out["mean"] = mean;
  out["std"] = sd;
  out["variance"] = sd * sd;
  // Mean: x̄ ± t_{1−α/2, n−1} s/√n.
  const double half = gsl_cdf_tdist_Qinv(alpha / 2.0, static_cast<double>(n - 1)) * sd / std::sqrt(static_cast<double>(n));
  out["mean_ci"] = {mean - half, mean + half};
  std::optional<std::array<double, 2>> std_ci;
  if (o_.std_interval == MomentsOptions::StdInterval::bonett) std_ci = bonett_std_interval(values, mean, sd, o_.level);
  out["std_ci_method"] = std_ci ? "bonett" : "chi2";
  if (!std_ci) std_ci = chi2_std_interval(n, sd, o_.level);
  out["std_ci"] = interval_json(std_ci);
  out["cov_ci"] = interval_json(cov_delta_interval(values, mean, sd, o_.level));
  if (o_.bootstrap > 0) out["bootstrap"] = bootstrap_block(values, mean, sd);
  // An std that is not representable has no skewness (GSL would say 0 and -3).
  const bool spread = sd > 0.0 && std::isfinite(sd);
  out["skewness"] = spread ? optional_json(adjusted_skewness(values, mean)) : nlohmann::json(nullptr);
  out["excess_kurtosis"] = spread ? optional_json(adjusted_excess_kurtosis(values, mean)) : nlohmann::json(nullptr);
  return out;
}

nlohmann::json MomentsStatistic::bootstrap_block(std::span<const double> values, double mean, double sd) const {
  const std::size_t n = values.size();
  const double alpha = 1.0 - o_.level;
  // Resample the values with replacement and recompute.
  Stream stream(o_.seed, 0, StreamPurpose::model);
  std::vector<double> resample(n), means, sds, covs;
  for (std::size_t b = 0; b < o_.bootstrap; ++b) {
    for (double& v : resample) v = values[static_cast<std::size_t>(stream.uniform() * static_cast<double>(n))];
    const double m = gsl_stats_mean(resample.data(), 1, n);
    const double s = gsl_stats_sd_m(resample.data(), 1, n, m);
    means.push_back(m);
    sds.push_back(s);
    if (m != 0.0) covs.push_back(s / std::abs(m));
  }
  const bool bca = o_.bootstrap_interval == MomentsOptions::BootstrapInterval::bca;
  // The jackknife (leave one out) of each statistic, BCa's acceleration, in O(n): without x_i the
  // mean is (n x̄ − x_i)/(n − 1) and the sum of squares SS − n/(n − 1) (x_i − x̄)².
  std::vector<double> jm, js, jc;
  if (bca && n > 2) {
    const double nn = static_cast<double>(n), ss = sd * sd * (nn - 1.0);
    for (const double v : values) {
      const double m = (nn * mean - v) / (nn - 1.0);
      const double s = std::sqrt(std::max(ss - nn / (nn - 1.0) * (v - mean) * (v - mean), 0.0) / (nn - 2.0));
      jm.push_back(m);
      js.push_back(s);
      if (m != 0.0) jc.push_back(s / std::abs(m));
    }
  }
  const auto interval = [&](std::vector<double>& v, double theta, const std::vector<double>& jack) {
    std::sort(v.begin(), v.end());
    if (v.empty() || !std::isfinite(theta)) return nlohmann::json(nullptr);
    if (!bca) return nlohmann::json::array({quantile_sorted(v, alpha / 2), quantile_sorted(v, 1 - alpha / 2)});
    return interval_json(bca_interval(v, theta, jack, o_.level));
  };
  const double cov = mean != 0.0 ? sd / std::abs(mean) : NAN;
  return {{"replicates", o_.bootstrap},
          {"method", bca ? "bca" : "percentile"},
          {"mean_ci", interval(means, mean, jm)},
          {"std_ci", interval(sds, sd, js)},
          {"cov_ci", interval(covs, cov, jc)}};
}

}  // namespace rdea::uq
