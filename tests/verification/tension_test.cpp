// dem.tension and the glued platens it pulls by (PlatenOptions::glue_band): a chain of bonded
// particles breaks at the bond's tensile strength, a prism is as stiff pulled as pushed, and the
// model runs from a study.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "apps/components.hpp"
#include "dem/experiment.hpp"
#include "dem/locality.hpp"
#include "dem/platen_loading.hpp"
#include "dem/specimen.hpp"
#include "tests/dem_support.hpp"
#include "tests/study_support.hpp"
#include "tests/support.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using dem::Vec3;
using nlohmann::json;

namespace {

dem::SceneOptions glued_platens(double strain_rate, double band) {
  dem::SceneOptions scene;
  scene.contacts.enabled = false;
  scene.platens.enabled = true;
  scene.platens.strain_rate = strain_rate;
  scene.platens.glue_band = band;
  return scene;
}

// Steps until |strain| reaches `target` (no recording beyond the platens' own state).
class UntilStrain final : public dem::Recorder {
 public:
  explicit UntilStrain(double target) : target_(target) {}
  bool observe(const dem::Simulation& sim) override { return std::abs(sim.boundary<dem::Platens>().state().strain()) >= target_; }

 private:
  double target_;
};

// The largest tensile platen force until the first bond breaks, where it stops.
class UntilFirstBreak final : public dem::Recorder {
 public:
  bool observe(const dem::Simulation& sim) override {
    if (sim.bonds().n_broken > 0) return true;
    peak = std::max(peak, -0.5 * (sim.boundary<dem::Platens>().state().force_bottom + sim.boundary<dem::Platens>().state().force_top));
    return false;
  }
  double peak = 0.0;
};

class NoProtocol final : public dem::LoadingProtocol {
 public:
  void after_step(dem::Simulation&) override {}
};

}  // namespace

TEST_CASE("dem.tension: a bonded chain pulled by glued end platens breaks at the bond's tensile strength pi r^2 c / tan phi") {
  // Five touching particles on z: four bonds of radius R = L/2 = r (ESyS' default), pure tension.
  const double r = 1e-3;
  dem::Packing chain;
  for (std::uint32_t i = 0; i < 5; ++i) {
    chain.centre.emplace_back(0, 0, 2 * r * i);
    chain.radius.push_back(r);
    if (i > 0) chain.bonds.push_back({i - 1, i});
  }
  for (const double tan_phi : {0.5, 1.0}) {
    dem::Material mat{test::kDensity, test::kYoung, test::kStrength, test::kFriction, {}};
    mat.bond.tan_phi = tan_phi;
    // Only the end particles lie within half a radius of a platen: they are the grips.
    dem::Simulation sim = dem::make_specimen(chain, mat, {}, glued_platens(-1.0, 0.5 * r), 1, std::nullopt, 0.5);
    REQUIRE(sim.boundary<dem::Platens>().glued() == 2);
    dem::PlatenLoading loading(sim, {-1.0, 0.0, 1.0, 1e-3, 1.0, 2.5e-4}, mat.density);
    UntilFirstBreak rec;
    dem::run_test(sim, loading, rec, 100'000'000, "the first break");
    const double strength = std::numbers::pi * r * r * test::kStrength / tan_phi;  // F_n,max [N]
    INFO("tan phi ", tan_phi);
    REQUIRE(sim.bonds().n_broken >= 1);  // the two end bonds of the symmetric chain may go in one step
    // Quasi-static (1e-6 strain per wave transit): the platens pull with the bond's strength when it
    // breaks, to within the force added in one step (~1e-4 of it).
    CHECK(rec.peak == doctest::Approx(strength).epsilon(1e-3));
    CHECK(sim.breaks().front().terms[0] == doctest::Approx(1.0).epsilon(1e-3));  // in tension alone
    CHECK(sim.breaks().front().terms[1] == 0.0);
    CHECK(sim.breaks().front().terms[2] == 0.0);
  }
}

