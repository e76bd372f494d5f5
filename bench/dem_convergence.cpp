// Time-step convergence of the production velocity-Verlet integrator against the ARKODE reference
// (dem/reference_integrator.hpp) on the elastic part of a UCS loading: a 2,000-particle sample as in
// studies/quick.json (r ∈ [0.75, 1.5] mm, the paper's E, ρ, c; tan φ 0.5; strain rate 1 /s), loaded
// up to half the time of its first bond breakage. Frictionless contacts and no damping, which the
// reference needs (the quick study's ν = 0.01 /s changes the stress by ~1e-5 over this time).
// Prints a markdown table: per step size, the errors in positions, platen stress and energy, the
// observed order and the cost. Usage: rdea_dem_convergence [--particles N] [--rtol R]
// `--small`: the same table for a bonded pair in each mode and a spinning cluster instead.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "dem/packing.hpp"
#include "dem/reference_integrator.hpp"

using namespace rdea::dem;

namespace {

constexpr double kYoung = 3.1e9, kStrength = 13e6, kDensity = 2650.0, kFriction = 0.577;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double mechanical(const Simulation& s) {
  const auto e = s.energy();
  return e.kinetic + e.bonds + e.contacts;
}

// A bonded pair (r = 0.75 mm) in one mode, or the 7-particle cluster spinning at 20,000 rad/s
// with a vibration (tests/verification/dem_reference_test.cpp): Verlet errors against the
// reference at rtol 1e-12 after `periods` × the stability limit.
Simulation small_scene(const std::string& name) {
  const double r = 0.75e-3, v0 = 0.05, w0 = 200.0;
  SceneOptions o;
  o.contacts.enabled = false;
  if (name == "cluster") {
    std::vector<Vec3> x = {Vec3::Zero()};
    for (int a = 0; a < 3; ++a) {
      x.push_back(2 * r * Vec3::Unit(a));
      x.push_back(-2 * r * Vec3::Unit(a));
    }
    Particles p = Particles::spheres(x, std::vector<double>(7, r), kDensity, kYoung, kStrength, kFriction);
    std::vector<std::array<std::uint32_t, 2>> pairs;
    for (std::uint32_t k = 1; k < 7; ++k) pairs.push_back({0, k});
    BondSet bonds = make_bonds(p, pairs, {});
    const Vec3 spin = 20000.0 * Vec3(0.3, -0.5, 1.0).normalized();
    for (std::size_t i = 0; i < 7; ++i) {
      p.v[i] = spin.cross(p.x[i]);
      p.w[i] = spin;
    }
    p.v[1] += Vec3(0.04, 0.01, 0);
    p.w[3] += Vec3(150, 0, 0);
    return Simulation(std::move(p), std::move(bonds), o);
  }
  Particles p = Particles::spheres({Vec3::Zero(), Vec3(2 * r, 0, 0)}, {r, r}, kDensity, kYoung, kStrength, kFriction);
  BondSet bonds = make_bonds(p, {{0, 1}}, {});
  Vec3 v = Vec3::Zero(), w = Vec3::Zero();
  if (name == "axial") v = Vec3(v0, 0, 0);
  if (name == "shear") v = Vec3(0, v0, 0);
  if (name == "twist") w = Vec3(w0, 0, 0);
  if (name == "bending") w = Vec3(0, 0, w0);
  p.v[0] = -v;
  p.v[1] = v;
  p.w[0] = -w;
  p.w[1] = w;
  return Simulation(std::move(p), std::move(bonds), o);
}

void small_table() {
  std::printf("| scene | dt / limit | state error | order | energy error | order | steps | Verlet wall [µs] | reference steps | reference wall [µs] |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const char* name : {"axial", "shear", "twist", "bending", "cluster"}) {
    Simulation ref = small_scene(name);
    const double T = std::string(name) == "cluster" ? 80e-6 : 20 * ref.critical_time_step();
    auto t0 = std::chrono::steady_clock::now();
    ReferenceIntegrator integrator(ref, {rdea::ode::ExplicitTable::verner_6_5, 1e-12, 100'000'000});
    integrator.advance(T);
    const double ref_wall = seconds_since(t0);
    const double e_ref = mechanical(ref);
    double prev_x = 0, prev_e = 0;
    for (double f : {0.5, 0.25, 0.1, 0.05, 0.025}) {
      Simulation s = small_scene(name);
      const auto n = static_cast<std::size_t>(std::llround(T / (f * s.critical_time_step())));
      s.set_time_step(T / static_cast<double>(n));
      t0 = std::chrono::steady_clock::now();
      s.run(n);
      const double wall = seconds_since(t0);
      double ex = 0.0;
      for (std::size_t i = 0; i < s.particles().size(); ++i) {
        ex = std::max({ex, (s.particles().x[i] - ref.particles().x[i]).norm() / 0.75e-3, s.particles().q[i].angularDistance(ref.particles().q[i])});
      }
      const double ee = std::abs(mechanical(s) - e_ref) / e_ref;
      char ox[16] = "", oe[16] = "";
      static double prev_f = 0;
      if (prev_x > 0) {
        std::snprintf(ox, sizeof ox, "%.2f", std::log(prev_x / ex) / std::log(prev_f / f));
        std::snprintf(oe, sizeof oe, "%.2f", std::log(prev_e / ee) / std::log(prev_f / f));
      }
      std::printf("| %s | %.3f | %.2e | %s | %.2e | %s | %zu | %.0f | %s | %s |\n", name, f, ex, ox, ee, oe, n, 1e6 * wall,
                  f == 0.5 ? std::to_string(integrator.stats().steps).c_str() : "",
                  f == 0.5 ? std::to_string(static_cast<long>(1e6 * ref_wall)).c_str() : "");
      prev_x = ex;
      prev_e = ee;
      prev_f = f;
    }
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t particles = 2000;
  double rtol = 1e-10;
  for (int k = 1; k + 1 < argc; k += 2) {
    if (std::strcmp(argv[k], "--particles") == 0) particles = std::stoul(argv[k + 1]);
    if (std::strcmp(argv[k], "--rtol") == 0) rtol = std::stod(argv[k + 1]);
  }
  if (argc > 1 && std::strcmp(argv[1], "--small") == 0) {
    small_table();
    return 0;
  }
  PackingSpec spec;
  spec.particles = particles;
  spec.seed = 20261213;
  spec.porosity = 0.42;  // dem.ucs default
  const Packing packing = generate_packing(spec);
  auto make = [&] {
    Particles p = Particles::spheres(packing.centre, packing.radius, kDensity, kYoung, kStrength, kFriction);
    BondOptions bo;
    bo.tan_phi = 0.5;
    BondSet bonds = make_bonds(p, packing.bonds, bo);
    SceneOptions o;
    o.platens.enabled = true;
    o.platens.strain_rate = 1.0;
    o.contacts.friction = false;
    return Simulation(std::move(p), std::move(bonds), o);
  };
  Simulation probe = make();
  const double critical = probe.critical_time_step();
  probe.set_time_step(0.5 * critical);
  while (probe.bonds().n_broken == 0) probe.run(100);
  const double t_end = 0.5 * probe.time();
  std::printf("%zu particles, %zu bonds; stability limit %.4g s; first breakage at t = %.4g s (strain %.4f %%); "
              "compared at t = %.4g s\n\n",
              particles, probe.bonds().size(), critical, probe.time(), 100 * probe.boundary<Platens>().state().strain(), t_end);

  Simulation ref = make();
  auto t0 = std::chrono::steady_clock::now();
  ReferenceIntegrator integrator(ref, {rdea::ode::ExplicitTable::verner_6_5, rtol, 100'000'000});
  integrator.advance(t_end);
  const double ref_wall = seconds_since(t0);
  const auto st = integrator.stats();
  // The reference's own accuracy: the same at 100 × looser tolerance.
  Simulation loose = make();
  ReferenceIntegrator(loose, {rdea::ode::ExplicitTable::verner_6_5, 100 * rtol, 100'000'000}).advance(t_end);
  double r_min = packing.radius[0];
  for (double r : packing.radius) r_min = std::min(r_min, r);
  // RMS over the particles: the largest single error belongs to a few loose particles whose
  // contacts open and close (kinks in the force), which neither integrator resolves smoothly.
  auto position_error = [&](const Simulation& s) {
    double e = 0.0;
    for (std::size_t i = 0; i < s.particles().size(); ++i) e += (s.particles().x[i] - ref.particles().x[i]).squaredNorm();
    return std::sqrt(e / static_cast<double>(s.particles().size())) / r_min;
  };
  const double stress_ref = ref.boundary<Platens>().state().stress();
  const double work = ref.energy().platen_work;
  std::printf("reference (ARKODE Verner 6(5), rtol %.0e): platen stress %.6f MPa, %ld steps, %ld force evaluations, %.1f s; "
              "at rtol %.0e the stress differs by %.2e relative, positions by %.2e r_min\n\n",
              rtol, stress_ref / 1e6, st.steps, st.rhs_evaluations, ref_wall, 100 * rtol,
              std::abs(loose.boundary<Platens>().state().stress() - stress_ref) / stress_ref, position_error(loose));

  std::printf("| dt [s] | dt / limit | stress error | order | RMS position error [r_min] | order | energy error [platen work] | order | steps | wall [s] |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  const double paper = 2e-7;
  std::vector<double> steps_list = {0.9 * critical, paper, 0.5 * critical, 0.25 * critical, 0.125 * critical, 0.0625 * critical};
  double prev_s = 0, prev_x = 0, prev_e = 0, prev_dt = 0;
  for (double dt_target : steps_list) {
    if (dt_target > critical) continue;
    Simulation s = make();
    const auto n = static_cast<std::size_t>(std::ceil(t_end / dt_target));
    s.set_time_step(t_end / static_cast<double>(n));
    t0 = std::chrono::steady_clock::now();
    s.run(n);
    const double wall = seconds_since(t0);
    const double es = std::abs(s.boundary<Platens>().state().stress() - stress_ref) / stress_ref;
    const double ex = position_error(s);
    const double ee = std::abs(mechanical(s) - mechanical(ref)) / work;
    auto order = [&](double e, double prev) {
      char b[32];
      if (prev_dt == 0) return std::string("");
      std::snprintf(b, sizeof b, "%.2f", std::log(prev / e) / std::log(prev_dt / s.time_step()));
      return std::string(b);
    };
    std::printf("| %.3e | %.3f | %.2e | %s | %.2e | %s | %.2e | %s | %zu | %.2f |\n", s.time_step(), s.time_step() / critical, es,
                order(es, prev_s).c_str(), ex, order(ex, prev_x).c_str(), ee, order(ee, prev_e).c_str(), n, wall);
    prev_s = es;
    prev_x = ex;
    prev_e = ee;
    prev_dt = s.time_step();
  }
  return 0;
}
