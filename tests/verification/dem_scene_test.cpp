// Whole scenes: damping against theory, determinism across thread counts, and the energy balance
// of a UCS test through failure.

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "dem/locality.hpp"
#include "dem/packing.hpp"
#include "dem/vtk.hpp"
#include "tests/dem_support.hpp"
#include "tests/support.hpp"

using rdea::dem::Vec3;
using namespace rdea::test;

namespace {

// Energy of an undamped-normal-mode bonded pair after `periods` periods with the given damping.
double energy_ratio(rdea::dem::DampingOptions damping, double periods, double* omega_out = nullptr) {
  const double r = 1e-3;
  auto pair = bonded_pair(Vec3::UnitX(), r);
  auto opts = bonded_only(false);
  opts.damping = damping;
  rdea::dem::Simulation sim(pair.particles, pair.bonds, opts);
  sim.particles().v[0] = Vec3(-1e-3, 0, 0);
  sim.particles().v[1] = Vec3(1e-3, 0, 0);
  const BondTheory th(2 * r, r);
  const double omega = std::sqrt(2 * th.kn / sim.particles().mass[0]);
  if (omega_out) *omega_out = omega;
  sim.set_time_step(0.01 * 2 * std::numbers::pi / omega);
  sim.step();
  const auto total = [&] { return sim.energy().kinetic + sim.energy().bonds; };
  const double e0 = total();
  sim.run(static_cast<std::size_t>(std::lround(periods * 100)));
  return total() / e0;
}

rdea::dem::Packing small_packing() {
  rdea::dem::PackingSpec spec;
  spec.particles = 400;
  spec.porosity = 0.45;
  spec.seed = 3;
  auto packing = rdea::dem::generate_packing(spec);
  rdea::dem::reorder_for_locality(packing);
  return packing;
}

rdea::dem::Simulation ucs_scene(const rdea::dem::Packing& packing, int threads, double strain_rate = 10.0) {
  auto p = spheres(packing.centre, packing.radius);
  // A heterogeneous material, so that failure starts somewhere in particular.
  std::vector<double> alpha(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) alpha[i] = 0.7 + 0.6 * std::fmod(0.618034 * static_cast<double>(i), 1.0);
  p.set_material(alpha, alpha, alpha, kYoung, kStrength, kFriction);
  rdea::dem::BondOptions bo;
  bo.tan_phi = 0.5;
  auto bonds = rdea::dem::make_bonds(p, packing.bonds, bo);
  rdea::dem::SceneOptions o;
  o.platens.enabled = true;
  o.platens.strain_rate = strain_rate;
  o.damping = {rdea::dem::DampingType::viscous, 0.01};
  o.threads = threads;
  rdea::dem::Simulation sim(std::move(p), std::move(bonds), o);
  sim.set_time_step(0.5 * sim.critical_time_step());
  return sim;
}

}  // namespace

TEST_CASE("damping: viscous damping decays the energy as exp(-ν t) — local damping removes 4λ per cycle") {
  double omega = 0;
  energy_ratio({}, 1, &omega);
  const double period = 2 * std::numbers::pi / omega;
  SUBCASE("viscous") {
    const double nu = 0.02 * omega;  // lightly damped: E ∝ exp(−ν t) over whole periods
    const double ratio = energy_ratio({rdea::dem::DampingType::viscous, nu}, 5);
    CHECK(ratio == doctest::Approx(std::exp(-nu * 5 * period)).epsilon(0.01));
  }
  SUBCASE("local") {
    const double lambda = 0.005;
    const double ratio = energy_ratio({rdea::dem::DampingType::local, lambda}, 4);
    // Over a cycle the damping works λ|kx| along 4 quarter-amplitudes: ΔE/E = 4λ (to O(λ²)).
    CHECK(ratio == doctest::Approx(std::pow(1 - 4 * lambda, 4)).epsilon(0.01));
  }
  SUBCASE("undamped reference") { CHECK(energy_ratio({}, 5) == doctest::Approx(1.0).epsilon(1e-3)); }
}

TEST_CASE("determinism: a failing UCS scene is bitwise the same with 1, 2 and 3 threads") {
  // The threads share the bonds and the contacts by particles (pair_shares.hpp); 3 threads on
  // this 2-core machine just take turns.
  const auto packing = small_packing();
  auto one = ucs_scene(packing, 1);
  auto two = ucs_scene(packing, 2);
  auto three = ucs_scene(packing, 3);
  // Run them well into failure (bonds breaking, contacts active).
  while (one.bonds().n_broken < one.bonds().size() / 20 && one.boundary<rdea::dem::Platens>().state().strain() < 0.05) {
    one.run(200);
    two.run(200);
    three.run(200);
  }
  REQUIRE(one.bonds().n_broken > 0);
  CHECK(one.active_contacts() > 0);
  const auto& a = one.particles();
  for (const auto* other : {&two, &three}) {
    CHECK(one.bonds().n_broken == other->bonds().n_broken);
    const auto& b = other->particles();
    CHECK(std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(Vec3)) == 0);
    CHECK(std::memcmp(a.v.data(), b.v.data(), a.v.size() * sizeof(Vec3)) == 0);
    CHECK(std::memcmp(a.w.data(), b.w.data(), a.w.size() * sizeof(Vec3)) == 0);
    CHECK(one.boundary<rdea::dem::Platens>().state().stress() == other->boundary<rdea::dem::Platens>().state().stress());
  }
}

