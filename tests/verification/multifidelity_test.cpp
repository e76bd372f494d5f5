// Multi-fidelity Monte Carlo (uq/statistics/multifidelity_estimators.hpp, uq/multifidelity/multifidelity.hpp):
// the allocations against their closed forms, the estimators' bias, variance and interval coverage
// against theory on correlated Gaussians, one field seen by several models, and whole studies.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include <sys/wait.h>

#include "apps/export_csv.hpp"
#include "tests/field_support.hpp"
#include "tests/support.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/multifidelity/multifidelity.hpp"
#include "uq/statistics/multifidelity_estimators.hpp"

using namespace rdea;
using nlohmann::json;
namespace fs = std::filesystem;

TEST_CASE("mfmc allocation: two models give Peherstorfer's ratio, and its variance factor times the cost is the work") {
  // w = (1, 0.01), ρ = 0.9: r = √(w0 ρ² / (w1 (1 − ρ²))) = √(0.81 / 0.0019) = 20.647;
  // work = (√(w0 (1 − ρ²)) + √(w1 ρ²))² = (√0.19 + √0.0081)² = 0.275855.
  const std::vector<double> w{1.0, 0.01}, rho{1.0, 0.9};
  const auto a = uq::mf::mfmc_allocation(w, rho);
  REQUIRE(a.models == std::vector<std::size_t>{0, 1});
  CHECK(a.ratios[1] == doctest::Approx(std::sqrt(0.81 / 0.0019)).epsilon(1e-12));
  CHECK(a.work == doctest::Approx(std::pow(std::sqrt(0.19) + 0.09, 2)).epsilon(1e-12));
  CHECK(a.variance_factor * a.cost_per_sample() == doctest::Approx(a.work).epsilon(1e-12));
  // A negative correlation serves as well as a positive one (α takes the sign).
  const std::vector<double> rho_negative{1.0, -0.9};
  CHECK(uq::mf::mfmc_allocation(w, rho_negative).work == doctest::Approx(a.work).epsilon(1e-12));
}

TEST_CASE("mfmc allocation: a model too dear for its correlation is left out, and models are ordered by correlation") {
  // w1/w0 = 0.9 with ρ = 0.5: the cost condition w0/w1 = 1.11 > (1 − 0.25)/0.25 = 3 fails: plain MC.
  const std::vector<double> w{1.0, 0.9}, rho{1.0, 0.5};
  const auto plain = uq::mf::mfmc_allocation(w, rho);
  CHECK(plain.models == std::vector<std::size_t>{0});
  CHECK(plain.work == doctest::Approx(1.0));
  CHECK(plain.variance_factor == doctest::Approx(1.0));
  // Three models given out of order: the 0.95 one comes before the 0.7 one whatever the listing.
  const std::vector<double> w3{1.0, 0.001, 0.05}, rho3{1.0, 0.7, 0.95};
  const auto a = uq::mf::mfmc_allocation(w3, rho3);
  REQUIRE(a.models == std::vector<std::size_t>{0, 2, 1});
  CHECK(a.ratios[1] < a.ratios[2]);
  // Each ratio from Theorem 3.4: r_i = √(w0 (ρ_i² − ρ_{i+1}²) / (w_i (1 − ρ_1²))).
  CHECK(a.ratios[1] == doctest::Approx(std::sqrt((0.9025 - 0.49) / (0.05 * 0.0975))).epsilon(1e-12));
  CHECK(a.ratios[2] == doctest::Approx(std::sqrt(0.49 / (0.001 * 0.0975))).epsilon(1e-12));
  CHECK(a.variance_factor * a.cost_per_sample() == doctest::Approx(a.work).epsilon(1e-12));
  // No subset beats the chosen one (the search is exhaustive): the pairs alone do worse.
  const std::vector<double> w_a{1.0, 0.05}, r_a{1.0, 0.95}, w_b{1.0, 0.001}, r_b{1.0, 0.7};
  CHECK(a.work < uq::mf::mfmc_allocation(w_a, r_a).work);
  CHECK(a.work < uq::mf::mfmc_allocation(w_b, r_b).work);
  CHECK_THROWS_AS(uq::mf::mfmc_allocation(std::vector<double>{1.0, 0.0}, rho), std::invalid_argument);
}

