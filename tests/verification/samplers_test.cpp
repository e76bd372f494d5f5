#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <set>

#include "samplers/latin_hypercube_sampler.hpp"
#include "samplers/sobol_sampler.hpp"
#include "tests/field_support.hpp"
#include "tests/support.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

std::unique_ptr<uq::Sampler> sampler(const json& spec, std::size_t dim) {
  uq::ResolveContext context;
  for (std::size_t j = 0; j < dim; ++j) context.parameter_names.push_back("x" + std::to_string(j));
  uq::Diagnostics d;
  const json resolved = test::registry().resolve(uq::Kind::sampler, spec, "/sampler", context, d);
  d.throw_if_any();
  return test::registry().make_sampler(resolved, "/sampler", context);
}

/// Estimate of E[f(u)] for f(u) = Σ_j (u_j² + u_j)·(j + 1) (smooth, additive; exact value
/// Σ_j (1/3 + 1/2)(j + 1)) with one design of N samples from `seed`.
double additive_mean(uq::Sampler& s, std::uint64_t seed, std::size_t dim) {
  s.prepare(seed, dim);
  std::vector<double> u(dim);
  double sum = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.coordinates(seed, i, u);
    for (std::size_t j = 0; j < dim; ++j) sum += (u[j] * u[j] + u[j]) * static_cast<double>(j + 1);
  }
  return sum / static_cast<double>(s.size());
}

double exact_additive(std::size_t dim) { return (1.0 / 3.0 + 0.5) * static_cast<double>(dim * (dim + 1) / 2); }

/// Root-mean-square error of the estimate over `reps` independent designs (seeds).
double rmse(const json& spec, std::size_t dim, int reps) {
  double ss = 0.0;
  for (int r = 0; r < reps; ++r) {
    auto s = sampler(spec, dim);
    const double e = additive_mean(*s, 1000 + static_cast<std::uint64_t>(r), dim) - exact_additive(dim);
    ss += e * e;
  }
  return std::sqrt(ss / reps);
}

}  // namespace

TEST_CASE("lhs: every input is exactly stratified, one sample per stratum") {
  const std::size_t n = 97, dim = 5;
  auto s = sampler({{"type", "lhs"}, {"samples", n}}, dim);
  s->prepare(3, dim);
  std::vector<std::vector<bool>> hit(dim, std::vector<bool>(n, false));
  std::vector<double> u(dim);
  for (std::size_t i = 0; i < n; ++i) {
    s->coordinates(3, i, u);
    for (std::size_t j = 0; j < dim; ++j) {
      REQUIRE(u[j] > 0.0);
      REQUIRE(u[j] < 1.0);
      const auto stratum = static_cast<std::size_t>(u[j] * n);
      CHECK_FALSE(hit[j][stratum]);
      hit[j][stratum] = true;
    }
  }
  for (const auto& h : hit) CHECK(std::all_of(h.begin(), h.end(), [](bool b) { return b; }));
  CHECK_FALSE(s->extensible());
}

TEST_CASE("lhs: maximin swaps increase the smallest distance between samples and keep the stratification") {
  samplers::LatinHypercubeSampler plain(60, 0), optimised(60, 4000);
  plain.prepare(11, 3);
  optimised.prepare(11, 3);
  CHECK(optimised.min_distance() > plain.min_distance());
  std::vector<double> u(3);
  std::vector<std::set<std::size_t>> strata(3);
  for (std::size_t i = 0; i < 60; ++i) {
    optimised.coordinates(11, i, u);
    for (std::size_t j = 0; j < 3; ++j) strata[j].insert(static_cast<std::size_t>(u[j] * 60));
  }
  for (const auto& s : strata) CHECK(s.size() == 60);
}

TEST_CASE("sobol: points in the open unit cube, the shifted net still stratified, at most 40 inputs") {
  auto s = sampler({{"type", "sobol"}, {"samples", 256}}, 3);
  s->prepare(5, 3);
  std::vector<double> u(3);
  std::vector<std::set<std::size_t>> strata(3);
  for (std::size_t i = 0; i < 256; ++i) {
    s->coordinates(5, i, u);
    for (std::size_t j = 0; j < 3; ++j) {
      CHECK(u[j] > 0.0);
      CHECK(u[j] < 1.0);
      strata[j].insert(static_cast<std::size_t>(u[j] * 256));
    }
  }
  // The first 2^m points of a Sobol' sequence hit each of the 2^m intervals of every coordinate
  // once; a digital shift permutes those intervals, so that survives.
  for (const auto& st : strata) CHECK(st.size() == 256);
  // Unshifted: the first point is 0, which must still map inside (0, 1).
  auto raw = sampler({{"type", "sobol"}, {"samples", 4}, {"randomize", "none"}}, 2);
  raw->prepare(5, 2);
  std::vector<double> first(2);
  raw->coordinates(5, 0, first);
  CHECK(first[0] > 0.0);
  CHECK(first[0] < 1e-8);
  CHECK_THROWS_WITH_AS(sampler({{"type", "sobol"}, {"samples", 8}}, 41), doctest::Contains("at most 40 inputs"),
                       uq::InputError);
}

