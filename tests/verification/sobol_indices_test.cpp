#include <doctest/doctest.h>

#include <cmath>

#include "tests/field_support.hpp"
#include "tests/support.hpp"
#include "uq/run/runner.hpp"
#include "uq/core/stream.hpp"
#include "uq/statistics/sobol_indices_statistic.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

/// Closed-form indices of the Ishigami function with x_i ~ U(−π, π) (Ishigami & Homma 1990):
/// V = a²/8 + bπ⁴/5 + b²π⁸/18 + ½, V1 = ½(1 + bπ⁴/5)², V2 = a²/8, V3 = 0, V13 = 8b²π⁸/225.
struct Exact {
  double s[3], st[3];
};
Exact ishigami(double a, double b) {
  const double pi4 = std::pow(M_PI, 4), pi8 = std::pow(M_PI, 8);
  const double v = a * a / 8 + b * pi4 / 5 + b * b * pi8 / 18 + 0.5;
  const double v1 = 0.5 * std::pow(1 + b * pi4 / 5, 2), v2 = a * a / 8, v13 = 8 * b * b * pi8 / 225;
  return {{v1 / v, v2 / v, 0.0}, {(v1 + v13) / v, v2 / v, v13 / v}};
}

json ishigami_study(const std::filesystem::path& out, const std::string& base, std::size_t n) {
  json study = json::parse(test::read_text(std::filesystem::path(RDEA_SOURCE_DIR) / "studies/ishigami_sobol.json"));
  REQUIRE(study["model"]["type"] == "analytic.ishigami");
  study["sampler"] = {{"type", "saltelli"}, {"base_samples", n}, {"base", base}};
  study["statistics"] = json::array({{{"type", "sobol_indices"}, {"bootstrap", 400}, {"level", 0.99}}});
  study["output"] = {{"dir", out.string()}, {"figures", false}};
  return study;
}

json run(const json& j) {
  uq::Study study = uq::build_study(j, test::registry());
  return uq::run_study(study, uq::RunOptions::quiet()).summary;
}

}  // namespace

TEST_CASE("Sobol' indices of the Ishigami function (a = 7, b = 0.1) against their analytic values") {
  const Exact exact = ishigami(7.0, 0.1);
  CHECK(exact.s[0] == doctest::Approx(0.3139).epsilon(1e-3));  // published values (Saltelli et al. 2008)
  CHECK(exact.s[1] == doctest::Approx(0.4424).epsilon(1e-3));
  CHECK(exact.st[2] == doctest::Approx(0.2437).epsilon(1e-3));
  const auto dir = test::fresh_dir("ishigami");
  // Scrambled Sobol' base, 4096 rows: each index within 0.02 of the exact value.
  const json qmc = run(ishigami_study(dir / "qmc", "sobol", 4096))["outputs"]["y"]["sobol_indices"];
  CHECK(qmc["rows_dropped"] == 0);
  const char* names[3] = {"x1", "x2", "x3"};
  for (int i = 0; i < 3; ++i) {
    CAPTURE(names[i]);
    CHECK(std::abs(qmc["first_order"][names[i]]["estimate"].get<double>() - exact.s[i]) < 0.02);
    CHECK(std::abs(qmc["total"][names[i]]["estimate"].get<double>() - exact.st[i]) < 0.02);
  }
  // Monte Carlo base: the rows are independent, so the 99 % bootstrap intervals cover the truth.
  const json mc = run(ishigami_study(dir / "mc", "mc", 4096))["outputs"]["y"]["sobol_indices"];
  for (int i = 0; i < 3; ++i) {
    CAPTURE(names[i]);
    const auto& f = mc["first_order"][names[i]]["ci"];
    const auto& t = mc["total"][names[i]]["ci"];
    CHECK(f[0].get<double>() <= exact.s[i]);
    CHECK(exact.s[i] <= f[1].get<double>());
    CHECK(t[0].get<double>() <= exact.st[i]);
    CHECK(exact.st[i] <= t[1].get<double>());
  }
}

TEST_CASE("Sobol' indices: a row with a failed sample is dropped from every estimate and counted") {
  // d = 1, N = 4: blocks A, B, A_B(1). y = x for A, x + 1 for B...; row 2 has a failed A_B sample.
  uq::SobolIndicesStatistic stat(4, {"x"}, 0, 0.95, 1);
  const std::vector<double> y = {0.1, 0.5, 0.9, 0.3, 0.7, 0.2, 0.4, 0.8, 0.7, 0.2, NAN, 0.8};
  const json r = stat.compute_samples(y)["sobol_indices"];
  CHECK(r["rows_used"] == 3);
  CHECK(r["rows_dropped"] == 1);
  // With one input, A_B = B for every row, so S = ST... estimated from rows 0, 1, 3 only.
  CHECK(std::isfinite(r["first_order"]["x"]["estimate"].get<double>()));
  const json incomplete = stat.compute_samples(std::vector<double>(5, 1.0))["sobol_indices"];
  CHECK(incomplete.contains("error"));
}

TEST_CASE("sobol_indices without the saltelli sampler is an input error at its path") {
  json study = ishigami_study("/tmp/unused", "mc", 8);
  study["sampler"] = {{"type", "mc"}, {"samples", 10}};
  try {
    uq::build_study(study, test::registry());
    FAIL("expected an InputError");
  } catch (const uq::InputError& e) {
    CHECK(e.issues()[0].path == "/statistics/0/type");
    CHECK(e.issues()[0].message.find("needs the 'saltelli' sampler") != std::string::npos);
  }
}