TEST_CASE("mlmc allocation: N_l = eps^-2 sqrt(V_l / C_l) sum_j sqrt(V_j C_j) meets the target variance exactly") {
  const std::vector<double> v{4.0, 0.25, 0.01}, c{0.01, 0.1, 1.0};
  const double eps2 = 1e-4;
  const auto n = uq::mf::mlmc_allocation(v, c, eps2);
  const double sum = std::sqrt(0.04) + std::sqrt(0.025) + std::sqrt(0.01);
  CHECK(n[0] == doctest::Approx(std::sqrt(400.0) * sum / eps2).epsilon(1e-12));
  double variance = 0;
  for (std::size_t l = 0; l < 3; ++l) variance += v[l] / n[l];
  CHECK(variance == doctest::Approx(eps2).epsilon(1e-12));
}

namespace {

// Model 0: f0 = x + 0.5 e0 (high fidelity); model 1: f1 = x + 0.2 e1 + 0.3 (biased), x ~ N(2, 1), e ~ N(0, 1):
// σ0² = 1.25, σ1² = 1.04, Cov = 1, ρ = 1/√(1.3): E[f0] = 2.
struct MfPair {
  std::mt19937_64 rng;
  std::normal_distribution<double> n01{0.0, 1.0};
  void draw(double& f0, double& f1) {
    const double x = 2.0 + n01(rng);
    f0 = x + 0.5 * n01(rng);
    f1 = x + 0.2 * n01(rng) + 0.3;
  }
};

}  // namespace

TEST_CASE("mfmc estimate: unbiased, with the variance of theory and a 95 % interval that covers in 95 % of studies") {
  // Var(ŷ) = σ0² (1/N0 − (1/N0 − 1/N1) ρ²) at the optimal α = Cov/σ1²; here with α estimated.
  const std::size_t n0 = 40, n1 = 400;
  const double s00 = 1.25, rho2 = 1.0 / 1.3;
  const double theory = s00 * (1.0 / n0 - (1.0 / n0 - 1.0 / n1) * rho2);
  MfPair pair{std::mt19937_64(2027)};
  const int studies = 4000;
  double sum = 0, sum2 = 0, reported = 0;
  int covered = 0;
  for (int s = 0; s < studies; ++s) {
    std::vector<std::vector<double>> v(2);
    for (std::size_t i = 0; i < n1; ++i) {
      double f0 = 0, f1 = 0;
      pair.draw(f0, f1);
      if (i < n0) v[0].push_back(f0);
      v[1].push_back(f1);
    }
    const auto e = uq::mf::mfmc_estimate(v, 0.95);
    sum += e.mean;
    sum2 += e.mean * e.mean;
    reported += e.variance;
    covered += std::abs(e.mean - 2.0) <= e.half_width ? 1 : 0;
  }
  const double mean = sum / studies, variance = sum2 / studies - mean * mean;
  // Bias within 4 standard errors of the mean of 4000 estimates.
  CHECK(std::abs(mean - 2.0) < 4.0 * std::sqrt(theory / studies));
  // The spread of the estimates: χ² bounds of 4000 draws (±~4.5 % at 3σ) plus α's estimation
  // (O(1/N0) more variance: +~2.5 % at N0 = 40), so within 8 %.
  CHECK(variance == doctest::Approx(theory).epsilon(0.08));
  CHECK(reported / studies == doctest::Approx(theory).epsilon(0.08));
  // Coverage 95 % ± 3 binomial σ (0.34 %·3 ≈ 1 %) plus the plug-in's small-sample loss.
  CHECK(covered / double(studies) > 0.93);
  CHECK(covered / double(studies) < 0.97);
  // The plain mean of the 40 high-fidelity samples has σ0²/N0: MFMC cut it by (1 − ρ²(1 − N0/N1)).
  CHECK(theory / (s00 / n0) == doctest::Approx(1 - rho2 * 0.9).epsilon(1e-12));
}

