// The ARKODE reference integrator (dem/reference_integrator.hpp) against closed-form motion and
// conservation laws, and the production velocity-Verlet step against it: its observed order in
// positions, orientations, energy and platen stress must be 2.

#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <sstream>
#include <string>

#include "dem/packing.hpp"
#include "dem/reference_integrator.hpp"
#include "tests/dem_support.hpp"

using rdea::dem::Quat;
using rdea::dem::Simulation;
using rdea::dem::Vec3;
using namespace rdea::test;

namespace {

// Largest difference of two scenes' states: positions per smallest radius and orientation angles [rad].
double state_error(const Simulation& a, const Simulation& b) {
  const auto& p = a.particles();
  const auto& q = b.particles();
  double r_min = p.radius[0];
  for (double r : p.radius) r_min = std::min(r_min, r);
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    e = std::max(e, (p.x[i] - q.x[i]).norm() / r_min);
    e = std::max(e, p.q[i].angularDistance(q.q[i]));
  }
  return e;
}

double mechanical_energy(const Simulation& s) {
  const auto e = s.energy();
  return e.kinetic + e.bonds + e.contacts + e.gravity;
}

struct Errors {
  double state = 0, energy = 0, stress = 0;
  double residual = 0;  // the production run's own energy-balance residual (relative)
};

std::string describe(const std::vector<Errors>& e) {
  std::ostringstream s;
  for (const Errors& x : e) s << "state " << x.state << " energy " << x.energy << " stress " << x.stress << "; ";
  return s.str();
}

// Production runs at dt = fraction × critical step to time T, each compared with the reference.
std::vector<Errors> verlet_errors(const std::function<Simulation()>& make, const Simulation& reference, double T,
                                  const std::vector<double>& fractions) {
  std::vector<Errors> out;
  const double e_scale = std::max(std::abs(mechanical_energy(reference)), reference.energy().platen_work);
  for (double f : fractions) {
    Simulation s = make();
    const auto steps = static_cast<std::size_t>(std::llround(T / (f * s.critical_time_step())));
    s.set_time_step(T / static_cast<double>(steps));
    s.run(steps);
    Errors e;
    e.state = state_error(s, reference);
    e.energy = std::abs(mechanical_energy(s) - mechanical_energy(reference)) / e_scale;
    if (const auto* platens = s.find_boundary<rdea::dem::Platens>()) {
      e.stress = std::abs(platens->state().stress() - reference.boundary<rdea::dem::Platens>().state().stress());
    }
    e.residual = s.energy().relative_residual;
    out.push_back(e);
  }
  return out;
}

// Observed orders log2(e_k / e_{k+1}) for halved steps.
std::vector<double> orders(const std::vector<Errors>& e, double Errors::*field) {
  std::vector<double> p;
  for (std::size_t k = 0; k + 1 < e.size(); ++k) p.push_back(std::log2(e[k].*field / e[k + 1].*field));
  return p;
}

const std::vector<double> kHalvings = {0.1, 0.05, 0.025};

}  // namespace

TEST_CASE("reference integrator: a bonded pair's axial oscillation matches the closed form") {
  // Two equal masses, bond stiffness k_n, initial velocities ±v₀ along the axis: the gap is
  // L + (2v₀/ω) sin ωt with ω = √(2 k_n / m). Reference at rtol 1e-12: error < 1e-9 of the
  // amplitude (1.6 µm), energy conserved to 1e-9.
  const double r = 0.75e-3, v0 = 1.0;
  auto pair = bonded_pair(Vec3::UnitX(), r);
  Simulation sim(pair.particles, pair.bonds, bonded_only(true));
  sim.particles().v[0] = Vec3(-v0, 0, 0);
  sim.particles().v[1] = Vec3(v0, 0, 0);
  rdea::dem::ReferenceIntegrator ref(sim, {rdea::ode::ExplicitTable::verner_6_5, 1e-12, 10'000'000});
  const BondTheory th(2 * r, r);
  const double omega = std::sqrt(2 * th.kn / sim.particles().mass[0]);
  const double amplitude = 2 * v0 / omega;
  const double e0 = mechanical_energy(sim);
  for (double periods : {0.3, 1.0, 3.7}) {
    const double t = periods * 2 * std::numbers::pi / omega;
    ref.advance(t);
    const double gap = (sim.particles().x[1] - sim.particles().x[0]).x();
    CHECK(std::abs(gap - (2 * r + amplitude * std::sin(omega * t))) < 1e-9 * amplitude);
  }
  CHECK(std::abs(mechanical_energy(sim) - e0) < 1e-9 * e0);
  CHECK(sim.time() == doctest::Approx(3.7 * 2 * std::numbers::pi / omega));
}

