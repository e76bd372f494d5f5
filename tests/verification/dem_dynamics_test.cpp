// Integration of bonded scenes: energy conservation at second order in dt, momentum
// conservation, unit quaternions, the stability limit, and a cantilever against beam theory.

#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "tests/dem_support.hpp"

using rdea::dem::Quat;
using rdea::dem::Vec3;
using namespace rdea::test;

namespace {

// Largest |E(t) − E(0)| over `periods` of an undamped bonded pair started in one mode.
double energy_error(double dt_fraction, const char* mode, double periods = 3) {
  const double r = 0.75e-3;
  auto pair = bonded_pair(Vec3(1, 0.5, 0.2).normalized(), r);
  const Vec3 n = Vec3(1, 0.5, 0.2).normalized();
  const Vec3 perp = n.cross(Vec3::UnitZ()).normalized();
  rdea::dem::Simulation sim(pair.particles, pair.bonds, bonded_only());
  auto& p = sim.particles();
  const double amp = 1e-7;
  const std::string m = mode;
  if (m == "normal") { p.v[1] = 1e-3 * n; }
  if (m == "shear") { p.v[1] = 1e-3 * perp; p.v[0] = -1e-3 * perp; }
  if (m == "twist") { p.w[1] = 0.5 * n; p.w[0] = -0.5 * n; }
  if (m == "bend") { p.w[1] = 0.5 * perp; p.w[0] = -0.5 * perp; }
  (void)amp;
  const double dt = dt_fraction * sim.critical_time_step();
  sim.set_time_step(dt);
  // The slowest mode of the pair sets the period; bending: ω² = 2·k_b'/I with k_b' = k_b + k_s L²/4.
  const BondTheory th(2 * r, r);
  const double m1 = p.mass[0], I1 = p.inertia[0];
  double omega = std::sqrt(2 * th.kn / m1);
  if (m == "shear" || m == "bend") omega = std::min(std::sqrt(2 * th.ks / m1), std::sqrt(2 * th.kb / I1));
  if (m == "twist") omega = std::sqrt(2 * th.kt / I1);
  const auto steps = static_cast<std::size_t>(periods * 2 * M_PI / omega / dt);
  sim.step();
  const double e0 = sim.energy().kinetic + sim.energy().bonds;
  double worst = 0;
  for (std::size_t k = 0; k < steps; ++k) {
    sim.step();
    const auto e = sim.energy();
    worst = std::max(worst, std::abs(e.kinetic + e.bonds - e0) / e0);
  }
  return worst;
}

}  // namespace

TEST_CASE("integrator: undamped bonded oscillation conserves energy, error falling as dt²") {
  for (const char* mode : {"normal", "shear", "twist", "bend"}) {
    CAPTURE(mode);
    const double e1 = energy_error(0.2, mode);
    const double e2 = energy_error(0.1, mode);
    CHECK(e1 < 1e-2);
    // Second order: halving dt divides the error by 4 (3 to 5 allows for where the peak falls).
    CHECK(e1 / e2 > 3.0);
    CHECK(e1 / e2 < 5.0);
  }
}