TEST_CASE("mlmc estimate: unbiased, the variance is the sum of the levels', and its interval covers in 95 % of studies") {
  // Y0 = f1 on its own samples, Y1 = f0 − f1 on others: E = E[f1] + E[f0 − f1] = 2 exactly;
  // Var(Y0) = 1.04, Var(Y1) = 0.25 + 0.04 = 0.29.
  const std::size_t n_coarse = 300, n_fine = 30;
  const double theory = 1.04 / n_coarse + 0.29 / n_fine;
  MfPair pair{std::mt19937_64(2028)};
  const int studies = 4000;
  double sum = 0, sum2 = 0;
  int covered = 0;
  for (int s = 0; s < studies; ++s) {
    std::vector<std::vector<double>> y(2);
    for (std::size_t i = 0; i < n_coarse; ++i) {
      double f0 = 0, f1 = 0;
      pair.draw(f0, f1);
      y[0].push_back(f1);
    }
    for (std::size_t i = 0; i < n_fine; ++i) {
      double f0 = 0, f1 = 0;
      pair.draw(f0, f1);
      y[1].push_back(f0 - f1);
    }
    const auto e = uq::mf::mlmc_estimate(y, 0.95);
    sum += e.mean;
    sum2 += e.mean * e.mean;
    covered += std::abs(e.mean - 2.0) <= e.half_width ? 1 : 0;
    if (s == 0) {  // Welch–Satterthwaite's degrees of freedom lie between the smallest level's and the total's
      CHECK(e.dof > n_fine - 1.0);
      CHECK(e.dof < n_coarse + n_fine - 2.0);
    }
  }
  const double mean = sum / studies, variance = sum2 / studies - mean * mean;
  CHECK(std::abs(mean - 2.0) < 4.0 * std::sqrt(theory / studies));
  CHECK(variance == doctest::Approx(theory).epsilon(0.07));
  CHECK(covered / double(studies) > 0.935);
  CHECK(covered / double(studies) < 0.965);
}

TEST_CASE("one field for several point sets: values at shared points are equal, and across sets correlated as the kernel") {
  // Two jittered lattices in one box prepared as their union: the correlation between set A's
  // point p and set B's point q over 3000 realizations must be ρ(p − q) (Cholesky: exact), within
  // its sampling error (SE of r ≈ (1 − ρ²)/√n ≤ 0.018: 4.5 SE = 0.08).
  const auto a = test::jittered_points(3, 3, 3, 0.01, 1);
  const auto b = test::jittered_points(4, 4, 4, 0.0075, 2);
  std::vector<uq::Point3> all = a;
  all.insert(all.end(), b.begin(), b.end());
  all.push_back(a[5]);  // a point given twice is one point, so one value
  std::vector<std::uint32_t> rows_a, rows_b;
  for (std::uint32_t i = 0; i < a.size(); ++i) rows_a.push_back(i);
  for (std::uint32_t i = 0; i < b.size(); ++i) rows_b.push_back(static_cast<std::uint32_t>(a.size() + i));
  rows_b.push_back(5);
  auto make = [&] {
    uq::FieldSet set;
    uq::FieldDefinition f;
    f.name = "g";
    f.kernel = test::kernel({{"type", "squared_exponential"}, {"theta", 0.02}});
    f.generator = test::generator({{"type", "cholesky"}});
    f.marginal = test::distribution({{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}});
    set.add(std::move(f));
    return set;
  };
  uq::FieldSet set_a = make(), set_b = make();
  set_a.prepare_shared(all, rows_a);
  set_b.prepare_shared(all, rows_b);
  const std::size_t n = 3000;
  const std::size_t p = 4, q = 21;  // a pair at a lag of about 0.4 θ
  const auto kernel = test::kernel({{"type", "squared_exponential"}, {"theta", 0.02}});
  const double expected = kernel->correlation(a[p], b[q]);
  REQUIRE(expected > 0.2);
  REQUIRE(expected < 0.9);
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    uq::FieldValues va, vb;
    uq::FieldReport report;
    set_a.realize(11, i, va, report);
    set_b.realize(11, i, vb, report);
    REQUIRE(va.values[0].size() == a.size());
    REQUIRE(vb.values[0].size() == b.size() + 1);
    REQUIRE(vb.values[0].back() == va.values[0][5]);  // the same point, the same value, bit for bit
    sxy += va.values[0][p] * vb.values[0][q];
    sxx += va.values[0][p] * va.values[0][p];
    syy += vb.values[0][q] * vb.values[0][q];
  }
  CHECK(sxy / std::sqrt(sxx * syy) == doctest::Approx(expected).epsilon(0.08 / expected));
}

