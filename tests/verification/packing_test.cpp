// Packing generator, CellList and the .geo reader/writer. Expected values come from the spec
// (radius bounds, porosity, box), from theory (moments of the uniform distribution, CLT bounds)
// or from an independent O(N²) search — never from printed output.

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "dem/cell_list.hpp"
#include "dem/packing.hpp"
#include "tests/support.hpp"

namespace {

using rdea::dem::Box;
using rdea::dem::CellList;
using rdea::dem::GeoFormatError;
using rdea::dem::Packing;
using rdea::dem::PackingSpec;
using Pair = std::array<std::uint32_t, 2>;

/// 2,000 spheres at porosity 0.42: comfortably inside what the method reaches for that count
/// (≈ 0.40, see dem/packing.cpp), ~0.2 s.
PackingSpec small_spec() {
  PackingSpec spec;
  spec.particles = 2000;
  spec.porosity = 0.42;
  spec.seed = 7;
  return spec;
}

const Packing& small_packing() {
  static const Packing packing = rdea::dem::generate_packing(small_spec());
  return packing;
}

std::vector<Pair> brute_force_pairs(const std::vector<Eigen::Vector3d>& x, double cutoff) {
  std::vector<Pair> out;
  for (std::uint32_t i = 0; i < x.size(); ++i) {
    for (std::uint32_t j = i + 1; j < x.size(); ++j) {
      if ((x[j] - x[i]).norm() <= cutoff) out.push_back({i, j});
    }
  }
  return out;
}

bool bitwise_equal(const Packing& a, const Packing& b) {
  return a.box.lo == b.box.lo && a.box.hi == b.box.hi && a.centre == b.centre && a.radius == b.radius &&
         a.bonds == b.bonds;
}

std::filesystem::path write_geo_text(const std::filesystem::path& dir, const std::string& name,
                                     const std::string& text) {
  const auto path = dir / name;
  rdea::test::write_text(path, text);
  return path;
}

const std::string kHeader =
    "LSMGeometry 1.2\n"
    "BoundingBox 0 0 0 1 1 1\n"
    "PeriodicBoundaries 0 0 0\n"
    "Dimension 3D\n";

}  // namespace

TEST_CASE("packing: CellList finds exactly the pairs a brute-force search finds") {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-0.05, 1.05);  // some points outside the box
  const Box box{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1.0, 0.7, 1.3)};
  std::vector<Eigen::Vector3d> x(1500);
  for (auto& p : x) p = Eigen::Vector3d(u(rng), 0.7 * u(rng), 1.3 * u(rng));
  x[10] = x[11];  // coincident points are still a pair

  for (const double cutoff : {0.04, 0.09, 0.3, 2.0}) {
    CAPTURE(cutoff);
    CellList cells;
    cells.build(x, box, cutoff);
    std::vector<Pair> candidates;
    std::vector<Pair> close;
    cells.for_each_candidate_pair([&](std::uint32_t i, std::uint32_t j) {
      candidates.push_back({i, j});
      if ((x[j] - x[i]).norm() <= cutoff) close.push_back({i, j});
    });
    CHECK(std::all_of(candidates.begin(), candidates.end(), [](const Pair& p) { return p[0] < p[1]; }));
    std::vector<Pair> sorted = candidates;
    std::sort(sorted.begin(), sorted.end());
    CHECK(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end());  // each pair once
    std::sort(close.begin(), close.end());
    CHECK(close == brute_force_pairs(x, cutoff));

    // Same input, same order (the order is part of the contract: no dependence on threads).
    std::vector<Pair> again;
    cells.build(x, box, cutoff);
    cells.for_each_candidate_pair([&](std::uint32_t i, std::uint32_t j) { again.push_back({i, j}); });
    CHECK(again == candidates);
  }
}

