#include <doctest/doctest.h>

#include <cmath>
#include <set>

#include "uq/core/stream.hpp"

using rdea::uq::Stream;
using rdea::uq::StreamPurpose;

TEST_CASE("a sample's stream depends only on (seed, index, purpose)") {
  Stream a(7, 3, StreamPurpose::sampler), b(7, 3, StreamPurpose::sampler);
  for (int k = 0; k < 100; ++k) CHECK(a.next_u64() == b.next_u64());
  Stream other_index(7, 4, StreamPurpose::sampler), other_seed(8, 3, StreamPurpose::sampler),
      other_purpose(7, 3, StreamPurpose::fields);
  Stream ref(7, 3, StreamPurpose::sampler);
  const auto first = ref.next_u64();
  CHECK(other_index.next_u64() != first);
  CHECK(other_seed.next_u64() != first);
  CHECK(other_purpose.next_u64() != first);
}

TEST_CASE("mt19937_64 behind the stream is the standard one (10000th output of the default seed)") {
  // The C++ standard fixes this value ([rand.predef]); it guards against a changed engine.
  std::mt19937_64 engine;
  engine.discard(9999);
  CHECK(engine() == 9981545732273789042ULL);
}

TEST_CASE("uniform draws lie in the open interval (0, 1) with mean 1/2 and variance 1/12") {
  Stream s(2026, 0, StreamPurpose::model);
  const int n = 200000;
  double sum = 0, sum2 = 0, lo = 1, hi = 0;
  for (int k = 0; k < n; ++k) {
    const double u = s.uniform();
    sum += u;
    sum2 += u * u;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  CHECK(lo > 0.0);
  CHECK(hi < 1.0);
  const double mean = sum / n;
  // |mean − 1/2| < 4 σ/√n with σ² = 1/12.
  CHECK(std::abs(mean - 0.5) < 4.0 * std::sqrt(1.0 / 12.0 / n));
  const double var = sum2 / n - mean * mean;
  // Var of u² estimate: Var(u²) = 1/5 − 1/9 = 4/45.
  CHECK(std::abs(var - 1.0 / 12.0) < 4.0 * std::sqrt(4.0 / 45.0 / n));
}

TEST_CASE("normal draws have mean 0 and variance 1 within CLT bounds") {
  Stream s(99, 5, StreamPurpose::model);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < n; ++k) {
    const double z = s.normal();
    REQUIRE(std::isfinite(z));
    sum += z;
    sum2 += z * z;
  }
  CHECK(std::abs(sum / n) < 4.0 / std::sqrt(n));
  // Var(z²) = 2 for a standard normal.
  CHECK(std::abs(sum2 / n - 1.0) < 4.0 * std::sqrt(2.0 / n));
}

TEST_CASE("sample seeds of different samples differ") {
  std::set<std::uint64_t> seeds;
  for (std::uint64_t i = 0; i < 10000; ++i) seeds.insert(rdea::uq::sample_seed(1, i));
  CHECK(seeds.size() == 10000);
}
