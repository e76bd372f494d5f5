// The moments statistic beyond normal data (uq/statistics/spread_intervals.hpp): the adjusted
// skewness and excess kurtosis are unbiased on normal data, Bonett's std interval and the
// delta-method cov interval cover at their nominal rate on normal data and far better than the χ²
// interval on lognormal data, and BCa beats the percentile bootstrap there. Coverage counts are
// Binomial(trials, p): the bounds are 4 standard deviations of that.

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "uq/statistics/moments_statistic.hpp"
#include "uq/statistics/spread_intervals.hpp"
#include "uq/core/stream.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

std::vector<double> normal_sample(uq::Stream& s, std::size_t n, double mean, double sd) {
  std::vector<double> x(n);
  for (double& v : x) v = mean + sd * s.normal();
  return x;
}

std::vector<double> lognormal_sample(uq::Stream& s, std::size_t n, double sigma_log) {
  std::vector<double> x(n);
  for (double& v : x) v = std::exp(sigma_log * s.normal());
  return x;
}

bool covers(const json& ci, double truth) { return ci[0].get<double>() <= truth && truth <= ci[1].get<double>(); }

double binomial_band(int trials, double p) { return 4.0 * std::sqrt(trials * p * (1.0 - p)); }

}  // namespace

TEST_CASE("moments: the adjusted skewness and excess kurtosis are unbiased on normal data (GSL's are not)") {
  // E[G1] = 0 and E[G2] = 0 exactly for normal data; at n = 20 the standard deviations of G1 and
  // G2 are sqrt(6n(n-1)/((n-2)(n+1)(n+3))) = 0.49 and sqrt(24n(n-1)^2/((n-3)(n-2)(n+3)(n+5))) =
  // 0.95, so the means of 2,000 sets lie within 4 x 0.011 and 4 x 0.021 of 0. GSL's moment
  // estimator of the kurtosis averages -0.58 here (the number), 27 of those bands off.
  uq::Stream stream(11, 0, uq::StreamPurpose::model);
  const uq::MomentsStatistic stat(0.95);
  const int trials = 2000;
  double skew = 0.0, kurt = 0.0;
  for (int t = 0; t < trials; ++t) {
    const json m = stat.moments(normal_sample(stream, 20, 5.0, 3.0));
    skew += m["skewness"].get<double>();
    kurt += m["excess_kurtosis"].get<double>();
  }
  CHECK(std::abs(skew / trials) < 4 * 0.49 / std::sqrt(trials));
  CHECK(std::abs(kurt / trials) < 4 * 0.95 / std::sqrt(trials));
}

TEST_CASE("moments: G1 and G2 of a small sample equal their definitions, too few values give null") {
  // x = 1, 2, 4, 8: mean 3.75; the central moments m_k = Σ(x - 3.75)^k / 4 from their definition.
  const std::vector<double> x = {1.0, 2.0, 4.0, 8.0};
  double m2 = 0, m3 = 0, m4 = 0;
  for (const double v : x) {
    const double d = v - 3.75;
    m2 += d * d / 4;
    m3 += d * d * d / 4;
    m4 += d * d * d * d / 4;
  }
  const double n = 4, g1 = m3 / std::pow(m2, 1.5), g2 = m4 / (m2 * m2) - 3;
  const json m = uq::MomentsStatistic(0.95).moments(x);
  CHECK(m["skewness"].get<double>() == doctest::Approx(g1 * std::sqrt(n * (n - 1)) / (n - 2)).epsilon(1e-13));
  CHECK(m["excess_kurtosis"].get<double>() ==
        doctest::Approx(((n + 1) * g2 + 6) * (n - 1) / ((n - 2) * (n - 3))).epsilon(1e-13));
  const json three = uq::MomentsStatistic(0.95).moments(std::vector<double>{1.0, 2.0, 4.0});
  CHECK(three["skewness"].is_number());
  CHECK(three["excess_kurtosis"].is_null());  // G2 needs n >= 4
  CHECK(three["std_ci_method"] == "chi2");    // Bonett's trimmed kurtosis needs n >= 5
}