namespace {

fs::path mf_fresh(const std::string& name) {
  const fs::path dir = fs::path(RDEA_TEST_TMP) / name;
  fs::remove_all(dir);
  return dir;
}

// y_fine = x1 + 0.5 x2 (level 1), y_coarse = x1 (level 0), x1 ~ N(1, 1), x2 ~ N(2, 1):
// E[y_fine] = 2, σ² = 1.25, ρ = 1/√1.25 = 0.894.
json mf_linear_levels(const fs::path& out, const std::string& estimator, std::uint64_t seed) {
  return {{"name", "mf"},
          {"seed", seed},
          {"sampler", {{"type", "mc"}, {"samples", 1}}},
          {"parameters", {{"x1", {{"type", "normal"}, {"mean", 1.0}, {"std", 1.0}}},
                          {"x2", {{"type", "normal"}, {"mean", 2.0}, {"std", 1.0}}}}},
          {"model", {{"type", "analytic.linear"}, {"coefficients", {{"x1", 1.0}, {"x2", 0.5}}}}},
          {"multifidelity",
           {{"estimator", estimator},
            {"pilot_samples", 20},
            {"levels", {{{"set", {{"/model/coefficients", {{"x1", 1.0}, {"x2", 0.0}}}}}, {"cost_s", 0.01}},
                        {{"set", json::object()}, {"cost_s", 1.0}}}},
            {"target", {{"output", "y"}, {"equivalent_samples", 200}}}}},
          {"execution", {{"samples_at_once", 1}}},
          {"output", {{"dir", out.string()}, {"figures", false}}}};
}

uq::MultifidelityResult mf_run(const json& doc, bool resume = false) {
  const uq::Study base = uq::build_study(doc, test::registry());
  const uq::Multifidelity mf = uq::expand_multifidelity(base.resolved, test::registry(), {});
  return uq::run_multifidelity(mf, test::registry(), uq::RunOptions::quiet(resume));
}

}  // namespace

TEST_CASE("multi-fidelity study (mfmc, analytic.linear): the counts follow the pilot, the estimate covers the mean, "
          "and the spread over seeds is the reported variance") {
  const int seeds = 12;
  double sum = 0, sum2 = 0, reported = 0;
  int covered = 0;
  for (int s = 0; s < seeds; ++s) {
    const fs::path dir = mf_fresh("mf_mfmc_" + std::to_string(s));
    const auto r = mf_run(mf_linear_levels(dir, "mfmc", 100 + s));
    const json& a = r.summary["allocation"];
    const double rho = a["pilot"][1]["correlation"].get<double>();  // the coarse level, by the pilot
    CHECK(rho == doctest::Approx(1 / std::sqrt(1.25)).epsilon(0.2));
    // Theorem 3.4 with the given costs: N_coarse / N_fine = √(1 · ρ² / (0.01 (1 − ρ²))), N_fine = 200 × factor.
    const auto n = a["samples"].get<std::vector<std::size_t>>();
    const double ratio = std::sqrt(rho * rho / (0.01 * (1 - rho * rho)));
    const double factor = (1 - rho * rho) + rho * rho / ratio;
    CHECK(std::abs(static_cast<double>(n[1]) - std::max(20.0, 200 * factor)) <= 1.0);
    CHECK(std::abs(static_cast<double>(n[0]) - 200 * factor * ratio) <= 1.0);
    const json& y = r.summary["outputs"]["y"];
    const double mean = y["mean"].get<double>();
    sum += mean;
    sum2 += mean * mean;
    reported += std::pow(y["std_error"].get<double>(), 2);
    covered += std::abs(mean - 2.0) <= y["half_width"].get<double>() ? 1 : 0;
    // The fine samples alone would need ~200 for this variance: MFMC spent far less model time.
    CHECK(r.summary["cost"]["ratio"].get<double>() < 0.6);
    CHECK(fs::exists(dir / "results.h5"));
  }
  const double mean = sum / seeds;
  // 12 estimates: their mean within 3.5 of its standard errors, their spread within the χ²(11) 99.8 % range.
  CHECK(std::abs(mean - 2.0) < 3.5 * std::sqrt(reported / seeds / seeds));
  const double spread = (sum2 - seeds * mean * mean) / (seeds - 1);
  CHECK(spread / (reported / seeds) > 0.22);
  CHECK(spread / (reported / seeds) < 2.6);
  CHECK(covered >= 9);
}