TEST_CASE("packing: CellList reuses its buffers and handles degenerate input") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Box box{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1)};
  std::vector<Eigen::Vector3d> x(500);
  for (auto& p : x) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  CellList cells;
  cells.build(x, box, 0.1);
  const auto dims = cells.dims();
  CHECK(dims == std::array<int, 3>{10, 10, 10});  // floor(1/0.1): edges exactly ≥ cell_size
  const std::uint32_t* start = cells.cell_start().data();
  const std::uint32_t* particles = cells.cell_particles().data();
  for (auto& p : x) p = Eigen::Vector3d(u(rng), u(rng), u(rng));  // moved points, same count and box
  cells.build(x, box, 0.1);
  CHECK(cells.cell_start().data() == start);
  CHECK(cells.cell_particles().data() == particles);

  // A tiny cell size is capped at 4N + 64 cells, and stays complete.
  cells.build(x, box, 1e-9);
  CHECK(static_cast<double>(cells.dims()[0]) * cells.dims()[1] * cells.dims()[2] <= 4.0 * 500 + 64);
  std::size_t count = 0;
  cells.for_each_candidate_pair([&](std::uint32_t, std::uint32_t) { ++count; });
  CHECK(count < 500u * 499u / 2u);

  // Empty, single point, NaN coordinates and a flat box: no pairs lost, no crash.
  cells.build({}, box, 0.1);
  cells.for_each_candidate_pair([&](std::uint32_t, std::uint32_t) { FAIL("no pairs expected"); });
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector3d> odd = {Eigen::Vector3d(nan, 0.5, 0.5), Eigen::Vector3d(0.5, 0.5, 0.5)};
  cells.build(odd, Box{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 0)}, 0.1);
  count = 0;
  cells.for_each_candidate_pair([&](std::uint32_t, std::uint32_t) { ++count; });
  CHECK(count <= 1);
  CHECK_THROWS_AS(cells.build(x, box, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(cells.build(x, box, nan), std::invalid_argument);
}

TEST_CASE("packing: same spec gives a bitwise identical packing, another seed a different one") {
  const Packing& a = small_packing();
  const Packing b = rdea::dem::generate_packing(small_spec());
  CHECK(bitwise_equal(a, b));
  PackingSpec other = small_spec();
  other.seed = 8;
  const Packing c = rdea::dem::generate_packing(other);
  CHECK(c.radius != a.radius);
  CHECK(rdea::dem::packing_key(other) != rdea::dem::packing_key(small_spec()));
  CHECK(rdea::dem::packing_key(small_spec()).size() == 16);
}

TEST_CASE("packing: radii are uniform on [r_min, r_max]") {
  const PackingSpec spec = small_spec();
  const Packing& p = small_packing();
  REQUIRE(p.radius.size() == spec.particles);
  const auto n = static_cast<double>(spec.particles);
  const double width = spec.r_max - spec.r_min;
  double mean = 0.0;
  for (const double r : p.radius) {
    REQUIRE(r >= spec.r_min);
    REQUIRE(r <= spec.r_max);
    mean += r / n;
  }
  double var = 0.0;
  for (const double r : p.radius) var += (r - mean) * (r - mean) / (n - 1.0);
  // U[a, b]: mean (a + b)/2, variance (b − a)²/12, fourth central moment (b − a)⁴/80, so
  // sd(sample variance) ≈ sqrt((μ₄ − σ⁴)/N) = (b − a)² sqrt(1/80 − 1/144)/√N. Bounds: 4σ.
  const double sigma = width / std::sqrt(12.0);
  CHECK(std::abs(mean - 0.5 * (spec.r_min + spec.r_max)) < 4.0 * sigma / std::sqrt(n));
  const double sd_var = width * width * std::sqrt(1.0 / 80.0 - 1.0 / 144.0) / std::sqrt(n);
  CHECK(std::abs(var - sigma * sigma) < 4.0 * sd_var);
}

TEST_CASE("packing: spheres inside the box, no overlaps, target porosity, box shape") {
  const PackingSpec spec = small_spec();
  const Packing& p = small_packing();
  for (std::size_t i = 0; i < p.centre.size(); ++i) {
    for (int d = 0; d < 3; ++d) {
      REQUIRE(p.centre[i][d] >= p.box.lo[d] + p.radius[i]);
      REQUIRE(p.centre[i][d] <= p.box.hi[d] - p.radius[i]);
    }
  }
  CHECK(p.max_overlap() <= 1e-3);
  // The box is sized from the drawn solid volume, so the porosity is the target to rounding
  // (tighter than the ±0.01 a box sized from E[r³] would give at N = 2000).
  CHECK(std::abs(p.porosity() - spec.porosity) < 1e-9);
  const Eigen::Vector3d size = p.box.size();
  CHECK(size.x() == doctest::Approx(size.y()).epsilon(1e-14));
  CHECK(size.z() == doctest::Approx(spec.aspect * size.x()).epsilon(1e-14));
}

TEST_CASE("packing: bonds follow the bond_gap rule and give a dense-packing coordination") {
  const PackingSpec spec = small_spec();
  const Packing& p = small_packing();
  // Brute-force neighbour pairs by the rule itself.
  std::vector<Pair> expected;
  for (std::uint32_t i = 0; i < p.centre.size(); ++i) {
    for (std::uint32_t j = i + 1; j < p.centre.size(); ++j) {
      const double gap = (p.centre[j] - p.centre[i]).norm() - (p.radius[i] + p.radius[j]);
      if (gap <= spec.bond_gap * std::min(p.radius[i], p.radius[j])) expected.push_back({i, j});
    }
  }
  CHECK(p.bonds == expected);
  CHECK(p.mean_coordination() == doctest::Approx(2.0 * static_cast<double>(expected.size()) / 2000.0));
  // Frictionless random packings are isostatic at jamming (Z = 6 touching contacts); a relaxed
  // packing below jamming has fewer exact contacts, and the 5 % gap shell adds near contacts.
  // Below 4 it would be a loose suspension, above 8 the gap shell would be reaching a second shell.
  CHECK(p.mean_coordination() > 4.0);
  CHECK(p.mean_coordination() < 8.0);
  // A wider gap can only add pairs.
  const auto wider = rdea::dem::find_neighbour_pairs(p, 0.2);
  CHECK(wider.size() >= p.bonds.size());
  CHECK(std::includes(wider.begin(), wider.end(), p.bonds.begin(), p.bonds.end()));
  CHECK_THROWS_AS(rdea::dem::find_neighbour_pairs(p, -0.1), std::invalid_argument);
}

TEST_CASE("packing: an invalid spec names the field and the allowed range") {
  const auto message_of = [](const PackingSpec& spec) -> std::string {
    try {
      rdea::dem::validate(spec);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<PackingSpec, std::string>> cases;
  PackingSpec s;
  s = {};
  s.particles = 1;
  cases.emplace_back(s, "particles");
  s = {};
  s.r_min = 0.0;
  cases.emplace_back(s, "r_min");
  s = {};
  s.r_min = nan;
  cases.emplace_back(s, "r_min");
  s = {};
  s.r_max = 0.5e-3;
  cases.emplace_back(s, "r_max");
  s = {};
  s.aspect = -1.0;
  cases.emplace_back(s, "aspect");
  s = {};
  s.porosity = 0.3;
  cases.emplace_back(s, "porosity");
  s = {};
  s.porosity = nan;
  cases.emplace_back(s, "porosity");
  s = {};
  s.porosity = 0.95;
  cases.emplace_back(s, "porosity");
  s = {};
  s.bond_gap = -0.01;
  cases.emplace_back(s, "bond_gap");
  for (const auto& [spec, field] : cases) {
    const std::string message = message_of(spec);
    CAPTURE(message);
    CHECK(message.find("PackingSpec." + field + " = ") != std::string::npos);
    CHECK(message.find("allowed") != std::string::npos);
  }
  CHECK(message_of(PackingSpec{}).empty());
  // Valid fields but a box narrower than the largest sphere.
  PackingSpec tiny;
  tiny.particles = 2;
  CHECK_THROWS_AS(rdea::dem::generate_packing(tiny), std::invalid_argument);
}

TEST_CASE("packing: write_geo then read_geo gives back the same packing bitwise") {
  const auto dir = rdea::test::fresh_dir("packing-roundtrip");
  const Packing& p = small_packing();
  const std::string path = (dir / "p.geo").string();
  rdea::dem::write_geo(path, p);
  const Packing q = rdea::dem::read_geo(path);
  CHECK(bitwise_equal(p, q));
  // Atomic write: no temporary file is left beside the result.
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
  CHECK(files == 1);
}

TEST_CASE("packing: read_geo reads a hand-written GenGeo file with connections") {
  const auto dir = rdea::test::fresh_dir("packing-handwritten");
  const auto path = write_geo_text(dir, "hand.geo",
                                   "LSMGeometry 1.2\r\n"
                                   "BoundingBox -1 -2 -3 4 5 6\n"
                                   "PeriodicBoundaries 0 0 0\n"
                                   "Dimensions 3D\n"
                                   "BeginParticles\n"
                                   "Simple\n"
                                   "4\n"
                                   "0.5 0.25 -1 0.5 10 -1\n"
                                   "1.5 0.25 -1 0.5 20 -1\n"
                                   "  1 1.25e0 -1   0.25 7 2  \n"
                                   "\n"
                                   "3 3 3 1e-3 30 0\n"
                                   "EndParticles\n"
                                   "BeginConnect\n"
                                   "3\n"
                                   "20 10 0\n"
                                   "7 10 1\n"
                                   "30 20 0\n"
                                   "EndConnect\n");
  const Packing p = rdea::dem::read_geo(path.string());
  CHECK(p.box.lo == Eigen::Vector3d(-1, -2, -3));
  CHECK(p.box.hi == Eigen::Vector3d(4, 5, 6));
  REQUIRE(p.centre.size() == 4);
  CHECK(p.centre[2] == Eigen::Vector3d(1, 1.25, -1));
  CHECK(p.radius == std::vector<double>{0.5, 0.5, 0.25, 1e-3});
  // ids 10, 20, 7, 30 are indices 0, 1, 2, 3; pairs as i < j, sorted.
  CHECK(p.bonds == std::vector<Pair>{{0, 1}, {0, 2}, {1, 3}});
  CHECK(p.mean_coordination() == doctest::Approx(1.5));
  CHECK(p.max_overlap() == doctest::Approx(0.0));  // spheres 0 and 1 touch exactly

  // No BeginConnect block: no bonds.
  const auto bare = write_geo_text(
      dir, "bare.geo", kHeader + "BeginParticles\nSimple\n2\n0 0 0 1 0 0\n1.5 0 0 1 1 0\nEndParticles\n");
  const Packing b = rdea::dem::read_geo(bare.string());
  CHECK(b.centre.size() == 2);
  CHECK(b.bonds.empty());
  CHECK(b.max_overlap() == doctest::Approx(0.5));  // (1 + 1 − 1.5)/1
}

TEST_CASE("packing: malformed .geo files give GeoFormatError at the right line") {
  const auto dir = rdea::test::fresh_dir("packing-malformed");
  const std::string particles2 = "BeginParticles\nSimple\n2\n0 0 0 1 0 0\n3 0 0 1 1 0\nEndParticles\n";
  struct Case {
    const char* what;
    std::string text;
    std::size_t line;
  };
  const std::vector<Case> cases = {
      {"empty file", "", 1},
      {"not LSMGeometry", "ESyS 1.2\n", 1},
      {"wrong version", "LSMGeometry 1.1\n", 1},
      {"unknown header", "LSMGeometry 1.2\nBoundingBox 0 0 0 1 1 1\nColour red\n", 3},
      {"non-numeric box", "LSMGeometry 1.2\nBoundingBox 0 0 zero 1 1 1\n", 2},
      {"inverted box", "LSMGeometry 1.2\nBoundingBox 0 0 0 1 -1 1\n", 2},
      {"periodic", "LSMGeometry 1.2\nBoundingBox 0 0 0 1 1 1\nPeriodicBoundaries 1 0 0\n", 3},
      {"2D", "LSMGeometry 1.2\nBoundingBox 0 0 0 1 1 1\nPeriodicBoundaries 0 0 0\nDimension 2D\n", 4},
      {"missing Dimension",
       "LSMGeometry 1.2\nBoundingBox 0 0 0 1 1 1\nPeriodicBoundaries 0 0 0\n" + particles2, 4},
      {"bad particle type", kHeader + "BeginParticles\nRotational\n", 6},
      {"negative count", kHeader + "BeginParticles\nSimple\n-2\n", 7},
      {"non-numeric x", kHeader + "BeginParticles\nSimple\n2\n0 0 0 1 0 0\nx 0 0 1 1 0\nEndParticles\n", 9},
      {"NaN", kHeader + "BeginParticles\nSimple\n2\n0 0 nan 1 0 0\n", 8},
      {"infinite", kHeader + "BeginParticles\nSimple\n1\n0 0 0 inf 0 0\n", 8},
      {"zero radius", kHeader + "BeginParticles\nSimple\n1\n0 0 0 0 0 0\n", 8},
      {"negative radius", kHeader + "BeginParticles\nSimple\n1\n0 0 0 -1 0 0\n", 8},
      {"fractional id", kHeader + "BeginParticles\nSimple\n1\n0 0 0 1 0.5 0\n", 8},
      {"too few fields", kHeader + "BeginParticles\nSimple\n1\n0 0 0 1 0\n", 8},
      {"too few particles", kHeader + "BeginParticles\nSimple\n3\n0 0 0 1 0 0\n3 0 0 1 1 0\nEndParticles\n",
       10},
      {"too many particles", kHeader + "BeginParticles\nSimple\n1\n0 0 0 1 0 0\n3 0 0 1 1 0\nEndParticles\n",
       9},
      {"truncated", kHeader + "BeginParticles\nSimple\n2\n0 0 0 1 0 0\n", 9},
      {"duplicate id", kHeader + "BeginParticles\nSimple\n2\n0 0 0 1 5 0\n3 0 0 1 5 0\nEndParticles\n", 9},
      {"unknown id", kHeader + particles2 + "BeginConnect\n1\n0 9 0\nEndConnect\n", 13},
      {"self-connection", kHeader + particles2 + "BeginConnect\n1\n1 1 0\nEndConnect\n", 13},
      {"duplicate connection", kHeader + particles2 + "BeginConnect\n2\n0 1 0\n1 0 0\nEndConnect\n", 14},
      {"too few connections", kHeader + particles2 + "BeginConnect\n2\n0 1 0\nEndConnect\n", 14},
      {"missing EndConnect", kHeader + particles2 + "BeginConnect\n1\n0 1 0\n", 14},
      {"junk after EndConnect", kHeader + particles2 + "BeginConnect\n0\nEndConnect\nmore\n", 14},
      {"junk after EndParticles", kHeader + particles2 + "Begin\n", 11},
  };
  for (const Case& c : cases) {
    CAPTURE(c.what);
    const auto path = write_geo_text(dir, "bad.geo", c.text);
    try {
      rdea::dem::read_geo(path.string());
      FAIL_CHECK("accepted a malformed file");
    } catch (const GeoFormatError& e) {
      CAPTURE(e.what());
      CHECK(e.line() == c.line);
      CHECK(std::string(e.what()).rfind(path.string() + ":" + std::to_string(c.line) + ": ", 0) == 0);
    }
  }
  CHECK_THROWS_AS(rdea::dem::read_geo((dir / "missing.geo").string()), std::runtime_error);
}

TEST_CASE("packing: read_geo survives random corruption of a valid file") {
  const auto dir = rdea::test::fresh_dir("packing-corrupt");
  const std::string valid = kHeader +
                            "BeginParticles\nSimple\n3\n0 0 0 0.5 0 0\n1 0 0 0.5 1 0\n0 1 0 0.5 2 0\n" +
                            "EndParticles\nBeginConnect\n2\n0 1 0\n1 2 0\nEndConnect\n";
  std::mt19937_64 rng(11);
  static constexpr char kAlphabet[] = "0123456789.-+eE \n\tnaifxBeginEndLSM\r\0\xff";
  const std::string alphabet(kAlphabet, sizeof kAlphabet - 1);  // keeps the embedded NUL
  std::size_t accepted = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::string text = valid;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0:
          text[at] = alphabet[rng() % alphabet.size()];
          break;
        case 1:
          text.erase(at, 1 + rng() % 8);
          break;
        default:
          text.insert(at, 1, alphabet[rng() % alphabet.size()]);
          break;
      }
      if (text.empty()) text = "\n";
    }
    const auto path = write_geo_text(dir, "fuzz.geo", text);
    try {
      const Packing p = rdea::dem::read_geo(path.string());
      ++accepted;
      for (const double r : p.radius) CHECK(r > 0);
      for (const Pair& b : p.bonds) CHECK((b[0] < b[1] && b[1] < p.centre.size()));
    } catch (const GeoFormatError&) {
    }
  }
  CHECK(accepted < 300);  // most corruptions are caught
}

