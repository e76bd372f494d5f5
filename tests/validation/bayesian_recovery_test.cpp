// Bayesian calibration's recovery test with power (issue 40 item 4): data made by rdea itself at
// a hidden random field (mean 10, COV 0.2, θ 0.2 m of a lognormal field along 1 m, fields.probe),
// paired per specimen (each realization's spatial mean and spatial std); the 90 % credible
// intervals must cover the truth at about their rate over 24 data sets and shrink as the data grow.
// Release only (≈ 80 s): the sanitizer runs take the verification label's smaller cases.
#include <doctest/doctest.h>

#include <map>
#include <string>
#include <vector>

#include "tests/bayes_support.hpp"

using namespace rdea;
using nlohmann::json;

TEST_CASE(
    "bayes recovery: 90 % credible intervals of a field's mean, COV and theta cover the truth and shrink "
    "with data") {
  const auto dir = test::fresh_dir("bayes_recovery");
  const std::map<std::string, double> truth = {{"/fields/strength/marginal/mean", test::kBayesTrueMean},
                                               {"/fields/strength/marginal/cov", test::kBayesTrueCov},
                                               {"/fields/strength/kernel/theta", test::kBayesTrueTheta}};
  std::map<std::string, int> covered;
  std::map<std::string, std::vector<double>> width_20, width_160;
  const auto calibrate_and_score = [&](std::size_t n, std::uint64_t data_seed,
                                       std::map<std::string, std::vector<double>>& widths) {
    const auto r = test::bayes_calibrate(test::bayes_recovery_study(
        dir / ("n" + std::to_string(n) + "_" + std::to_string(data_seed)), n, data_seed));
    REQUIRE(r.summary["status"] == "finished");
    for (const auto& entry : truth) {
      const std::string pointer = entry.first;  // named copies: doctest's INFO is a lambda (clang)
      const json& p = r.summary["posterior"]["parameters"][pointer];
      INFO(pointer << " n " << n << " seed " << data_seed << ": [" << p["lower"] << ", " << p["upper"]
                   << "]");
      CHECK(p["rhat"].get<double>() < 1.05);
      if (n == 20 && p["lower"].get<double>() <= entry.second && p["upper"].get<double>() >= entry.second)
        ++covered[pointer];
      widths[pointer].push_back(p["upper"].get<double>() - p["lower"].get<double>());
    }
  };
  for (std::uint64_t seed = 1; seed <= 24; ++seed) calibrate_and_score(20, 1000 + seed, width_20);
  for (std::uint64_t seed = 1; seed <= 2; ++seed) calibrate_and_score(160, 2000 + seed, width_160);
  const auto mean_of = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  for (const auto& entry : truth) {
    const std::string pointer = entry.first;
    INFO(pointer << ": covered " << covered[pointer] << " of 24; mean width " << mean_of(width_20[pointer])
                 << " at n 20, " << mean_of(width_160[pointer]) << " at n 160");
    // A right 90 % interval covers 19 or more of 24 with probability 0.97 (binomial), one that
    // covers 60 % with probability 0.04. θ's intervals cover about 80 % (32 of 40 data sets with
    // 8,000 MCMC steps, 34 with 4,000; 34 with 120 realizations per design point), missing
    // high: the synthetic likelihood's normal form for the skewed spatial std of a long-θ field
    // (docs/calibration.md). θ is held to 17 of 24: passed at 80 % with probability 0.91, at 50 %
    // with 0.03.
    CHECK(covered[pointer] >= (pointer == "/fields/strength/kernel/theta" ? 17 : 19));
    // 8 times the data: 1/√8 = 0.35 of the width for a flat prior and exact emulators; the
    // emulators' own error (30 realizations per design point) keeps some: at most 0.7.
    CHECK(mean_of(width_160[pointer]) < 0.7 * mean_of(width_20[pointer]));
  }
}

TEST_CASE("bayes recovery with the sparse-PCE emulator: its credible intervals cover the truth as kriging's do") {
  // The same data sets as above (n = 20, seeds 1001-1012) calibrated through /bayesian/emulator
  // 'pce'. The mean and COV enter the field's moments smoothly, so a degree ≤ 6 chaos of the 60
  // design points emulates them; its one error variance (the leave-one-out residual less the
  // realizations' noise) stands in for kriging's local variance. A right 90 % interval covers 10 or
  // more of 12 with probability 0.89, one covering 60 % with probability 0.08. θ: on these 12 data
  // sets kriging's intervals covered 9 and the PCE's 7 (measured; the PCE's constant variance is
  // too small away from the design points), so θ is held to 6 of 12 (at 80 % passed with
  // probability 0.996) — a floor, not a claim of calibration.
  const auto dir = test::fresh_dir("bayes_recovery_pce");
  const std::map<std::string, double> truth = {{"/fields/strength/marginal/mean", test::kBayesTrueMean},
                                               {"/fields/strength/marginal/cov", test::kBayesTrueCov},
                                               {"/fields/strength/kernel/theta", test::kBayesTrueTheta}};
  std::map<std::string, int> covered;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    json study = test::bayes_recovery_study(dir / ("s" + std::to_string(seed)), 20, 1000 + seed);
    study["bayesian"]["emulator"] = "pce";
    const auto r = test::bayes_calibrate(study);
    REQUIRE(r.summary["status"] == "finished");
    for (const auto& entry : truth) {
      const std::string pointer = entry.first;
      const json& p = r.summary["posterior"]["parameters"][pointer];
      MESSAGE("pce " << pointer << " seed " << seed << ": [" << p["lower"] << ", " << p["upper"] << "] median "
                     << p["median"]);
      if (p["lower"].get<double>() <= entry.second && p["upper"].get<double>() >= entry.second) ++covered[pointer];
    }
    CHECK(r.summary["emulators"]["strength_mean"]["mean"]["type"] == "pce");
  }
  for (const auto& entry : truth) {
    const std::string pointer = entry.first;
    INFO(pointer << ": covered " << covered[pointer] << " of 12");
    CHECK(covered[pointer] >= (pointer == "/fields/strength/kernel/theta" ? 6 : 10));
  }
}
