#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_sf_psi.h>

#include "tests/field_support.hpp"
#include "uq/statistics/families.hpp"
#include "uq/statistics/fit_statistic.hpp"
#include "uq/statistics/percentiles_statistic.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

std::unique_ptr<uq::Statistic> statistic(const json& spec) {
  uq::Diagnostics d;
  const json resolved = test::registry().resolve(uq::Kind::statistic, spec, "/statistics/0", {}, d);
  d.throw_if_any();
  return test::registry().make_statistic(resolved, "/statistics/0", {});
}

/// n draws by inversion of the given quantile function.
template <class Q>
std::vector<double> draw(std::size_t n, std::uint64_t seed, Q quantile) {
  uq::Stream s(seed, 0, uq::StreamPurpose::model);
  std::vector<double> x(n);
  for (auto& v : x) v = quantile(s.uniform());
  return x;
}

bool inside(const json& ci, double truth) { return ci[0].get<double>() <= truth && truth <= ci[1].get<double>(); }

}  // namespace

TEST_CASE("fit: each family recovers its parameters (within 99.9 % bootstrap intervals) and ranks first") {
  const std::size_t n = 1000;
  struct Case {
    std::string family;
    std::vector<double> data;
    std::vector<std::pair<std::string, double>> truth;
  };
  const std::vector<Case> cases = {
      {"normal", draw(n, 1, [](double u) { return 10.0 + 0.4 * gsl_cdf_ugaussian_Pinv(u); }), {{"mean", 10.0}, {"std", 0.4}}},
      {"lognormal", draw(n, 2, [](double u) { return std::exp(1.0 + 0.5 * gsl_cdf_ugaussian_Pinv(u)); }),
       {{"mu_log", 1.0}, {"sigma_log", 0.5}}},
      {"weibull", draw(n, 3, [](double u) { return 2.0 * std::pow(-std::log1p(-u), 1.0 / 1.5); }), {{"shape", 1.5}, {"scale", 2.0}}},
      {"gamma", draw(n, 4, [](double u) { return gsl_cdf_gamma_Pinv(u, 3.0, 0.5); }), {{"shape", 3.0}, {"scale", 0.5}}},
      {"gumbel", draw(n, 5, [](double u) { return 5.0 - 2.0 * std::log(-std::log(u)); }), {{"location", 5.0}, {"scale", 2.0}}},
  };
  for (const auto& c : cases) {
    CAPTURE(c.family);
    const auto stat = statistic({{"type", "fit"}, {"families", {c.family}}, {"bootstrap", 300}, {"level", 0.999}});
    const json result = stat->compute(c.data)["fit"]["families"][c.family];
    for (const auto& entry : c.truth) {
      const auto& key = entry.first;
      CAPTURE(key);
      CHECK(inside(result["parameter_ci"][key], entry.second));
    }
    CHECK(result["ks"]["p_value"].get<double>() > 0.001);  // the right family is not rejected
  }
}

TEST_CASE("fit: the 2-parameter Beta with the paper's known bounds recovers a = 1.86, b = 3.78") {
  const double lo = 0.4577, hi = 2.1020;
  const auto x = draw(2000, 6, [&](double u) { return lo + (hi - lo) * gsl_cdf_beta_Pinv(u, 1.86, 3.78); });
  const auto stat = statistic({{"type", "fit"}, {"families", {"beta"}}, {"beta_bounds", {lo, hi}}, {"bootstrap", 200}, {"level", 0.999}});
  const json r = stat->compute(x)["fit"]["families"]["beta"];
  CHECK(inside(r["parameter_ci"]["a"], 1.86));
  CHECK(inside(r["parameter_ci"]["b"], 3.78));
  CHECK(r["parameters"]["bounds"] == "given");
}