TEST_CASE("integrator: an isolated spinning and vibrating cluster conserves momentum and angular momentum") {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> N01;
  std::uniform_real_distribution<double> U(0.75e-3, 1.5e-3);
  // A small chain-and-ring cluster with random radii, touching neighbours bonded.
  std::vector<Vec3> x;
  std::vector<double> r;
  Vec3 at = Vec3::Zero();
  for (int i = 0; i < 8; ++i) {
    const double ri = U(rng);
    if (i > 0) at += (r.back() + ri) * Vec3(1, 0.3 * N01(rng), 0.3 * N01(rng)).normalized();
    x.push_back(at);
    r.push_back(ri);
  }
  auto p = spheres(x, r);
  std::vector<std::array<std::uint32_t, 2>> pairs;
  for (std::uint32_t i = 0; i + 1 < 8; ++i) pairs.push_back({i, i + 1});
  auto bonds = rdea::dem::make_bonds(p, pairs, {});
  rdea::dem::Simulation sim(p, bonds, bonded_only());
  auto& q = sim.particles();
  for (std::size_t i = 0; i < 8; ++i) {
    q.v[i] = 1e-2 * Vec3(N01(rng), N01(rng), N01(rng)) + Vec3(0, 0, 5.0).cross(q.x[i]);
    q.w[i] = Vec3(0, 0, 5.0) + 20.0 * Vec3(N01(rng), N01(rng), N01(rng));
  }
  const auto momenta = [&] {
    Vec3 P = Vec3::Zero(), Lm = Vec3::Zero();
    for (std::size_t i = 0; i < 8; ++i) {
      P += q.mass[i] * q.v[i];
      Lm += q.mass[i] * q.x[i].cross(q.v[i]) + q.inertia[i] * q.w[i];
    }
    return std::pair{P, Lm};
  };
  sim.set_time_step(0.3 * sim.critical_time_step());
  const auto [P0, L0] = momenta();
  sim.run(20000);
  const auto [P1, L1] = momenta();
  CHECK(sim.bonds().n_broken == 0);
  CHECK((P1 - P0).norm() <= 1e-12 * (P0.norm() + q.mass[0] * 1e-2));
  CHECK((L1 - L0).norm() <= 1e-10 * L0.norm());
  // Verlet's energy error oscillates with amplitude ~(ω_max dt)²/8 of the vibration energy.
  const auto e = sim.energy();
  CHECK(e.relative_residual < 1e-2);
  // Newton's third law per bond: the per-bond results are applied as ±force.
  Vec3 total = Vec3::Zero();
  for (std::size_t i = 0; i < 8; ++i) total += q.f[i];
  CHECK(total.norm() <= 1e-12 * q.f[0].norm() * 8);
}

TEST_CASE("integrator: the quaternion of a spinning particle stays unit and turns at exactly ω") {
  auto p = spheres({Vec3::Zero()}, {1e-3});
  rdea::dem::Simulation sim(p, rdea::dem::make_bonds(p, {}, {}), bonded_only());
  const Vec3 omega = 300.0 * Vec3(0.2, -0.7, 0.4).normalized();
  sim.particles().w[0] = omega;
  const double dt = 1e-6;
  sim.set_time_step(dt);
  double worst = 0;
  for (int k = 0; k < 1000000; ++k) {
    sim.step();
    if (k % 1000 == 0) worst = std::max(worst, std::abs(sim.particles().q[0].norm() - 1));
  }
  CHECK(worst <= 1e-12);
  // Exact: rotation by |ω| t about ω̂ (t = 1 s, 300 rad: many turns).
  const Quat exact = rdea::dem::quaternion_from_rotation_vector(omega * sim.time());
  const double angle_error = exact.angularDistance(sim.particles().q[0]);
  CHECK(angle_error < 1e-8);
}

TEST_CASE("integrator: a time step above the stability limit is refused — just below it stays bounded") {
  const double r = 1e-3;
  std::vector<Vec3> x;
  for (int i = 0; i < 6; ++i) x.emplace_back(2 * r * i, 0, 0);
  auto p = spheres(x, std::vector<double>(6, r));
  auto bonds = rdea::dem::make_bonds(p, {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}}, {});
  rdea::dem::Simulation sim(p, bonds, bonded_only());
  const double limit = sim.critical_time_step();
  REQUIRE(std::isfinite(limit));
  CHECK_THROWS_WITH_AS(sim.set_time_step(1.01 * limit), doctest::Contains("exceeds the stability limit"),
                       std::invalid_argument);
  sim.set_time_step(0.99 * limit);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> N01;
  for (std::size_t i = 0; i < 6; ++i) {
    sim.particles().v[i] = 1e-3 * Vec3(N01(rng), N01(rng), N01(rng));
    sim.particles().w[i] = 1.0 * Vec3(N01(rng), N01(rng), N01(rng));
  }
  sim.step();
  const double e0 = sim.energy().kinetic + sim.energy().bonds;
  sim.run(100000);
  const double e1 = sim.energy().kinetic + sim.energy().bonds;
  CHECK(e1 < 2 * e0);  // bounded, not growing
  CHECK(e1 > 0.5 * e0);
}

