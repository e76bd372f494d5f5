// The experiment seam (dem/experiment.hpp): platens in their own home, the platen loading
// protocol, a recorder of one's own, and dem.ucs composed of them with its outputs unchanged.
#include <doctest/doctest.h>

#include <cmath>

#include "apps/components.hpp"
#include "dem/bond_loops.hpp"
#include "dem/experiment.hpp"
#include "dem/models/lab_test.hpp"
#include "dem/models/ucs_recorder.hpp"
#include "dem/platen_loading.hpp"
#include "dem/platens.hpp"
#include "dem/specimen.hpp"
#include "tests/dem_support.hpp"
#include "tests/support.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using dem::Vec3;
using nlohmann::json;

namespace {

// Two particles stacked on z, so that the platens' H₀ is 4 r.
dem::Platens stacked_platens(double rate, double ramp) {
  const auto p = test::spheres({Vec3(0, 0, 0), Vec3(0, 0, 2e-3)}, {1e-3, 1e-3});
  return dem::Platens(p, {true, rate, ramp}, 1.0);
}

// Stops the test once the axial strain reaches a target.
class StrainTarget final : public dem::Recorder {
 public:
  explicit StrainTarget(double target) : target_(target) {}
  bool observe(const dem::Simulation& sim) override {
    strains.push_back(sim.boundary<dem::Platens>().state().strain());
    breaks.push_back(sim.bonds().n_broken);
    return sim.boundary<dem::Platens>().state().strain() >= target_;
  }
  std::vector<double> strains;
  std::vector<std::size_t> breaks;

 private:
  double target_;
};

}  // namespace

TEST_CASE("platens: the production move integrates the ramped speed exactly where the ramp ends on a step") {
  const double rate = 2.0, dt = 1e-6, ramp = 10 * dt;
  dem::Platens pl = stacked_platens(rate, ramp);
  const double h0 = pl.state().height0, v = 0.5 * rate * h0;
  CHECK(h0 == doctest::Approx(4e-3).epsilon(1e-15));
  // travel() is the integral of speed(): v t² / (2 ramp) on the ramp, v (t − ramp/2) after it.
  CHECK(pl.speed(0.5 * ramp) == doctest::Approx(0.5 * v).epsilon(1e-15));
  CHECK(pl.speed(3 * ramp) == v);
  CHECK(pl.travel(0.5 * ramp) == doctest::Approx(v * 0.125 * ramp).epsilon(1e-14));
  CHECK(pl.travel(3 * ramp) == doctest::Approx(2.5 * v * ramp).epsilon(1e-14));
  const double z0 = pl.state().z_bottom;
  for (int k = 0; k < 40; ++k) {
    pl.move((k + 0.5) * dt, dt);
    // The midpoint rule is exact for a speed linear over each step.
    CHECK(pl.state().z_bottom - z0 == doctest::Approx(pl.travel((k + 1) * dt)).epsilon(1e-12));
  }
  CHECK(pl.travel_since_list() == doctest::Approx(pl.travel(40 * dt)).epsilon(1e-12));
  CHECK(pl.state().strain() == doctest::Approx(2 * pl.travel(40 * dt) / h0).epsilon(1e-12));
}

TEST_CASE("platens: a ramp ending in the middle of a step costs (v / ramp) dt² / 8 of travel, once") {
  const double rate = 1.0, dt = 1e-6, ramp = 7.5 * dt;
  dem::Platens pl = stacked_platens(rate, ramp);
  const double v = 0.5 * rate * pl.state().height0;
  const double z0 = pl.state().z_bottom;
  for (int k = 0; k < 20; ++k) pl.move((k + 0.5) * dt, dt);
  // Midpoint rule over the step [7, 8] dt with the kink of the speed at its middle: the exact
  // integral is v dt − (v / ramp) dt² / 8, the midpoint rule's v dt; every other step is exact.
  const double error = pl.state().z_bottom - z0 - pl.travel(20 * dt);
  CHECK(error == doctest::Approx((v / ramp) * dt * dt / 8).epsilon(1e-6));
}

namespace {

// Three bonded spheres of radius r standing on their base (x axis), apex up.
dem::Packing bonded_triangle(double r) {
  dem::Packing packing;
  packing.centre = {Vec3(-r, 0, 0), Vec3(r, 0, 0), Vec3(0, 0, std::sqrt(3.0) * r)};
  packing.radius.assign(3, r);
  packing.bonds = {{0, 1}, {0, 2}, {1, 2}};
  return packing;
}

}  // namespace