TEST_CASE("fit: the 4-parameter Beta brackets the data and its likelihood is at least the 2-parameter one's") {
  const auto x = draw(1500, 7, [](double u) { return 1.0 + 2.0 * gsl_cdf_beta_Pinv(u, 2.5, 4.0); });
  std::string why;
  const auto four = uq::fit_family("beta", x, std::nullopt, why);
  REQUIRE(four);
  const auto two = uq::fit_family("beta", x, std::make_pair(1.0, 3.0), why);
  REQUIRE(two);
  const json p = four->parameters();
  CHECK(p["lower"].get<double>() < *std::min_element(x.begin(), x.end()));
  CHECK(p["upper"].get<double>() > *std::max_element(x.begin(), x.end()));
  CHECK(p["lower"].get<double>() == doctest::Approx(1.0).epsilon(0.1));
  CHECK(p["upper"].get<double>() == doctest::Approx(3.0).epsilon(0.1));
  CHECK(four->log_likelihood(x) >= two->log_likelihood(x) - 1e-6);
}

TEST_CASE("fit: KS and AD reject a wrong family — AIC ranks the true one first") {
  // Lognormal with sigma_log 0.6 (skewness ~2): a normal fit is rejected at 1 %.
  const auto x = draw(500, 8, [](double u) { return std::exp(0.6 * gsl_cdf_ugaussian_Pinv(u)); });
  const auto stat = statistic({{"type", "fit"}, {"families", {"normal", "lognormal", "gumbel"}}, {"bootstrap", 200}});
  const json r = stat->compute(x)["fit"];
  CHECK(r["families"]["normal"]["ks"]["p_value"].get<double>() < 0.01);
  CHECK(r["families"]["normal"]["ad"]["p_value"].get<double>() < 0.01);
  CHECK(r["families"]["lognormal"]["ad"]["p_value"].get<double>() > 0.01);
  CHECK(r["best"] == "lognormal");
  CHECK(r["ranking_aic"][0] == "lognormal");
}

TEST_CASE("fit: families that cannot describe the data say why instead of returning nonsense") {
  const std::vector<double> x = {-1.0, 0.5, 2.0, 3.0, -0.2};
  const auto stat = statistic({{"type", "fit"}, {"families", {"lognormal", "weibull", "normal"}}, {"bootstrap", 0}});
  const json r = stat->compute(x)["fit"];
  CHECK(r["families"]["lognormal"]["error"].get<std::string>().find("positive") != std::string::npos);
  CHECK(r["families"]["weibull"].contains("error"));
  CHECK(r["best"] == "normal");
  const std::vector<double> constant(10, 3.0);
  CHECK(stat->compute(constant)["fit"]["families"]["normal"]["error"] == "all values are equal");
}

TEST_CASE("percentile intervals: ranks from the binomial, and coverage at the nominal rate") {
  // n = 100, p = 0.5, 95 %: the classical interval is [x_(40), x_(61)] (binomial ranks).
  const auto [l, u] = uq::order_statistic_ranks(100, 0.5, 0.95);
  CHECK(l == 40);
  CHECK(u == 61);
  CHECK(uq::order_statistic_ranks(10, 0.05, 0.95).first == 0);  // 10 samples cannot bound the 5th percentile
  // Coverage of the 90 % interval of the median and of the 20th percentile over 400 synthetic sets of 50.
  uq::PercentilesStatistic stat({20, 50}, 0.90);
  int covered20 = 0, covered50 = 0;
  const double q20 = gsl_cdf_ugaussian_Pinv(0.2);
  for (int t = 0; t < 400; ++t) {
    const auto x = draw(50, 100 + static_cast<std::uint64_t>(t), [](double v) { return gsl_cdf_ugaussian_Pinv(v); });
    const json ci = stat.compute(x)["percentile_ci"];
    covered20 += inside(ci["20"], q20) ? 1 : 0;
    covered50 += inside(ci["50"], 0.0) ? 1 : 0;
  }
  // Order-statistic intervals are conservative (coverage ≥ 0.90); binomial sd of the count is 6.
  CHECK(covered20 >= 0.90 * 400 - 4 * 6);
  CHECK(covered50 >= 0.90 * 400 - 4 * 6);
  CHECK(covered50 <= 400);
}

