#include <doctest/doctest.h>

#include <cmath>

#include "apps/components.hpp"
#include "tests/support.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using nlohmann::json;

TEST_CASE("a 20,000-sample study of a Gaussian linear model: percentiles match the exact normal quantiles") {
  // y = 2 + 3 x1 − x2 with x1, x2 ~ N(0, 1): y ~ N(2, 10) exactly.
  const std::size_t n = 20000;
  const auto dir = test::fresh_dir("analytic-percentiles");
  json study = test::linear_study(n, dir / "out", 4242);
  study["parameters"]["x2"] = {{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}};
  study["parameters"]["x1"] = {{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}};
  study["model"]["intercept"] = 2.0;
  study["model"]["coefficients"] = {{"x1", 3.0}, {"x2", -1.0}};
  study["execution"] = {{"samples_at_once", 2}};
  static const auto registry = app::make_registry();
  uq::Study built = uq::build_study(study, registry);
  const auto r = uq::run_study(built, uq::RunOptions::quiet());
  REQUIRE(r.n_done == n);
  const double sigma = std::sqrt(10.0);
  // z_p of the standard normal and the asymptotic sd of the sample p-quantile,
  // √(p(1 − p)/n) / f(q_p) with f the N(2, 10) density at q_p.
  const struct { const char* key; double p, z; } levels[] = {
      {"5", 0.05, -1.6448536269514722}, {"50", 0.5, 0.0}, {"95", 0.95, 1.6448536269514722}};
  for (const auto& l : levels) {
    CAPTURE(l.key);
    const double q = 2.0 + sigma * l.z;
    const double density = std::exp(-0.5 * l.z * l.z) / (sigma * std::sqrt(2 * M_PI));
    const double sd = std::sqrt(l.p * (1 - l.p) / n) / density;
    CHECK(std::abs(r.summary["outputs"]["y"]["percentiles"][l.key].get<double>() - q) < 4 * sd);
  }
}
