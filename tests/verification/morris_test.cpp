// Morris screening (samplers/morris_sampler, uq/statistics/morris_design and morris_statistic):
// the design moves one input per step by Δ; on a linear model every elementary effect is the
// coefficient times the input's range exactly; on Ishigami's function μ*, μ and σ converge to the
// design's own expectations, enumerated here over its grid, and the inert-most input ranks last.

#include <doctest/doctest.h>

#include <array>
#include <cmath>

#include "tests/study_support.hpp"
#include "tests/support.hpp"
#include "uq/run/runner.hpp"
#include "uq/statistics/morris_design.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

json uniform(double lo, double hi) { return {{"type", "uniform"}, {"lower", lo}, {"upper", hi}}; }

json morris_study(const std::filesystem::path& out, const json& model, const json& parameters, std::size_t r) {
  return {{"name", "morris"},
          {"seed", 11},
          {"parameters", parameters},
          {"sampler", {{"type", "morris"}, {"trajectories", r}}},
          {"model", model},
          {"statistics", json::array({{{"type", "morris"}, {"bootstrap", 200}}})},
          {"output", {{"dir", out.string()}, {"figures", false}}}};
}

json run_morris(const json& study) {
  uq::Study s = uq::build_study(study, test::app_registry());
  const auto r = uq::run_study(s, uq::RunOptions::quiet());
  REQUIRE(r.n_done == s.sampler->size());
  return r.summary["outputs"]["y"]["morris"];
}

}  // namespace

TEST_CASE("morris design: each step moves one input by Delta of its [edge, 1 - edge] range, on the grid") {
  const std::size_t r = 40, d = 5;
  const int p = 6;
  const double edge = 0.01, span = 1.0 - 2.0 * edge;
  const uq::MorrisDesign design(3, r, d, p, edge);
  CHECK(design.delta() == doctest::Approx(6.0 / 10.0));
  std::vector<double> a(d), b(d);
  int up = 0, down = 0;
  for (std::size_t t = 0; t < r; ++t) {
    for (std::size_t j = 0; j < d; ++j) {
      design.coordinates(t * (d + 1) + j, a);
      design.coordinates(t * (d + 1) + j + 1, b);
      const auto step = design.step(t, j);
      for (std::size_t i = 0; i < d; ++i) {
        CHECK(a[i] >= edge - 1e-15);
        CHECK(a[i] <= 1 - edge + 1e-15);
        const double level = (a[i] - edge) / span * (p - 1);  // an integer level
        CHECK(std::abs(level - std::round(level)) < 1e-9);
        if (i == step.input) {
          CHECK((b[i] - a[i]) / span == doctest::Approx(step.step).epsilon(1e-12));
        } else {
          CHECK(b[i] == a[i]);
        }
      }
      (step.step > 0 ? up : down) += 1;
    }
  }
  CHECK(up > 0.3 * r * d);  // both directions, about equally often
  CHECK(down > 0.3 * r * d);
  // More trajectories keep the first ones (the design is extensible).
  const uq::MorrisDesign longer(3, 2 * r, d, p, edge);
  for (std::size_t s = 0; s < r * (d + 1); ++s) {
    design.coordinates(s, a);
    longer.coordinates(s, b);
    CHECK(a == b);
  }
}

TEST_CASE("morris: on a linear model every elementary effect is its coefficient times the input's range") {
  // y = 2 x1 - 5 x2 + 0 x3: EE_i = c_i (q(1 - edge) - q(edge)) per unit of the scaled range, for
  // every step, so mu = c_i w_i, mu* = |c_i| w_i and sigma = 0 (w_i the quantile span).
  const auto dir = test::fresh_dir("morris-linear");
  const json params = {{"x1", uniform(0.0, 1.0)}, {"x2", uniform(-2.0, 2.0)}, {"x3", uniform(5.0, 9.0)}};
  const json model = {{"type", "analytic.linear"}, {"intercept", 1.0}, {"coefficients", {{"x1", 2.0}, {"x2", -5.0}, {"x3", 0.0}}}};
  const json m = run_morris(morris_study(dir / "out", model, params, 20));
  const double span = 1.0 - 2.0 * 0.005;  // the default edge
  CHECK(m["inputs"]["x1"]["mu"].get<double>() == doctest::Approx(2.0 * 1.0 * span).epsilon(1e-12));
  CHECK(m["inputs"]["x2"]["mu"].get<double>() == doctest::Approx(-5.0 * 4.0 * span).epsilon(1e-12));
  CHECK(m["inputs"]["x2"]["mu_star"].get<double>() == doctest::Approx(5.0 * 4.0 * span).epsilon(1e-12));
  CHECK(m["inputs"]["x3"]["mu_star"].get<double>() == 0.0);
  for (const char* x : {"x1", "x2", "x3"}) CHECK(m["inputs"][x]["sigma"].get<double>() < 1e-9);
  CHECK(m["ranking"] == json::array({"x2", "x1", "x3"}));
  CHECK(m["inputs"]["x1"]["n"] == 20);
  CHECK(m["effects_dropped"] == 0);
}

