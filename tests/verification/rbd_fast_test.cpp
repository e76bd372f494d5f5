// RBD-FAST first-order indices (uq/statistics/rbd_fast.*): a linear model's a_i²σ_i²/Σ, white
// noise's spectral share 2M/N removed by the bias correction (Tissot & Prieur 2012), and
// Ishigami's S1 from a Latin hypercube study, whose half-sample intervals hold the exact indices.

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <vector>

#include "tests/study_support.hpp"
#include "tests/support.hpp"
#include "uq/statistics/rbd_fast.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

/// Ishigami's exact first-order indices (a = 7, b = 0.1, x_i ~ U(−π, π); Sobol' & Levitan 1999).
std::vector<double> ishigami_first_order() {
  const double a = 7, b = 0.1, pi4 = std::pow(M_PI, 4), pi8 = pi4 * pi4;
  const double v = a * a / 8 + b * pi4 / 5 + b * b * pi8 / 18 + 0.5;
  return {0.5 * std::pow(1 + b * pi4 / 5, 2) / v, a * a / 8 / v, 0.0};
}

json ishigami_study(const std::filesystem::path& out, std::size_t n, std::uint64_t seed) {
  const json u = {{"type", "uniform"}, {"lower", -M_PI}, {"upper", M_PI}};
  return {{"name", "rbd_fast"},
          {"seed", seed},
          {"parameters", {{"x1", u}, {"x2", u}, {"x3", u}}},
          {"sampler", {{"type", "lhs"}, {"samples", n}}},
          {"model", {{"type", "analytic.ishigami"}, {"a", 7.0}, {"b", 0.1}}},
          {"statistics", json::array({{{"type", "rbd_fast"}, {"outputs", {"y"}}}})},
          {"output", {{"dir", out.string()}, {"figures", false}}}};
}

}  // namespace

TEST_CASE("rbd_fast: a linear model's indices, and white noise's share 2M/N removed by the bias correction") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::size_t n = 4000;
  // y = 1·x1 + 2·x2 + 3·x3 of independent U(0, 1): S_i = a_i²/14.
  std::vector<std::vector<double>> x(3, std::vector<double>(n));
  std::vector<double> y(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      x[j][i] = unit(rng);
      y[i] += static_cast<double>(j + 1) * x[j][i];
    }
  }
  for (std::size_t j = 0; j < 3; ++j) {
    CAPTURE(j);
    CHECK(std::abs(uq::rbd_fast_first_order(x[j], y, 10) - static_cast<double>((j + 1) * (j + 1)) / 14.0) < 0.02);
  }
  // An output independent of x: every bin holds the same expected power, so the first M of N/2
  // bins hold 2M/N of it; the corrected index is 0 on average (60 seeds, within 4 standard errors).
  const int reps = 60;
  const std::size_t m = 500;
  const int harmonics = 10;
  double share = 0.0, share2 = 0.0, corrected = 0.0, corrected2 = 0.0;
  for (int r = 0; r < reps; ++r) {
    std::vector<double> xs(m), noise(m);
    for (std::size_t i = 0; i < m; ++i) xs[i] = unit(rng), noise[i] = unit(rng);
    const double s = uq::rbd_fast_spectral_share(xs, noise, harmonics), c = uq::rbd_fast_first_order(xs, noise, harmonics);
    share += s / reps, share2 += s * s / reps, corrected += c / reps, corrected2 += c * c / reps;
  }
  const double lambda = 2.0 * harmonics / static_cast<double>(m);
  CHECK(std::abs(share - lambda) < 4.0 * std::sqrt((share2 - share * share) / reps));
  CHECK(std::abs(corrected) < 4.0 * std::sqrt((corrected2 - corrected * corrected) / reps));
  CHECK_THROWS_AS((void)uq::rbd_fast_first_order(std::vector<double>(20, 0.5), std::vector<double>(20, 1.0), 10),
                  std::invalid_argument);
}

TEST_CASE("rbd_fast: Ishigami's first-order indices from a Latin hypercube study, intervals that hold them") {
  const auto dir = test::fresh_dir("rbd_fast_ishigami");
  const auto exact = ishigami_first_order();
  const char* names[] = {"x1", "x2", "x3"};
  // One study of 2,000 points: each index within 0.03 (SALib's rbd_fast on Ishigami at this N is
  // within about that; the bias correction leaves x3's index near 0).
  {
    const auto r = test::run_quietly(ishigami_study(dir / "one", 2000, 5));
    const auto& block = r.summary["relations"]["rbd_fast"]["y"];
    MESSAGE("rbd_fast on Ishigami, N = 2000: " << block.dump());
    for (std::size_t i = 0; i < 3; ++i) CHECK(std::abs(block["first_order"][names[i]].get<double>() - exact[i]) < 0.03);
  }
  // Over 30 seeds at N = 1,000, the 95 % half-sample intervals hold the exact index in at least
  // 85 % of the 90 cases (the bias correction is exact only for noise, so a little under 95 %).
  int held = 0, total = 0;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    const auto r = test::run_quietly(ishigami_study(dir / ("s" + std::to_string(seed)), 1000, 100 + seed));
    const auto& interval = r.summary["relations"]["rbd_fast"]["y"]["first_order_interval"];
    for (std::size_t i = 0; i < 3; ++i) {
      const double lo = interval[names[i]][0].get<double>(), hi = interval[names[i]][1].get<double>();
      held += (lo <= exact[i] && exact[i] <= hi) ? 1 : 0;
      ++total;
    }
  }
  MESSAGE("rbd_fast intervals held the exact index in " << held << " of " << total);
  CHECK(held >= 0.85 * total);
}
