// Specimen preparation (docs/theory.md "Specimen preparation"): a specimen carved from a larger
// packing (carve_margin) has the bulk's density and coordination in its end layers, where the
// generated box's own end layers, against its walls, are looser and less bonded; carve_margin 0
// is the generated box itself; a margin that leaves nothing is an input error at its JSON path;
// dem.ucs's glue_band glues the end layers to the platens.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dem/locality.hpp"
#include "dem/models/specimen_params.hpp"
#include "dem/packing.hpp"
#include "tests/study_support.hpp"
#include "tests/support.hpp"
#include "uq/core/diagnostics.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

json packing_params(const std::filesystem::path& cache, double carve) {
  return {{"packing_file", nullptr}, {"packing_scale", nullptr}, {"packing_bonds", "file"},
          {"particles", 2000},       {"radius_min", 0.75e-3},     {"radius_max", 1.5e-3},
          {"porosity", 0.42},        {"packing_seed", 1},         {"bond_gap", 0.05},
          {"carve_margin", carve},   {"cache_dir", cache.string()}};
}

struct Layer {
  double porosity = 0.0;      ///< over the box's cross-section [-]
  double coordination = 0.0;  ///< bonds per particle of the particles whose centre lies in it [-]
};

/// The slab z0 <= z <= z1: the spheres' solid volume in it (exact sphere segments) over the box's
/// cross-section times its thickness, and the bonds per particle centred in it.
Layer layer(const dem::Packing& p, double z0, double z1) {
  std::vector<int> degree(p.centre.size(), 0);
  for (const auto& [i, j] : p.bonds) {
    ++degree[i];
    ++degree[j];
  }
  double solid = 0.0, bonds = 0.0, count = 0.0;
  for (std::size_t i = 0; i < p.centre.size(); ++i) {
    const double r = p.radius[i], z = p.centre[i].z();
    const double a = std::clamp(z0 - z, -r, r), b = std::clamp(z1 - z, -r, r);
    solid += std::numbers::pi * (r * r * (b - a) - (b * b * b - a * a * a) / 3.0);  // ∫ π (r² − t²) dt
    if (z >= z0 && z < z1) {
      bonds += degree[i];
      count += 1.0;
    }
  }
  const dem::Vec3 size = p.box.size();
  return {1.0 - solid / (size.x() * size.y() * (z1 - z0)), bonds / std::max(count, 1.0)};
}

/// Slabs measured from the box's end faces (the generator's walls, or the carving planes), both
/// ends together: the outer one [0, d], the inner one [d, 3 d] and the middle (more than 6 d from
/// either face).
struct EndProfile {
  Layer outer, inner, middle;
};
EndProfile end_profile(const dem::Packing& p, double d) {
  const double lo = p.box.lo.z(), hi = p.box.hi.z();
  const auto both = [&](double a, double b) {
    const Layer bottom = layer(p, lo + a, lo + b), top = layer(p, hi - b, hi - a);
    return Layer{0.5 * (bottom.porosity + top.porosity), 0.5 * (bottom.coordination + top.coordination)};
  };
  return {both(0.0, d), both(d, 3.0 * d), layer(p, lo + 6.0 * d, hi - 6.0 * d)};
}

}  // namespace

TEST_CASE("specimen preparation: carve_margin 0 is the generated box itself, bitwise") {
  const auto dir = test::fresh_dir("carve-zero");
  const dem::Packing made = dem::make_packing(packing_params(dir / "cache", 0.0), 2.0);
  dem::PackingSpec spec;
  spec.particles = 2000;
  spec.porosity = 0.42;
  spec.r_min = 0.75e-3;
  spec.r_max = 1.5e-3;
  spec.aspect = 2.0;
  spec.bond_gap = 0.05;
  dem::Packing direct = dem::generate_packing(spec);
  dem::reorder_for_locality(direct);
  REQUIRE(made.centre.size() == direct.centre.size());
  CHECK(made.bonds == direct.bonds);
  bool same = true;
  for (std::size_t i = 0; i < made.centre.size(); ++i) same = same && made.centre[i] == direct.centre[i];
  CHECK(same);
}

