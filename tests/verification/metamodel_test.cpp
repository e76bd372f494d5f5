// Metamodels (uq/metamodels/polynomial_chaos.*, metamodel_statistic.*): the orthonormal bases
// against Gauss quadrature, the hyperbolic index set's size, a polynomial model expanded exactly
// (Q² = 1, the linear model's Sobol' indices a_i²σ_i²/Σ), and Ishigami's Sobol' indices from
// ≤ 500 evaluations within 0.02 (the criterion), for both the PCE and kriging.
// Ishigami (a = 7, b = 0.1, x_i ~ U(−π, π)): V = a²/8 + bπ⁴/5 + b²π⁸/18 + 1/2,
// V1 = (1 + bπ⁴/5)²/2, V2 = a²/8, V13 = b²π⁸(1/18 − 1/50): S1 0.3139, S2 0.4424, S3 0,
// ST1 0.5576, ST2 0.4424, ST3 0.2437.

#include <doctest/doctest.h>

#include <gsl/gsl_integration.h>

#include <cmath>
#include <random>

#include "tests/study_support.hpp"
#include "tests/support.hpp"
#include "uq/run/runner.hpp"
#include "uq/bayes/emulator.hpp"
#include "uq/metamodels/polynomial_chaos.hpp"
#include "uq/metamodels/sparse_chaos.hpp"

using namespace rdea;
using nlohmann::json;

TEST_CASE("polynomial chaos: Legendre and Hermite bases are orthonormal (Gauss quadrature), the hyperbolic set's size") {
  const int p = 10;
  for (const auto& rule : {std::pair{uq::PolyFamily::legendre, gsl_integration_fixed_legendre},
                           std::pair{uq::PolyFamily::hermite, gsl_integration_fixed_hermite}}) {
    const uq::PolyFamily family = rule.first;
    const gsl_integration_fixed_type* type = rule.second;
    // Gauss rules exact to degree 2·30 − 1; Hermite's weight e^{−x²} is the normal's with x = ξ/√2.
    gsl_integration_fixed_workspace* w =
        gsl_integration_fixed_alloc(type, 30, family == uq::PolyFamily::legendre ? -1.0 : 0.0, 1.0, 0.0, 0.0);
    const double* nodes = gsl_integration_fixed_nodes(w);
    const double* weights = gsl_integration_fixed_weights(w);
    std::vector<double> psi(p + 1);
    std::vector<std::vector<double>> gram(p + 1, std::vector<double>(p + 1, 0.0));
    for (std::size_t k = 0; k < 30; ++k) {
      const bool legendre = family == uq::PolyFamily::legendre;
      const double xi = legendre ? nodes[k] : std::sqrt(2.0) * nodes[k];
      const double wk = legendre ? 0.5 * weights[k] : weights[k] / std::sqrt(M_PI);
      uq::orthonormal_values(family, p, xi, psi);
      for (int a = 0; a <= p; ++a) {
        for (int b = 0; b <= p; ++b) gram[a][b] += wk * psi[a] * psi[b];
      }
    }
    gsl_integration_fixed_free(w);
    for (int a = 0; a <= p; ++a) {
      for (int b = 0; b <= p; ++b) CHECK(gram[a][b] == doctest::Approx(a == b ? 1.0 : 0.0).epsilon(1e-10).scale(1.0));
    }
  }
  // Total degree p in d dimensions: C(p + d, d) terms; q < 1 keeps fewer, never the pure terms fewer.
  CHECK(uq::hyperbolic_indices(3, 5, 1.0).size() == 56);
  CHECK(uq::hyperbolic_indices(10, 3, 1.0).size() == 286);
  const auto h = uq::hyperbolic_indices(3, 10, 0.5);
  CHECK(h.size() < uq::hyperbolic_indices(3, 10, 1.0).size());
  CHECK(std::find(h.begin(), h.end(), std::vector<int>{0, 10, 0}) != h.end());
  CHECK(h.front() == std::vector<int>{0, 0, 0});
}