TEST_CASE("convergence: Monte Carlo ~ N^-1/2, LHS far below MC on an additive model, Sobol' close to N^-1") {
  const std::size_t dim = 4;
  const int reps = 40;
  const double mc_small = rmse({{"type", "mc"}, {"samples", 128}}, dim, reps);
  const double mc_large = rmse({{"type", "mc"}, {"samples", 2048}}, dim, reps);
  // 16× the samples: MC error / 4. The RMSE over 40 replicates has a relative sd of ~1/√80 = 11 %.
  const double mc_ratio = mc_small / mc_large;
  CHECK(mc_ratio > 4.0 * 0.65);
  CHECK(mc_ratio < 4.0 / 0.65);
  // LHS removes the additive part of the variance entirely (Stein 1987): far below MC at equal N.
  const double lhs = rmse({{"type", "lhs"}, {"samples", 128}}, dim, reps);
  CHECK(lhs < 0.2 * mc_small);
  // Randomised Sobol': for a smooth additive integrand the error falls close to N^-1 (or faster).
  const double qmc_small = rmse({{"type", "sobol"}, {"samples", 128}}, dim, reps);
  const double qmc_large = rmse({{"type", "sobol"}, {"samples", 2048}}, dim, reps);
  const double rate = std::log(qmc_small / qmc_large) / std::log(16.0);
  CHECK(rate > 0.75);  // N^-1 up to log factors (measured 0.88), against Monte Carlo's 0.5
  CHECK(qmc_large < 0.1 * mc_large);
}

TEST_CASE("samplers through the pipeline: sobol extends on resume, lhs refuses a new sample count") {
  const auto dir = test::fresh_dir("samplers-resume");
  auto run = [](const json& j, bool resume) {
    uq::Study study = uq::build_study(j, test::registry());
    return uq::run_study(study, uq::RunOptions::quiet(resume));
  };
  json sobol = test::linear_study(64, dir / "sobol");
  sobol["sampler"] = {{"type", "sobol"}, {"samples", 64}};
  run(sobol, false);
  sobol["sampler"]["samples"] = 128;
  CHECK(run(sobol, true).evaluated == 64);
  json lhs = test::linear_study(64, dir / "lhs");
  lhs["sampler"] = {{"type", "lhs"}, {"samples", 64}};
  run(lhs, false);
  lhs["sampler"]["samples"] = 128;
  CHECK_THROWS_WITH_AS(run(lhs, true), doctest::Contains("places samples by their count"), uq::OutputDirError);
}

TEST_CASE("lhs: discrepancy swaps lower the centred L2 discrepancy and keep the stratification") {
  // CD2 of the strata centres, from Hickernell's formula written out here, equals the sampler's
  // (which updates it in O(N d) per swap); the swaps keep one sample per stratum and lower CD2
  // well below a plain Latin hypercube's, as scipy's random-cd does.
  const std::size_t n = 40, d = 4;
  const auto cd_of = [&](const samplers::LatinHypercubeSampler& s) {
    std::vector<double> x(n * d);
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<double> u(d);
      s.coordinates(1, i, u);
      for (std::size_t k = 0; k < d; ++k) x[i * d + k] = (std::floor(u[k] * n) + 0.5) / n;  // the stratum centre
    }
    double single = 0, pairs = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double p = 1;
      for (std::size_t k = 0; k < d; ++k) {
        const double z = std::abs(x[i * d + k] - 0.5);
        p *= 1 + 0.5 * z - 0.5 * z * z;
      }
      single += p;
      for (std::size_t j = 0; j < n; ++j) {
        double q = 1;
        for (std::size_t k = 0; k < d; ++k) {
          const double a = x[i * d + k], b = x[j * d + k];
          q *= 1 + 0.5 * std::abs(a - 0.5) + 0.5 * std::abs(b - 0.5) - 0.5 * std::abs(a - b);
        }
        pairs += q;
      }
    }
    return std::sqrt(std::pow(13.0 / 12.0, d) - 2.0 / n * single + pairs / (n * n));
  };
  samplers::LatinHypercubeSampler plain(n, 0), optimised(n, 0, 20000);
  plain.prepare(1, d);
  optimised.prepare(1, d);
  CHECK(plain.centered_discrepancy() == doctest::Approx(cd_of(plain)).epsilon(1e-12));
  CHECK(optimised.centered_discrepancy() == doctest::Approx(cd_of(optimised)).epsilon(1e-10));
  // scipy 1.10's qmc.discrepancy (which is CD2 squared) of LatinHypercube(d = 4) at N = 40, mean
  // of 10 seeds: 0.00588 plain, 0.00190 with random-cd (3.1 x); here 0.0053 and 0.0017.
  const double plain2 = std::pow(plain.centered_discrepancy(), 2), opt2 = std::pow(optimised.centered_discrepancy(), 2);
  CHECK(opt2 < plain2 / 2.5);
  CHECK(opt2 < 0.0019);
  for (std::size_t k = 0; k < d; ++k) {  // still a Latin hypercube
    std::set<std::size_t> strata;
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<double> u(d);
      optimised.coordinates(1, i, u);
      strata.insert(static_cast<std::size_t>(u[k] * n));
    }
    CHECK(strata.size() == n);
  }
  // One point at the centre of [0, 1]: CD2^2 = 13/12 - 2 + 1 = 1/12.
  samplers::LatinHypercubeSampler one(1, 0);
  one.prepare(1, 1);
  CHECK(one.centered_discrepancy() == doctest::Approx(std::sqrt(1.0 / 12.0)).epsilon(1e-14));
}

