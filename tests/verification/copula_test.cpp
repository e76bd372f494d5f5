// Copulas (uq/core/copula.*, /copulas): dependent scalar parameters with their own marginals. The
// conditional inverses invert the closed-form conditional CDFs (which are ∂C/∂u) into the far
// tails; Kendall's τ follows the closed forms (Frank's against the generator integral); sampled
// studies reproduce the copula's CDF, τ and the marginals within their sampling error; FORM over a
// Gaussian copula is the Nataf transform's exact β; and bad blocks are refused at their path.

#include <doctest/doctest.h>

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tests/study_support.hpp"
#include "tests/support.hpp"
#include "uq/core/copula.hpp"
#include "uq/reliability/reliability.hpp"

using namespace rdea;
using nlohmann::json;
using uq::ArchimedeanCopula;
using uq::ArchimedeanFamily;

namespace {

struct Case {
  ArchimedeanFamily family;
  double theta;
};

const std::vector<Case> kCases = {
    {ArchimedeanFamily::clayton, 0.5}, {ArchimedeanFamily::clayton, 2.0},  {ArchimedeanFamily::clayton, 50.0},
    {ArchimedeanFamily::gumbel, 1.2},  {ArchimedeanFamily::gumbel, 3.0},   {ArchimedeanFamily::gumbel, 20.0},
    {ArchimedeanFamily::frank, -8.0},  {ArchimedeanFamily::frank, 1.0},    {ArchimedeanFamily::frank, 40.0}};

/// Kendall's τ of an Archimedean copula from its generator φ: τ = 1 + 4∫₀¹ φ(t)/φ'(t) dt (Nelsen
/// 2006, Thm 5.1.1), by the midpoint rule on 2·10⁵ cells.
double tau_from_generator(ArchimedeanFamily family, double theta) {
  const int n = 200000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = (i + 0.5) / n;
    double ratio = 0.0;  // φ(t)/φ'(t)
    switch (family) {
      case ArchimedeanFamily::clayton: ratio = (std::pow(t, theta + 1.0) - t) / theta; break;
      case ArchimedeanFamily::gumbel: ratio = t * std::log(t) / theta; break;
      case ArchimedeanFamily::frank:
        ratio = -std::log(std::expm1(-theta * t) / std::expm1(-theta)) * std::expm1(-theta * t) / (theta * std::exp(-theta * t));
        break;
    }
    sum += ratio;
  }
  return 1.0 + 4.0 * sum / n;
}

json copula_study(const std::filesystem::path& out, const json& copulas, std::size_t samples,
                  const std::string& sampler = "mc") {
  return {{"name", "copula"},
          {"seed", 11},
          {"parameters",
           {{"a", {{"type", "lognormal"}, {"mean", 2.0}, {"cov", 0.25}}},
            {"b", {{"type", "uniform"}, {"lower", -1.0}, {"upper", 3.0}}},
            {"c", {{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}}}}},
          {"sampler", {{"type", sampler}, {"samples", samples}}},
          {"copulas", copulas},
          {"model", {{"type", "analytic.linear"}, {"intercept", 0.0}, {"coefficients", {{"a", 1.0}, {"b", 1.0}, {"c", 1.0}}}}},
          {"output", {{"dir", out.string()}, {"figures", false}}}};
}

std::vector<double> inputs_of(const std::filesystem::path& dir, const std::string& name) {
  return uq::Hdf5File(dir / "results.h5", uq::Hdf5File::Mode::read_only).read_doubles("/inputs/" + name);
}

/// Kendall's τ of paired samples (no ties), O(n²).
double sample_kendall_tau(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) s += ((x[i] - x[j]) * (y[i] - y[j]) > 0.0) ? 1.0 : -1.0;
  }
  return 2.0 * s / (static_cast<double>(n) * static_cast<double>(n - 1));
}

/// Largest |F̂ − F| of a sample against a CDF (Kolmogorov–Smirnov statistic).
template <class Cdf>
double ks_distance(std::vector<double> x, Cdf cdf) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = cdf(x[i]);
    d = std::max({d, std::abs(f - static_cast<double>(i) / n), std::abs(f - static_cast<double>(i + 1) / n)});
  }
  return d;
}

double lognormal_cdf(double x) {
  // mean 2, cov 0.25: σ² = ln(1 + 0.25²), μ = ln 2 − σ²/2.
  const double s2 = std::log1p(0.0625);
  return gsl_cdf_lognormal_P(x, std::log(2.0) - 0.5 * s2, std::sqrt(s2));
}

}  // namespace