namespace {

json metamodel_study(const std::filesystem::path& out, const json& model, const json& parameters, std::size_t n,
                     const json& statistics) {
  return {{"name", "metamodel"},
          {"seed", 17},
          {"parameters", parameters},
          {"sampler", {{"type", "lhs"}, {"samples", n}}},
          {"model", model},
          {"statistics", statistics},
          {"output", {{"dir", out.string()}, {"figures", false}}}};
}

/// Ishigami's exact first and total indices at a = 7, b = 0.1 (x_i ~ U(−π, π)):
/// V = a²/8 + bπ⁴/5 + b²π⁸/18 + 1/2, V₁ = (1 + bπ⁴/5)²/2, V₂ = a²/8, V₁₃ = b²π⁸(1/18 − 1/50).
std::pair<std::vector<double>, std::vector<double>> ishigami_indices() {
  const double a = 7, b = 0.1, pi4 = std::pow(M_PI, 4), pi8 = pi4 * pi4;
  const double v = a * a / 8 + b * pi4 / 5 + b * b * pi8 / 18 + 0.5;
  const double v1 = 0.5 * std::pow(1 + b * pi4 / 5, 2), v2 = a * a / 8, v13 = b * b * pi8 * (1.0 / 18 - 1.0 / 50);
  return {{v1 / v, v2 / v, 0.0}, {(v1 + v13) / v, v2 / v, v13 / v}};
}

json ishigami_parameters() {
  const json u = {{"type", "uniform"}, {"lower", -M_PI}, {"upper", M_PI}};
  return {{"x1", u}, {"x2", u}, {"x3", u}};
}

}  // namespace

TEST_CASE("pce: a linear model of normal and uniform inputs is expanded exactly") {
  const auto dir = test::fresh_dir("pce_linear");
  // y = 0.5 + 1.5 x1 − 2 x2, x1 ~ N(1, 2), x2 ~ U(0, 3): Var = 1.5²·4 + 2²·0.75 = 12, S1 = 0.75.
  json study = test::linear_study(60, dir / "out");
  study["statistics"] = json::array({{{"type", "pce"}, {"outputs", {"y"}}, {"max_degree", 3}}});
  uq::Study s = uq::build_study(study, test::app_registry());
  const auto r = uq::run_study(s, uq::RunOptions::quiet());
  const auto& p = r.summary["relations"]["pce"]["y"];
  INFO(p.dump());
  CHECK(p["loo_q2"].get<double>() == doctest::Approx(1.0).epsilon(1e-10));
  CHECK(p["mean"].get<double>() == doctest::Approx(0.5 + 1.5 - 3.0).epsilon(1e-10));
  CHECK(p["variance"].get<double>() == doctest::Approx(12.0).epsilon(1e-10));
  CHECK(p["first_order"]["x1"].get<double>() == doctest::Approx(0.75).epsilon(1e-10));
  CHECK(p["total_order"]["x2"].get<double>() == doctest::Approx(0.25).epsilon(1e-10));
}

TEST_CASE("pce and kriging: Ishigami's Sobol' indices within 0.02 from 500 (PCE) and 450 (kriging) evaluations") {
  const auto dir = test::fresh_dir("metamodel_ishigami");
  const auto exact = ishigami_indices();  // named, not a structured binding: doctest captures (clang)
  const std::vector<double>& s1 = exact.first;
  const std::vector<double>& st = exact.second;
  const json model = {{"type", "analytic.ishigami"}, {"a", 7.0}, {"b", 0.1}};
  for (const auto& run : {std::pair{std::string("pce"), std::size_t{500}}, std::pair{std::string("kriging"), std::size_t{450}}}) {
    const std::string kind = run.first;
    const std::size_t n = run.second;
    CAPTURE(kind);
    json stat = {{"type", kind}, {"outputs", {"y"}}};
    if (kind == "pce") stat["max_degree"] = 16, stat["q_norm"] = 0.5;
    uq::Study s = uq::build_study(metamodel_study(dir / kind, model, ishigami_parameters(), n, json::array({stat})),
                                  test::app_registry());
    const auto r = uq::run_study(s, uq::RunOptions::quiet());
    const auto& m = r.summary["relations"][kind]["y"];
    MESSAGE(kind << " on Ishigami: " << m["first_order"].dump() << " " << m["total_order"].dump() << " Q2 " << m["loo_q2"]
                 << (kind == "pce" ? " degree " + m["degree"].dump() + ", " + m["terms"].dump() + " terms" : std::string()));
    const char* names[] = {"x1", "x2", "x3"};
    for (std::size_t i = 0; i < 3; ++i) {
      CHECK(std::abs(m["first_order"][names[i]].get<double>() - s1[i]) < 0.02);
      CHECK(std::abs(m["total_order"][names[i]].get<double>() - st[i]) < 0.02);
    }
    CHECK(m["loo_q2"].get<double>() > 0.95);
  }
}

