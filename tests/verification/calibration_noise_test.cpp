// Noise-aware calibration (issue 40): /calibration/sample is a stated choice, /calibration/pool
// scores the targets on K members' samples pooled with the noise of the member means, and the
// equivalence stop rule refuses to call a target met that the noise cannot confirm.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <gsl/gsl_cdf.h>

#include "apps/components.hpp"
#include "tests/study_support.hpp"
#include "tests/support.hpp"
#include "uq/calibration/calibration.hpp"
#include "uq/run/runner.hpp"
#include "uq/study/study.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

/// analytic.linear (y = a + 1.5 x1 - 2 x2, x1 ~ N(1, 2²), x2 ~ U(0, 3): E y = a - 1.5, sd y = sqrt 12)
/// calibrated in its intercept a to a mean y of 1, over a pool of three seeds of `samples` each.
json pooled_linear(const std::filesystem::path& out, std::size_t samples, double tolerance) {
  json study = test::linear_study(samples, out, 5);
  study["calibration"] = {{"sample", "realizations"},
                          {"parameters", {{{"pointer", "/model/intercept"}, {"lower", -10.0}, {"upper", 10.0}}}},
                          {"targets", {{{"output", "y"}, {"value", 1.0}, {"tolerance", tolerance}, {"error", "relative"}}}},
                          {"pool", {{{"/seed", 1}}, {{"/seed", 2}}, {{"/seed", 3}}}},
                          {"method", {{"type", "cobyla"}, {"xtol", 1e-9}}},
                          {"max_evaluations", 40}};
  return study;
}

uq::CalibrationResult calibrate_quietly(const json& document) {
  const uq::Study study = uq::build_study(document, test::app_registry());
  return uq::run_calibration(study, test::app_registry(), uq::CalibrationOptions{});
}

json first_evaluation(const std::filesystem::path& out) {
  std::ifstream in(out / "calibration.jsonl");
  std::string header, line;
  std::getline(in, header);
  std::getline(in, line);
  return json::parse(line);
}

}  // namespace

TEST_CASE("calibration pool: each evaluation's mean pools the members' samples, its noise is the member means' standard error") {
  const auto dir = test::fresh_dir("calibration-pool");
  const auto result = calibrate_quietly(pooled_linear(dir / "out", 40, 0.5));
  // The journaled mean of evaluation 0 against the three member runs' own summaries.
  double n = 0, sum = 0;
  std::vector<double> means;
  for (int k = 0; k < 3; ++k) {
    std::ifstream in(dir / "out" / "eval_000" / ("pool_" + std::to_string(k)) / "summary.json");
    const json y = json::parse(in)["outputs"]["y"];
    n += y["n"].get<double>();
    sum += y["n"].get<double>() * y["mean"].get<double>();
    means.push_back(y["mean"].get<double>());
  }
  REQUIRE(n == 120.0);
  const double mean = (means[0] + means[1] + means[2]) / 3.0;
  double ss = 0;
  for (double m : means) ss += (m - mean) * (m - mean);
  const json e0 = first_evaluation(dir / "out");
  CHECK(e0["y"][0].get<double>() == doctest::Approx(sum / n).epsilon(1e-12));
  CHECK(e0["se"][0].get<double>() == doctest::Approx(std::sqrt(ss / 2.0) / std::sqrt(3.0)).epsilon(1e-12));
  CHECK(e0["dof"][0].get<double>() == 2.0);
  CHECK(e0["used"][0].get<double>() == 120.0);
  // The verdict is the equivalence rule on the best evaluation's own numbers.
  const json& row = result.summary["best"]["targets"][0];
  const double margin = gsl_cdf_tdist_Pinv(0.95, 2.0) * row["noise_se"].get<double>();
  CHECK(row["margin_90"].get<double>() == doctest::Approx(margin).epsilon(1e-12));
  const double miss = std::abs(row["achieved"].get<double>() - 1.0);
  CHECK(row["met"].get<bool>() == (miss + margin <= 0.5));
  CHECK(result.summary["pool_members"].get<int>() == 3);
  CHECK(result.summary["stop_rule"] == "equivalence");
}

TEST_CASE("calibration pool: a tolerance below the noise is flagged and never met, though the point estimate meets it") {
  // The intercept moves the pooled mean one for one, so cobyla puts the point estimate within
  // 1e-3 of the target; the standard error of a mean of 3 x 40 samples (sqrt 12 / sqrt 120 = 0.32
  // in theory) is far above it. 'equivalence' must say so and not converge; 'point' converges.
  const auto dir = test::fresh_dir("calibration-pool-flag");
  const auto strict = calibrate_quietly(pooled_linear(dir / "strict", 40, 1e-3));
  CHECK_FALSE(strict.converged);
  CHECK(strict.summary["best"]["targets"][0]["within_tolerance"].get<bool>());
  CHECK_FALSE(strict.summary["best"]["targets"][0]["met"].get<bool>());
  REQUIRE(strict.summary["noise_flags"].size() == 1);
  CHECK(strict.summary["noise_flags"][0].get<std::string>().find("tighter than its noise") != std::string::npos);
  json point = pooled_linear(dir / "point", 40, 1e-3);
  point["calibration"]["stop"] = "point";
  const auto loose = calibrate_quietly(point);
  CHECK(loose.converged);
  CHECK(loose.summary["best"]["targets"][0]["met"].get<bool>());
}

