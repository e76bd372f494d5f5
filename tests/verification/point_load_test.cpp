// dem.point_load and its spherical tips (dem/models/point_load_indenters.hpp): a bonded chain on
// the loading axis is as stiff as its springs in series, the tips' work is the energy stored, and
// the model runs from a study with Is = P / De^2.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "apps/components.hpp"
#include "dem/experiment.hpp"
#include "dem/models/point_load_indenters.hpp"
#include "dem/specimen.hpp"
#include "tests/dem_support.hpp"
#include "tests/study_support.hpp"
#include "tests/support.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

class UntilTipClosure final : public dem::Recorder {
 public:
  explicit UntilTipClosure(double target) : target_(target) {}
  bool observe(const dem::Simulation& sim) override { return sim.boundary<dem::PointIndenters>().strain() >= target_; }

 private:
  double target_;
};

class TipsAlone final : public dem::LoadingProtocol {
 public:
  void after_step(dem::Simulation&) override {}
};

}  // namespace

TEST_CASE("dem.point_load: a bonded chain between the tips has the series stiffness 1 / (2 / k_tip + sum 1 / k_n)") {
  // Three touching particles on the axis: two bonds k_n = E pi R^2 / L with R = L/2 = r, so
  // k_n = pi E r / 2, and a tip spring pi E r at each end (docs/theory.md "Point-load test"):
  // 1/K = 2/(pi E r) + 2 · 2/(pi E r), K = pi E r / 6.
  const double r = 1e-3, tip = 2e-3;
  dem::Packing chain;
  for (std::uint32_t i = 0; i < 3; ++i) {
    chain.centre.emplace_back(0, 0, 2 * r * i);
    chain.radius.push_back(r);
    if (i > 0) chain.bonds.push_back({i - 1, i});
  }
  const dem::Material mat{test::kDensity, test::kYoung, test::kStrength, test::kFriction, {}};
  dem::SceneOptions scene;
  scene.contacts.enabled = false;
  const double rate = 1.0, ramp = 2e-4;  // 1e-6 strain per wave transit, a gentle start
  scene.boundaries.push_back([&](const dem::Particles& p, double m) -> std::unique_ptr<dem::Boundary> {
    return std::make_unique<dem::PointIndenters>(p, tip, rate, ramp, m);
  });
  dem::Simulation sim = dem::make_specimen(chain, mat, {}, scene, 1, std::nullopt, 0.5);
  const dem::PointIndenters& tips = sim.boundary<dem::PointIndenters>();
  CHECK(tips.state().height0 == doctest::Approx(6 * r).epsilon(1e-12));  // tip to tip: the chain's length
  TipsAlone none;
  UntilTipClosure until(1e-3);
  dem::run_test(sim, none, until, 100'000'000, "the target closure");
  REQUIRE(sim.bonds().n_broken == 0);
  const double K = std::numbers::pi * test::kYoung * r / 6.0;
  const double closure = tips.strain() * tips.state().height0;
  // Quasi-static (1e-6 strain per wave transit): the inertia of the chain's rise is a few 1e-6 of
  // the force (6e-6 measured); the force and the closure are read at the same step.
  CHECK(tips.state().force() / closure == doctest::Approx(K).epsilon(1e-4));
  CHECK(tips.state().force_bottom == doctest::Approx(tips.state().force_top).epsilon(1e-4));
  // The tips' work is what the springs store (the chain moves as a whole only by round-off).
  const dem::EnergyReport e = sim.energy();
  CHECK(tips.work() == doctest::Approx(0.5 * K * closure * closure).epsilon(1e-4));
  CHECK(std::abs(e.residual) / e.boundary_work_magnitude < 1e-3);
}

TEST_CASE("dem.point_load: a study runs, Is = P / De^2 and Is(50) follow, and bad input names its path") {
  const auto dir = test::fresh_dir("dem-point-load");
  const json study = test::model_study("point_load", {{"type", "dem.point_load"}, {"particles", 600}, {"porosity", 0.45},
                                                      {"strain_rate", 4.0}, {"cache_dir", (dir / "cache").string()}},
                                       dir / "point_load");
  REQUIRE(test::run_quietly(study).n_done == 1);
  const auto read = [&](const std::string& path) { return test::result_value(dir / "point_load", path); };
  const double P = read("/outputs/peak_force"), de = read("/outputs/equivalent_diameter");
  CHECK(P > 0.0);
  CHECK(read("/outputs/point_load_index") == doctest::Approx(P / (de * de)).epsilon(1e-12));
  CHECK(read("/outputs/point_load_index_50") ==
        doctest::Approx(std::pow(de / 0.05, 0.45) * P / (de * de)).epsilon(1e-12));
  CHECK(read("/outputs/energy_residual") < 0.01);
  CHECK(read("/outputs/stop_strain") >= read("/outputs/strain_at_peak"));
  json bad = study;
  bad["model"]["tip_ratio"] = 0.0;
  CHECK_THROWS_WITH_AS(uq::build_study(bad, test::app_registry()), doctest::Contains("/model/tip_ratio"), std::exception);
}
