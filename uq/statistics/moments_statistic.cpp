#include "uq/statistics/moments_statistic.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_statistics_double.h>

#include "uq/statistics/descriptive.hpp"
#include "uq/stream.hpp"

namespace rdea::uq {

ComponentInfo MomentsStatistic::info() {
  ComponentInfo info;
  info.kind = Kind::statistic;
  info.name = "moments";
  info.summary =
      "Mean, std, variance, skewness, excess kurtosis; t interval of the mean, chi-square interval "
      "of the std.";
  info.params.add("level", ParamType::number)
      .with_unit("1")
      .above(0)
      .below(1)
      .with_default(0.95)
      .with_doc("Confidence level of the intervals.");
  info.params.add("bootstrap", ParamType::integer).with_unit("").at_least(0).at_most(100000).with_default(0).with_doc(
      "Bootstrap resamples for percentile intervals of mean, std and cov (0: none).");
  info.params.add("seed", ParamType::integer).with_unit("").at_least(0).with_default(1).with_doc("Seed of the bootstrap.");
  return info;
}

nlohmann::json MomentsStatistic::compute(std::span<const double> values) const {
  return {{"moments", moments(values)}};
}

nlohmann::json MomentsStatistic::moments(std::span<const double> values) const {
  const std::size_t n = values.size();
  nlohmann::json out;
  out["n"] = n;
  out["level"] = level_;
  if (n < 2) {
    out["note"] = "fewer than 2 successful samples: no moments";
    return out;
  }
  const double* x = values.data();
  const double mean = gsl_stats_mean(x, 1, n);
  const double sd = sample_std(values, mean);
  const double dof = static_cast<double>(n - 1);
  const double alpha = 1.0 - level_;
  out["mean"] = mean;
  out["std"] = sd;
  out["variance"] = sd * sd;
  // Mean: x̄ ± t_{1−α/2, n−1} s/√n.
  const double half = gsl_cdf_tdist_Qinv(alpha / 2.0, dof) * sd / std::sqrt(static_cast<double>(n));
  out["mean_ci"] = {mean - half, mean + half};
  // Std: s √((n−1)/χ²_{1−α/2}) ≤ σ ≤ s √((n−1)/χ²_{α/2}).
  out["std_ci"] = {sd * std::sqrt(dof / gsl_cdf_chisq_Qinv(alpha / 2.0, dof)),
                   sd * std::sqrt(dof / gsl_cdf_chisq_Pinv(alpha / 2.0, dof))};
  if (bootstrap_ > 0) {
    // Percentile bootstrap: resample the values with replacement, recompute, take the quantiles.
    Stream stream(seed_, 0, StreamPurpose::model);
    std::vector<double> resample(n), means, sds, covs;
    for (std::size_t b = 0; b < bootstrap_; ++b) {
      for (double& v : resample) v = values[static_cast<std::size_t>(stream.uniform() * static_cast<double>(n))];
      const double m = gsl_stats_mean(resample.data(), 1, n);
      const double s = gsl_stats_sd_m(resample.data(), 1, n, m);
      means.push_back(m);
      sds.push_back(s);
      if (m != 0.0) covs.push_back(s / std::abs(m));
    }
    auto interval = [&](std::vector<double>& v) {
      std::sort(v.begin(), v.end());
      return v.empty() ? nlohmann::json(nullptr)
                       : nlohmann::json::array({quantile_sorted(v, alpha / 2), quantile_sorted(v, 1 - alpha / 2)});
    };
    out["bootstrap"] = {{"replicates", bootstrap_},
                        {"mean_ci", interval(means)},
                        {"std_ci", interval(sds)},
                        {"cov_ci", interval(covs)}};
  }
  if (sd > 0.0 && std::isfinite(sd)) {  // an overflowed variance has no skewness (GSL would say 0 and -3)
    out["skewness"] = gsl_stats_skew_m_sd(x, 1, n, mean, sd);
    out["excess_kurtosis"] = gsl_stats_kurtosis_m_sd(x, 1, n, mean, sd);
  } else {
    out["skewness"] = nullptr;
    out["excess_kurtosis"] = nullptr;
  }
  return out;
}

}  // namespace rdea::uq
