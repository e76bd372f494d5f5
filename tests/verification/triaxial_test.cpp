// dem.triaxial and the servo-controlled side walls it confines by: a simple cubic lattice pressed
// hydrostatically has the bulk modulus of its theory, the wall work closes the energy balance,
// the servo holds sigma_3 through the peak of a random packing, confinement strengthens it, and
// bad input names its path.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "apps/components.hpp"
#include "dem/experiment.hpp"
#include "dem/specimen.hpp"
#include "dem/triaxial_loading.hpp"
#include "tests/dem_support.hpp"
#include "tests/study_support.hpp"
#include "tests/support.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using dem::Vec3;
using nlohmann::json;

namespace {

// An n × n × n simple cubic lattice of touching spheres of radius r, nearest neighbours bonded.
dem::Packing cubic_lattice(int n, double r) {
  dem::Packing lattice;
  const auto index = [n](int i, int j, int k) { return static_cast<std::uint32_t>((k * n + j) * n + i); };
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        lattice.centre.emplace_back(2 * r * i, 2 * r * j, 2 * r * k);
        lattice.radius.push_back(r);
        if (i > 0) lattice.bonds.push_back({index(i - 1, j, k), index(i, j, k)});
        if (j > 0) lattice.bonds.push_back({index(i, j - 1, k), index(i, j, k)});
        if (k > 0) lattice.bonds.push_back({index(i, j, k - 1), index(i, j, k)});
      }
    }
  }
  std::sort(lattice.bonds.begin(), lattice.bonds.end());
  lattice.box = {Vec3::Constant(-r), Vec3::Constant((2 * n - 1) * r)};
  return lattice;
}

// Steps until the protocol begins axial loading.
class UntilAxial final : public dem::Recorder {
 public:
  explicit UntilAxial(const dem::TriaxialLoading& loading) : loading_(loading) {}
  bool observe(const dem::Simulation&) override { return loading_.axial(); }

 private:
  const dem::TriaxialLoading& loading_;
};

}  // namespace

TEST_CASE("side walls and platens: a simple cubic lattice under servo-held hydrostatic stress has K = pi E / 12") {
  // Theory (docs/theory.md "Triaxial compression"): a bond of radius R = r between touching spheres
  // has k_n = E pi r^2 / (2 r); a face's spring pi E r is the mirror image's half bond, so a row of
  // N spheres between two faces shortens by F N / (k_n 2 r) over its length 2 r N: the strain of
  // one bond. Each row carries (2 r)^2 of a face: sigma = k_n eps / (2 r) = (pi E / 4) eps along each
  // axis with no Poisson coupling (the lattice's bonds are axial), so K = sigma / (3 eps) = pi E / 12.
  const double r = 1e-3;
  const dem::Packing lattice = cubic_lattice(6, r);
  dem::Material mat{test::kDensity, test::kYoung, test::kStrength, test::kFriction, {}};
  dem::SceneOptions scene;
  scene.contacts.enabled = false;
  scene.platens.enabled = true;
  scene.side_walls = true;
  dem::Simulation sim = dem::make_specimen(lattice, mat, {}, scene, 1, std::nullopt, 0.1);
  dem::TriaxialLoadingSpec spec;
  spec.confining_stress = 2e6;
  spec.confining_time = spec.confining_stress / (test::kYoung * 2.0);
  spec.settle_tolerance = 1e-5;
  dem::TriaxialLoading loading(sim, spec, mat.density);
  UntilAxial until(loading);
  dem::run_test(sim, loading, until, 10'000'000, "the end of the hydrostatic stage");
  const double K = std::numbers::pi * test::kYoung / 12.0;
  const double eps_v = loading.hydrostatic_strain();
  INFO("hydrostatic steps ", loading.confining_steps(), ", volumetric strain ", eps_v);
  // Exactly (the bonds and face springs are linear in the stretch), each axis' strain eps_a satisfies
  // sigma_3 = (pi E / 4) eps_a / (1 - eps_a)^2: the row force over the face's current area.
  const double side = 12 * r;
  for (const double length : {loading.width_x0(), loading.width_y0(), loading.height0()}) {
    const double eps = 1.0 - length / side;
    CHECK(std::numbers::pi * test::kYoung / 4.0 * eps / ((1 - eps) * (1 - eps)) ==
          doctest::Approx(spec.confining_stress).epsilon(1e-4));  // the settle tolerance and what still rings
  }
  // So sigma_3 / eps_v = K (1 - eps)^-3 (1 + O(eps^2)): 0.25 % above pi E / 12 at eps = 8e-4.
  const double eps = 1.0 - loading.height0() / side;
  CHECK(spec.confining_stress / eps_v == doctest::Approx(K / std::pow(1 - eps, 3)).epsilon(1e-4));
  CHECK(sim.bonds().n_broken == 0);
  // The cube shrank alike along x, y and z (the servo of each face found the same strain).
  const double ex = 1.0 - loading.width_x0() / side;
  CHECK(ex == doctest::Approx(eps).epsilon(2e-3));
  const dem::EnergyReport e = sim.energy();
  CHECK(e.wall_work > 0.0);
  CHECK(e.wall_work == doctest::Approx(2.0 * e.platen_work).epsilon(5e-3));  // four faces against two
  // The work of the walls and platens is the energy stored (and the little still in motion). The
  // residual is 1.2e-4 of the work at a step of 0.1 x the stability limit and 4.1e-3 at 0.5 x: it
  // shrinks as dt^2, the error of velocity Verlet's kinetic energy for the vibration the servo
  // excites, not of the faces' work.
  CHECK(std::abs(e.residual) < 1e-3 * (e.platen_work + e.wall_work));
}

