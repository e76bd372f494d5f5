#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_sf_gamma.h>

#include "fields/marginals/beta_distribution.hpp"
#include "tests/field_support.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

/// Kolmogorov–Smirnov statistic of n draws x = F⁻¹(Φ(z)) (uq::from_standard_normal, as
/// FieldSet does) against the distribution's own cdf.
double ks_statistic(const uq::Distribution& d, std::size_t n, std::uint64_t seed) {
  uq::Stream s(seed, 0, uq::StreamPurpose::fields);
  std::vector<double> x(n);
  for (auto& v : x) {
    const double z = s.normal();
    v = uq::from_standard_normal(d, z);
  }
  std::sort(x.begin(), x.end());
  double worst = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double f = d.cdf(x[i]);
    const double count = static_cast<double>(n);
    worst = std::max({worst, f - static_cast<double>(i) / count, static_cast<double>(i + 1) / count - f});
  }
  return worst;
}

}  // namespace

TEST_CASE("marginals: each passes a Kolmogorov-Smirnov test at the 1 % level") {
  // Critical value of √n D at α = 0.01: 1.628 (Kolmogorov distribution).
  const std::size_t n = 20000;
  const json specs[] = {
      {{"type", "beta"}, {"a", 1.86}, {"b", 3.78}, {"mean", 1.0}, {"cov", 0.3}},
      {{"type", "beta"}, {"a", 0.5}, {"b", 0.5}, {"mean", 2.0}, {"cov", 0.2}},
      {{"type", "lognormal"}, {"mean", 3.1e9}, {"cov", 0.3}},
      {{"type", "normal"}, {"mean", 13e6}, {"std", 2e6}},
      {{"type", "truncated_normal"}, {"mean", 1.0}, {"std", 0.3}, {"lower", 0.2}, {"upper", 1.5}},
      {{"type", "truncated_normal"}, {"mean", 0.0}, {"std", 1.0}, {"lower", 6.0}},  // far upper tail
      {{"type", "truncated_normal"}, {"mean", 0.0}, {"std", 1.0}, {"upper", -5.0}},
      {{"type", "uniform"}, {"lower", 0.5}, {"upper", 1.5}},
  };
  std::uint64_t seed = 1;
  for (const auto& spec : specs) {
    CAPTURE(spec.dump());
    const auto d = test::distribution(spec);
    CHECK(std::sqrt(static_cast<double>(n)) * ks_statistic(*d, n, seed++) < 1.628);
  }
}

TEST_CASE("beta: the paper's bounds, exact moments, and the largest nonnegative cov") {
  fields::BetaDistribution d(1.86, 3.78, 1.0, 0.3);
  // μ_B = a/(a+b), σ_B = √(ab/((a+b)²(a+b+1))), lower = 1 − 0.3 μ_B/σ_B, upper = lower + 0.3/σ_B.
  const double mb = 1.86 / 5.64, sb = std::sqrt(1.86 * 3.78 / (5.64 * 5.64 * 6.64));
  CHECK(d.lower() == doctest::Approx(1.0 - 0.3 * mb / sb).epsilon(1e-14));
  CHECK(d.upper() == doctest::Approx(1.0 - 0.3 * mb / sb + 0.3 / sb).epsilon(1e-14));
  CHECK(d.lower() == doctest::Approx(0.458).epsilon(1e-3));  // the paper: α ∈ [0.458, 2.102]
  CHECK(d.upper() == doctest::Approx(2.102).epsilon(1e-3));
  CHECK(d.mean() == 1.0);
  CHECK(d.variance() == doctest::Approx(0.09).epsilon(1e-14));
  CHECK(fields::BetaDistribution::max_cov_nonnegative(1.86, 3.78) == doctest::Approx(sb / mb).epsilon(1e-14));
  // Mean of the quantile function by quadrature equals the mean (midpoint rule, 10^5 nodes).
  double sum = 0.0;
  for (int i = 0; i < 100000; ++i) sum += d.quantile((i + 0.5) / 100000.0);
  CHECK(sum / 100000.0 == doctest::Approx(1.0).epsilon(1e-4));
}

TEST_CASE("beta: z = +-10 maps inside the support with the right tail behaviour") {
  fields::BetaDistribution d(1.86, 3.78, 1.0, 0.3);
  const double w = d.upper() - d.lower();
  const double log_beta = gsl_sf_lnbeta(1.86, 3.78);
  // Lower tail: P(B ≤ t) ≈ t^a/(a B(a,b)) → t = (p a B)^(1/a); upper: 1 − t = (q b B)^(1/b).
  const double p = gsl_cdf_ugaussian_P(-10.0);  // 7.6e-24
  const double lo = d.quantile(p);
  CHECK(lo > d.lower());
  CHECK((lo - d.lower()) / w == doctest::Approx(std::exp((std::log(p) + std::log(1.86) + log_beta) / 1.86)).epsilon(1e-3));
  const double q = gsl_cdf_ugaussian_Q(10.0);
  const double hi = d.quantile_complement(q);
  CHECK(hi < d.upper());
  CHECK((d.upper() - hi) / w == doctest::Approx(std::exp((std::log(q) + std::log(3.78) + log_beta) / 3.78)).epsilon(1e-3));
  // The naive F⁻¹(Φ(z)) saturates: Φ(10) rounds to 1 and gives the bound itself.
  CHECK(d.quantile(gsl_cdf_ugaussian_P(10.0)) == d.upper());
  // Monotone through the switch between the two tails.
  CHECK(d.quantile(gsl_cdf_ugaussian_P(-1e-9)) <= d.quantile_complement(gsl_cdf_ugaussian_Q(1e-9)));
}

TEST_CASE("truncated normal: moments by closed form match quadrature — never outside the bounds") {
  const auto d = test::distribution({{"type", "truncated_normal"}, {"mean", 1.0}, {"std", 0.5}, {"lower", 0.0}, {"upper", 1.2}});
  double sum = 0.0, sum2 = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = d->quantile((i + 0.5) / n);
    sum += x;
    sum2 += x * x;
  }
  CHECK(d->mean() == doctest::Approx(sum / n).epsilon(1e-6));
  CHECK(d->variance() == doctest::Approx(sum2 / n - (sum / n) * (sum / n)).epsilon(1e-4));
  for (const double u : {1e-300, 1e-16, 0.5, 1.0 - 1e-16}) {
    CHECK(d->quantile(u) >= 0.0);
    CHECK(d->quantile(u) <= 1.2);
    CHECK(d->quantile_complement(u) >= 0.0);
    CHECK(d->quantile_complement(u) <= 1.2);
  }
}

TEST_CASE("constant: every value is the constant, variance 0") {
  const auto d = test::distribution({{"type", "constant"}, {"value", 1.0}});
  CHECK(d->quantile(0.01) == 1.0);
  CHECK(d->quantile_complement(1e-30) == 1.0);
  CHECK(d->variance() == 0.0);
}