TEST_CASE("histogram: Freedman-Diaconis bins and a kernel density estimate that integrate to 1 and find the normal") {
  const auto x = draw(4000, 9, [](double u) { return 2.0 + 0.5 * gsl_cdf_ugaussian_Pinv(u); });
  const auto stat = statistic({{"type", "histogram"}});
  const json r = stat->compute(x);
  const auto& h = r["histogram"];
  const auto edges = h["edges"].get<std::vector<double>>();
  const auto counts = h["counts"].get<std::vector<std::size_t>>();
  std::size_t total = 0;
  for (auto c : counts) total += c;
  CHECK(total == 4000);
  // FD width 2·IQR·n^(−1/3) with IQR = 1.349 σ: 2·0.674·4000^(−1/3) ≈ 0.085 → about (max − min)/0.085 bins.
  const double width = edges[1] - edges[0];
  CHECK(width == doctest::Approx(2 * 1.349 * 0.5 / std::cbrt(4000.0)).epsilon(0.1));
  double integral = 0.0;
  const auto& kx = r["kde"]["x"];
  const auto& kf = r["kde"]["density"];
  for (std::size_t i = 1; i < kx.size(); ++i) {
    integral += 0.5 * (kf[i].get<double>() + kf[i - 1].get<double>()) * (kx[i].get<double>() - kx[i - 1].get<double>());
  }
  CHECK(integral == doctest::Approx(1.0).epsilon(0.01));
  // Silverman: 0.9 · min(s, IQR/1.34) · n^(−1/5) ≈ 0.9 · 0.5 · 4000^(−0.2) = 0.0857.
  CHECK(r["kde"]["bandwidth"].get<double>() == doctest::Approx(0.9 * 0.5 * std::pow(4000.0, -0.2)).epsilon(0.05));
  // At the mean the smoothed density is 1/(√(σ² + h²) √(2π)) = 0.786 (the normal's 0.798, smoothed).
  std::size_t nearest = 0;
  for (std::size_t i = 0; i < kx.size(); ++i) {
    if (std::abs(kx[i].get<double>() - 2.0) < std::abs(kx[nearest].get<double>() - 2.0)) nearest = i;
  }
  CHECK(kf[nearest].get<double>() == doctest::Approx(0.798 / std::sqrt(1 + std::pow(0.0857 / 0.5, 2))).epsilon(0.06));
}

TEST_CASE("moments: bootstrap intervals of mean, std and cov bracket the truth for lognormal data") {
  // Lognormal, mean 1 and cov 0.3 exactly: σ_log² = ln(1.09).
  const double sl = std::sqrt(std::log(1.09)), ml = -0.5 * sl * sl;
  const auto x = draw(2000, 10, [&](double u) { return std::exp(ml + sl * gsl_cdf_ugaussian_Pinv(u)); });
  const auto stat = statistic({{"type", "moments"}, {"bootstrap", 1000}, {"level", 0.99}});
  const json b = stat->compute(x)["moments"]["bootstrap"];
  CHECK(inside(b["mean_ci"], 1.0));
  CHECK(inside(b["std_ci"], 0.3));
  CHECK(inside(b["cov_ci"], 0.3));
}

TEST_CASE("fit: the known-bounds Beta solves its likelihood equations on a damage zone where a simplex search stalled") {
  // α of the dispersed particles of a quick-study realization (seed 7002, sample 1) whose Beta fit
  // failed with Nelder–Mead ("did not converge"), which cost the realization.
  std::ifstream in(std::string(RDEA_SOURCE_DIR) + "/tests/data/damage_zone_alpha_stall.txt");
  std::vector<double> x;
  for (double v; in >> v;) x.push_back(v);
  REQUIRE(x.size() == 580);
  const double lo = 0.458, hi = 2.102;
  std::string why;
  const auto fit = uq::fit_family("beta", x, std::make_pair(lo, hi), why);
  REQUIRE_MESSAGE(fit, why);
  const double a = fit->parameters()["a"].get<double>(), b = fit->parameters()["b"].get<double>();
  // The maximum likelihood equations: ψ(a) − ψ(a+b) = mean ln t, ψ(b) − ψ(a+b) = mean ln(1 − t).
  double l1 = 0, l2 = 0;
  for (double v : x) {
    l1 += std::log((v - lo) / (hi - lo)) / static_cast<double>(x.size());
    l2 += std::log1p(-(v - lo) / (hi - lo)) / static_cast<double>(x.size());
  }
  CHECK(gsl_sf_psi(a) - gsl_sf_psi(a + b) == doctest::Approx(l1).epsilon(1e-9));
  CHECK(gsl_sf_psi(b) - gsl_sf_psi(a + b) == doctest::Approx(l2).epsilon(1e-9));
}