TEST_CASE("copulas: each Archimedean conditional quantile inverts its conditional CDF, which is dC/du, into the tails") {
  for (const Case& c : kCases) {
    const ArchimedeanCopula copula(c.family, 0, 1, c.theta);
    CAPTURE(static_cast<int>(c.family));
    CAPTURE(c.theta);
    for (double u : {1e-12, 1e-4, 0.1, 0.5, 0.9, 1.0 - 1e-9}) {
      for (double p : {1e-12, 1e-6, 0.01, 0.3, 0.5, 0.7, 0.99, 1.0 - 1e-9}) {
        const double v = copula.conditional_quantile(p, u);
        CAPTURE(u);
        CAPTURE(p);
        CAPTURE(v);
        REQUIRE(v > 0.0);
        REQUIRE(v < 1.0);
        // C(v|u) returns p to 1e-8 relative wherever v holds its digits: within 1e-6 of 1 a
        // double keeps y = −log v to only 1e-16/(1 − v), so p moves with it there.
        if (1.0 - v > 1e-6) CHECK(copula.conditional_cdf(v, u) == doctest::Approx(p).epsilon(1e-8));
      }
    }
    // The conditional CDF is the u-derivative of the CDF (central difference, away from the edges).
    for (double u : {0.2, 0.5, 0.8}) {
      for (double v : {0.1, 0.5, 0.9}) {
        const double h = 1e-6;
        const double dcdu = (copula.cdf(u + h, v) - copula.cdf(u - h, v)) / (2.0 * h);
        CHECK(copula.conditional_cdf(v, u) == doctest::Approx(dcdu).epsilon(1e-6));
      }
    }
  }
}

TEST_CASE("copulas: Kendall's tau in closed form equals the generator integral, and theta(tau) inverts it") {
  for (const Case& c : kCases) {
    if (c.theta > 25.0) continue;  // the midpoint rule loses φ/φ' of a near-comonotone generator
    CAPTURE(static_cast<int>(c.family));
    CAPTURE(c.theta);
    const double tau = uq::archimedean_kendall_tau(c.family, c.theta);
    CHECK(tau == doctest::Approx(tau_from_generator(c.family, c.theta)).epsilon(1e-6));
    CHECK(uq::archimedean_theta(c.family, tau) == doctest::Approx(c.theta).epsilon(1e-9));
  }
  // Published pairs: Frank θ = 5.736 has τ = 0.5 (Genest 1987's table), Clayton θ = 2 has 0.5,
  // Gumbel θ = 2 has 0.5; Frank's series near θ = 0 joins the closed form.
  CHECK(uq::archimedean_kendall_tau(ArchimedeanFamily::frank, 5.736) == doctest::Approx(0.5).epsilon(1e-3));
  CHECK(uq::archimedean_kendall_tau(ArchimedeanFamily::clayton, 2.0) == doctest::Approx(0.5));
  CHECK(uq::archimedean_kendall_tau(ArchimedeanFamily::gumbel, 2.0) == doctest::Approx(0.5));
  CHECK(uq::archimedean_kendall_tau(ArchimedeanFamily::frank, 0.999e-3) ==
        doctest::Approx(uq::archimedean_kendall_tau(ArchimedeanFamily::frank, 1.001e-3)).epsilon(3e-3));
  CHECK(uq::archimedean_kendall_tau(ArchimedeanFamily::frank, -3.0) ==
        doctest::Approx(-uq::archimedean_kendall_tau(ArchimedeanFamily::frank, 3.0)).epsilon(1e-12));
}

TEST_CASE("copulas: a sampled study has the copula's CDF and Kendall's tau, and keeps each marginal") {
  const auto dir = test::fresh_dir("copula_sampled");
  const std::size_t n = 8000;
  // 99.9 % Kolmogorov–Smirnov bound 1.95/√n for the marginals; the copula's CDF at a point is a
  // binomial mean (σ ≤ 0.5/√n), checked within 4σ; τ̂'s σ is below 2/(3√n) for any copula.
  const double ks = 1.95 / std::sqrt(static_cast<double>(n)), point = 4.0 * 0.5 / std::sqrt(static_cast<double>(n));
  const double tau_tol = 4.0 * 2.0 / (3.0 * std::sqrt(static_cast<double>(n)));
  for (const Case& c : {Case{ArchimedeanFamily::clayton, 2.0}, Case{ArchimedeanFamily::gumbel, 3.0},
                        Case{ArchimedeanFamily::frank, -8.0}}) {
    const char* type = c.family == ArchimedeanFamily::clayton ? "clayton"
                       : c.family == ArchimedeanFamily::gumbel ? "gumbel"
                                                                : "frank";
    CAPTURE(type);
    const auto out = dir / type;
    (void)test::run_quietly(copula_study(out, json::array({{{"type", type}, {"parameters", {"a", "b"}}, {"theta", c.theta}}}), n));
    const auto a = inputs_of(out, "a"), b = inputs_of(out, "b"), cc = inputs_of(out, "c");
    CHECK(ks_distance(a, lognormal_cdf) < ks);
    CHECK(ks_distance(b, [](double x) { return (x + 1.0) / 4.0; }) < ks);
    CHECK(std::abs(sample_kendall_tau(a, b) - uq::archimedean_kendall_tau(c.family, c.theta)) < tau_tol);
    CHECK(std::abs(sample_kendall_tau(a, cc)) < tau_tol);  // c is not in the block
    const ArchimedeanCopula copula(c.family, 0, 1, c.theta);
    for (double u : {0.05, 0.3, 0.7}) {
      for (double v : {0.05, 0.5, 0.95}) {
        double hits = 0.0;
        for (std::size_t i = 0; i < n; ++i) hits += (lognormal_cdf(a[i]) <= u && (b[i] + 1.0) / 4.0 <= v) ? 1.0 : 0.0;
        CAPTURE(u);
        CAPTURE(v);
        CHECK(std::abs(hits / static_cast<double>(n) - copula.cdf(u, v)) < point);
      }
    }
  }
}