TEST_CASE("calibration: what is calibrated, the pool and the start are checked by their JSON paths") {
  const auto dir = test::fresh_dir("calibration-sample-checks");
  const json good = pooled_linear(dir / "out", 10, 0.1);
  CHECK_NOTHROW((void)uq::build_study(good, test::app_registry()));
  json missing = good;
  missing["calibration"].erase("sample");
  CHECK(test::study_refused_at(missing, "/calibration/sample"));
  json uniform = good;
  uniform["calibration"]["sample"] = "uniform";  // the study has input distributions
  CHECK(test::study_refused_at(uniform, "/calibration/sample"));
  json fixed = good;
  fixed["parameters"] = json::object();
  fixed["model"]["coefficients"] = json::object();
  CHECK(test::study_refused_at(fixed, "/calibration/sample"));  // 'realizations' of nothing random
  json single = good;
  single["sampler"]["samples"] = 1;
  CHECK(test::study_refused_at(single, "/sampler/samples"));
  json empty_member = good;
  empty_member["calibration"]["pool"][1] = json::object();
  CHECK(test::study_refused_at(empty_member, "/calibration/pool/1"));
  json calibrated_member = good;
  calibrated_member["calibration"]["pool"][0] = {{"/model/intercept", 2.0}};
  CHECK(test::study_refused_at(calibrated_member, "/calibration/pool/0/~1model~1intercept"));
  json median = good;
  median["calibration"]["targets"][0]["statistic"] = "p50";
  CHECK(test::study_refused_at(median, "/calibration/targets/0/statistic"));
  json replicate = good;
  replicate["calibration"]["uncertainty"] = {{"replicates", {{{"/seed", 9}}}}};
  CHECK(test::study_refused_at(replicate, "/calibration/uncertainty/replicates/0/~1seed"));
  json outside = good;
  outside["model"]["intercept"] = 20.0;  // outside [-10, 10], no start given
  CHECK(test::study_refused_at(outside, "/calibration/parameters/0/start"));
}

TEST_CASE("calibration pool: the member prediction interval covers a fresh member's mean 95 % of the time") {
  // 30 calibrations of the intercept, each over a pool of 4 seeds of 10 samples; at the best
  // evaluation the 95 % prediction interval of one more member's mean, then that member run for
  // real (a fifth seed, the calibrated study). Member means are i.i.d. N(a - 1.5, 12 / 10), so the
  // t interval covers with probability 0.95: 25 or more of 30 with probability 0.997. Its median
  // half-width is near t_0.975(3) sqrt(1.2) sqrt(1 + 1/4) x 0.89 (the median of s / sigma with 3
  // degrees of freedom) = 3.46; a confidence interval of the mean (1.5) or one from the samples'
  // own spread (12) would fail the band.
  const auto dir = test::fresh_dir("calibration-pool-coverage");
  int covered = 0;
  std::vector<double> halves;
  for (int r = 0; r < 30; ++r) {
    CAPTURE(r);
    const auto out = dir / ("cal_" + std::to_string(r));
    json study = pooled_linear(out, 10, 0.5);
    study["calibration"]["pool"] = json::array();
    for (int k = 0; k < 4; ++k) study["calibration"]["pool"].push_back({{"/seed", 100 * r + k}});
    study["calibration"]["max_evaluations"] = 2;
    const auto result = calibrate_quietly(study);
    const json& interval = result.summary["best"]["targets"][0]["member_prediction_95"];
    REQUIRE(interval.size() == 2);
    halves.push_back(0.5 * (interval[1].get<double>() - interval[0].get<double>()));
    std::ifstream in(out / "calibrated_study.json");
    json fresh = json::parse(in);
    fresh["seed"] = 100 * r + 50;
    fresh["output"]["dir"] = (out / "fresh").string();
    uq::Study s = uq::build_study(fresh, test::app_registry());
    const double y = uq::run_study(s, uq::RunOptions{}).summary["outputs"]["y"]["mean"].get<double>();
    covered += y >= interval[0].get<double>() && y <= interval[1].get<double>() ? 1 : 0;
  }
  MESSAGE("covered " << covered << " of 30");
  CHECK(covered >= 25);
  std::sort(halves.begin(), halves.end());
  const double median = 0.5 * (halves[14] + halves[15]);
  MESSAGE("median half-width " << median);
  CHECK(median > 2.5);
  CHECK(median < 4.5);
}