TEST_CASE("pce, kriging: a study without parameters is refused at the statistic") {
  const auto dir = test::fresh_dir("metamodel_refused");
  for (const char* kind : {"pce", "kriging"}) {
    const json study = {{"name", "no_parameters"},
                        {"seed", 1},
                        {"sampler", {{"type", "mc"}, {"samples", 10}}},
                        {"model", {{"type", "bar.dynamic"}, {"segments", 4}}},
                        {"statistics", json::array({{{"type", kind}, {"outputs", {"effective_modulus"}}}})},
                        {"output", {{"dir", (dir / "out").string()}, {"figures", false}}}};
    CHECK(test::study_refused_at(study, "/statistics/0"));
  }
}

TEST_CASE("lars: on orthogonal columns the order is by correlation, and a sparse polynomial is found among more terms than samples") {
  // Orthogonal ±1 columns of a 2³ factorial: LAR brings them in by |correlation| with y.
  Eigen::MatrixXd x(8, 3);
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 3; ++j) x(i, j) = ((i >> j) & 1) ? 1.0 : -1.0;
  }
  const Eigen::VectorXd y = 3.0 * x.col(0) + 1.0 * x.col(1) - 2.0 * x.col(2);
  CHECK(uq::lar_order(x, y, 3) == std::vector<Eigen::Index>{0, 2, 1});
  // y = 2 + 3ψ₁(ξ₁) + 1.5ψ₁(ξ₃)ψ₁(ξ₇) − 0.8ψ₂(ξ₅) + 0.5ψ₃(ξ₁₀) of 10 uniform inputs (orthonormal
  // Legendre): 4 of the 285 non-constant terms of total degree 3, from 80 samples. Hybrid LAR must
  // find exactly them and their coefficients (least squares on the exact terms is exact).
  const std::size_t d = 10, n = 80;
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::MatrixXd xi(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(d));
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  std::vector<double> psi(4);
  auto p = [&](double t, int k) {
    uq::orthonormal_values(uq::PolyFamily::legendre, 3, t, psi);
    return psi[static_cast<std::size_t>(k)];
  };
  for (Eigen::Index i = 0; i < xi.rows(); ++i) {
    for (Eigen::Index j = 0; j < xi.cols(); ++j) xi(i, j) = unit(rng);
    v(i) = 2.0 + 3.0 * p(xi(i, 0), 1) + 1.5 * p(xi(i, 2), 1) * p(xi(i, 6), 1) - 0.8 * p(xi(i, 4), 2) + 0.5 * p(xi(i, 9), 3);
  }
  const std::vector<uq::PolyFamily> families(d, uq::PolyFamily::legendre);
  const uq::PceFit f = uq::fit_pce_lars(xi, v, families, 3, 1.0);
  CHECK(f.degree == 3);
  CHECK(f.candidates == 286);
  REQUIRE(f.indices.size() == 4 + 1);
  CHECK(f.loo_q2 == doctest::Approx(1.0).epsilon(1e-10));
  CHECK(f.mean == doctest::Approx(2.0).epsilon(1e-10));
  CHECK(f.variance == doctest::Approx(9.0 + 2.25 + 0.64 + 0.25).epsilon(1e-10));
  CHECK(f.first[0] == doctest::Approx(9.0 / 12.14).epsilon(1e-10));
  CHECK(f.total[6] == doctest::Approx(2.25 / 12.14).epsilon(1e-10));
  const std::vector<std::vector<int>> truth = {{0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, {1, 0, 0, 0, 0, 0, 0, 0, 0, 0},
                                               {0, 0, 0, 0, 2, 0, 0, 0, 0, 0}, {0, 0, 1, 0, 0, 0, 1, 0, 0, 0},
                                               {0, 0, 0, 0, 0, 0, 0, 0, 0, 3}};
  for (const auto& t : truth) CHECK(std::find(f.indices.begin(), f.indices.end(), t) != f.indices.end());
}