TEST_CASE("cantilever: a clamped chain of bonded particles deflects as the discrete Euler–Bernoulli beam") {
  // N bonds of length L, node 0 clamped, tip load P ⊥ the chain. Per bond, moment M = k_b Δφ and
  // shear force P = k_s (Δy − L φ̄). Summed: δ = P ℓ³/(3 k_b L)·(1 − 1/(4N²)) + N P/k_s,
  // Euler–Bernoulli with EI = k_b L plus the shear term (docs/theory.md).
  const int N = 10;
  const double r = 1e-3, L = 2 * r;
  std::vector<Vec3> x;
  for (int i = 0; i <= N; ++i) x.emplace_back(L * i, 0, 0);
  auto p = spheres(x, std::vector<double>(N + 1, r));
  std::vector<std::array<std::uint32_t, 2>> pairs;
  for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(N); ++i) pairs.push_back({i, i + 1});
  auto bonds = rdea::dem::make_bonds(p, pairs, {});
  p.inv_mass[0] = 0;  // clamped: never moves or turns
  p.inv_inertia[0] = 0;
  const BondTheory th(L, r);
  const double ell = N * L;
  const double P = 1e-4 * th.fs_max;
  const double expected = P * ell * ell * ell / (3 * th.kb * L) * (1 - 1.0 / (4 * N * N)) + N * P / th.ks;

  auto opts = bonded_only();
  opts.damping = {rdea::dem::DampingType::viscous, 0.0};
  // Critically damp the first bending mode (k_tip = 3 k_b L/ℓ³, effective mass ≈ ¼ of the chain).
  const double omega1 = std::sqrt(3 * th.kb * L / (ell * ell * ell) / (0.25 * N * p.mass[1]));
  opts.damping.coefficient = 2 * omega1;
  rdea::dem::Simulation sim(p, bonds, opts);
  sim.set_external_force(N, Vec3(0, P, 0));
  sim.set_time_step(0.5 * sim.critical_time_step());
  const auto steps = static_cast<std::size_t>(40.0 / omega1 / sim.time_step());
  sim.run(steps);
  const double tip = sim.particles().x[N].y();
  CHECK(sim.particles().v[N].norm() * (1 / omega1) < 1e-6 * expected);  // at rest
  CHECK(tip == doctest::Approx(expected).epsilon(1e-4));
  const auto e = sim.energy();
  CHECK(e.relative_residual < 1e-3);
}

TEST_CASE("integrator: a free particle under gravity follows x0 + v0 t + g t²/2 exactly — energy balances") {
  auto p = spheres({Vec3::Zero()}, {1e-3});
  auto opts = bonded_only();
  opts.gravity = Vec3(0, 0, -9.81);
  rdea::dem::Simulation sim(p, rdea::dem::make_bonds(p, {}, {}), opts);
  const Vec3 v0(0.3, 0, 2.0);
  sim.particles().v[0] = v0;
  sim.set_time_step(1e-4);
  sim.run(5000);
  const double t = sim.time();
  // Velocity Verlet integrates a constant force exactly (up to rounding).
  const Vec3 exact = v0 * t + 0.5 * opts.gravity * t * t;
  CHECK((sim.particles().x[0] - exact).norm() <= 1e-12 * exact.norm());
  const auto e = sim.energy();
  CHECK(std::abs(e.residual) <= 1e-12 * e.kinetic);
}