TEST_CASE("Sobol' indices do not change when a constant is added to the output (a modulus in Pa: mean >> spread)") {
  // The indices of y and y + c are the same by definition. The estimators must see it too: the
  // variance in two passes and f_B centred in the first-order sum (uncentred, a shift by 1e9 × the
  // spread moves S by O(c²/N) in its variance, and the one-pass variance loses every digit).
  const std::size_t n = 64, d = 2;
  std::vector<double> y((d + 2) * n), shifted(y.size());
  std::uint64_t state = 7;
  const auto next = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  for (double& v : y) v = next();
  const double c = 1e9;
  for (std::size_t k = 0; k < y.size(); ++k) shifted[k] = y[k] + c;
  uq::SobolIndicesStatistic stat(n, {"a", "b"}, 0, 0.95, 1);
  const json r = stat.compute_samples(y)["sobol_indices"], s = stat.compute_samples(shifted)["sobol_indices"];
  for (const char* p : {"a", "b"}) {
    for (const char* kind : {"first_order", "total"}) {
      CHECK(s[kind][p]["estimate"].get<double>() == doctest::Approx(r[kind][p]["estimate"].get<double>()).epsilon(1e-5));
    }
  }
}

TEST_CASE("Sobol' second-order indices of the Ishigami function: S13 = V13/V, S12 = S23 = 0") {
  // With the sampler's second_order the design adds B_A^(i): N (2d + 2) samples; the only
  // interaction of Ishigami's function is x1-x3, V13 = 8 b^2 pi^8 / 225 (S13 = 0.2437).
  const Exact exact = ishigami(7.0, 0.1);
  const double s13 = exact.st[2];  // x3 acts only through x1: ST3 = S13
  const auto dir = test::fresh_dir("ishigami-second");
  json study = ishigami_study(dir / "out", "sobol", 4096);
  study["sampler"]["second_order"] = true;
  const json r = run(study)["outputs"]["y"]["sobol_indices"];
  REQUIRE(r.contains("second_order"));
  CHECK(r["second_order"]["x1,x3"]["estimate"].get<double>() == doctest::Approx(s13).epsilon(0.08));
  CHECK(std::abs(r["second_order"]["x1,x2"]["estimate"].get<double>()) < 0.02);
  CHECK(std::abs(r["second_order"]["x2,x3"]["estimate"].get<double>()) < 0.02);
  for (int i = 0; i < 3; ++i) {  // the first-order and total indices as without second_order
    const char* names[3] = {"x1", "x2", "x3"};
    CHECK(std::abs(r["first_order"][names[i]]["estimate"].get<double>() - exact.s[i]) < 0.02);
  }
}

TEST_CASE("Sobol' first-order estimators: Jansen, Martinez and Janon are more accurate for a large index") {
  // y = x1 + 0.3 x2, x_i ~ U(0, 1): S1 = 1/1.09 = 0.9174, S2 = 0.0826. Over 100 independent
  // Monte Carlo designs of N = 128 rows, the RMSE of each estimator's S1: Saltelli 2010's product
  // form multiplies two noisy terms, the others difference or correlate the pair sharing x1, and
  // have several times less error here (issue 42: 0.016 against 0.045 for Martinez and Jansen).
  const std::size_t n = 128, d = 2, trials = 100;
  const double s1 = 1.0 / 1.09;
  const uq::FirstOrderEstimator kinds[] = {uq::FirstOrderEstimator::saltelli, uq::FirstOrderEstimator::jansen,
                                           uq::FirstOrderEstimator::martinez, uq::FirstOrderEstimator::janon};
  double sq[4] = {0, 0, 0, 0};
  std::vector<double> y((d + 2) * n);
  for (std::size_t t = 0; t < trials; ++t) {
    uq::Stream stream(100 + t, 0, uq::StreamPurpose::sampler);
    std::vector<double> a(n * d), b(n * d);
    for (double& v : a) v = stream.uniform();
    for (double& v : b) v = stream.uniform();
    for (std::size_t r = 0; r < n; ++r) {
      y[r] = a[r * d] + 0.3 * a[r * d + 1];
      y[n + r] = b[r * d] + 0.3 * b[r * d + 1];
      y[2 * n + r] = b[r * d] + 0.3 * a[r * d + 1];  // A_B^(1): x1 from B
      y[3 * n + r] = a[r * d] + 0.3 * b[r * d + 1];  // A_B^(2)
    }
    for (int k = 0; k < 4; ++k) {
      const uq::SobolIndicesStatistic stat(n, {"x1", "x2"}, 0, 0.95, 1, kinds[k]);
      const double e = stat.compute_samples(y)["sobol_indices"]["first_order"]["x1"]["estimate"].get<double>();
      sq[k] += (e - s1) * (e - s1) / trials;
    }
  }
  const double saltelli = std::sqrt(sq[0]);
  for (int k = 1; k < 4; ++k) {
    CAPTURE(k);
    CAPTURE(saltelli);
    CAPTURE(std::sqrt(sq[k]));
    CHECK(std::sqrt(sq[k]) < saltelli / 2);
  }
}