TEST_CASE("fit: on normal data the 4-parameter Beta runs to its normal limit and is refused, not ranked") {
  // The 4-parameter Beta's likelihood on normal data rises without bound towards the normal limit
  // (a, b -> infinity, bounds -> +-infinity): there is no maximum. The search once came back with
  // b ~ 5e12 and the "Beta" competed in the AIC ranking.
  const auto normal = draw(1000, 21, [](double u) { return 10.0 + gsl_cdf_ugaussian_Pinv(u); });
  std::string why;
  CHECK_FALSE(uq::fit_family("beta", normal, std::nullopt, why));
  CAPTURE(why);
  CHECK(why.find("normal or gamma limit") != std::string::npos);
  const auto stat = statistic({{"type", "fit"}, {"families", {"normal", "gamma", "beta"}}, {"bootstrap", 50}});
  const json r = stat->compute(normal)["fit"];
  CHECK(r["best"] == "normal");
  // With known bounds the 2-parameter likelihood has a maximum for any data inside them, so large
  // shapes are fitted there (Beta(200, 300)).
  const auto peaked = draw(2000, 23, [](double u) { return gsl_cdf_beta_Pinv(u, 200.0, 300.0); });
  CHECK(uq::fit_family("beta", peaked, std::make_pair(0.0, 1.0), why));
}

TEST_CASE("fit: on gamma data the 4-parameter Beta is refused at its gamma limit or is a finite maximum, and gamma ranks first") {
  // Gamma(k = 4, scale 0.25) is the b -> infinity limit of the 4-parameter Beta (upper bound ->
  // infinity). For a given sample the likelihood either rises towards that limit (refused, as on
  // normal data) or has a finite maximum — when written: seeds 31 and 32 refused, seed 33 a Beta(3.6,
  // 43) on [0.017, 12.4], a real distribution bracketing the data. Either way AIC ranks gamma first.
  for (const std::uint64_t seed : {31, 32, 33}) {
    CAPTURE(seed);
    const auto gamma = draw(2000, seed, [](double u) { return gsl_cdf_gamma_Pinv(u, 4.0, 0.25); });
    std::string why;
    const auto beta = uq::fit_family("beta", gamma, std::nullopt, why);
    CAPTURE(why);
    if (beta) {
      const json p = beta->parameters();
      CHECK(p["b"].get<double>() < uq::kBetaShapeLimit);
      CHECK(p["lower"].get<double>() < *std::min_element(gamma.begin(), gamma.end()));
      CHECK(p["upper"].get<double>() > *std::max_element(gamma.begin(), gamma.end()));
    } else {
      CHECK(why.find("normal or gamma limit") != std::string::npos);
    }
    const auto stat = statistic({{"type", "fit"}, {"families", {"normal", "gamma", "lognormal", "beta"}}, {"bootstrap", 0}});
    CHECK(stat->compute(gamma)["fit"]["best"] == "gamma");
  }
}

