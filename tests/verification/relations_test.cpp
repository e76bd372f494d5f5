#include <doctest/doctest.h>

#include <cmath>

#include "tests/field_support.hpp"
#include "tests/support.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using nlohmann::json;

namespace {
json run(const json& j) {
  uq::Study study = uq::build_study(j, test::registry());
  return uq::run_study(study, uq::RunOptions::quiet()).summary;
}
}  // namespace

TEST_CASE("regression and correlation of y = 0.5 + 1.5 x1 - 2 x2 against their closed forms") {
  // x1 ~ N(1, 2²), x2 ~ U(0, 3): regressing y on x1 gives slope Cov(y, x1)/Var(x1) = 1.5 and
  // intercept E[y] − 1.5 E[x1] = −1 − 1.5 = −2.5; the residual is −2 x2 + const, variance 4·9/12 = 3,
  // so se(slope) = √(3/(n Var x1)). ρ(y, x1) = 1.5·2/√12 = 0.8660.
  const std::size_t n = 3000;
  const auto dir = test::fresh_dir("relations");
  json study = test::linear_study(n, dir / "out", 31);
  study["statistics"] = json::array({{{"type", "regression"}, {"x", "x1"}, {"y", "y"}},
                                     {{"type", "correlation"}, {"variables", {"y", "x1", "x2"}}}});
  const json s = run(study)["relations"];
  const json& reg = s["regression_y_on_x1"];
  const double se = std::sqrt(3.0 / (n * 4.0));
  CHECK(std::abs(reg["slope"]["estimate"].get<double>() - 1.5) < 4 * se);
  CHECK(reg["slope"]["se"].get<double>() == doctest::Approx(se).epsilon(0.1));
  CHECK(reg["slope"]["ci"][0].get<double>() < 1.5);
  CHECK(reg["slope"]["ci"][1].get<double>() > 1.5);
  CHECK(std::abs(reg["intercept"]["estimate"].get<double>() + 2.5) < 0.1);
  // R² = Var(1.5 x1)/Var(y) = 9/12.
  CHECK(reg["r_squared"].get<double>() == doctest::Approx(0.75).epsilon(0.03));
  const json& r = s["correlation"]["pearson"]["y|x1"];
  const double rho = 3.0 / std::sqrt(12.0);
  CHECK(std::abs(r["r"].get<double>() - rho) < 4 * (1 - rho * rho) / std::sqrt(static_cast<double>(n)));
  CHECK(r["ci"][0].get<double>() < rho);
  CHECK(r["ci"][1].get<double>() > rho);
  // Spearman of a monotone function of x2 (y decreases in x2 at fixed x1) is negative; x1, x2 independent.
  CHECK(s["correlation"]["spearman"]["y|x2"]["r"].get<double>() < 0);
  CHECK(std::abs(s["correlation"]["pearson"]["x1|x2"]["r"].get<double>()) < 4 / std::sqrt(static_cast<double>(n)));
}

TEST_CASE("regression: a noiseless line is recovered exactly — failed samples are left out and counted") {
  const auto dir = test::fresh_dir("relations-exact");
  json study = test::linear_study(200, dir / "out", 5);
  study["parameters"].erase("x2");
  study["model"]["coefficients"] = {{"x1", -3.0}};
  study["model"]["fail_above"] = 0.0;  // y = 0.5 − 3 x1 > 0 fails for x1 < 1/6
  study["statistics"] = json::array({{{"type", "regression"}, {"x", "x1"}, {"y", "y"}}});
  const json s = run(study);
  const json& reg = s["relations"]["regression_y_on_x1"];
  CHECK(reg["slope"]["estimate"].get<double>() == doctest::Approx(-3.0).epsilon(1e-12));
  CHECK(reg["intercept"]["estimate"].get<double>() == doctest::Approx(0.5).epsilon(1e-12));
  CHECK(reg["r_squared"].get<double>() == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(reg["n"] == s["n_done"]);
}

TEST_CASE("regression naming an unknown variable is an input error with a did-you-mean") {
  json study = test::linear_study(5, "/tmp/unused");
  study["statistics"] = json::array({{{"type", "regression"}, {"x", "x3"}, {"y", "y"}}});
  try {
    uq::build_study(study, test::registry());
    FAIL("expected an InputError");
  } catch (const uq::InputError& e) {
    CHECK(e.issues()[0].path == "/statistics/0");
    CHECK(e.issues()[0].message.find("no scalar output or parameter named 'x3' (did you mean 'x1'?)") != std::string::npos);
  }
}