TEST_CASE("multi-fidelity study (mlmc, analytic.linear): the level differences on their own seeds give the mean") {
  const fs::path dir = mf_fresh("mf_mlmc");
  const auto r = mf_run(mf_linear_levels(dir, "mlmc", 7));
  const json& y = r.summary["outputs"]["y"];
  // Y1 = 0.5 x2 has variance 0.25 and Y0 = x1 has 1: the pilot sees them.
  CHECK(r.summary["allocation"]["pilot"][1]["variance"].get<double>() == doctest::Approx(0.25).epsilon(0.7));
  CHECK(std::abs(y["mean"].get<double>() - 2.0) <= y["half_width"].get<double>());
  // Runs: level_0 (seed 7), level_1 and level_1_coarse (seed 8), the pair sharing samples.
  REQUIRE(r.summary["runs"].size() == 3);
  CHECK(r.summary["runs"][1]["seed"] == 8);
  CHECK(r.summary["runs"][2]["seed"] == 8);
  CHECK(r.summary["runs"][1]["samples"] == r.summary["runs"][2]["samples"]);
  // The variance target of 200 fine samples, 1.25 / 200, is met up to the pilot's error.
  CHECK(y["equivalent_plain_samples"].get<double>() > 100);
}

TEST_CASE("multi-fidelity study: two levels of fields.probe see one field (the shared corner agrees in every sample), "
          "and an interrupted run resumes to the same result") {
  const fs::path dir = mf_fresh("mf_probe");
  json doc = {{"name", "mfp"},
              {"seed", 3},
              {"sampler", {{"type", "mc"}, {"samples", 1}}},
              {"fields", {{"a", {{"kernel", {{"type", "squared_exponential"}, {"theta", 2.0}}},
                                 {"generator", {{"type", "cholesky"}}},
                                 {"marginal", {{"type", "normal"}, {"mean", 1.0}, {"std", 0.3}}}}}}},
              {"model", {{"type", "fields.probe"}, {"lower", {0.0, 0.0, 0.0}}, {"upper", {1.0, 1.0, 1.0}},
                         {"n", {5, 5, 5}}}},
              {"multifidelity", {{"pilot_samples", 10},
                                 {"levels", {{{"set", {{"/model/n", {2, 2, 2}}}}, {"cost_s", 0.1}},
                                             {{"cost_s", 1.0}}}},
                                 {"target", {{"output", "a_mean"}, {"equivalent_samples", 40}}}}},
              {"execution", {{"samples_at_once", 1}}},
              {"output", {{"dir", dir.string()}, {"figures", false}}}};
  const auto r = mf_run(doc);
  const auto first_coarse = uq::Hdf5File(dir / "level_0" / "results.h5", uq::Hdf5File::Mode::read_only).read_doubles("/outputs/a_first");
  const auto first_fine = uq::Hdf5File(dir / "level_1" / "results.h5", uq::Hdf5File::Mode::read_only).read_doubles("/outputs/a_first");
  REQUIRE(first_coarse.size() >= 10);
  REQUIRE(first_fine.size() >= 10);
  for (std::size_t i = 0; i < std::min(first_fine.size(), first_coarse.size()); ++i) CHECK(first_fine[i] == first_coarse[i]);
  // The grid means of a field with θ = 2 over a unit box are strongly correlated between levels.
  REQUIRE(r.summary["outputs"]["a_mean"]["models"].size() == 2);
  CHECK(r.summary["outputs"]["a_mean"]["models"][1]["correlation"].get<double>() > 0.9);
  CHECK(std::abs(r.summary["outputs"]["a_mean"]["mean"].get<double>() - 1.0) <=
        r.summary["outputs"]["a_mean"]["half_width"].get<double>() * 1.5);
  // `rdea export` writes each run's samples and one row of estimates per output.
  const auto written = app::export_csv(dir, {});
  REQUIRE(fs::exists(dir / "csv" / "estimates.csv"));
  CHECK(fs::exists(dir / "level_0" / "csv" / "samples.csv"));
  CHECK(written.size() == 3);
  CHECK(test::read_text(dir / "csv" / "estimates.csv").find("\"a_mean\",") != std::string::npos);
  // A rerun without --resume is refused; with it, the same numbers (nothing left to run).
  CHECK_THROWS_AS(mf_run(doc), uq::OutputDirError);
  const auto again = mf_run(doc, true);
  CHECK(again.summary["outputs"]["a_mean"]["mean"] == r.summary["outputs"]["a_mean"]["mean"]);
  CHECK(again.summary["allocation"] == r.summary["allocation"]);
}