TEST_CASE("calibration pool: the parameter intervals come from the member means, and a fresh member's own value falls in its interval") {
  // y = a - 1.5 + noise: the intercept a moves the pooled mean one for one (the Jacobian is 1 in
  // a, 20 in its scaled coordinate), so the pooled mean's interval for a has the std of the K = 4
  // member means over √K, and one fresh member's own a (the value its mean alone would be
  // calibrated to: 1 minus its mean at a = 0) has std s_m √(1 + 1/K) — both exactly so, from the
  // journaled member means. The member interval covers the fresh member's a with probability
  // 0.95: 25 or more of 30 with probability 0.997; the pooled mean's interval (√5 = 2.2 times
  // narrower) would not.
  const auto dir = test::fresh_dir("calibration-pool-parameters");
  int covered = 0, covered_by_mean_interval = 0;
  for (int r = 0; r < 30; ++r) {
    CAPTURE(r);
    const auto out = dir / ("cal_" + std::to_string(r));
    json study = pooled_linear(out, 10, 0.5);
    study["calibration"]["pool"] = json::array();
    for (int k = 0; k < 4; ++k) study["calibration"]["pool"].push_back({{"/seed", 100 * r + k}});
    study["calibration"]["max_evaluations"] = 2;
    study["calibration"]["uncertainty"] = json::object();
    const auto result = calibrate_quietly(study);
    const json& pool = result.summary["uncertainty"]["pool"];
    REQUIRE(pool["members"] == 4);
    const json& mean_a = pool["parameters"]["/model/intercept"];
    const json& member_a = pool["member_parameters"]["/model/intercept"];
    // Without replicates the pool's interval is the one reported for the parameter.
    CHECK(result.summary["uncertainty"]["parameters"]["/model/intercept"] == mean_a);
    if (r == 0) {
      const std::size_t best = result.summary["best"]["evaluation"].get<std::size_t>();
      std::ifstream in(out / "calibration.jsonl");
      std::string line;
      std::getline(in, line);
      std::vector<double> means;
      while (std::getline(in, line)) {
        const json e = json::parse(line);
        if (e["k"].get<std::size_t>() == best) means = e["members"][0].get<std::vector<double>>();
      }
      REQUIRE(means.size() == 4);
      double m = 0.0, ss = 0.0;
      for (double v : means) m += v / 4.0;
      for (double v : means) ss += (v - m) * (v - m);
      const double s_m = std::sqrt(ss / 3.0);
      CHECK(mean_a["std"].get<double>() == doctest::Approx(s_m / 2.0).epsilon(1e-6));
      CHECK(member_a["std"].get<double>() == doctest::Approx(s_m * std::sqrt(1.25)).epsilon(1e-6));
    }
    json fresh = study;
    fresh.erase("calibration");
    fresh["model"]["intercept"] = 0.0;
    fresh["seed"] = 100 * r + 50;
    fresh["output"]["dir"] = (out / "fresh").string();
    uq::Study s = uq::build_study(fresh, test::app_registry());
    const double a_own = 1.0 - uq::run_study(s, uq::RunOptions{}).summary["outputs"]["y"]["mean"].get<double>();
    covered += a_own >= member_a["lower_95"].get<double>() && a_own <= member_a["upper_95"].get<double>() ? 1 : 0;
    covered_by_mean_interval += a_own >= mean_a["lower_95"].get<double>() && a_own <= mean_a["upper_95"].get<double>() ? 1 : 0;
  }
  MESSAGE("member interval covered " << covered << " of 30, the pooled mean's " << covered_by_mean_interval);
  CHECK(covered >= 25);
  CHECK(covered_by_mean_interval < covered);
}

TEST_CASE("calibration: the Jacobian's step is reported in each parameter's own terms") {
  // jacobian_step 0.05 of the intercept's linear range [-10, 10] is a step of 1 in the intercept:
  // relative to the calibrated intercept a (near 2.5 for a pooled mean of 1) that is 1 / a.
  const auto dir = test::fresh_dir("calibration-jacobian-step");
  json study = pooled_linear(dir / "out", 10, 0.5);
  study["calibration"]["uncertainty"] = {{"replicates", {{{"/model/coefficients/x2", -2.0}}}}};
  const auto result = calibrate_quietly(study);
  const double a = result.summary["best"]["parameters"]["/model/intercept"].get<double>();
  const json& steps = result.summary["uncertainty"]["jacobian_relative_steps"];
  REQUIRE(steps.contains("/model/intercept"));
  CHECK(steps["/model/intercept"].get<double>() == doctest::Approx(1.0 / a).epsilon(1e-9));
}