TEST_CASE("pce lars: Ishigami's Sobol' indices within 0.02 from 200 evaluations, where full least squares falls short") {
  const auto dir = test::fresh_dir("pce_lars_ishigami");
  const auto exact = ishigami_indices();  // named, not a structured binding: doctest captures (clang)
  const std::vector<double>& s1 = exact.first;
  const std::vector<double>& st = exact.second;
  const json model = {{"type", "analytic.ishigami"}, {"a", 7.0}, {"b", 0.1}};
  const char* names[] = {"x1", "x2", "x3"};
  double worst_lars = 0.0, worst_ls = 0.0;
  for (const std::string method : {"lars", "least_squares"}) {
    json stat = {{"type", "pce"}, {"outputs", {"y"}}, {"max_degree", 16}, {"q_norm", 0.75}, {"method", method}};
    uq::Study s = uq::build_study(metamodel_study(dir / method, model, ishigami_parameters(), 200, json::array({stat})),
                                  test::app_registry());
    const auto r = uq::run_study(s, uq::RunOptions::quiet());
    const auto& m = r.summary["relations"]["pce"]["y"];
    MESSAGE(method << " on Ishigami, 200 points: " << m.dump());
    double& worst = method == "lars" ? worst_lars : worst_ls;
    for (std::size_t i = 0; i < 3; ++i) {
      worst = std::max({worst, std::abs(m["first_order"][names[i]].get<double>() - s1[i]),
                        std::abs(m["total_order"][names[i]].get<double>() - st[i])});
    }
  }
  CHECK(worst_lars < 0.02);
  CHECK(worst_lars < worst_ls);
}

TEST_CASE("emulator pce: a quadratic is predicted exactly with no error variance, and kriging's is the GP's own") {
  // y = 1 + 2x₁ − 3x₁x₂ + x₂² on 30 points of [0, 1]²: degree 2 in ξ = 2x − 1 holds it exactly.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd x(30, 2);
  Eigen::VectorXd y(30);
  const auto f = [](double a, double b) { return 1.0 + 2.0 * a - 3.0 * a * b + b * b; };
  for (Eigen::Index i = 0; i < 30; ++i) {
    x(i, 0) = unit(rng), x(i, 1) = unit(rng);
    y(i) = f(x(i, 0), x(i, 1));
  }
  uq::bayes::EmulatorOptions o;
  o.kind = uq::bayes::EmulatorKind::pce;
  const auto pce = uq::bayes::fit_emulator(x, y, Eigen::VectorXd::Zero(30), o);
  const Eigen::Vector2d at(0.3, 0.8);
  CHECK(pce->predict(at).mean == doctest::Approx(f(0.3, 0.8)).epsilon(1e-10));
  CHECK(pce->predict(at).variance == doctest::Approx(0.0).scale(1.0).epsilon(1e-12));
  CHECK(pce->to_json()["type"] == "pce");
  CHECK(pce->to_json()["degree"].get<int>() <= 3);
  // With noise of known variance 0.01 added, the error variance is what the leave-one-out residuals
  // hold beyond it: small beside the noise itself.
  std::normal_distribution<double> noise(0.0, 0.1);
  Eigen::VectorXd yn = y;
  for (Eigen::Index i = 0; i < 30; ++i) yn(i) += noise(rng);
  const auto noisy = uq::bayes::fit_emulator(x, yn, Eigen::VectorXd::Constant(30, 0.01), o);
  CHECK(noisy->predict(at).variance < 0.01);
  CHECK(std::abs(noisy->predict(at).mean - f(0.3, 0.8)) < 0.15);
  o.kind = uq::bayes::EmulatorKind::kriging;
  const auto gp = uq::bayes::fit_emulator(x, y, Eigen::VectorXd::Zero(30), o);
  const auto direct = uq::bayes::GaussianProcess::fit(x, y, Eigen::VectorXd::Zero(30), o.gp);
  CHECK(gp->predict(at).mean == direct.predict(at).mean);
  CHECK(gp->predict(at).variance == direct.predict(at).variance);
}
