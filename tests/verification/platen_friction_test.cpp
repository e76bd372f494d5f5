// Frictional platens (PlatenOptions::friction, dem.ucs's platen_friction): a particle pressed
// between the platens and pushed sideways sticks on its tangential springs below μ_p F_n per
// platen and slides at μ_p F_n above it, with the slip booked as friction in the energy balance;
// a frictionless scene is unchanged; the model refuses bad values by their JSON path.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "dem/platens.hpp"
#include "dem/simulation.hpp"
#include "tests/dem_support.hpp"
#include "tests/study_support.hpp"
#include "tests/support.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using dem::Vec3;
using nlohmann::json;

namespace {

constexpr double kR = 1e-3;

// One particle of radius kR touching both platens (gap 0), no bonds, no particle contacts.
dem::Simulation pressed_particle(double mu, bool rotation) {
  dem::SceneOptions o = test::bonded_only(rotation);
  o.platens.enabled = true;
  o.platens.strain_rate = 1.0;
  o.platens.friction = mu;
  dem::Particles p = test::spheres({Vec3::Zero()}, {kR});
  dem::BondSet none = dem::make_bonds(p, {}, {});
  dem::Simulation sim(std::move(p), std::move(none), o);
  // It touches both platens, whose springs add along z (the stable step takes one boundary
  // spring per axis): a short step resolves the oscillations the energy balance integrates.
  sim.set_time_step(0.1 * sim.critical_time_step());
  return sim;
}

// Closes the platens by `closure` each (quasi-statically: the particle sits between them), then
// holds them (a rate too small to move them over the test).
void press(dem::Simulation& sim, double closure) {
  auto& platens = sim.boundary<dem::Platens>();
  const double h0 = platens.state().height0;
  const double rate = 2.0 * closure / h0 / 2e-3;  // over 2 ms: far slower than the particle's transit
  platens.set_rate(rate, 0.0);
  const auto steps = static_cast<long>(std::ceil(2e-3 / sim.time_step()));
  for (long s = 0; s < steps; ++s) sim.step();
  platens.set_rate(1e-30, 0.0);
}

// Whether building a one-sample study of `model` is refused with an issue at `path`.
bool refused_at(const json& model, const std::string& path) {
  return test::study_refused_at(test::model_study("bad", model, test::fresh_dir("platen-friction-bad")), path);
}

}  // namespace

TEST_CASE("frictional platens: a pressed particle sticks below mu_p F_n per platen and slides at it above") {
  const double mu = 0.5;
  const double k = std::numbers::pi * test::kYoung * kR;  // the particle's platen spring pi E r
  const double kt = k / (2.0 * (1.0 + 0.25));             // the contacts' k_s / k_n, nu = 0.25
  for (const bool rotation : {false, true}) {
    INFO("rotation ", rotation);
    dem::Simulation sim = pressed_particle(mu, rotation);
    const double delta = 1e-7;
    press(sim, delta);
    const auto& platens = sim.boundary<dem::Platens>();
    const double fn = 0.5 * (platens.state().force_bottom + platens.state().force_top);
    CHECK(fn == doctest::Approx(k * delta).epsilon(2e-2));
    const double cap = 2.0 * mu * fn;  // both platens hold it

    SUBCASE("below the cap: the tangential springs carry the push, F = 2 k_t u") {
      const double push = 0.3 * cap;  // a sudden load overshoots to twice its static force: 0.6 × the cap
      sim.set_external_force(0, Vec3(push, 0, 0));
      const double x0 = sim.particles().x[0].x();
      // Damped by nothing: it oscillates about u = F / (2 k_t); average over many periods.
      const double period = 2.0 * std::numbers::pi * std::sqrt(sim.particles().mass[0] / (2.0 * kt));
      const auto steps = static_cast<long>(std::ceil(40.0 * period / sim.time_step()));
      double mean_u = 0.0, max_ft = 0.0;
      for (long s = 0; s < steps; ++s) {
        sim.step();
        mean_u += sim.particles().x[0].x() - x0;
        max_ft = std::max(max_ft, std::abs(platens.tangential_force(0, 0).x()));
      }
      mean_u /= static_cast<double>(steps);
      CHECK(mean_u == doctest::Approx(push / (2.0 * kt)).epsilon(2e-2));
      CHECK(max_ft <= 0.5 * cap);  // each platen holds half, below its cap
      CHECK(platens.friction_dissipated() == 0.0);
      // No rolling: the two platens' moments cancel.
      CHECK(std::abs(sim.particles().w[0].y()) < 1e-9);
      CHECK(sim.energy().relative_residual < 1e-3);
    }
    SUBCASE("above the cap: it slides, m a = F - 2 mu_p F_n, and the slip is friction") {
      const double push = 2.0 * cap;
      sim.set_external_force(0, Vec3(push, 0, 0));
      const double m = sim.particles().mass[0];
      const double t_slide = 2e-4;
      const auto steps = static_cast<long>(std::ceil(t_slide / sim.time_step()));
      for (long s = 0; s < 100; ++s) sim.step();  // past the spring's build-up
      const double v0 = sim.particles().v[0].x();
      const double x0 = sim.particles().x[0].x();
      const double d0 = platens.friction_dissipated();
      for (long s = 0; s < steps; ++s) sim.step();
      const double t = static_cast<double>(steps) * sim.time_step();
      const double a = (sim.particles().v[0].x() - v0) / t;
      CHECK(a == doctest::Approx((push - cap) / m).epsilon(1e-3));
      CHECK(std::abs(platens.tangential_force(0, 0).x()) == doctest::Approx(0.5 * cap).epsilon(1e-9));
      CHECK(std::abs(platens.tangential_force(0, 1).x()) == doctest::Approx(0.5 * cap).epsilon(1e-9));
      // The slip's dissipation: the cap × the distance slid.
      const double slid = sim.particles().x[0].x() - x0;
      CHECK(platens.friction_dissipated() - d0 == doctest::Approx(cap * slid).epsilon(1e-3));
      const dem::EnergyReport e = sim.energy();
      CHECK(e.friction == doctest::Approx(platens.friction_dissipated()));
      CHECK(e.relative_residual < 1e-3);
    }
  }
}