TEST_CASE("multi-fidelity study: what cannot share a germ or choose counts is refused with its JSON path") {
  const fs::path dir = mf_fresh("mf_bad");
  auto expect = [&](json doc, const std::string& path) {
    try {
      (void)uq::build_study(doc, test::registry());
      FAIL("accepted: " << doc.dump());
    } catch (const uq::InputError& e) {
      bool found = false;
      for (const auto& issue : e.issues()) found = found || issue.path == path;
      CHECK_MESSAGE(found, e.what());
    }
  };
  json base = mf_linear_levels(dir, "mfmc", 1);
  json lhs = base;
  lhs["sampler"] = {{"type", "lhs"}, {"samples", 4}};
  expect(lhs, "/sampler/type");
  json fields = base;
  fields["multifidelity"]["levels"][0]["set"] = {{"/seed", 3}};
  expect(fields, "/multifidelity/levels/0/set/~1seed");
  json both = base;
  both["multifidelity"]["target"]["budget_s"] = 10.0;
  expect(both, "/multifidelity/target");
  json one = base;
  one["multifidelity"]["levels"] = json::array({base["multifidelity"]["levels"][0]});
  expect(one, "/multifidelity/levels");
  json sweep = base;
  sweep["sweep"] = {{"parameters", {{"/model/intercept", {0.0, 1.0}}}}};
  expect(sweep, "/sweep");
  // The target must be a scalar output of every level.
  json target = base;
  target["multifidelity"]["target"]["output"] = "z";
  const uq::Study s = uq::build_study(target, test::registry());
  CHECK_THROWS_AS(uq::expand_multifidelity(s.resolved, test::registry(), {}), uq::InputError);
}

