#include <doctest/doctest.h>

#include <chrono>
#include <cmath>

#include "tests/field_support.hpp"
#include "uq/core/diagnostics.hpp"

using namespace rdea;
using nlohmann::json;

namespace {
bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}
}  // namespace

TEST_CASE("hard case: theta far larger than the domain gives a nearly constant field") {
  const auto points = test::jittered_points(5, 5, 5, 0.01);  // 5 cm cube, θ = 10 m
  const auto k = test::kernel({{"type", "squared_exponential"}, {"theta", 10.0}});
  // fft too: its grid has 2 nodes per axis, whose 2 × 2 circulant is the exact covariance.
  for (const char* name : {"cholesky", "mlem", "kronecker", "fft"}) {
    CAPTURE(name);
    json spec = {{"type", name}};
    if (std::string(name) == "mlem") spec["coarse_points"] = 10;
    auto gen = test::generator(spec);
    uq::FieldReport report;
    gen->prepare(points, *k, report);
    const auto m = test::realize_moments(*gen, points.size(), 2000);
    CHECK(m.cov.allFinite());
    // ρ ≥ exp(−π (0.07/10)²) > 0.9998 for every pair: the field is one number per realization.
    CHECK(m.cov.minCoeff() > 0.95 * m.cov.maxCoeff());
    CHECK(std::abs(m.cov(0, 0) - 1.0) < 5 * std::sqrt(2.0 / 2000));
  }
}

TEST_CASE("hard case: theta of 3e8 m and 1e-9 m on the grid generators: a constant field, or a refusal naming the key") {
  // θ 3e10 × the extent: a grid of one node per axis once gave an infinite spacing and every
  // sample failed ("non-finite Gaussian value"); it has the two end nodes now.
  const auto points = test::jittered_points(4, 4, 4, 0.01);
  for (const char* name : {"kronecker", "fft"}) {
    CAPTURE(name);
    auto gen = test::generator({{"type", name}});
    uq::FieldReport report;
    gen->prepare(points, *test::kernel({{"type", "squared_exponential"}, {"theta", 3e8}}), report);
    const auto m = test::realize_moments(*gen, points.size(), 400);
    CHECK(m.cov.allFinite());
    CHECK(m.cov.minCoeff() > 0.99 * m.cov.maxCoeff());  // one number per realization
    // θ = 1e-9 m over 3 cm: 1.8e8 nodes per axis; refused with the node count as counted (not an
    // overflowed integer) and the generator's own key.
    auto tiny = test::generator({{"type", name}});
    const std::string key = std::string(name) == "fft" ? "max_embedding_nodes" : "max_grid_nodes";
    try {
      tiny->prepare(points, *test::kernel({{"type", "squared_exponential"}, {"theta", 1e-9}}), report);
      FAIL("accepted");
    } catch (const uq::InputError& e) {
      const std::string what = e.what();
      CAPTURE(what);
      CHECK(what.find("exceeds " + key) != std::string::npos);
      CHECK(what.find('-') == std::string::npos);  // no negative count
    }
  }
}

TEST_CASE("hard case: a circulant embedding that cannot be made non-negative is refused, naming the alternatives") {
  // A fine grid (2 cm cube at θ/20 spacing of θ = 1 m would need an embedding of ~6θ per axis).
  const auto points = test::jittered_points(4, 4, 4, 0.25);
  const auto k = test::kernel({{"type", "squared_exponential"}, {"theta", 1.0}});
  auto fft = test::generator({{"type", "fft"}, {"points_per_theta", 20}, {"max_embedding_nodes", 100000}});
  uq::FieldReport report;
  CHECK_THROWS_WITH_AS(fft->prepare(points, *k, report), doctest::Contains("use 'kronecker'"), uq::InputError);
}

TEST_CASE("hard case: theta far below the spacing is white noise in practice") {
  const auto points = test::jittered_points(5, 5, 5, 1.0);
  const auto k = test::kernel({{"type", "exponential"}, {"theta", 1e-4}});
  for (const char* name : {"cholesky", "mlem"}) {
    CAPTURE(name);
    json spec = {{"type", name}};
    if (std::string(name) == "mlem") spec["coarse_points"] = 10;
    auto gen = test::generator(spec);
    uq::FieldReport report;
    gen->prepare(points, *k, report);
    const auto m = test::realize_moments(*gen, points.size(), 3000);
    const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(125, 125);
    CHECK(test::max_standardized_error(m.cov, identity, 3000) < 5.5);
  }
  // A grid at θ/6 over this cube would need 10^12 nodes: refused, with the alternative named.
  auto fft = test::generator({{"type", "fft"}});
  uq::FieldReport report;
  CHECK_THROWS_WITH_AS(fft->prepare(points, *k, report), doctest::Contains("use 'mlem'"), uq::InputError);
}

