// Bayesian calibration (issue 40 items 3-4): the synthetic likelihood against its integral, the
// design helpers, and a recovery test with power — data made by rdea itself at a hidden field
// (mean, COV, θ), whose posterior must contain the truth and shrink as the data grow.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tests/bayes_support.hpp"
#include "uq/bayes/goodness_of_fit.hpp"
#include "uq/bayes/synthetic_likelihood.hpp"
#include "uq/bayes/bayesian.hpp"
#include "uq/bayes/bayesian_design.hpp"
#include "uq/store/journal.hpp"
#include "uq/run/runner.hpp"
#include "uq/study/study.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

double bayes_normal_logpdf(double y, double m, double s) {
  return -0.5 * std::log(2.0 * M_PI) - std::log(s) - 0.5 * (y - m) * (y - m) / (s * s);
}

}  // namespace

TEST_CASE("bayes: the emulated synthetic likelihood is the exact normal likelihood without emulator noise") {
  const std::vector<double> y = {9.1, 10.4, 11.8, 8.7, 10.2, 9.9};
  const double m = 10.1, s = 1.3;
  double exact = 0.0;
  for (double v : y) exact += bayes_normal_logpdf(v, m, s);
  const auto d = uq::bayes::DataSummary::of(y);
  // The closed form regroups the same sum: equal to rounding (1e-12 relative).
  CHECK(uq::bayes::emulated_normal_loglik(d, {m, 0.0}, {std::log(s), 0.0}) ==
        doctest::Approx(exact).epsilon(1e-12));
}

TEST_CASE("bayes: the emulators' uncertainty is integrated out as the double integral says") {
  const std::vector<double> y = {9.1, 10.4, 11.8, 8.7, 10.2, 9.9, 12.3, 7.9};
  const auto d = uq::bayes::DataSummary::of(y);
  const double mh = 10.6, vm = 0.4, gh = std::log(1.1), vg = 0.09;
  // Brute force: ∫∫ Π N(y_i; m, e^{2g}) N(m; mh, vm) N(g; gh, vg) dm dg on a fine grid (±8 sd),
  // midpoint rule; the integrand is smooth, so 1e-6 relative in the likelihood.
  const int k = 1601;
  const double m0 = mh - 8.0 * std::sqrt(vm), dm = 16.0 * std::sqrt(vm) / k;
  const double g0 = gh - 8.0 * std::sqrt(vg), dg = 16.0 * std::sqrt(vg) / k;
  double sum = 0.0;
  for (int a = 0; a < k; ++a) {
    const double mm = m0 + (a + 0.5) * dm;
    for (int b = 0; b < k; ++b) {
      const double g = g0 + (b + 0.5) * dg;
      double l = bayes_normal_logpdf(mm, mh, std::sqrt(vm)) + bayes_normal_logpdf(g, gh, std::sqrt(vg));
      for (double v : y) l += bayes_normal_logpdf(v, mm, std::exp(g));
      sum += std::exp(l) * dm * dg;
    }
  }
  CHECK(uq::bayes::emulated_normal_loglik(d, {mh, vm}, {gh, vg}) ==
        doctest::Approx(std::log(sum)).epsilon(1e-6));
}