TEST_CASE("morris: Ishigami's mu*, mu and sigma converge to the design's exact values, x3 ranks last") {
  // The expectations over the design: each input's level uniform on the p = 4 grid of
  // x = -pi + 2 pi u_k, u_k = 0.005 + 0.99 k/3, a step of 2 levels; enumerated over all 4^3 level
  // triples. They are mu* = 7.676, 7.769, 6.184 (x2 and x1 within 1.2 %: Morris' mu* at 4 levels
  // does not separate them, the total Sobol' indices do, 0.558 > 0.442) and sigma 6.18, 7.77, 8.44.
  // 2,000 trajectories: each within 4 standard errors sigma/sqrt(r).
  std::array<double, 4> x{};
  for (int k = 0; k < 4; ++k) x[k] = -M_PI + 2 * M_PI * (0.005 + 0.99 * k / 3.0);
  const auto f = [](double a, double b, double c) { return std::sin(a) + 7 * std::sin(b) * std::sin(b) + 0.1 * std::pow(c, 4) * std::sin(a); };
  std::array<double, 3> mu_star{}, mu{}, m2{};
  for (int i = 0; i < 3; ++i) {
    for (int l0 = 0; l0 < 4; ++l0) {
      for (int l1 = 0; l1 < 4; ++l1) {
        for (int l2 = 0; l2 < 4; ++l2) {
          std::array<int, 3> lv = {l0, l1, l2}, moved = lv;
          moved[i] = lv[i] < 2 ? lv[i] + 2 : lv[i] - 2;
          const double step = lv[i] < 2 ? 2.0 / 3.0 : -2.0 / 3.0;
          const double ee = (f(x[moved[0]], x[moved[1]], x[moved[2]]) - f(x[lv[0]], x[lv[1]], x[lv[2]])) / step;
          mu_star[i] += std::abs(ee) / 64;
          mu[i] += ee / 64;
          m2[i] += ee * ee / 64;
        }
      }
    }
  }
  const auto dir = test::fresh_dir("morris-ishigami");
  const json params = {{"x1", uniform(-M_PI, M_PI)}, {"x2", uniform(-M_PI, M_PI)}, {"x3", uniform(-M_PI, M_PI)}};
  const std::size_t r = 2000;
  const json m = run_morris(morris_study(dir / "out", {{"type", "analytic.ishigami"}, {"a", 7.0}, {"b", 0.1}}, params, r));
  const std::array<const char*, 3> names = {"x1", "x2", "x3"};
  for (int i = 0; i < 3; ++i) {
    CAPTURE(names[i]);
    const double sigma = std::sqrt(m2[i] - mu[i] * mu[i]);
    const double se = sigma / std::sqrt(static_cast<double>(r));
    const json& e = m["inputs"][names[i]];
    CHECK(std::abs(e["mu_star"].get<double>() - mu_star[i]) < 4 * se + 1e-9);
    CHECK(std::abs(e["mu"].get<double>() - mu[i]) < 4 * se + 1e-9);
    CHECK(e["sigma"].get<double>() == doctest::Approx(sigma).epsilon(0.1));
  }
  CHECK(mu_star[2] < mu_star[0]);
  CHECK(m["ranking"][2] == "x3");
}

TEST_CASE("morris: the statistic needs the morris sampler, the sampler even levels") {
  const auto dir = test::fresh_dir("morris-bad");
  const json params = {{"x1", uniform(0.0, 1.0)}};
  const json model = {{"type", "analytic.linear"}, {"coefficients", {{"x1", 1.0}}}};
  json wrong = morris_study(dir / "a", model, params, 4);
  wrong["sampler"] = {{"type", "mc"}, {"samples", 10}};
  CHECK_THROWS_WITH_AS(uq::build_study(wrong, test::app_registry()), doctest::Contains("/statistics/0/type"), std::exception);
  json odd = morris_study(dir / "b", model, params, 4);
  odd["sampler"]["levels"] = 5;
  CHECK_THROWS_WITH_AS(uq::build_study(odd, test::app_registry()), doctest::Contains("/sampler/levels"), std::exception);
}
