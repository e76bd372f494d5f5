#include <doctest/doctest.h>

#include <cmath>

#include "apps/components.hpp"
#include "tests/support.hpp"
#include "uq/run/runner.hpp"
#include "uq/statistics/descriptive.hpp"
#include "uq/statistics/moments_statistic.hpp"

using namespace rdea;
using nlohmann::json;

namespace {
uq::RunResult run(const json& study_json) {
  static const auto registry = app::make_registry();
  uq::Study study = uq::build_study(study_json, registry);
  return uq::run_study(study, uq::RunOptions::quiet());
}
}  // namespace

TEST_CASE("analytic.linear through the whole pipeline: mean and variance equal the closed form within CLT bounds") {
  // y = 0.5 + 1.5 x1 − 2 x2, x1 ~ N(1, 2²), x2 ~ U(0, 3):
  // E[y] = 0.5 + 1.5·1 − 2·1.5 = −1;  Var[y] = 1.5²·4 + 2²·9/12 = 9 + 3 = 12.
  const double mean = -1.0, variance = 12.0;
  // Fourth central moment of y (independent terms): μ4 = Σ μ4ᵢ + 6 Σ_{i<j} σᵢ² σⱼ²,
  // with μ4 = 3σ⁴ for the normal term (σ² = 9) and (b−a)⁴/80 for the uniform one (6⁴/80 = 16.2).
  const double mu4 = 3 * 81.0 + 16.2 + 6 * 9.0 * 3.0;
  const std::size_t n = 4000;
  const auto dir = test::fresh_dir("analytic-clt");
  json study = test::linear_study(n, dir / "out", 777);
  study["statistics"] = json::array({{{"type", "moments"}, {"level", 0.95}}});
  const auto r = run(study);
  REQUIRE(r.n_done == n);
  const auto& y = r.summary["outputs"]["y"];
  const double sd_mean = std::sqrt(variance / n);
  CHECK(std::abs(y["mean"].get<double>() - mean) < 4 * sd_mean);
  // Var(s²) ≈ (μ4 − σ⁴)/n for large n.
  const double s2 = std::pow(y["std"].get<double>(), 2);
  CHECK(std::abs(s2 - variance) < 4 * std::sqrt((mu4 - variance * variance) / n));
  // Inputs are reported too: x1's sample mean within 4σ/√n of 1.
  CHECK(std::abs(r.summary["inputs"]["x1"]["mean"].get<double>() - 1.0) < 4 * 2.0 / std::sqrt(n));
  // The t interval of the mean is there and brackets the estimate.
  const auto ci = y["moments"]["mean_ci"];
  CHECK(ci[0].get<double>() < y["mean"].get<double>());
  CHECK(ci[1].get<double>() > y["mean"].get<double>());
}

TEST_CASE("moments: the 90 % t interval of the mean covers the true mean at its nominal rate") {
  // 400 synthetic normal data sets of size 10; coverage count ~ Binomial(400, 0.9): sd = 6.
  uq::MomentsStatistic stat(0.90);
  uq::Stream stream(5, 0, uq::StreamPurpose::model);
  int covered = 0;
  const int trials = 400;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> x(10);
    for (double& v : x) v = 3.0 + 0.5 * stream.normal();
    const auto ci = stat.moments(x)["mean_ci"];
    if (ci[0].get<double>() <= 3.0 && 3.0 <= ci[1].get<double>()) ++covered;
  }
  CHECK(std::abs(covered - 0.9 * trials) < 4 * std::sqrt(trials * 0.9 * 0.1));
}

TEST_CASE("moments: the chi-square interval of the std covers the true std at its nominal rate") {
  uq::MomentsStatistic stat(uq::MomentsOptions{.level = 0.90, .std_interval = uq::MomentsOptions::StdInterval::chi2});
  uq::Stream stream(6, 0, uq::StreamPurpose::model);
  int covered = 0;
  const int trials = 400;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> x(8);
    for (double& v : x) v = -1.0 + 2.0 * stream.normal();
    const auto ci = stat.moments(x)["std_ci"];
    if (ci[0].get<double>() <= 2.0 && 2.0 <= ci[1].get<double>()) ++covered;
  }
  CHECK(std::abs(covered - 0.9 * trials) < 4 * std::sqrt(trials * 0.9 * 0.1));
}

TEST_CASE("moments: values near 1e308 get their finite std, skewness and kurtosis (their squares overflow)") {
  // 0.75e308 ± 0.25e308: the deviations' squares overflow a double, the std sqrt(4/3) 0.25e308 does
  // not. GSL's two-pass formula gave an infinite std, then a skewness of 0 and a kurtosis of -3.
  const std::vector<double> huge = {1e308, 0.5e308, 1e308, 0.5e308};
  const json m = uq::MomentsStatistic(0.95).moments(huge);
  CHECK(m["mean"].get<double>() == doctest::Approx(0.75e308).epsilon(1e-12));
  CHECK(m["std"].get<double>() == doctest::Approx(std::sqrt(4.0 / 3.0) * 0.25e308).epsilon(1e-12));
  CHECK(m["skewness"].get<double>() == doctest::Approx(0.0));
  // The adjusted excess kurtosis of a two-point sample of n = 4: g2 = m4/m2^2 - 3 = -2, so
  // G2 = ((n + 1) g2 + 6)(n - 1)/((n - 2)(n - 3)) = (-4)(3)/2 = -6.
  CHECK(m["excess_kurtosis"].get<double>() == doctest::Approx(-6.0).epsilon(1e-12));
  CHECK(uq::describe(huge, {})["std"].get<double>() == doctest::Approx(std::sqrt(4.0 / 3.0) * 0.25e308).epsilon(1e-12));
  const std::vector<double> plain = {1.0, 2.0, 4.0, 8.0};
  CHECK(uq::MomentsStatistic(0.95).moments(plain)["skewness"].get<double>() > 0.0);  // right-skewed
}

TEST_CASE("fields.probe: a one-point grid has no FIELD_std output (a spread of one value is not 0)") {
  const auto dir = test::fresh_dir("probe-one-point");
  json study = {{"name", "one_point"},
                {"seed", 3},
                {"sampler", {{"type", "mc"}, {"samples", 20}}},
                {"fields", {{"g", {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.01}}},
                                   {"marginal", {{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}}}}}}},
                {"model", {{"type", "fields.probe"}, {"lower", {0, 0, 0}}, {"upper", {0, 0, 0}}, {"n", {1, 1, 1}}, {"series", false}}},
                {"output", {{"dir", (dir / "out").string()}, {"figures", false}}}};
  const auto r = run(study);
  CHECK(r.n_done == 20);
  CHECK(r.summary["outputs"].contains("g_mean"));
  CHECK_FALSE(r.summary["outputs"].contains("g_std"));
  study["model"]["n"] = {2, 1, 1};
  study["model"]["upper"] = {0.01, 0, 0};
  study["output"]["dir"] = (dir / "two").string();
  CHECK(run(study).summary["outputs"]["g_std"]["mean"].get<double>() > 0.0);
}