TEST_CASE("frictional platens: a bonded pair between them, pushed sideways at its top, slides at the top platen's cap") {
  // A vertical bonded pair (rotation on); the external force on the upper particle is resisted by
  // both platens through the bond; above the total cap the pair moves, and the balance closes.
  dem::SceneOptions o = test::bonded_only(true);
  o.platens.enabled = true;
  o.platens.strain_rate = 1.0;
  o.platens.friction = 0.3;
  test::Pair pair = test::bonded_pair(Vec3::UnitZ(), kR);
  dem::Simulation sim(std::move(pair.particles), std::move(pair.bonds), o);
  sim.set_time_step(0.1 * sim.critical_time_step());
  press(sim, 1e-7);
  const auto& platens = sim.boundary<dem::Platens>();
  const double fn = 0.5 * (platens.state().force_bottom + platens.state().force_top);
  REQUIRE(fn > 0.0);
  sim.set_external_force(1, Vec3(0, 3.0 * 0.6 * fn, 0));
  const auto steps = static_cast<long>(std::ceil(2e-4 / sim.time_step()));
  for (long s = 0; s < steps; ++s) sim.step();
  CHECK(sim.particles().x[1].y() > 0.0);
  CHECK(platens.friction_dissipated() > 0.0);
  const dem::EnergyReport e = sim.energy();
  INFO("kinetic ", e.kinetic, " bonds ", e.bonds, " contacts ", e.contacts, " load ", e.gravity, " friction ", e.friction,
       " platen work ", e.platen_work, " residual ", e.residual);
  // The load's work goes to motion (|load| ≈ kinetic) and friction: the residual against the
  // friction booked. Slip under a varying normal force is booked to first order in the step, as
  // the particle contacts' (0.34 % here at 0.1 × the stable step, 1.6 % at 0.5 ×).
  CHECK(std::abs(e.residual) < 1e-2 * e.friction);
}

TEST_CASE("frictional platens: friction 0 keeps the frictionless platens bit for bit") {
  const dem::Simulation a = [] {
    dem::Simulation s = pressed_particle(0.0, true);
    press(s, 1e-7);
    return s;
  }();
  dem::SceneOptions o = test::bonded_only(true);
  o.platens.enabled = true;
  o.platens.strain_rate = 1.0;
  dem::Particles p = test::spheres({Vec3::Zero()}, {kR});
  dem::BondSet none = dem::make_bonds(p, {}, {});
  dem::Simulation b(std::move(p), std::move(none), o);
  b.set_time_step(0.1 * b.critical_time_step());
  press(b, 1e-7);
  CHECK(a.particles().x[0] == b.particles().x[0]);
  CHECK(a.critical_time_step() == b.critical_time_step());
  CHECK(a.energy().residual == b.energy().residual);
  CHECK(a.boundary<dem::Platens>().friction_dissipated() == 0.0);
}

TEST_CASE("frictional platens: the stable step counts the tangential spring's rotation coupling") {
  dem::Simulation frictionless = pressed_particle(0.0, true);
  dem::Simulation frictional = pressed_particle(0.5, true);
  // A lone particle: λ = k/m (normal) against k/m + k_t (r/√(mI) + r/√(mI) + r²/I) with friction.
  CHECK(frictional.critical_time_step() < frictionless.critical_time_step());
  dem::Simulation no_rotation = pressed_particle(0.5, false);
  CHECK(no_rotation.critical_time_step() == frictionless.critical_time_step());
}

TEST_CASE("dem.ucs: platen_friction, glue_ends and end_trim are checked by their JSON paths") {
  const json base = {{"type", "dem.ucs"}, {"particles", 300}, {"max_strain", 0.004}, {"store_alpha", false}};
  {
    json m = base;
    m["platen_friction"] = -0.1;
    CHECK(refused_at(m, "/model/platen_friction"));
  }
  {
    json m = base;
    m["glue_ends"] = "left";
    CHECK(refused_at(m, "/model/glue_ends"));
  }
  {
    json m = base;
    m["glue_ends"] = "top";  // without glue_band
    CHECK(refused_at(m, "/model/glue_ends"));
  }
  {
    json m = base;
    m["end_trim"] = -1.0;
    CHECK(refused_at(m, "/model/end_trim"));
  }
  {
    json m = {{"type", "dem.triaxial"}, {"particles", 300}, {"platen_friction", 11.0}};
    CHECK(refused_at(m, "/model/platen_friction"));
  }
}

TEST_CASE("dem.ucs platen_friction: the ends slip on their platens, the slip is booked and the balance closes") {
  const auto dir = test::fresh_dir("ucs-platen-friction");
  json model = {{"type", "dem.ucs"}, {"particles", 600}, {"porosity", 0.45}, {"strain_rate", 4.0},
                {"store_alpha", false}, {"platen_friction", 0.3}, {"cache_dir", (dir / "cache").string()}};
  const auto result = test::run_quietly(test::model_study("friction", model, dir / "friction"));
  REQUIRE(result.n_done == 1);
  CHECK(test::result_value(dir / "friction", "/diagnostics/platen_friction_dissipated") > 0.0);
  CHECK(test::result_value(dir / "friction", "/outputs/energy_residual") < 5e-3);
  CHECK(test::result_value(dir / "friction", "/outputs/ucs") > 0.0);
}
