// Control-variate estimates of a mean (uq/statistics/control_variate.hpp) against closed forms,
// their interval's coverage, and convergence control sharpened by a control.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "tests/field_support.hpp"
#include "tests/support.hpp"
#include "uq/run/runner.hpp"
#include "uq/statistics/control_variate.hpp"

using namespace rdea;
using nlohmann::json;

namespace {
uq::RunResult run(const json& j) {
  uq::Study study = uq::build_study(j, test::registry());
  return uq::run_study(study, uq::RunOptions::quiet());
}
}  // namespace

TEST_CASE("control variate: y exactly linear in the control is degenerate: flagged, with the plain mean and its interval") {
  // The regression would return 3 + 2 · 0.5 = 4 with a zero-width interval: control_mean mapped
  // through the line, which the samples do not measure (issue 43: the control the output itself).
  const std::vector<double> x{0.1, 0.7, 0.3, 0.9, 0.2};
  std::vector<double> y;
  for (double v : x) y.push_back(3.0 + 2.0 * v);
  const auto e = uq::control_variate_mean(x, y, 0.5, 0.95);
  CHECK(e.degenerate);
  CHECK(e.correlation == doctest::Approx(1.0).epsilon(1e-14));
  CHECK(e.plain_mean == doctest::Approx(3.0 + 2.0 * 0.44).epsilon(1e-14));
  CHECK(e.estimate == e.plain_mean);
  CHECK(e.half_width == e.plain_half_width);
  CHECK(e.half_width > 0.1);
  CHECK(uq::control_variate_warning(e, 0.5).find("degenerate") != std::string::npos);
  // A close but not exact line (r = 0.9998) is a strong control, not a degenerate one.
  std::vector<double> noisy = y;
  noisy[1] += 1e-2;
  const auto strong = uq::control_variate_mean(x, noisy, 0.5, 0.95);
  CHECK_FALSE(strong.degenerate);
  CHECK(strong.half_width < 0.1 * strong.plain_half_width);
  CHECK(uq::control_variate_warning(strong, 0.5).empty());
}

TEST_CASE("control variate: a control that does not vary gives the plain mean and its t interval, and NaN pairs are left out") {
  const std::vector<double> x{1.0, 1.0, NAN, 1.0, 1.0};
  const std::vector<double> y{1.0, 2.0, 100.0, 3.0, 4.0};
  const auto e = uq::control_variate_mean(x, y, 1.0, 0.95);
  CHECK(e.n == 4);
  CHECK_FALSE(e.control_varies);
  CHECK(e.estimate == doctest::Approx(2.5));
  // s = √(5/3), t_{0.975, 3} = 3.182446
  CHECK(e.half_width == doctest::Approx(3.182446 * std::sqrt(5.0 / 3.0 / 4.0)).epsilon(1e-5));
  CHECK(e.half_width == e.plain_half_width);
  const auto two = uq::control_variate_mean(std::vector<double>{0.0, 1.0}, std::vector<double>{0.0, 1.0}, 0.5, 0.95);
  CHECK(two.estimate == doctest::Approx(0.5));
  CHECK(std::isinf(two.half_width));  // n − 2 = 0 degrees of freedom: no interval
}

TEST_CASE("control variate: under y = a + b x + e its t interval covers the mean in 95 % of studies, "
          "and its spread is the residual's") {
  // x ~ N(1, 2²), e ~ N(0, 1), y = 0.5 + 1.5 x + e: E[y] = 2, Var(y) = 9 + 1 = 10. The estimator's
  // variance is σ_e²(1/n + E[(x̄ − μ)²/S_xx]) = (1/n)(1 + 1/(n − 3)) for normal x; the plain mean's 10/n.
  std::mt19937_64 rng(2026);
  std::normal_distribution<double> nx(1.0, 2.0), ne(0.0, 1.0);
  const int studies = 4000;
  const std::size_t n = 20;
  int covered = 0;
  double sum = 0, sum2 = 0;
  for (int s = 0; s < studies; ++s) {
    std::vector<double> x(n), y(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = nx(rng);
      y[i] = 0.5 + 1.5 * x[i] + ne(rng);
    }
    const auto e = uq::control_variate_mean(x, y, 1.0, 0.95);
    covered += std::abs(e.estimate - 2.0) <= e.half_width ? 1 : 0;
    sum += e.estimate;
    sum2 += e.estimate * e.estimate;
  }
  const double coverage = static_cast<double>(covered) / studies;
  // Exact under this model (the interval of a regression's mean response); binomial SD 0.34 %.
  CHECK(coverage == doctest::Approx(0.95).epsilon(0.012 / 0.95));
  const double mean = sum / studies, var = sum2 / studies - mean * mean;
  CHECK(std::abs(mean - 2.0) < 4 * std::sqrt(var / studies));  // unbiased
  const double expected = (1.0 / n) * (1.0 + 1.0 / (n - 3.0));
  CHECK(var == doctest::Approx(expected).epsilon(0.1));  // SD of a variance from 4000 studies: 2.2 %
  CHECK(10.0 / n / var > 8.0);  // ≈ 9.4 × fewer samples than the plain mean for the same precision
}