TEST_CASE("platen loading: k × the rate until the first break, back to the rate over one wave transit") {
  // A bonded triangle standing on the bottom platen: pressing its apex pulls its base bond apart
  // (tension F / (2√3) for an apex force F), so that bond breaks after a few steps.
  const dem::Packing packing = bonded_triangle(1e-3);
  dem::SceneOptions scene;
  scene.contacts.enabled = false;
  scene.platens.enabled = true;
  const dem::Material mat{test::kDensity, test::kYoung, 0.2e6, test::kFriction, {}};
  dem::Simulation sim = dem::make_specimen(packing, mat, {}, scene, 1, std::nullopt, 0.5);
  dem::PlatenLoadingSpec spec;
  spec.strain_rate = 50.0;
  spec.elastic_rate_factor = 3.0;
  spec.max_strain_per_transit = 1.0;  // dynamic on purpose: the loading law is under test, not the rock
  dem::PlatenLoading loading(sim, spec, mat.density);
  const double transit = sim.boundary<dem::Platens>().state().height0 / std::sqrt(test::kYoung / test::kDensity);
  CHECK(loading.strain_per_transit() == doctest::Approx(50.0 * transit).epsilon(1e-14));
  CHECK(loading.elastic_factor() == 3.0);
  StrainTarget recorder(0.05);
  dem::run_test(sim, loading, recorder, 10'000'000, "the target strain");
  const double dt = sim.time_step();
  // strains[k] is the strain after step k + 1; the protocol sees the first break after step E
  // and from step E + 1 + j on loads at 50 /s × (1 + 2 max(0, 1 − j dt / transit)).
  const std::size_t E = loading.elastic_steps();
  REQUIRE(E > 2);
  CHECK(recorder.breaks[E - 2] == 0);
  CHECK(recorder.breaks[E - 1] > 0);
  for (std::size_t k = 1; k <= E; ++k) {
    CHECK(recorder.strains[k] - recorder.strains[k - 1] == doctest::Approx(150.0 * dt).epsilon(1e-9));
  }
  const double T = transit / dt;
  const auto j = static_cast<std::size_t>(0.5 * T);
  REQUIRE(recorder.strains.size() > E + static_cast<std::size_t>(T) + 3);
  const double x = static_cast<double>(j) / T;
  CHECK(recorder.strains[E + j] - recorder.strains[E + j - 1] == doctest::Approx(50.0 * (3.0 - 2.0 * x) * dt).epsilon(1e-9));
  const std::size_t after = E + static_cast<std::size_t>(T) + 2;
  CHECK(recorder.strains[after] - recorder.strains[after - 1] == doctest::Approx(50.0 * dt).epsilon(1e-9));
}

TEST_CASE("experiment seam: dem.ucs gives the outputs of the code before the seam, to the last bit") {
  // The expected values are what dem.ucs printed on commit 552baf5, before it was split into
  // specimen, loading protocol and recorder (a refactoring must not move a bit). They hold for the
  // build this project ships — g++ -O3, the AVX2 + FMA bond loops — and not for another compiler's
  // rounding (a DEM run amplifies a last-bit difference to percent within a few thousand steps).
#if defined(__clang__) || !defined(__GNUC__) || !defined(NDEBUG)
  return;
#endif
  if (!dem::bond_loops_fma()) return;
  const auto dir = test::fresh_dir("experiment-seam");
  const json s = {
      {"name", "golden"},
      {"seed", 9},
      {"sampler", {{"type", "mc"}, {"samples", 2}}},
      {"fields", {{"alpha", {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.005}}},
                             {"marginal", {{"type", "beta"}, {"a", 1.86}, {"b", 3.78}, {"mean", 1.0}, {"cov", 0.3}}}}}}},
      {"model", {{"type", "dem.ucs"}, {"particles", 600}, {"porosity", 0.45}, {"strain_rate", 4.0},
                 {"elastic_rate_factor", 2}, {"ramp_strain", 1e-4}, {"alpha_field", "alpha"},
                 {"damage_zone_bounds", {0.458, 2.102}}, {"cache_dir", (dir / "cache").string()}}},
      {"execution", {{"samples_at_once", 1}}},
      {"output", {{"dir", (dir / "out").string()}, {"figures", false}}}};
  static const auto registry = app::make_registry();
  uq::Study study = uq::build_study(s, registry);
  REQUIRE(uq::run_study(study, uq::RunOptions::quiet()).n_done == 2);
  const uq::Hdf5File h(dir / "out" / "results.h5", uq::Hdf5File::Mode::read_only);
  const std::vector<std::pair<std::string, std::array<double, 2>>> expected{
      {"/outputs/ucs", {7440977.4922353029, 7600863.0677521192}},
      {"/outputs/strain_at_ucs", {0.005384473482038632, 0.0057949527065734863}},
      {"/outputs/young_modulus", {1396086187.6143649, 1343304858.8027515}},
      {"/outputs/onset_strain", {0.0053708657110006497, 0.0055691000350336362}},
      {"/outputs/damage_ratio", {0.07217847769028872, 0.11614173228346457}},
      {"/outputs/damage_zone_alpha_mean", {0.99342169994005158, 0.85596652322304645}},
      {"/outputs/damage_zone_beta_a", {1.8051826300928533, 1.829547074842621}},
      {"/outputs/stop_strain", {0.0059006216021002533, 0.0065001473626968842}},
      {"/outputs/energy_residual", {0.00083174822959156049, 0.0021046431825074803}},
      {"/outputs/fragments", {35, 48}},
      {"/diagnostics/steps", {5095, 5595}},
      {"/diagnostics/elastic_steps", {4253, 4145}},
  };
  for (const auto& entry : expected) {
    const std::string& path = entry.first;  // not a structured binding: INFO captures it
    const auto& values = entry.second;
    const auto got = h.read_doubles(path);
    REQUIRE(got.size() == 2);
    for (std::size_t k = 0; k < 2; ++k) {
      INFO(path, " sample ", k);
      CHECK(got[k] == values[k]);
    }
  }
}