TEST_CASE("reference integrator: velocity Verlet converges at order 2 for each mode of a bonded pair") {
  // Axial, shear, twisting and bending motions of one bond over 200 critical steps, against the
  // reference at rtol 1e-12. Expected order 2 (the scheme's), asserted within ±0.15.
  const double r = 0.75e-3, v0 = 0.05, w0 = 200.0;
  struct Mode {
    const char* name;
    Vec3 v, w;  // of particle 1; particle 0 gets the opposite
  };
  for (const Mode& mode : {Mode{"axial", Vec3(v0, 0, 0), Vec3::Zero()}, Mode{"shear", Vec3(0, v0, 0), Vec3::Zero()},
                           Mode{"twist", Vec3::Zero(), Vec3(w0, 0, 0)}, Mode{"bending", Vec3::Zero(), Vec3(0, 0, w0)}}) {
    INFO("mode " << mode.name);
    auto make = [&] {
      auto pair = bonded_pair(Vec3::UnitX(), r);
      Simulation s(pair.particles, pair.bonds, bonded_only(true));
      s.particles().v[0] = -mode.v;
      s.particles().v[1] = mode.v;
      s.particles().w[0] = -mode.w;
      s.particles().w[1] = mode.w;
      return s;
    };
    Simulation reference = make();
    const double T = 20 * reference.critical_time_step();
    rdea::dem::ReferenceIntegrator ref(reference, {rdea::ode::ExplicitTable::verner_6_5, 1e-12, 10'000'000});
    ref.advance(T);
    const auto e = verlet_errors(make, reference, T, kHalvings);
    INFO(describe(e));
    for (double p : orders(e, &Errors::state)) CHECK(p == doctest::Approx(2.0).epsilon(0.075));
    for (double p : orders(e, &Errors::energy)) CHECK(p == doctest::Approx(2.0).epsilon(0.075));
  }
}

TEST_CASE("reference integrator: a spinning, vibrating cluster keeps its angular momentum and |q| = 1") {
  // Seven particles (a centre bonded to six neighbours on the axes) spinning at Ω = 5000 rad/s
  // about a tilted axis — 1.6 rad over the run, a large rotation — with a vibration on top.
  // Reference: angular momentum Σ m x × v + I ω conserved to 1e-9, |q| − 1 < 1e-9. Its energy
  // changes by 4e-8 of the total (7e-5 of the bond energy) whatever the tolerance (1e-10 and 1e-12
  // agree to 1e-10): the bond law's stored energy is not an exact potential of its forces under
  // finite rotations (docs/accuracy-cost.md); bounded here by 1e-6. Verlet against it: order 2
  // in state and energy (±0.15).
  const double r = 0.75e-3;
  auto make = [&] {
    std::vector<Vec3> x = {Vec3::Zero()};
    for (int a = 0; a < 3; ++a) {
      x.push_back(2 * r * Vec3::Unit(a));
      x.push_back(-2 * r * Vec3::Unit(a));
    }
    auto p = spheres(x, std::vector<double>(7, r));
    std::vector<std::array<std::uint32_t, 2>> pairs;
    for (std::uint32_t k = 1; k < 7; ++k) pairs.push_back({0, k});
    auto bonds = rdea::dem::make_bonds(p, pairs, {});
    const Vec3 spin = 20000.0 * Vec3(0.3, -0.5, 1.0).normalized();
    for (std::size_t i = 0; i < 7; ++i) {
      p.v[i] = spin.cross(p.x[i]);
      p.w[i] = spin;
    }
    p.v[1] += Vec3(0.04, 0.01, 0);  // vibration
    p.w[3] += Vec3(150, 0, 0);
    Simulation s(std::move(p), std::move(bonds), bonded_only(true));
    return s;
  };
  auto momentum = [](const Simulation& s) {
    const auto& p = s.particles();
    Vec3 L = Vec3::Zero();
    for (std::size_t i = 0; i < p.size(); ++i) L += p.mass[i] * p.x[i].cross(p.v[i]) + p.inertia[i] * p.w[i];
    return L;
  };
  Simulation reference = make();
  const Vec3 L0 = momentum(reference);
  const double E0 = mechanical_energy(reference);
  const double T = 80e-6;
  rdea::dem::ReferenceIntegrator ref(reference, {rdea::ode::ExplicitTable::verner_6_5, 1e-12, 10'000'000});
  ref.advance(T);
  CHECK((momentum(reference) - L0).norm() < 1e-9 * L0.norm());
  Simulation looser = make();
  rdea::dem::ReferenceIntegrator(looser, {rdea::ode::ExplicitTable::verner_6_5, 1e-10, 10'000'000}).advance(T);
  CHECK(std::abs(mechanical_energy(reference) - mechanical_energy(looser)) < 1e-10 * E0);
  CHECK(std::abs(mechanical_energy(reference) - E0) < 1e-6 * E0);
  CHECK(ref.quaternion_drift() < 1e-9);
  CHECK(reference.particles().q[0].angularDistance(Quat::Identity()) > 1.0);  // it did turn far
  const auto e = verlet_errors(make, reference, T, kHalvings);
  INFO(describe(e));
  for (double p : orders(e, &Errors::state)) CHECK(p == doctest::Approx(2.0).epsilon(0.075));
  for (double p : orders(e, &Errors::energy)) CHECK(p == doctest::Approx(2.0).epsilon(0.075));
}