TEST_CASE("copulas: a Gaussian block's normal scores have its correlations, and the kendall and spearman measures convert") {
  const auto dir = test::fresh_dir("copula_gaussian");
  const std::size_t n = 8000;
  const json matrix = {{1.0, 0.7, -0.3}, {0.7, 1.0, 0.2}, {-0.3, 0.2, 1.0}};
  (void)test::run_quietly(copula_study(dir / "g", json::array({{{"type", "gaussian"}, {"parameters", {"a", "b", "c"}}, {"matrix", matrix}}}), n));
  std::vector<std::vector<double>> z(3);
  const auto a = inputs_of(dir / "g", "a"), b = inputs_of(dir / "g", "b"), c = inputs_of(dir / "g", "c");
  for (std::size_t i = 0; i < n; ++i) {
    z[0].push_back(gsl_cdf_ugaussian_Pinv(lognormal_cdf(a[i])));
    z[1].push_back(gsl_cdf_ugaussian_Pinv((b[i] + 1.0) / 4.0));
    z[2].push_back(c[i]);
  }
  // Sample correlation of normal scores: σ ≈ (1 − ρ²)/√n; checked within 4σ + the (b) score's rounding.
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = i + 1; j < 3; ++j) {
      double sxy = 0, sxx = 0, syy = 0;
      for (std::size_t k = 0; k < n; ++k) sxy += z[i][k] * z[j][k], sxx += z[i][k] * z[i][k], syy += z[j][k] * z[j][k];
      const double rho = matrix[i][j].get<double>();
      CAPTURE(i);
      CAPTURE(j);
      CHECK(std::abs(sxy / std::sqrt(sxx * syy) - rho) < 4.0 * (1.0 - rho * rho) / std::sqrt(static_cast<double>(n)) + 1e-3);
    }
  }
  // Kendall's tau given directly: the sample's τ is that τ.
  (void)test::run_quietly(copula_study(dir / "k", json::array({{{"type", "gaussian"}, {"parameters", {"a", "c"}},
                                                                 {"matrix", {{1.0, -0.4}, {-0.4, 1.0}}}, {"measure", "kendall"}}}), n));
  CHECK(std::abs(sample_kendall_tau(inputs_of(dir / "k", "a"), inputs_of(dir / "k", "c")) + 0.4) <
        4.0 * 2.0 / (3.0 * std::sqrt(static_cast<double>(n))));
  CHECK(uq::gaussian_rho_from_spearman(0.5) == doctest::Approx(2.0 * std::sin(M_PI / 12.0)));
}

TEST_CASE("copulas: a rho = 1 block is comonotone, and lhs keeps the first member's strata") {
  const auto dir = test::fresh_dir("copula_edges");
  const std::size_t n = 200;
  (void)test::run_quietly(copula_study(dir / "one", json::array({{{"type", "gaussian"}, {"parameters", {"a", "c"}},
                                                                   {"matrix", {{1.0, 1.0}, {1.0, 1.0}}}}}), n));
  const auto a = inputs_of(dir / "one", "a"), c = inputs_of(dir / "one", "c");
  for (std::size_t i = 0; i < n; ++i) CHECK(gsl_cdf_ugaussian_Pinv(lognormal_cdf(a[i])) == doctest::Approx(c[i]).epsilon(1e-9));
  // Latin hypercube + a positive definite Gaussian block: the first member is the Cholesky factor's
  // first row, its own coordinate, so its N values fill the N strata one each.
  (void)test::run_quietly(copula_study(dir / "lhs", json::array({{{"type", "gaussian"}, {"parameters", {"b", "a"}},
                                                                   {"matrix", {{1.0, 0.8}, {0.8, 1.0}}}}}), n, "lhs"));
  std::vector<int> strata(n, 0);
  for (double x : inputs_of(dir / "lhs", "b")) ++strata[static_cast<std::size_t>((x + 1.0) / 4.0 * static_cast<double>(n))];
  CHECK(std::all_of(strata.begin(), strata.end(), [](int k) { return k == 1; }));
}