TEST_CASE("run_test: with a progress board, the recorder's status and the step count are reported from the first step") {
  auto pair = test::bonded_pair(Vec3::UnitZ());
  dem::SceneOptions scene = test::bonded_only();
  scene.platens.enabled = true;
  scene.platens.strain_rate = 1.0;
  dem::Simulation sim(pair.particles, pair.bonds, scene);
  struct Hold final : dem::LoadingProtocol {
    void after_step(dem::Simulation&) override {}
  } none;
  // Stops after 3 steps: the board holds the report of the first (later ones come half a second apart).
  struct ThreeSteps final : dem::Recorder {
    bool observe(const dem::Simulation& s) override { return s.steps() >= 3; }
  } three;
  uq::SampleProgress board;
  board.start(7);
  CHECK(board.line().empty());  // nothing said yet
  dem::run_test(sim, none, three, 100, "three steps", &board);
  const std::string line = board.line();
  CAPTURE(line);
  CHECK(line.rfind("sample 7: t ", 0) == 0);  // the default status: the scene's time
  CHECK(line.find(" ms, step 1") != std::string::npos);
  board.start(8);
  CHECK(board.line().empty());
  // The UCS recorder says strain, stress, peak and broken bonds.
  const dem::UcsRecorder ucs(sim.particles().alpha, sim.bonds().size(), {});
  CHECK(ucs.status(sim).find("strain 0 %, 0 MPa (peak 0), 0 bonds broken") != std::string::npos);
}

TEST_CASE("step bound: a realization runs at most 1.5 x its predicted steps, then fails with the count") {
  // The bonded triangle of "platen loading" above, loaded by a lab test's LabTestLoading: the
  // prediction to a strain (max_strain + 2 ramp_strain) / rate, its hard bound 1.5 × that.
  const dem::Packing packing = bonded_triangle(1e-3);
  dem::SceneOptions scene;
  scene.contacts.enabled = false;
  const dem::Material mat{test::kDensity, test::kYoung, 0.2e6, test::kFriction, {}};
  dem::LabTestLoading l;
  l.strain_rate = 50.0;
  l.ramp_strain = 0.01;
  l.max_strain_per_transit = 1.0;  // dynamic on purpose, as above
  l.configure_platens(scene);
  const double max_strain = 0.05;
  CHECK(l.prediction(max_strain, l.strain_rate).seconds() == doctest::Approx((0.05 + 0.02) / 50.0).epsilon(1e-14));
  {
    dem::Simulation sim = dem::make_specimen(packing, mat, {}, scene, 1, std::nullopt, 0.5);
    dem::PlatenLoading loading(sim, l.spec(), mat.density);
    const std::uint64_t bound = l.max_steps(max_strain, loading.base_rate(), sim.time_step());
    const double predicted = (0.05 + 0.02) / 50.0 / sim.time_step();
    CHECK(static_cast<double>(bound) <= dem::kStepBoundFactor * predicted);  // the whole steps of 1.5 N
    CHECK(static_cast<double>(bound) > dem::kStepBoundFactor * predicted - 1.0);
    CHECK(dem::kStepBoundFactor == 1.5);
    StrainTarget recorder(max_strain);  // reached inside the prediction: the bound changes nothing
    dem::run_test(sim, loading, recorder, bound, "the target strain");
    CHECK(static_cast<double>(sim.steps()) <= predicted + 1);
    CHECK(static_cast<double>(sim.steps()) >= 0.9 * (0.05 + 0.01) / 50.0 / sim.time_step());
  }
  {
    // A goal the loading never reaches in time: the run stops at bound + 1 steps with the reason.
    dem::Simulation sim = dem::make_specimen(packing, mat, {}, scene, 1, std::nullopt, 0.5);
    dem::PlatenLoading loading(sim, l.spec(), mat.density);
    const std::uint64_t bound = l.max_steps(max_strain, loading.base_rate(), sim.time_step());
    StrainTarget never(10.0);
    bool failed = false;
    try {
      dem::run_test(sim, loading, never, bound, "max_strain");
    } catch (const dem::NumericalFailure& e) {
      failed = true;
      CHECK(std::string(e.what()).find("within " + std::to_string(bound) + " steps") != std::string::npos);
    }
    CHECK(failed);
    CHECK(sim.steps() == bound + 1);
  }
}