TEST_CASE("moments: Bonett's std interval and the delta-method cov interval cover at 95 % on normal data") {
  uq::Stream stream(12, 0, uq::StreamPurpose::model);
  const uq::MomentsStatistic stat(0.95);
  const int trials = 1000;
  int std_hits = 0, cov_hits = 0;
  for (int t = 0; t < trials; ++t) {
    const json m = stat.moments(normal_sample(stream, 100, 10.0, 2.0));
    REQUIRE(m["std_ci_method"] == "bonett");
    std_hits += covers(m["std_ci"], 2.0) ? 1 : 0;
    cov_hits += covers(m["cov_ci"], 0.2) ? 1 : 0;
  }
  CHECK(std::abs(std_hits - 0.95 * trials) < binomial_band(trials, 0.95));
  CHECK(std::abs(cov_hits - 0.95 * trials) < binomial_band(trials, 0.95));
}

TEST_CASE("moments: on lognormal data Bonett's std interval covers far more often than the chi-square one") {
  // sigma_log 0.5 (skewness 1.75), n = 50: the chi-square interval assumes a kurtosis of 3 where
  // the population has 8.9 and covers ~74 %, Bonett's uses the sample's and ~89 % (scipy-based
  // simulation of 2,000 sets). Acceptance: Bonett >= 85 % and at least 10 points above chi2.
  uq::Stream stream(13, 0, uq::StreamPurpose::model);
  const double s2 = 0.25, truth = std::sqrt((std::exp(s2) - 1) * std::exp(s2));
  const uq::MomentsStatistic bonett(0.95);
  const uq::MomentsStatistic chi2(uq::MomentsOptions{.std_interval = uq::MomentsOptions::StdInterval::chi2});
  const int trials = 1000;
  int b_hits = 0, c_hits = 0;
  for (int t = 0; t < trials; ++t) {
    const auto x = lognormal_sample(stream, 50, 0.5);
    b_hits += covers(bonett.moments(x)["std_ci"], truth) ? 1 : 0;
    c_hits += covers(chi2.moments(x)["std_ci"], truth) ? 1 : 0;
  }
  INFO("Bonett " << b_hits << ", chi2 " << c_hits << " of " << trials);
  CHECK(b_hits >= 0.85 * trials);
  CHECK(b_hits >= c_hits + 0.10 * trials);
}

TEST_CASE("moments: the BCa bootstrap interval covers more often than the percentile one on skewed data") {
  // The percentile interval of the std is too narrow and too low for right-skewed data (68-86 %
  // at 95 % in the check); BCa shifts and widens it by the bias and the acceleration. On
  // the same 300 lognormal sets of n = 30 BCa must cover more often, and on normal data its
  // interval of the mean must agree with the t interval (width within 10 % at n = 200).
  uq::Stream stream(14, 0, uq::StreamPurpose::model);
  const double s2 = 0.25, truth = std::sqrt((std::exp(s2) - 1) * std::exp(s2));
  const uq::MomentsStatistic bca(uq::MomentsOptions{.bootstrap = 1000, .seed = 3});
  const uq::MomentsStatistic pct(uq::MomentsOptions{
      .bootstrap = 1000, .bootstrap_interval = uq::MomentsOptions::BootstrapInterval::percentile, .seed = 3});
  int bca_hits = 0, pct_hits = 0;
  for (int t = 0; t < 300; ++t) {
    const auto x = lognormal_sample(stream, 30, 0.5);
    const json b = bca.moments(x), p = pct.moments(x);
    REQUIRE(b["bootstrap"]["method"] == "bca");
    bca_hits += covers(b["bootstrap"]["std_ci"], truth) ? 1 : 0;
    pct_hits += covers(p["bootstrap"]["std_ci"], truth) ? 1 : 0;
  }
  INFO("BCa " << bca_hits << ", percentile " << pct_hits << " of 300");
  CHECK(bca_hits > pct_hits);
  const json m = bca.moments(normal_sample(stream, 200, 1.0, 1.0));
  const double t_width = m["mean_ci"][1].get<double>() - m["mean_ci"][0].get<double>();
  const double b_width = m["bootstrap"]["mean_ci"][1].get<double>() - m["bootstrap"]["mean_ci"][0].get<double>();
  CHECK(b_width == doctest::Approx(t_width).epsilon(0.10));
}

TEST_CASE("bca_interval: replicates all on one side of the estimate have no interval") {
  const std::vector<double> reps = {2.0, 3.0, 4.0};
  const std::vector<double> jack = {1.0, 1.5, 2.0};
  CHECK_FALSE(uq::bca_interval(reps, 1.0, jack, 0.95).has_value());
  const auto ci = uq::bca_interval(reps, 3.0, jack, 0.95);
  REQUIRE(ci.has_value());
  CHECK((*ci)[0] <= 3.0);
  CHECK((*ci)[1] >= 3.0);
}