TEST_CASE("specimen preparation: a carved specimen has the bulk's porosity and coordination in its end layers") {
  const auto dir = test::fresh_dir("carve");
  const dem::Packing walled = dem::make_packing(packing_params(dir / "cache", 0.0), 2.0);
  const dem::Packing carved = dem::make_packing(packing_params(dir / "cache", 4.0), 2.0);
  // About the requested count (the box holds 2,000 at the porosity; the carved bulk is denser).
  CHECK(carved.centre.size() > 2000);
  CHECK(carved.centre.size() < 2300);
  // The specimen box has the walled box's shape: width within 1 %, aspect 2 within 1 %.
  CHECK(carved.box.size().x() == doctest::Approx(walled.box.size().x()).epsilon(0.01));
  CHECK(carved.box.size().z() / carved.box.size().x() == doctest::Approx(2.0).epsilon(0.01));
  const double d = 0.75e-3 + 1.5e-3;  // the mean diameter [m]
  const EndProfile w = end_profile(walled, d), c = end_profile(carved, d);
  MESSAGE("walled: outer " << w.outer.porosity << " / " << w.outer.coordination << ", inner " << w.inner.porosity
                           << " / " << w.inner.coordination << ", middle " << w.middle.porosity << " / "
                           << w.middle.coordination);
  MESSAGE("carved: outer " << c.outer.porosity << " / " << c.outer.coordination << ", inner " << c.inner.porosity
                           << " / " << c.inner.coordination << ", middle " << c.middle.porosity << " / "
                           << c.middle.coordination);
  // The generated box's outer diameter against its walls is looser and less bonded than its middle
  // (the issue; measured 0.50 against 0.41, 4.2-4.4 bonds per particle against 5.9) ...
  CHECK(w.outer.porosity > w.middle.porosity + 0.05);
  CHECK(w.outer.coordination < w.middle.coordination - 1.0);
  // ... below it the carved specimen is bulk material, within the scatter of two slabs of ~200
  // particles (measured 2,102 spheres: docs/theory.md "Specimen preparation") ...
  CHECK(std::abs(c.inner.porosity - c.middle.porosity) < 0.025);
  CHECK(std::abs(c.inner.coordination - c.middle.coordination) < 0.5);
  // ... but its outermost diameter has lost the bonds that crossed the cut: a free face is less
  // bonded whatever made it (measured 3.6 bonds per particle), which carving does not mend.
  CHECK(c.outer.coordination < c.middle.coordination - 1.0);
}

TEST_CASE("specimen preparation: a carve_margin that leaves nothing of a packing_file is an input error at its path") {
  // A generated specimen is carved from a box enlarged to fit, so only a file's box can be cut away.
  const auto dir = test::fresh_dir("carve-bad");
  dem::PackingSpec spec;
  spec.particles = 300;
  spec.porosity = 0.5;
  const std::string file = (dir / "small.geo").string();
  dem::write_geo(file, dem::generate_packing(spec));
  json p = packing_params(dir / "cache", 20.0);  // 30 mm off every face of a ~10 mm box
  p["packing_file"] = file;
  p["packing_scale"] = 1.0;
  try {
    (void)dem::make_packing(p, 2.0);
    FAIL("expected an InputError");
  } catch (const uq::InputError& e) {
    REQUIRE(e.issues().size() == 1);
    CHECK(e.issues()[0].path == "/model/carve_margin");
  }
}

TEST_CASE("specimen preparation: dem.ucs glue_band glues the end layers to the platens") {
  const auto dir = test::fresh_dir("ucs-glue");
  json model = {{"type", "dem.ucs"}, {"particles", 600}, {"porosity", 0.45}, {"strain_rate", 4.0},
                {"store_alpha", false}, {"glue_band", 1.0},
                {"cache_dir", (dir / "cache").string()}};
  const auto result = test::run_quietly(test::model_study("glue", model, dir / "glue"));
  REQUIRE(result.n_done == 1);
  const double glued = test::result_value(dir / "glue", "/diagnostics/glued_particles");
  CHECK(glued > 20);  // both end layers of a ~15 mm wide face
  CHECK(test::result_value(dir / "glue", "/outputs/ucs") > 0.0);
}