TEST_CASE("control_variate statistic on y = 0.5 + 1.5 x1 - 2 x2 with x1 as control: the closed-form mean "
          "and a 4 x variance reduction") {
  // E[y] = 0.5 + 1.5 − 3 = −1. Var(y) = 1.5²·4 + 4·9/12 = 12; given x1 the residual −2 x2 has variance 3.
  const std::size_t n = 2000;
  const auto dir = test::fresh_dir("control-variate");
  json study = test::linear_study(n, dir / "out", 41);
  study["statistics"] = json::array(
      {{{"type", "control_variate"}, {"outputs", {"y", "x2"}}, {"control", "x1"}, {"control_mean", 1.0}}});
  const auto r = run(study);
  const json& cv = r.summary["relations"]["control_variate_x1"];
  const json& y = cv["outputs"]["y"];
  const double se = std::sqrt(3.0 / n);
  CHECK(std::abs(y["estimate"].get<double>() + 1.0) < 4 * se);
  CHECK(y["se"].get<double>() == doctest::Approx(se).epsilon(0.1));
  CHECK(y["ci"][0].get<double>() < -1.0);
  CHECK(y["ci"][1].get<double>() > -1.0);
  CHECK(y["variance_reduction"].get<double>() == doctest::Approx(4.0).epsilon(0.15));
  CHECK(y["slope"].get<double>() == doctest::Approx(1.5).epsilon(0.05));
  // x2 is independent of x1: no gain, and the estimate stays its mean 1.5.
  CHECK(cv["outputs"]["x2"]["variance_reduction"].get<double>() == doctest::Approx(1.0).epsilon(0.05));
  CHECK(std::abs(cv["outputs"]["x2"]["estimate"].get<double>() - 1.5) < 4 * std::sqrt(0.75 / n));
}

TEST_CASE("convergence with a control variate stops far earlier at the same tolerance, on the right value") {
  // fields.probe of a smooth normal field (mean 2, std 1, θ = 10 m over a 0.1 m grid): the first grid
  // value and the grid mean are almost the same variable, and the grid mean's expectation is exactly 2.
  // A half-width of 0.01 on the first value's mean needs n ≈ (1.96 · 1 / 0.01)² ≈ 38,000 plain samples.
  const auto dir = test::fresh_dir("convergence-control");
  const auto study_with = [&](const std::string& name, bool control) {
    json target = {{"output", "g_first"}, {"half_width", 0.01}, {"relative", false}};
    if (control) {
      target["control"] = "g_mean";
      target["control_mean"] = 2.0;
    }
    return json{{"name", name},
                {"seed", 5},
                {"sampler", {{"type", "mc"}, {"samples", 400}}},
                {"fields",
                 {{"g",
                   {{"kernel", {{"type", "squared_exponential"}, {"theta", 10.0}}},
                    {"generator", {{"type", "cholesky"}}},
                    {"marginal", {{"type", "normal"}, {"mean", 2.0}, {"std", 1.0}}}}}}},
                {"model", {{"type", "fields.probe"}, {"lower", {0, 0, 0}}, {"upper", {0.1, 0.1, 0.1}}, {"n", {3, 3, 3}}, {"series", false}}},
                {"convergence", {{"targets", {target}}, {"min_samples", 20}, {"batch", 20}}},
                {"output", {{"dir", (dir / name).string()}, {"figures", false}}}};
  };
  const auto with = run(study_with("with", true));
  const auto without = run(study_with("without", false));
  REQUIRE(with.converged);
  CHECK_FALSE(without.converged);
  CHECK(without.n_done == 400);
  const json& last = with.summary["convergence"]["trace"].back()["targets"][0];
  CHECK(last["control"] == "g_mean");
  CHECK(with.n_done <= 60);
  CHECK(std::abs(last["estimate"].get<double>() - 2.0) < 3 * last["half_width"].get<double>());
}

TEST_CASE("convergence control: a control needs its mean, must be a scalar output and sharpens only a mean") {
  const auto expect = [](json targets, const std::string& path, const std::string& words) {
    json s = test::linear_study(10, "/tmp/unused");
    s["convergence"] = {{"targets", targets}};
    try {
      uq::build_study(s, test::registry());
      FAIL("expected an InputError");
    } catch (const uq::InputError& e) {
      CHECK(e.issues()[0].path == path);
      CHECK(e.issues()[0].message.find(words) != std::string::npos);
    }
  };
  expect(json::array({{{"output", "y"}, {"half_width", 0.1}, {"control", "y"}}}), "/convergence/targets/0/control_mean",
         "required with control");
  expect(json::array({{{"output", "y"}, {"half_width", 0.1}, {"control", "q"}, {"control_mean", 0.0}}}),
         "/convergence/targets/0/control", "no scalar output named 'q'");
  expect(json::array({{{"output", "y"}, {"half_width", 0.1}, {"statistic", "percentile"}, {"control", "y"}, {"control_mean", 0.0}}}),
         "/convergence/targets/0/control", "sharpens statistic 'mean' only");
}
