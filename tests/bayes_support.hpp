#pragma once
/// The Bayesian calibration tests' pieces: a lognormal field probed along 1 m (fields.probe), "lab"
/// data made by rdea at a hidden truth, and the calibration of (mean, COV, θ) to them.

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/study_support.hpp"
#include "tests/support.hpp"
#include "uq/bayes/bayesian.hpp"
#include "uq/store/journal.hpp"
#include "uq/run/runner.hpp"
#include "uq/study/study.hpp"

namespace rdea::test {

using nlohmann::json;

/// A lognormal field of mean `mean`, COV `cov` and scale of fluctuation `theta` [m] probed at 40
/// points along 1 m: each realization's spatial mean and spatial std (fields.probe).
inline nlohmann::json bayes_probe_study(const std::filesystem::path& out, std::size_t samples,
                                        std::uint64_t seed, double mean, double cov, double theta) {
  json study =
      model_study("bayes_probe",
                  {{"type", "fields.probe"}, {"lower", {0, 0, 0}}, {"upper", {1, 0, 0}}, {"n", {40, 1, 1}}},
                  out, samples);
  study["seed"] = seed;
  study["fields"] = {{"strength",
                      {{"kernel", {{"type", "squared_exponential"}, {"theta", theta}}},
                       {"generator", {{"type", "cholesky"}}},
                       {"marginal", {{"type", "lognormal"}, {"mean", mean}, {"cov", cov}}}}}};
  return study;
}

/// Runs `study` and returns, per output named, its values over the done samples.
inline std::map<std::string, std::vector<double>> bayes_output_values(
    const json& study, const std::vector<std::string>& outputs) {
  const uq::RunResult r = run_quietly(study);
  const uq::Study s = uq::build_study(study, app_registry());
  const auto names = s.model->scalar_names();
  const auto records = uq::Journal::read(r.dir / "journal.jsonl").records;
  std::map<std::string, std::vector<double>> out;
  for (const std::string& output : outputs) {
    const auto at = static_cast<std::size_t>(std::find(names.begin(), names.end(), output) - names.begin());
    for (const auto& rec : records) {
      if (rec.status == uq::SampleStatus::done) out[output].push_back(rec.scalars.at(at));
    }
  }
  return out;
}

/// The hidden truth of the recovery test.
inline constexpr double kBayesTrueMean = 10.0, kBayesTrueCov = 0.2, kBayesTrueTheta = 0.2;

/// A Bayesian calibration of (mean, COV, θ) to `n` "lab" values of the spatial mean and spatial
/// std made at the truth with seed `data_seed`.
inline nlohmann::json bayes_recovery_study(const std::filesystem::path& dir, std::size_t n,
                                           std::uint64_t data_seed) {
  auto lab = bayes_output_values(
      bayes_probe_study(dir / "lab", n, data_seed, kBayesTrueMean, kBayesTrueCov, kBayesTrueTheta),
      {"strength_mean", "strength_std"});
  json study = bayes_probe_study(dir / "calibration", 30, 7, 12.0, 0.3, 0.3);
  study["bayesian"] = {
      {"parameters",
       {{{"pointer", "/fields/strength/marginal/mean"}, {"lower", 5.0}, {"upper", 20.0}, {"scale", "log"}},
        {{"pointer", "/fields/strength/marginal/cov"}, {"lower", 0.05}, {"upper", 0.5}},
        {{"pointer", "/fields/strength/kernel/theta"}, {"lower", 0.05}, {"upper", 1.0}, {"scale", "log"}}}},
      {"data",
       {{{"output", "strength_mean"}, {"values", lab["strength_mean"]}, {"family", "lognormal"}},
        {{"output", "strength_std"}, {"values", lab["strength_std"]}, {"family", "lognormal"}}}},
      {"paired", true},
      {"design", {{"points", 30}, {"rounds", 3}, {"refine_points", 15}}},
      {"mcmc", {{"chains", 4}, {"steps", 4000}}},
      {"check", false}};
  return study;
}

inline uq::BayesianResult bayes_calibrate(const json& document, bool resume = false) {
  const uq::Study study = uq::build_study(document, app_registry());
  uq::CalibrationOptions o;
  o.resume = resume;
  return uq::run_bayesian(study, app_registry(), o);
}

/// A smaller design for the tests that check the run's plumbing, not its statistics (they also run
/// under the sanitizers): 12 + 6 points in 2 rounds, 2,000 MCMC steps per chain.
inline void bayes_small_design(json& study) {
  study["bayesian"]["design"] = {{"points", 12}, {"rounds", 2}, {"refine_points", 6}};
  study["bayesian"]["mcmc"]["steps"] = 2000;
}

}  // namespace rdea::test