TEST_CASE("reference integrator: the elastic part of a UCS loading — Verlet's platen stress converges at order 2") {
  // 400 bonded particles between platens (strain rate 10 /s, frictionless contacts, no damping),
  // up to half the time of the first bond breakage. Expected order 2 (±0.2) in state, energy and
  // platen stress. The energy balance's residual (2e-4 of the platen work here) is the same for
  // the reference and the finest Verlet run to 1e-6: it belongs to the bond law, not the stepping.
  rdea::dem::PackingSpec spec;
  spec.particles = 400;
  spec.porosity = 0.45;
  spec.seed = 3;
  const auto packing = rdea::dem::generate_packing(spec);
  auto make = [&] {
    auto p = spheres(packing.centre, packing.radius);
    rdea::dem::BondOptions bo;
    bo.tan_phi = 0.5;
    auto bonds = rdea::dem::make_bonds(p, packing.bonds, bo);
    rdea::dem::SceneOptions o;
    o.platens.enabled = true;
    o.platens.strain_rate = 10.0;
    o.contacts.friction = false;
    return Simulation(std::move(p), std::move(bonds), o);
  };
  // Time of the first breakage, from the production step at half the critical step.
  Simulation probe = make();
  while (probe.bonds().n_broken == 0) probe.run(50);
  const double t_elastic = 0.5 * probe.time();
  Simulation reference = make();
  rdea::dem::ReferenceIntegrator ref(reference, {rdea::ode::ExplicitTable::verner_6_5, 1e-11, 10'000'000});
  ref.advance(t_elastic);
  CHECK(reference.bonds().n_broken == 0);
  CHECK(reference.boundary<rdea::dem::Platens>().state().stress() > 0.0);
  const auto e = verlet_errors(make, reference, t_elastic, {0.1, 0.05, 0.025});
  INFO(describe(e));
  CHECK(std::abs(reference.energy().relative_residual - e.back().residual) < 1e-6);
  for (double p : orders(e, &Errors::state)) CHECK(p == doctest::Approx(2.0).epsilon(0.1));
  for (double p : orders(e, &Errors::stress)) CHECK(p == doctest::Approx(2.0).epsilon(0.1));
  for (double p : orders(e, &Errors::energy)) CHECK(p == doctest::Approx(2.0).epsilon(0.1));
}

TEST_CASE("reference integrator: breakage, friction and damping are refused with a reason") {
  auto pair = bonded_pair(Vec3::UnitX());
  SUBCASE("a bond reaching its strength") {
    Simulation sim(pair.particles, pair.bonds, bonded_only(true));
    sim.particles().v[1] = Vec3(50.0, 0, 0);  // pulls the bond apart within a fraction of a period
    rdea::dem::ReferenceIntegrator ref(sim);
    CHECK_THROWS_WITH_AS(ref.advance(1e-5), doctest::Contains("reaches its strength"), rdea::dem::NotSmooth);
  }
  SUBCASE("frictional contacts") {
    rdea::dem::SceneOptions o;
    Simulation sim(pair.particles, pair.bonds, o);
    CHECK_THROWS_WITH_AS(rdea::dem::ReferenceIntegrator{sim}, doctest::Contains("frictional contacts"), std::invalid_argument);
  }
  SUBCASE("damping") {
    auto o = bonded_only(true);
    o.damping = {rdea::dem::DampingType::viscous, 1.0};
    Simulation sim(pair.particles, pair.bonds, o);
    CHECK_THROWS_WITH_AS(rdea::dem::ReferenceIntegrator{sim}, doctest::Contains("damping"), std::invalid_argument);
  }
}