TEST_CASE("dem.triaxial: the servo holds sigma_3 within 1 % to the peak, confinement strengthens, bad input names its path") {
  const auto dir = test::fresh_dir("dem-triaxial");
  const auto study = [&](double s3, const std::string& name) {
    return test::model_study(name,
                             {{"type", "dem.triaxial"}, {"particles", 800}, {"porosity", 0.45}, {"strain_rate", 4.0},
                              {"confining_stress", s3}, {"cache_dir", (dir / "cache").string()}},
                             dir / name);
  };
  REQUIRE(test::run_quietly(study(0.0, "free")).n_done == 1);
  REQUIRE(test::run_quietly(study(2e6, "confined")).n_done == 1);
  const auto read = [&](const std::string& name, const std::string& path) { return test::result_value(dir / name, path); };
  const double free_peak = read("free", "/outputs/peak_stress");
  const double confined_peak = read("confined", "/outputs/peak_stress");
  CHECK(free_peak > 0.0);
  CHECK(confined_peak > free_peak + 2e6);  // more than sigma_3 itself: the bonds' friction angle
  CHECK(read("confined", "/outputs/confinement_error") < 0.01);
  CHECK(read("confined", "/outputs/energy_residual") < 0.01);
  CHECK(read("confined", "/outputs/bulk_modulus") > 0.0);
  CHECK(read("free", "/outputs/bulk_modulus") == 0.0);
  const double nu = read("confined", "/outputs/poisson_ratio");
  CHECK(nu > 0.0);
  CHECK(nu < 0.5);
  // The hydrostatic stage against the packing's isotropic elasticity, E / (3 (1 - 2 nu)) with E and nu
  // of the axial stage (10-50 % of the peak, where a few bonds have broken): 3 % apart here.
  const double E = read("confined", "/outputs/young_modulus");
  CHECK(read("confined", "/outputs/bulk_modulus") == doctest::Approx(E / (3 * (1 - 2 * nu))).epsilon(0.1));
  CHECK(read("confined", "/outputs/dilatancy_ratio") <= 1.0);
  CHECK(read("confined", "/outputs/stop_strain") >= read("confined", "/outputs/strain_at_peak"));
  json bad = study(-1.0, "bad");
  CHECK_THROWS_WITH_AS(uq::build_study(bad, test::app_registry()), doctest::Contains("/model/confining_stress"), std::exception);
}