TEST_CASE("packing: load_or_generate reuses the cache file") {
  const auto dir = rdea::test::fresh_dir("packing-cache") / "cache";  // created by the call
  PackingSpec spec;
  spec.particles = 500;
  spec.porosity = 0.45;
  spec.seed = 3;
  const Packing first = rdea::dem::load_or_generate(spec, dir.string());
  const auto path = dir / ("packing-" + rdea::dem::packing_key(spec) + ".geo");
  REQUIRE(std::filesystem::exists(path));
  CHECK(bitwise_equal(first, rdea::dem::generate_packing(spec)));

  // An intact cache file (its CRC-32 beside it matches) is read, not generated again.
  const auto mtime = std::filesystem::last_write_time(path);
  CHECK(bitwise_equal(rdea::dem::load_or_generate(spec, dir.string()), first));
  CHECK(std::filesystem::last_write_time(path) == mtime);
  REQUIRE(std::filesystem::exists(path.string() + ".crc32"));

  // A file changed on disk — the same particle count with one radius halved, or one sphere fewer —
  // no longer matches its checksum: the spec's packing is generated again instead of trusted.
  Packing marked = first;
  marked.radius[0] *= 0.5;
  marked.bonds.clear();
  Packing wrong = first;
  wrong.centre.pop_back();
  wrong.radius.pop_back();
  wrong.bonds.clear();
  for (const Packing* edited : {&marked, &wrong}) {
    rdea::dem::write_geo(path.string(), *edited);
    CHECK(bitwise_equal(rdea::dem::load_or_generate(spec, dir.string()), first));
    CHECK(bitwise_equal(rdea::dem::read_geo(path.string()), first));  // and the cache repaired
  }
  std::filesystem::remove(path.string() + ".crc32");  // a cache from before the checksums: regenerated
  CHECK(bitwise_equal(rdea::dem::load_or_generate(spec, dir.string()), first));
  CHECK(std::filesystem::exists(path.string() + ".crc32"));

  // Every spec field enters the key.
  const std::string key = rdea::dem::packing_key(spec);
  std::set<std::string> keys = {key};
  PackingSpec v = spec;
  v.particles += 1;
  keys.insert(rdea::dem::packing_key(v));
  v = spec;
  v.r_min *= 1.0 + 1e-15;
  keys.insert(rdea::dem::packing_key(v));
  v = spec;
  v.r_max *= 1.0 + 1e-15;
  keys.insert(rdea::dem::packing_key(v));
  v = spec;
  v.aspect = 1.5;
  keys.insert(rdea::dem::packing_key(v));
  v = spec;
  v.porosity = 0.46;
  keys.insert(rdea::dem::packing_key(v));
  v = spec;
  v.seed = 4;
  keys.insert(rdea::dem::packing_key(v));
  v = spec;
  v.bond_gap = 0.06;
  keys.insert(rdea::dem::packing_key(v));
  CHECK(keys.size() == 8);
}

TEST_CASE("packing: a target the method cannot reach throws PackingError, bounded in time") {
  PackingSpec spec;
  spec.particles = 300;  // tiny box: the wall layers are loose, porosity 0.38 jams
  spec.porosity = 0.38;
  CHECK_THROWS_AS(rdea::dem::generate_packing(spec), rdea::dem::PackingError);
}