TEST_CASE("neighbour lists: updating only a few fast particles' pairs gives bitwise the state of full rebuilds") {
  // Two scenes with a particle that breaks the Verlet criterion every few dozen steps: (a) one
  // flying at 5 m/s into a row of resting spheres, each 1.2 skins from the next (so no pair is
  // listed before the flyer or a struck sphere comes close); (b) an unbonded packing squeezed
  // between platens at 100 /s, one particle rattling at 5 m/s through it. With partial updates
  // only the movers' pairs are searched again; with partial_movers 0 the whole list is rebuilt.
  // Both lists hold every touching pair, sorted by key: the same force sums in the same order.
  const auto compare = [](auto make) {
    auto partial = make(8);
    auto full = make(0);
    std::size_t touched = 0;
    for (int k = 0; k < 80; ++k) {
      partial.run(50);
      full.run(50);
      touched = std::max(touched, partial.active_contacts());
    }
    CHECK(partial.neighbour_partial_updates() > 5);
    CHECK(partial.neighbour_rebuilds() < full.neighbour_rebuilds());
    CHECK(full.neighbour_partial_updates() == 0);
    CHECK(touched > 0);
    const auto& a = partial.particles();
    const auto& b = full.particles();
    CHECK(std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(Vec3)) == 0);
    CHECK(std::memcmp(a.v.data(), b.v.data(), a.v.size() * sizeof(Vec3)) == 0);
    CHECK(std::memcmp(a.w.data(), b.w.data(), a.w.size() * sizeof(Vec3)) == 0);
  };
  SUBCASE("a row struck by a flyer") {
    const double r = 1e-3, gap = 1.2 * 0.3 * r;  // skin 0.3 r
    std::vector<Vec3> x{Vec3(-2 * r - gap, 0, 0)};
    for (int k = 0; k < 8; ++k) x.emplace_back(k * (2 * r + gap), 0.05 * r * k, 0);
    compare([&](int partial) {
      auto p = spheres(x, std::vector<double>(x.size(), r));
      auto bonds = rdea::dem::make_bonds(p, {}, {});
      rdea::dem::SceneOptions o;
      o.contacts.partial_movers = partial;
      rdea::dem::Simulation sim(std::move(p), std::move(bonds), o);
      sim.set_time_step(2e-7);  // no bond, no platen: nothing bounds the step; 0.1 of the contact's limit
      sim.particles().v[0] = Vec3(5.0, 0.0, 0.0);
      return sim;
    });
  }
  SUBCASE("a rattler in a squeezed packing") {
    const auto packing = small_packing();
    compare([&](int partial) {
      auto p = spheres(packing.centre, packing.radius);
      auto bonds = rdea::dem::make_bonds(p, {}, {});
      rdea::dem::SceneOptions o;
      o.contacts.partial_movers = partial;
      o.platens.enabled = true;
      o.platens.strain_rate = 100.0;
      rdea::dem::Simulation sim(std::move(p), std::move(bonds), o);
      sim.set_time_step(0.5 * sim.critical_time_step());
      auto& q = sim.particles();
      for (std::size_t i = 0; i < q.size(); ++i) {
        const double s = static_cast<double>(i);
        q.v[i] = 0.02 * Vec3(std::sin(s), std::cos(2.0 * s), std::sin(3.0 * s));
      }
      q.v[200] = Vec3(0.3, 0.2, 5.0);
      return sim;
    });
  }
}

TEST_CASE("energy balance: platen work equals stored + kinetic + dissipated energy through failure") {
  const auto packing = small_packing();
  auto sim = ucs_scene(packing, 1);
  double peak = 0;
  while (sim.boundary<rdea::dem::Platens>().state().strain() < 0.03) {
    sim.run(100);
    peak = std::max(peak, sim.boundary<rdea::dem::Platens>().state().stress());
    if (sim.boundary<rdea::dem::Platens>().state().stress() < 0.5 * peak) break;
  }
  const auto e = sim.energy();
  CAPTURE(e.platen_work);
  CAPTURE(e.bonds);
  CAPTURE(e.broken);
  CAPTURE(e.friction);
  REQUIRE(sim.bonds().n_broken > sim.bonds().size() / 50);
  CHECK(e.broken > 0);
  CHECK(e.friction > 0);
  // First-order non-conservative terms of the rotation coupling and the breakage events leave
  // a residual of order 1e-3 of the work (docs/theory.md, "Energy balance").
  CHECK(e.relative_residual < 5e-3);
}

TEST_CASE("vtk: particles and broken bonds are written as VTK XML unstructured grids") {
  const auto dir = rdea::test::fresh_dir("vtk");
  auto p = spheres({Vec3::Zero(), Vec3(2e-3, 0, 0), Vec3(4e-3, 0, 0)}, {1e-3, 1e-3, 1e-3});
  auto bonds = rdea::dem::make_bonds(p, {{0, 1}, {1, 2}}, {});
  bonds.broken[1] = 1;
  rdea::dem::write_particles_vtu((dir / "p.vtu").string(), p, {{"dispersed", {0, 1, 1}}});
  rdea::dem::write_bonds_vtu((dir / "b.vtu").string(), p, bonds, true);
  const std::string particles = rdea::test::read_text(dir / "p.vtu");
  const std::string broken = rdea::test::read_text(dir / "b.vtu");
  CHECK(particles.find("NumberOfPoints=\"3\" NumberOfCells=\"3\"") != std::string::npos);
  CHECK(particles.find("Name=\"dispersed\"") != std::string::npos);
  CHECK(particles.find("Name=\"radius\"") != std::string::npos);
  CHECK(broken.find("NumberOfCells=\"1\"") != std::string::npos);
  CHECK(broken.find("\n1 2\n") != std::string::npos);  // the broken bond's line cell
  CHECK_THROWS(rdea::dem::write_particles_vtu((dir / "bad.vtu").string(), p, {{"x", {1.0}}}));
}