TEST_CASE("bayes: the paired (multivariate) likelihood is the bivariate normal's, and integrates its means") {
  const std::vector<std::vector<double>> y = {{9.1, 10.4, 11.8, 8.7, 10.2, 9.9},
                                              {1.2, 1.5, 1.9, 1.1, 1.4, 1.6}};
  const auto d = uq::bayes::PairedData::of(y);
  const double m0 = 10.0, m1 = 1.45, s0 = 1.2, s1 = 0.3, rho = 0.7;
  // Exact: Σ_i ln N₂(y_i; m, Σ), Σ = [[s0², ρ s0 s1], [ρ s0 s1, s1²]] (1e-12 relative).
  const auto bivariate = [&](double a, double b, double ma, double mb) {
    const double za = (a - ma) / s0, zb = (b - mb) / s1,
                 q = (za * za - 2 * rho * za * zb + zb * zb) / (1 - rho * rho);
    return -std::log(2 * M_PI * s0 * s1 * std::sqrt(1 - rho * rho)) - 0.5 * q;
  };
  double exact = 0.0;
  for (std::size_t i = 0; i < y[0].size(); ++i) exact += bivariate(y[0][i], y[1][i], m0, m1);
  Eigen::MatrixXd r(2, 2);
  r << 1, rho, rho, 1;
  const std::vector<uq::bayes::Emulated> g = {{std::log(s0), 0.0}, {std::log(s1), 0.0}};
  CHECK(uq::bayes::emulated_mvn_loglik(d, {{m0, 0.0}, {m1, 0.0}}, g, r) ==
        doctest::Approx(exact).epsilon(1e-12));
  // One output: the univariate form.
  const auto d1 = uq::bayes::PairedData::of({y[0]});
  Eigen::MatrixXd one = Eigen::MatrixXd::Identity(1, 1);
  CHECK(uq::bayes::emulated_mvn_loglik(d1, {{m0, 0.3}}, {{std::log(s0), 0.05}}, one) ==
        doctest::Approx(uq::bayes::emulated_normal_loglik(uq::bayes::DataSummary::of(y[0]), {m0, 0.3},
                                                          {std::log(s0), 0.05}))
            .epsilon(1e-12));
  // Means uncertain (v_m = 0.2, 0.01): ∫∫ Π N₂(y_i; m, Σ) N(m0'; m0, 0.2) N(m1'; m1, 0.01) on a
  // 801² midpoint grid over ±8 sd (1e-6 relative).
  const int k = 801;
  const double va = 0.2, vb = 0.01, da = 16 * std::sqrt(va) / k, db = 16 * std::sqrt(vb) / k;
  double sum = 0.0;
  for (int a = 0; a < k; ++a) {
    const double ma = m0 - 8 * std::sqrt(va) + (a + 0.5) * da;
    for (int b = 0; b < k; ++b) {
      const double mb = m1 - 8 * std::sqrt(vb) + (b + 0.5) * db;
      double l = bayes_normal_logpdf(ma, m0, std::sqrt(va)) + bayes_normal_logpdf(mb, m1, std::sqrt(vb));
      for (std::size_t i = 0; i < y[0].size(); ++i) l += bivariate(y[0][i], y[1][i], ma, mb);
      sum += std::exp(l) * da * db;
    }
  }
  CHECK(uq::bayes::emulated_mvn_loglik(d, {{m0, va}, {m1, vb}}, g, r) ==
        doctest::Approx(std::log(sum)).epsilon(1e-6));
  // Uncorrelated outputs with uncertain spreads: the product of the univariate likelihoods, the
  // 12 × 12 tensor rule against 20 nodes each: within 1e-4 in the log-likelihood (a likelihood
  // ratio of 1.0001; the 7 × 7 rule was 1.4e-3 off).
  const std::vector<uq::bayes::Emulated> gu = {{std::log(s0), 0.04}, {std::log(s1), 0.09}};
  const double product =
      uq::bayes::emulated_normal_loglik(uq::bayes::DataSummary::of(y[0]), {m0, 0.1}, gu[0]) +
      uq::bayes::emulated_normal_loglik(uq::bayes::DataSummary::of(y[1]), {m1, 0.001}, gu[1]);
  CHECK(uq::bayes::emulated_mvn_loglik(d, {{m0, 0.1}, {m1, 0.001}}, gu, Eigen::MatrixXd::Identity(2, 2)) ==
        doctest::Approx(product).epsilon(1e-4 / std::abs(product)));
  // An emulated correlation matrix that is not positive definite still gives a finite value.
  Eigen::MatrixXd bad(3, 3);
  bad << 1, 0.99, -0.99, 0.99, 1, 0.99, -0.99, 0.99, 1;
  const auto d3 = uq::bayes::PairedData::of({y[0], y[1], y[0]});
  CHECK(std::isfinite(
      uq::bayes::emulated_mvn_loglik(d3, {{m0, 0.1}, {m1, 0.01}, {m0, 0.1}}, {gu[0], gu[1], gu[0]}, bad)));
}

TEST_CASE("bayes: the likelihood stays finite at extreme moments (many data, tiny or huge spreads)") {
  std::vector<double> y;
  for (int i = 0; i < 500; ++i) y.push_back(1e6 + 1e3 * std::sin(i));
  const auto d = uq::bayes::DataSummary::of(y);
  for (const double g : {std::log(1e-3), std::log(1e3), std::log(1e9)}) {
    for (const double vg : {0.0, 1e-8, 4.0}) {
      CHECK(std::isfinite(uq::bayes::emulated_normal_loglik(d, {1e6, 1e6}, {g, vg})));
    }
  }
}