TEST_CASE("glued platens: a cushion of stiffness f in series with the chain, K = pi E r f / (2 (1 + f))") {
  // Two touching particles of radius r between glued platens: the bond k_n = E pi r^2 / (2 r) =
  // pi E r / 2 (R = L/2 = r) in series with the two glued springs f pi E r (the particle's own
  // platen spring pi E R^2 / r, scaled by the cushion): 1/K = 2/(f pi E r) + 2/(pi E r).
  const double r = 1e-3;
  dem::Packing pair;
  pair.centre = {Vec3(0, 0, 0), Vec3(0, 0, 2 * r)};
  pair.radius = {r, r};
  pair.bonds = {{0, 1}};
  for (const double f : {1.0, 0.25, 0.02}) {
    dem::Material mat{test::kDensity, test::kYoung, 1e12, test::kFriction, {}};
    dem::SceneOptions scene = glued_platens(1.0, 0.5 * r);
    scene.platens.glue_stiffness = f;
    scene.platens.ramp_time = 1e-4;  // a gentle start: no ringing to speak of
    dem::Simulation sim = dem::make_specimen(pair, mat, {}, scene, 1, std::nullopt, 0.5);
    REQUIRE(sim.boundary<dem::Platens>().glued() == 2);
    NoProtocol none;
    UntilStrain until(2e-4);
    dem::run_test(sim, none, until, 100'000'000, "the target strain");
    const dem::PlatenState& s = sim.boundary<dem::Platens>().state();
    const double closure = s.strain() * s.height0;
    const double expected = std::numbers::pi * test::kYoung * r * f / (2.0 * (1.0 + f));
    INFO("cushion ", f);
    // Quasi-static loading (the ramp is many transits long): within the ringing, 1e-3.
    CHECK(0.5 * (s.force_bottom + s.force_top) / closure == doctest::Approx(expected).epsilon(1e-3));
  }
}

TEST_CASE("glued platens: a bonded prism is as stiff pulled as pushed at small strain (a linear network)") {
  dem::PackingSpec spec;
  spec.particles = 400;
  spec.porosity = 0.45;
  spec.seed = 3;
  dem::Packing packing = dem::generate_packing(spec);
  dem::reorder_for_locality(packing);
  const double band = 1.5e-3;
  double stiffness[2] = {0, 0};
  int k = 0;
  for (const double rate : {5.0, -5.0}) {
    dem::Material mat{test::kDensity, test::kYoung, test::kStrength, test::kFriction, {}};
    dem::SceneOptions scene = glued_platens(rate, band);
    scene.platens.ramp_time = 2e-5;  // a gentle start: no stress wave to compare
    dem::Simulation sim = dem::make_specimen(packing, mat, {}, scene, 1, std::nullopt, 0.5);
    NoProtocol none;
    UntilStrain until(2e-4);
    dem::run_test(sim, none, until, 10'000'000, "the target strain");
    REQUIRE(sim.bonds().n_broken == 0);
    stiffness[k++] = sim.boundary<dem::Platens>().state().stress() / sim.boundary<dem::Platens>().state().strain();
  }
  CHECK(stiffness[0] > 0.0);
  CHECK(stiffness[1] == doctest::Approx(stiffness[0]).epsilon(2e-3));  // geometric nonlinearity: O(strain)
}

TEST_CASE("dem.tension: a study runs, pulled apart it is weaker than crushed, and bad input names its path") {
  const auto dir = test::fresh_dir("dem-tension");
  const auto study = [&](const std::string& type, const std::string& name) {
    return test::model_study(name, {{"type", type}, {"particles", 600}, {"porosity", 0.45}, {"strain_rate", 4.0},
                                    {"cache_dir", (dir / "cache").string()}}, dir / name);
  };
  REQUIRE(test::run_quietly(study("dem.tension", "tension")).n_done == 1);
  REQUIRE(test::run_quietly(study("dem.ucs", "ucs")).n_done == 1);
  const auto read = [&](const std::string& name, const std::string& path) { return test::result_value(dir / name, path); };
  const double sigma_t = read("tension", "/outputs/tensile_strength");
  const double ucs = read("ucs", "/outputs/ucs");
  CHECK(sigma_t > 0.0);
  CHECK(sigma_t < ucs);
  CHECK(read("tension", "/outputs/energy_residual") < 0.01);
  CHECK(read("tension", "/outputs/damage_ratio") > 0.0);
  const double ends = read("tension", "/outputs/end_break_share");
  CHECK(ends >= 0.0);
  CHECK(ends <= 1.0);
  CHECK(read("tension", "/outputs/stop_strain") >= read("tension", "/outputs/strain_at_peak"));
  json bad = study("dem.tension", "bad");
  bad["model"]["strain_rate"] = -1.0;
  CHECK_THROWS_WITH_AS(uq::build_study(bad, test::app_registry()), doctest::Contains("/model/strain_rate"), std::exception);
}