TEST_CASE("fit: the 4-parameter Beta reaches its interior maximum where a 4-parameter simplex stopped unconverged") {
  // Beta(5, 6.28) on [2.5, 3.7] GPa, the shape of bar.dynamic's E_eff in the issue (scipy and
  // OpenTURNS find a = 5.0, b = 6.28 there): 4 of these 5 samples were refused as "did not
  // converge". At the maximum the shapes solve the likelihood equations for its bounds, and moving
  // either bound by 1e-3 of the range lowers the likelihood.
  const std::vector<std::pair<std::size_t, std::uint64_t>> samples = {{400, 42}, {400, 43}, {1000, 41}, {1000, 43}, {1000, 44}};
  for (const auto& sample : samples) {
    const std::size_t n = sample.first;
    const std::uint64_t seed = sample.second;
    CAPTURE(n);
    CAPTURE(seed);
    const auto x = draw(n, seed, [](double u) { return 2.5e9 + 1.2e9 * gsl_cdf_beta_Pinv(u, 5.0, 6.28); });
    std::string why;
    const auto fit = uq::fit_family("beta", x, std::nullopt, why);
    REQUIRE_MESSAGE(fit, why);
    const json p = fit->parameters();
    const double a = p["a"].get<double>(), b = p["b"].get<double>(), lo = p["lower"].get<double>(), hi = p["upper"].get<double>();
    CHECK(a > 2.0);
    CHECK(a < 12.0);
    CHECK(b > 2.0);
    CHECK(b < 16.0);
    double l1 = 0, l2 = 0;
    for (double v : x) {
      l1 += std::log((v - lo) / (hi - lo)) / static_cast<double>(n);
      l2 += std::log1p(-(v - lo) / (hi - lo)) / static_cast<double>(n);
    }
    CHECK(gsl_sf_psi(a) - gsl_sf_psi(a + b) == doctest::Approx(l1).epsilon(1e-8));
    CHECK(gsl_sf_psi(b) - gsl_sf_psi(a + b) == doctest::Approx(l2).epsilon(1e-8));
    const double best = fit->log_likelihood(x), step = 1e-3 * (hi - lo);
    for (const auto& [dl, dh] : std::vector<std::pair<double, double>>{{step, 0}, {-step, 0}, {0, step}, {0, -step}}) {
      // The shapes refitted on the moved bounds: the profile likelihood there.
      std::string w;
      const auto moved = uq::fit_family("beta", x, std::make_pair(lo + dl, hi + dh), w);
      REQUIRE(moved);
      CHECK(moved->log_likelihood(x) < best);
    }
  }
}

TEST_CASE("fit: the 3-parameter Weibull, lognormal and gamma reach a likelihood above the truth's") {
  // The maximum-likelihood estimate maximises the likelihood, so from 1,000 draws its log-likelihood
  // is at least the true distribution's (written here from its density), its parameters are near
  // the truth (their sampling error, location and shape correlated: 15 % + 0.1), and it beats its
  // 2-parameter family by more than the AIC's price of one parameter. (Against OpenTURNS' own
  // maximum-likelihood fits: tests/python/test_statistics.py.)
  const std::size_t n = 1000;
  struct Case {
    std::string family, base;
    std::vector<double> data;
    std::vector<std::pair<std::string, double>> truth;
    std::function<double(double)> true_log_pdf;
  };
  const std::vector<Case> cases = {
      {"weibull3", "weibull", draw(n, 61, [](double u) { return 3.0 + std::pow(-std::log1p(-u), 1.0 / 2.5); }),
       {{"location", 3.0}, {"shape", 2.5}, {"scale", 1.0}},
       [](double x) { return std::log(2.5) + 1.5 * std::log(x - 3.0) - std::pow(x - 3.0, 2.5); }},
      {"lognormal3", "lognormal", draw(n, 62, [](double u) { return 2.0 + std::exp(0.4 * gsl_cdf_ugaussian_Pinv(u)); }),
       {{"location", 2.0}, {"mu_log", 0.0}, {"sigma_log", 0.4}},
       [](double x) {
         const double z = std::log(x - 2.0) / 0.4;
         return -0.5 * z * z - std::log(0.4 * (x - 2.0)) - 0.5 * std::log(2 * M_PI);
       }},
      {"gamma3", "gamma", draw(n, 63, [](double u) { return -1.0 + gsl_cdf_gamma_Pinv(u, 3.0, 0.5); }),
       {{"location", -1.0}, {"shape", 3.0}, {"scale", 0.5}},
       [](double x) { return 2.0 * std::log(x + 1.0) - (x + 1.0) / 0.5 - std::lgamma(3.0) - 3.0 * std::log(0.5); }},
  };
  for (const auto& c : cases) {
    CAPTURE(c.family);
    std::string why;
    const auto fit = uq::fit_family(c.family, c.data, std::nullopt, why);
    REQUIRE_MESSAGE(fit, why);
    const json p = fit->parameters();
    CAPTURE(p.dump());
    double truth_ll = 0.0;
    for (const double v : c.data) truth_ll += c.true_log_pdf(v);
    CHECK(fit->log_likelihood(c.data) >= truth_ll);
    for (const auto& truth : c.truth) {
      const std::string& key = truth.first;
      const double value = truth.second;
      CAPTURE(key);
      CHECK(std::abs(p[key].get<double>() - value) < 0.15 * std::abs(value) + 0.1);
    }
    if (c.base != "gamma") {  // gamma needs positive data; this sample has negative values
      const auto two = uq::fit_family(c.base, c.data, std::nullopt, why);
      REQUIRE(two);
      CHECK(fit->log_likelihood(c.data) > two->log_likelihood(c.data) + 1.0);
    }
  }
  // Through the statistic, with its bootstrap (the refits of a 3-parameter family succeed).
  const auto stat = statistic({{"type", "fit"}, {"families", {"weibull3"}}, {"bootstrap", 20}});
  const json r = stat->compute(cases[0].data)["fit"]["families"]["weibull3"];
  CHECK(r["bootstrap"]["failed_refits"].get<int>() < 3);
  CHECK(inside(r["parameter_ci"]["location"], r["parameters"]["location"].get<double>()));
}