TEST_CASE("multi-fidelity study (mlmc, bar.dynamic): the multilevel mean effective modulus agrees with plain Monte Carlo "
          "of the finest level") {
  // A smooth modulus field (θ = 0.3 L) over 4, 10 and 40 segments, costs given so the counts do not
  // depend on this machine; the plain run uses its own seed, so the two estimates are independent
  // and their difference must lie within √(h₁² + h₂²) (both 95 % half-widths).
  json bar = {{"type", "bar.dynamic"}, {"segments", 40}, {"modulus_field", "E"}, {"strain_rate", 0.01},
              {"ramp_time", 0.01}, {"viscosity", 3e5}, {"rtol", 1e-5}, {"max_strain", 0.001}, {"failure", false},
              {"output_points", 10}};
  json field = {{"E", {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.3}}}, {"generator", {{"type", "cholesky"}}},
                       {"marginal", {{"type", "lognormal"}, {"mean", 1.0}, {"cov", 0.2}}}}}};
  const fs::path dir = mf_fresh("mf_bar");
  json doc = {{"name", "mfbar"},
              {"seed", 41},
              {"sampler", {{"type", "mc"}, {"samples", 1}}},
              {"fields", field},
              {"model", bar},
              {"multifidelity", {{"estimator", "mlmc"},
                                 {"pilot_samples", 20},
                                 {"levels", {{{"set", {{"/model/segments", 4}}}, {"cost_s", 0.1}},
                                             {{"set", {{"/model/segments", 10}}}, {"cost_s", 0.25}},
                                             {{"cost_s", 1.0}}}},
                                 {"target", {{"output", "effective_modulus"}, {"equivalent_samples", 200}}}}},
              {"execution", {{"samples_at_once", 1}}},
              {"output", {{"dir", dir.string()}, {"figures", false}}}};
  const auto r = mf_run(doc);
  const json& e = r.summary["outputs"]["effective_modulus"];
  // The differences shrink level by level (a smooth field: the coarse bar already sees it).
  const json& pilot = r.summary["allocation"]["pilot"];
  CHECK(pilot[2]["variance"].get<double>() < pilot[1]["variance"].get<double>());
  CHECK(pilot[1]["variance"].get<double>() < pilot[0]["variance"].get<double>());
  json plain = {{"name", "mfbar_plain"},
                {"seed", 4242},
                {"sampler", {{"type", "mc"}, {"samples", 200}}},
                {"fields", field},
                {"model", bar},
                {"statistics", {{{"type", "moments"}}}},
                {"execution", {{"samples_at_once", 1}}},
                {"output", {{"dir", mf_fresh("mf_bar_plain").string()}, {"figures", false}}}};
  uq::Study p = uq::build_study(plain, test::registry());
  const auto pr = uq::run_study(p, uq::RunOptions::quiet());
  const json& m = pr.summary["outputs"]["effective_modulus"];
  const double plain_half = 1.972 * m["std"].get<double>() / std::sqrt(200.0);  // t_{0.975, 199}
  const double difference = e["mean"].get<double>() - m["mean"].get<double>();
  CHECK(std::abs(difference) <= std::hypot(e["half_width"].get<double>(), plain_half));
  // The mean modulus lies below the field's 3.1 GPa mean: a bar is the harmonic mean of its segments.
  CHECK(e["mean"].get<double>() < 3.1e9);
  CHECK(r.summary["cost"]["ratio"].get<double>() < 0.5);
}

TEST_CASE("multi-fidelity study from the command line: validate, --estimate of the pilot, and --samples refused") {
  const fs::path dir = mf_fresh("mf_cli");
  const std::string exe = RDEA_EXE;
  const std::string study = std::string(RDEA_SOURCE_DIR) + "/studies/multifidelity_bar.json";
  CHECK(std::system((exe + " validate " + study + " > /dev/null").c_str()) == 0);
  // --samples has no meaning here: exit code 2 (bad input).
  CHECK(WEXITSTATUS(std::system((exe + " run " + study + " --samples 5 --out " + dir.string() + " 2> /dev/null").c_str())) == 2);
  CHECK(WEXITSTATUS(std::system((exe + " run " + study + " --estimate --out " + dir.string() + " > " +
                                 (dir.string() + ".estimate") + " 2> /dev/null").c_str())) == 0);
  std::ifstream estimate(dir.string() + ".estimate");
  const std::string text((std::istreambuf_iterator<char>(estimate)), std::istreambuf_iterator<char>());
  CHECK(text.find("level_2_coarse") != std::string::npos);
  CHECK(text.find("pilot:") != std::string::npos);
}