TEST_CASE("dem.triaxial glue_band: the end layers are glued, the servo holds sigma_3 and the balance closes") {
  // dem.ucs's end condition in the confined test, so that an envelope's sigma_3 = 0 point is the UCS
  // specimen's. Glued springs push and pull like the platen contact they replace, so the confined
  // specimen must still be a linear-elastic solid in its hydrostatic stage: K = E / (3 (1 - 2 nu))
  // with E and nu of its own axial stage, to the 10 % of the unglued test above.
  const auto dir = test::fresh_dir("dem-triaxial-glue");
  const json model = {{"type", "dem.triaxial"}, {"particles", 800}, {"porosity", 0.45}, {"strain_rate", 4.0},
                      {"confining_stress", 2e6}, {"glue_band", 1.0}, {"platen_friction", 0.2},
                      {"cache_dir", (dir / "cache").string()}};
  REQUIRE(test::run_quietly(test::model_study("glued", model, dir / "glued")).n_done == 1);
  const auto read = [&](const std::string& path) { return test::result_value(dir / "glued", path); };
  CHECK(read("/diagnostics/glued_particles") > 20);  // both end layers of a ~15 mm wide face
  CHECK(read("/outputs/confinement_error") < 0.01);
  CHECK(read("/outputs/energy_residual") < 0.01);
  CHECK(read("/outputs/peak_stress") > 2e6);
  const double nu = read("/outputs/poisson_ratio");
  const double E = read("/outputs/young_modulus");
  REQUIRE(nu > 0.0);
  REQUIRE(nu < 0.5);
  CHECK(read("/outputs/bulk_modulus") == doctest::Approx(E / (3 * (1 - 2 * nu))).epsilon(0.1));
  json bad = model;
  bad["glue_band"] = -1.0;
  CHECK_THROWS_WITH_AS(uq::build_study(test::model_study("bad", bad, dir / "bad"), test::app_registry()),
                       doctest::Contains("/model/glue_band"), std::exception);
}

TEST_CASE("dem.triaxial glue_ends: one end glued, the other by contact, refused without glue_band") {
  // dem.ucs's glue_ends in the confined test: the bottom and the top layers are disjoint, so the
  // particles glued at one end and at the other add up to those glued at both, exactly.
  const auto dir = test::fresh_dir("dem-triaxial-glue-ends");
  const auto glued = [&](const std::string& ends) {
    const json model = {{"type", "dem.triaxial"}, {"particles", 800}, {"porosity", 0.45}, {"strain_rate", 4.0},
                        {"confining_stress", 0.0}, {"glue_band", 1.0}, {"glue_ends", ends}, {"max_strain", 6e-4},
                        {"strain_step", 2e-5}, {"stop_fraction", 0.0}, {"cache_dir", (dir / "cache").string()}};
    REQUIRE(test::run_quietly(test::model_study(ends, model, dir / ends)).n_done == 1);
    return test::result_value(dir / ends, "/diagnostics/glued_particles");
  };
  const double both = glued("both"), bottom = glued("bottom"), top = glued("top");
  CHECK(bottom > 5);
  CHECK(top > 5);
  CHECK(bottom + top == both);
  const json bad = {{"type", "dem.triaxial"}, {"particles", 800}, {"porosity", 0.45}, {"glue_ends", "top"},
                    {"cache_dir", (dir / "cache").string()}};
  CHECK_THROWS_WITH_AS(uq::build_study(test::model_study("bad", bad, dir / "bad"), test::app_registry()),
                       doctest::Contains("/model/glue_ends"), std::exception);
}