namespace {

/// f(u) = Π_j e^{u_j}/(e − 1): smooth, not additive, ∫ = 1.
double exponential_product_mean(uq::Sampler& s, std::uint64_t seed, std::size_t dim) {
  s.prepare(seed, dim);
  std::vector<double> u(dim);
  double sum = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.coordinates(seed, i, u);
    double f = 1.0;
    for (double x : u) f *= std::exp(x) / (M_E - 1.0);
    sum += f;
  }
  return sum / static_cast<double>(s.size());
}

struct ErrorOverSeeds {
  double bias = 0.0, rmse = 0.0;
};

ErrorOverSeeds product_errors(const std::string& randomize, std::size_t n, std::size_t dim, int reps) {
  ErrorOverSeeds e;
  for (int r = 0; r < reps; ++r) {
    auto s = sampler({{"type", "sobol"}, {"samples", n}, {"randomize", randomize}}, dim);
    const double err = exponential_product_mean(*s, 500 + static_cast<std::uint64_t>(r), dim) - 1.0;
    e.bias += err / reps;
    e.rmse += err * err / reps;
  }
  e.rmse = std::sqrt(e.rmse);
  return e;
}

}  // namespace

TEST_CASE("sobol lms and owen: still a (0, m, 2)-net in the first two inputs, unbiased, Owen's error near N^-1.5") {
  // Every elementary interval [i/2^a, (i+1)/2^a) × [j/2^(m−a), (j+1)/2^(m−a)) of area 2^−m holds
  // exactly one of the first 2^m points: the first two Sobol' coordinates are a (0, m, 2)-net, and
  // nonsingular lower-triangular (LMS) and nested (Owen) scrambles keep that (Owen 1995, Matoušek 1998).
  const int m = 8;
  const std::size_t n = std::size_t{1} << m;
  for (const std::string how : {"lms", "owen"}) {
    CAPTURE(how);
    auto s = sampler({{"type", "sobol"}, {"samples", n}, {"randomize", how}}, 3);
    s->prepare(9, 3);
    std::vector<std::array<double, 3>> pts(n);
    for (std::size_t i = 0; i < n; ++i) s->coordinates(9, i, pts[i]);
    for (int a = 0; a <= m; ++a) {
      std::vector<int> count(n, 0);
      for (const auto& p : pts) {
        const auto i = static_cast<std::size_t>(p[0] * std::ldexp(1.0, a));
        const auto j = static_cast<std::size_t>(p[1] * std::ldexp(1.0, m - a));
        ++count[(i << (m - a)) | j];
      }
      CAPTURE(a);
      CHECK(std::all_of(count.begin(), count.end(), [](int k) { return k == 1; }));
    }
    // Sample i does not depend on N (the scrambles act on each point alone): a study extends.
    auto longer = sampler({{"type", "sobol"}, {"samples", 2 * n}, {"randomize", how}}, 3);
    longer->prepare(9, 3);
    std::array<double, 3> q{};
    longer->coordinates(9, n - 1, q);
    CHECK(q == pts[n - 1]);
  }
  // Over 60 seeds: each randomisation is unbiased (mean error within 4 standard errors of 0), and
  // 16× the points cut the RMSE by ~N^-1 (shift, LMS; up to log factors) and ~N^-1.5 for Owen's
  // scramble of a smooth integrand (Owen 1997: variance O(N^-3 (log N)^(s−1))).
  const int reps = 60;
  const std::size_t dim = 3;
  for (const std::string how : {"digital_shift", "lms", "owen"}) {
    CAPTURE(how);
    const auto small = product_errors(how, 128, dim, reps), large = product_errors(how, 2048, dim, reps);
    const double rate = std::log(small.rmse / large.rmse) / std::log(16.0);
    MESSAGE(how << ": RMSE " << small.rmse << " at N = 128, " << large.rmse << " at 2048, rate " << rate);
    CHECK(std::abs(small.bias) < 4.0 * small.rmse / std::sqrt(static_cast<double>(reps)));
    CHECK(std::abs(large.bias) < 4.0 * large.rmse / std::sqrt(static_cast<double>(reps)));
    CHECK(rate > (how == "owen" ? 1.25 : 0.75));
  }
}