TEST_CASE("fit: a 3-parameter family without an interior maximum says which limit it runs to") {
  // Weibull shape 0.8: the likelihood is unbounded as the location approaches the minimum (no MLE).
  // Normal data: the lognormal3 likelihood keeps rising as the location goes to -infinity, where
  // the family becomes the normal.
  const auto j = draw(300, 55, [](double u) { return 1.0 + std::pow(-std::log1p(-u), 1.0 / 0.8); });
  std::string why;
  CHECK_FALSE(uq::fit_family("weibull3", j, std::nullopt, why));
  CHECK(why.find("approaches the minimum") != std::string::npos);
  const auto normal = draw(500, 54, [](double u) { return 5.0 + gsl_cdf_ugaussian_Pinv(u); });
  CHECK_FALSE(uq::fit_family("lognormal3", normal, std::nullopt, why));
  CHECK(why.find("2-parameter limit") != std::string::npos);
}

TEST_CASE("fit: AIC, AICc and BIC rank the families, rank_by picks the best") {
  // 24 values, as a study's realizations: AICc = AIC + 2k(k + 1)/(n - k - 1) and BIC = k ln n -
  // 2 ln L from each family's log-likelihood; the rankings sort them.
  const auto x = draw(24, 71, [](double u) { return 10.0 + 0.5 * gsl_cdf_ugaussian_Pinv(u); });
  const auto stat = statistic({{"type", "fit"}, {"families", {"normal", "lognormal", "weibull3"}}, {"bootstrap", 0},
                               {"rank_by", "bic"}});
  const json r = stat->compute(x)["fit"];
  CHECK(r["rank_by"] == "bic");
  for (const char* criterion : {"aic", "aicc", "bic"}) {
    const json order = r[std::string("ranking_") + criterion];
    for (std::size_t i = 1; i < order.size(); ++i) {
      CHECK(r["families"][order[i - 1].get<std::string>()][criterion].get<double>() <=
            r["families"][order[i].get<std::string>()][criterion].get<double>());
    }
  }
  for (const auto& item : r["families"].items()) {
    const std::string name = item.key();
    const json& f = item.value();
    if (!f.contains("log_likelihood")) continue;
    CAPTURE(name);
    const double k = static_cast<double>(f["parameters"].size()), ll = f["log_likelihood"].get<double>();
    CHECK(f["aicc"].get<double>() == doctest::Approx(2 * k - 2 * ll + 2 * k * (k + 1) / (24 - k - 1)).epsilon(1e-12));
    CHECK(f["bic"].get<double>() == doctest::Approx(k * std::log(24.0) - 2 * ll).epsilon(1e-12));
  }
  CHECK(r["best"] == r["ranking_bic"][0]);
}