TEST_CASE("copulas: FORM over a Gaussian copula is the Nataf transform's exact beta") {
  // x1, x2 standard normal with normal-score correlation ρ: y = x1 + x2 ~ N(0, 2 + 2ρ), so
  // P(y < −t) has β = t/√(2 + 2ρ), which FORM in the independent germ space must find.
  const auto dir = test::fresh_dir("copula_form");
  const double rho = 0.6, t = 4.0;
  json doc = {{"name", "copula_form"},
              {"seed", 3},
              {"parameters", {{"x1", {{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}}},
                              {"x2", {{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}}}}},
              {"copulas", json::array({{{"type", "gaussian"}, {"parameters", {"x1", "x2"}}, {"matrix", {{1.0, rho}, {rho, 1.0}}}}})},
              {"sampler", {{"type", "mc"}, {"samples", 10}}},
              {"model", {{"type", "analytic.linear"}, {"intercept", 0.0}, {"coefficients", {{"x1", 1.0}, {"x2", 1.0}}}}},
              {"output", {{"dir", (dir / "form").string()}, {"figures", false}}},
              {"reliability", {{"output", "y"}, {"threshold", -t}, {"method", "form"}}}};
  uq::Study s = uq::build_study(doc, test::app_registry());
  const auto r = uq::run_reliability(s, uq::RunOptions::quiet());
  CHECK(r.summary["beta"].get<double>() == doctest::Approx(t / std::sqrt(2.0 + 2.0 * rho)).epsilon(1e-6));
}

TEST_CASE("copulas: bad blocks and independence-assuming samplers and statistics are refused at their paths") {
  const auto dir = test::fresh_dir("copula_refused");
  const auto refused = [&](const json& copulas, const std::string& path, const std::string& sampler = "mc") {
    return test::study_refused_at(copula_study(dir / "x", copulas, 10, sampler), path);
  };
  CHECK(refused(json::array({{{"type", "clayton"}, {"parameters", {"a", "bb"}}, {"theta", 1.0}}}), "/copulas/0/parameters/1"));
  CHECK(refused(json::array({{{"type", "clayton"}, {"parameters", {"a", "b"}}, {"theta", 1.0}},
                             {{"type", "frank"}, {"parameters", {"b", "c"}}, {"theta", 1.0}}}),
                "/copulas/1/parameters/0"));
  CHECK(refused(json::array({{{"type", "gumbel"}, {"parameters", {"a", "b", "c"}}, {"theta", 2.0}}}), "/copulas/0/parameters"));
  CHECK(refused(json::array({{{"type", "gumbel"}, {"parameters", {"a", "b"}}, {"theta", 0.5}}}), "/copulas/0/theta"));
  CHECK(refused(json::array({{{"type", "clayton"}, {"parameters", {"a", "b"}}, {"kendall_tau", -0.2}}}), "/copulas/0/kendall_tau"));
  CHECK(refused(json::array({{{"type", "frank"}, {"parameters", {"a", "b"}}, {"theta", 1.0}, {"kendall_tau", 0.2}}}), "/copulas/0"));
  CHECK(refused(json::array({{{"type", "frank"}, {"parameters", {"a", "b"}}}}), "/copulas/0"));
  CHECK(refused(json::array({{{"type", "gaussian"}, {"parameters", {"a", "b"}}}}), "/copulas/0/matrix"));
  CHECK(refused(json::array({{{"type", "gaussian"}, {"parameters", {"a", "b", "c"}},
                              {"matrix", {{1.0, 0.9, 0.9}, {0.9, 1.0, -0.9}, {0.9, -0.9, 1.0}}}}}),
                "/copulas/0/matrix"));
  CHECK(refused(json::array({{{"type", "gaussian"}, {"parameters", {"a", "b"}}, {"matrix", {{1.0, 0.5}, {0.4, 1.0}}}}}),
                "/copulas/0/matrix/1/0"));
  CHECK(refused(json::array({{{"type", "t"}, {"parameters", {"a", "b"}}}}), "/copulas/0/type"));
  const json ok = json::array({{{"type", "clayton"}, {"parameters", {"a", "b"}}, {"theta", 1.0}}});
  CHECK(refused(ok, "/copulas", "saltelli"));
  json pce = copula_study(dir / "x", ok, 10, "lhs");
  pce["statistics"] = json::array({{{"type", "pce"}, {"outputs", {"y"}}}});
  CHECK(test::study_refused_at(pce, "/statistics/0"));
  CHECK_NOTHROW((void)uq::build_study(copula_study(dir / "x", ok, 10, "sobol"), test::app_registry()));
}
