// Latin-hypercube stratification of a random field's germ ("germ": "lhs"): every normal the
// generator draws has, over the study, exactly one value in each of the N equal-probability strata.

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include <gsl/gsl_cdf.h>

#include "tests/field_support.hpp"
#include "tests/support.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/run/runner.hpp"
#include "uq/core/stream.hpp"

using namespace rdea;
using nlohmann::json;

TEST_CASE("germ lhs: the keyed permutation is a bijection of 0..n-1 for any n") {
  for (std::uint64_t n : {1ULL, 2ULL, 3ULL, 7ULL, 24ULL, 500ULL, 1025ULL, 4096ULL}) {
    for (std::uint64_t key : {1ULL, 99ULL}) {
      std::set<std::uint64_t> seen;
      for (std::uint64_t x = 0; x < n; ++x) {
        const auto y = uq::permute(x, n, key);
        CHECK(y < n);
        seen.insert(y);
      }
      CHECK(seen.size() == n);
    }
  }
  // Different keys give different permutations (so germ coordinates are not all alike).
  int same = 0;
  for (std::uint64_t x = 0; x < 100; ++x) same += uq::permute(x, 100, 1) == uq::permute(x, 100, 2) ? 1 : 0;
  CHECK(same < 10);
}

TEST_CASE("germ lhs: each field value of a white-noise and a Cholesky field falls once in each stratum") {
  const std::size_t n = 40;
  const auto dir = test::fresh_dir("germ-lhs");
  json study = {{"name", "germ"},
                {"seed", 77},
                {"sampler", {{"type", "mc"}, {"samples", n}}},
                {"fields",
                 {{"w", {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.0}}}, {"germ", "lhs"}}},
                  {"g", {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.01}}},
                         {"generator", {{"type", "cholesky"}}}, {"germ", "lhs"}}},
                  {"m", {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.01}}},
                         {"generator", {{"type", "cholesky"}}}}}}},
                {"model", {{"type", "fields.probe"}, {"lower", {0, 0, 0}}, {"upper", {0.02, 0.02, 0.02}}, {"n", {3, 3, 3}}}},
                {"output", {{"dir", (dir / "out").string()}, {"figures", false}}}};
  uq::Study built = uq::build_study(study, test::registry());
  const auto r = uq::run_study(built, uq::RunOptions::quiet());
  REQUIRE(r.n_done == n);
  uq::Hdf5File f(dir / "out/results.h5", uq::Hdf5File::Mode::read_only);
  // White noise: each value is one germ normal, so its strata are exactly a permutation.
  const auto w = f.read_doubles("/series/w/values");
  for (std::size_t p = 0; p < 27; ++p) {
    std::set<long> strata;
    for (std::size_t i = 0; i < n; ++i) strata.insert(static_cast<long>(std::floor(gsl_cdf_ugaussian_P(w[i * 27 + p]) * n)));
    CHECK(strata.size() == n);
  }
  // Correlated field g = L z: with stratified z the sample mean of g at each point is far closer to 0
  // than with Monte Carlo z (sd 1/√N = 0.16 for m); LHS of a smooth function gives O(1/N^1.5).
  const auto g = f.read_doubles("/series/g/values");
  const auto m = f.read_doubles("/series/m/values");
  double worst_g = 0, rms_m = 0;
  for (std::size_t p = 0; p < 27; ++p) {
    double sg = 0, sm = 0;
    for (std::size_t i = 0; i < n; ++i) {
      sg += g[i * 27 + p];
      sm += m[i * 27 + p];
    }
    worst_g = std::max(worst_g, std::abs(sg / n));
    rms_m += (sm / n) * (sm / n) / 27;
  }
  CHECK(worst_g < 0.05);
  CHECK(std::sqrt(rms_m) > 0.05);  // the Monte Carlo field is not stratified

  SUBCASE("a study with a stratified germ cannot grow on --resume") {
    auto grown = study;
    grown["sampler"]["samples"] = n + 10;
    uq::Study b = uq::build_study(grown, test::registry());
    auto options = uq::RunOptions::quiet();
    options.resume = true;
    CHECK_THROWS_WITH(uq::run_study(b, options), doctest::Contains("germ"));
  }
}