TEST_CASE("bayes: the maximin Latin hypercube has one point per stratum, and the subset keeps off the design") {
  const auto x = uq::maximin_lhs(12, 3, 4);
  REQUIRE(x.size() == 12);
  for (std::size_t j = 0; j < 3; ++j) {
    std::set<int> strata;
    for (const auto& p : x) strata.insert(static_cast<int>(std::floor(p[j] * 12.0)));
    CHECK(strata.size() == 12);
  }
  const std::vector<std::vector<double>> candidates = {
      {0.1, 0.1}, {0.11, 0.1}, {0.9, 0.9}, {0.5, 0.5}, {0.12, 0.11}};
  const std::vector<std::vector<double>> existing = {{0.5, 0.5}};
  const auto chosen = uq::maximin_subset(candidates, existing, 2);
  REQUIRE(chosen.size() == 2);
  // Farthest from (0.5, 0.5) first, then the far corner's opposite: never the design point itself.
  CHECK(chosen[0] == std::vector<double>{0.1, 0.1});
  CHECK(chosen[1] == std::vector<double>{0.9, 0.9});
}

TEST_CASE("bayes: bad /bayesian sections are refused at their JSON paths") {
  const auto dir = test::fresh_dir("bayes_refused");
  json base = test::bayes_probe_study(dir / "s", 10, 1, 10.0, 0.2, 0.2);
  base["bayesian"] = {
      {"parameters", {{{"pointer", "/fields/strength/marginal/cov"}, {"lower", 0.05}, {"upper", 0.5}}}},
      {"data", {{{"output", "strength_mean"}, {"values", {9.0, 10.0, 11.0}}}}}};
  CHECK_NOTHROW((void)uq::build_study(base, test::app_registry()));
  json bad = base;
  bad["bayesian"]["data"][0]["output"] = "strength_maen";
  CHECK(test::study_refused_at(bad, "/bayesian/data/0/output"));
  bad = base;
  bad["bayesian"]["parameters"][0]["upper"] = 0.01;
  CHECK(test::study_refused_at(bad, "/bayesian/parameters/0/upper"));
  bad = base;
  bad["bayesian"]["parameters"][0]["pointer"] = "/fields/strength/marginal/kov";
  CHECK(test::study_refused_at(bad, "/bayesian/parameters/0/pointer"));
  bad = base;
  bad["bayesian"]["data"][0]["family"] = "lognormal";
  bad["bayesian"]["data"][0]["values"] = {1.0, -2.0};
  CHECK(test::study_refused_at(bad, "/bayesian/data/0/values/1"));
  bad = base;
  bad["sampler"]["samples"] = 3;
  CHECK(test::study_refused_at(bad, "/sampler/samples"));
  bad = base;
  bad.erase("fields");
  bad["bayesian"]["parameters"][0]["pointer"] = "/model/upper/0";
  CHECK(test::study_refused_at(bad, "/bayesian"));
}

TEST_CASE("bayes: a killed calibration resumes to the same posterior, and another study is refused") {
  const auto dir = test::fresh_dir("bayes_resume");
  json whole = test::bayes_recovery_study(dir / "whole", 20, 1001);
  test::bayes_small_design(whole);
  const uq::BayesianResult a = test::bayes_calibrate(whole);
  REQUIRE(a.summary["status"] == "finished");
  // The same calibration killed in round 1 after four of its six points: their studies and the
  // round's design are on disk, nothing after them.
  json killed = whole;
  killed["output"]["dir"] = (dir / "killed" / "calibration").string();
  std::filesystem::create_directories(dir / "killed");
  std::filesystem::copy(dir / "whole" / "calibration", dir / "killed" / "calibration",
                        std::filesystem::copy_options::recursive);
  std::filesystem::remove(dir / "killed" / "calibration" / "bayesian.json");
  std::filesystem::remove(dir / "killed" / "calibration" / "posterior.csv");
  for (int k = 4; k < 6; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "point_%03d", k);
    std::filesystem::remove_all(dir / "killed" / "calibration" / "round_1" / name);
  }
  CHECK_THROWS_AS((void)test::bayes_calibrate(killed), uq::OutputDirError);  // not without --resume
  const uq::BayesianResult b = test::bayes_calibrate(killed, true);
  CHECK(test::read_text(dir / "killed" / "calibration" / "posterior.csv") ==
        test::read_text(dir / "whole" / "calibration" / "posterior.csv"));
  CHECK(b.summary["posterior"] == a.summary["posterior"]);
  json other = killed;
  other["bayesian"]["mcmc"]["steps"] = 3000;  // the study used 2000
  CHECK_THROWS_AS((void)test::bayes_calibrate(other, true), uq::OutputDirError);
}