TEST_CASE("hard case: nearly coincident points and squared exponential at spacing 0.05 theta") {
  auto points = test::jittered_points(4, 4, 4, 0.05);  // spacing 0.05 θ: R numerically singular
  points.push_back({points[5][0] + 1e-12, points[5][1], points[5][2]});  // near-duplicates (the
  points.push_back({points[5][0], points[5][1] - 1e-12, points[5][2]});  // ordering puts them last)
  const auto k = test::kernel({{"type", "squared_exponential"}, {"theta", 1.0}});
  for (const json& spec : {json{{"type", "cholesky"}}, json{{"type", "mlem"}, {"coarse_points", 8}}}) {
    CAPTURE(spec.dump());
    auto gen = test::generator(spec);
    uq::FieldReport report;
    gen->prepare(points, *k, report);
    for (const auto& [name, value] : report) CHECK(std::isfinite(value));
    if (spec["type"] == "mlem") {  // the last copy sees the other copy as a near-duplicate neighbour
      const auto skipped = std::find_if(report.begin(), report.end(),
                                        [](const auto& r) { return r.first == "near_duplicate_neighbours_skipped"; });
      REQUIRE(skipped != report.end());
      CHECK(skipped->second >= 1.0);
    }
    const auto m = test::realize_moments(*gen, points.size(), 2000);
    REQUIRE(m.cov.allFinite());
    for (Eigen::Index i = 0; i < m.cov.rows(); ++i) CHECK(std::abs(m.cov(i, i) - 1.0) < 5 * std::sqrt(2.0 / 2000));
    // The near-duplicate pair is perfectly correlated.
    // (MLEM: up to its nugget 1e-6, which leaves the copy an independent part of variance ~1e-6.)
    CHECK(m.cov(5, 64) == doctest::Approx(m.cov(5, 5)).epsilon(1e-4));
  }
  // Cholesky needed and reported a jitter for this matrix.
  auto chol = test::generator({{"type", "cholesky"}});
  uq::FieldReport report;
  chol->prepare(points, *k, report);
  const auto jitter = std::find_if(report.begin(), report.end(), [](const auto& r) { return r.first == "jitter"; });
  REQUIRE(jitter != report.end());
  CHECK(jitter->second > 0.0);
  CHECK(jitter->second < 1e-4 * 65);
}

TEST_CASE("hard case: 100,000 points in the paper's sample volume, fast generators, finite and unit variance") {
  // 58 × 58 × 117 mm box (31,400 particles of the paper at porosity 0.48 fill about this), θ = 10 mm.
  uq::Stream s(5, 0, uq::StreamPurpose::model);
  std::vector<uq::Point3> points(100000);
  for (auto& p : points) p = {0.058 * s.uniform(), 0.058 * s.uniform(), 0.117 * s.uniform()};
  for (const json& kernel_spec : {json{{"type", "squared_exponential"}, {"theta", 0.01}},
                                  json{{"type", "exponential"}, {"theta", 0.01}}}) {
    CAPTURE(kernel_spec.dump());
    const auto k = test::kernel(kernel_spec);
    auto gen = test::generator({{"type", "auto"}});
    uq::FieldReport report;
    gen->prepare(points, *k, report);
    std::vector<double> g(points.size());
    double sum2 = 0.0;
    const int realizations = 3;
    for (int r = 0; r < realizations; ++r) {
      uq::Stream stream(9, static_cast<std::uint64_t>(r), uq::StreamPurpose::fields);
      gen->generate(stream, g, report);
      REQUIRE(all_finite(g));
      for (double v : g) sum2 += v * v;
    }
    // Spatial average of g² over the box: about V/θ³ ≈ 394 independent volumes, so its sd is
    // ≈ √(2/394) per realization and √(2/(3·394)) = 0.041 over three; 5 sd = 0.2.
    CHECK(std::abs(sum2 / (realizations * 1e5) - 1.0) < 0.2);
  }
}