TEST_CASE("bayes: the check run and the predictive test the posterior against the data") {
  const auto dir = test::fresh_dir("bayes_check");
  json study = test::bayes_recovery_study(dir, 20, 1003);
  test::bayes_small_design(study);
  study["bayesian"]["check"] = true;
  const uq::BayesianResult r = test::bayes_calibrate(study);
  REQUIRE(r.summary["status"] == "finished");
  const json& check = r.summary["check"];
  // Data and check are realizations of the same field (the truth and the posterior median):
  // neither test may reject at 1 %, and the check ran the study's 30 realizations.
  for (const char* output : {"strength_mean", "strength_std"}) {
    INFO(output);
    CHECK(check["outputs"][output]["n"] == 30);
    CHECK(check["outputs"][output]["ks_two_sample"]["p_value"].get<double>() > 0.01);
    CHECK(r.summary["predictive"][output]["ks"]["p_value"].get<double>() > 0.01);
    CHECK(r.summary["predictive"][output]["ad"]["p_value"].get<double>() > 0.01);
    const json& p = r.summary["predictive"][output];
    CHECK(p["lower"].get<double>() < p["median"].get<double>());
    CHECK(p["median"].get<double>() < p["upper"].get<double>());
  }
  // The check used a seed no design point did (the study's + 1 + the number of points).
  CHECK(check["seed"] == 7 + 1 + r.summary["design_points"].get<int>());
  // Data far from anything the priors allow (a mean of 40 against priors up to 20): the
  // predictive tests reject.
  json far = test::bayes_recovery_study(dir / "far", 20, 1004);
  test::bayes_small_design(far);
  for (auto& v : far["bayesian"]["data"][0]["values"]) v = 4.0 * v.get<double>();
  const uq::BayesianResult f = test::bayes_calibrate(far);
  CHECK(f.summary["predictive"]["strength_mean"]["ks"]["p_value"].get<double>() < 0.01);
}

TEST_CASE("bayes: the two-sample Kolmogorov-Smirnov test has its D, its size and power") {
  // Disjoint samples: D = 1; interleaved {1,3,5} against {2,4,6}: D = 1/3.
  CHECK(uq::bayes::ks_two_sample({1, 2, 3}, {4, 5, 6}).statistic == doctest::Approx(1.0));
  CHECK(uq::bayes::ks_two_sample({1, 3, 5}, {2, 4, 6}).statistic == doctest::Approx(1.0 / 3.0));
  CHECK_THROWS_AS(uq::bayes::ks_two_sample({1.0}, {2.0, 3.0}), std::invalid_argument);
  // Under the null (both N(0, 1), n 20 and 30, 2000 replicates) the share of p < 0.05 is at most
  // 0.05 + 0.015: the asymptotic p of discrete statistics is conservative at these sizes, so the
  // lower side is 0.02. Against a shift of one sd the test rejects more often than not (> 0.8).
  std::mt19937_64 rng(17);
  std::normal_distribution<double> z(0.0, 1.0);
  int null_rejected = 0, shift_rejected = 0;
  for (int r = 0; r < 2000; ++r) {
    std::vector<double> a(20), b(30), c(30);
    for (double& v : a) v = z(rng);
    for (double& v : b) v = z(rng);
    for (double& v : c) v = z(rng) + 1.0;
    null_rejected += uq::bayes::ks_two_sample(a, b).p_value < 0.05 ? 1 : 0;
    shift_rejected += uq::bayes::ks_two_sample(a, c).p_value < 0.05 ? 1 : 0;
  }
  CHECK(null_rejected / 2000.0 <= 0.065);
  CHECK(null_rejected / 2000.0 >= 0.02);
  CHECK(shift_rejected / 2000.0 > 0.8);
}
