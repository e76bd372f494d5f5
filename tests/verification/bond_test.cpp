// Parallel bond (paper eqs 1–4, ESyS rotational bond): force and moment versus displacement and
// rotation for each mode, breakage exactly at criterion 1, objectivity, particle-order symmetry.
// Expected values come from the stiffness and strength formulas (tests/dem_support.hpp).

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <set>

#include "dem/bond_block.hpp"
#include "dem/bond_kernels.hpp"
#include "tests/dem_support.hpp"

using rdea::dem::Quat;
using rdea::dem::Vec3;
using namespace rdea::test;

namespace {

struct Result {
  Vec3 f_i, t_i, t_j;
  double criterion;
  std::array<double, 4> terms;
};

Result evaluate(const rdea::dem::BondSet& bonds, const rdea::dem::Particles& p, std::size_t k = 0) {
  Result r{};
  const auto& c = bonds.constants[k];
  r.criterion = rdea::dem::bond_force<true>(c, p.x[c.i], p.x[c.j], p.q[c.i], p.q[c.j], r.f_i, r.t_i, r.t_j, &r.terms);
  return r;
}

Quat rotation(const Vec3& phi) { return rdea::dem::quaternion_from_rotation_vector(phi); }

double rel(double got, double want) { return std::abs(got - want) / std::abs(want); }

}  // namespace

TEST_CASE("bond: stiffness and strength constants follow the ESyS formulas") {
  const double r = 0.75e-3;
  auto pair = bonded_pair(Vec3::UnitX(), r);
  const BondTheory th(2 * r, r);  // R̄ = L/2 = r
  const auto& c = pair.bonds.constants[0];
  CHECK(rel(c.kn, th.kn) < 1e-14);
  CHECK(rel(c.ks, th.ks) < 1e-14);
  CHECK(rel(c.kb, th.kb) < 1e-14);
  CHECK(rel(c.kt, th.kt) < 1e-14);
  CHECK(rel(1 / c.inv_fn_max, th.fn_max) < 1e-14);
  CHECK(rel(1 / c.inv_fs_max, th.fs_max) < 1e-14);
  CHECK(rel(1 / c.inv_mb_max, th.mb_max) < 1e-14);
  CHECK(rel(1 / c.inv_mt_max, th.mt_max) < 1e-14);

  SUBCASE("min_radius and mean_radius rules with unequal radii") {
    rdea::dem::Particles p = spheres({Vec3::Zero(), Vec3(1.9e-3, 0, 0)}, {0.8e-3, 1.2e-3});
    rdea::dem::BondOptions o;
    o.radius = rdea::dem::BondRadius::min_radius;
    auto b = rdea::dem::make_bonds(p, {{0, 1}}, o);
    const BondTheory t1(1.9e-3, 0.8e-3, o);
    CHECK(rel(b.constants[0].kn, t1.kn) < 1e-14);
    CHECK(rel(b.constants[0].rest, 1.9e-3) < 1e-15);  // initial distance, not r1 + r2
    o.radius = rdea::dem::BondRadius::mean_radius;
    o.rest_length = rdea::dem::RestLength::sum_radii;
    b = rdea::dem::make_bonds(p, {{0, 1}}, o);
    const BondTheory t2(1.9e-3, 1.0e-3, o);
    CHECK(rel(b.constants[0].kb, t2.kb) < 1e-14);
    CHECK(rel(b.constants[0].rest, 2.0e-3) < 1e-15);
  }
  SUBCASE("pair rules combine two particles' E and c") {
    rdea::dem::Particles p = spheres({Vec3::Zero(), Vec3(1.5e-3, 0, 0)}, {0.75e-3, 0.75e-3});
    p.young = {2e9, 6e9};
    p.bond_strength = {10e6, 30e6};
    rdea::dem::BondOptions o;
    o.stiffness_rule = rdea::dem::PairRule::harmonic;
    o.strength_rule = rdea::dem::PairRule::min;
    auto b = rdea::dem::make_bonds(p, {{1, 0}}, o);
    const BondTheory t(1.5e-3, 0.75e-3, o, 3e9, 10e6);  // 2·2·6/(2+6) = 3 GPa; min c = 10 MPa
    CHECK(rel(b.constants[0].kn, t.kn) < 1e-14);
    CHECK(rel(1 / b.constants[0].inv_fn_max, t.fn_max) < 1e-14);
  }
}

TEST_CASE("bond: force and moment equal the stiffness times each pure deformation") {
  const double r = 0.75e-3;
  const double L = 2 * r;
  const Vec3 axis = Vec3(1, 2, -0.5).normalized();
  const Vec3 perp = axis.cross(Vec3::UnitZ()).normalized();
  const BondTheory th(L, r);
  // Small load: rounding of the ~1e-3 m coordinates stays ~1e-10 of it, second-order terms 1e-12.
  const double eps = 1e-6 * L;

  SUBCASE("tension and compression") {
    for (double s : {1.0, -1.0}) {
      auto pair = bonded_pair(axis, r);
      pair.particles.x[1] += s * eps * axis;
      const Result res = evaluate(pair.bonds, pair.particles);
      // Tension pulls i towards j: F_i = k_n δ n.
      CHECK((res.f_i - th.kn * s * eps * axis).norm() <= 1e-9 * th.kn * eps);
      CHECK(res.t_i.norm() <= 1e-9 * th.kn * eps * L);
      CHECK(rel(res.terms[0], s * th.kn * eps / th.fn_max) < 1e-9);
    }
  }
  SUBCASE("shear by translation") {
    auto pair = bonded_pair(axis, r);
    pair.particles.x[1] += eps * perp;
    const Result res = evaluate(pair.bonds, pair.particles);
    // F_j = −k_s u, F_i = +k_s u; the couple's moment −(d/2) n × F_j on each particle. Along
    // the axis only second-order terms (normal extension u²/2L, tilt of n by u/L).
    CHECK(rel(res.f_i.dot(perp), th.ks * eps) < 1e-9);
    CHECK(std::abs(res.f_i.dot(axis)) <= (th.kn + 2 * th.ks) * eps * eps / L);
    const Vec3 moment = -(0.5 * L) * axis.cross(-th.ks * eps * perp);
    CHECK((res.t_i - moment).norm() <= 1e-6 * moment.norm());  // arm and direction tilt by u/L
    CHECK((res.t_j - moment).norm() <= 1e-6 * moment.norm());
    CHECK(rel(res.terms[1], th.ks * eps / th.fs_max) < 1e-9);
  }
  SUBCASE("bending: opposite rotations of the two particles") {
    auto pair = bonded_pair(axis, r);
    const double phi = 1e-6;
    pair.particles.q[0] = rotation(-0.5 * phi * perp);
    pair.particles.q[1] = rotation(0.5 * phi * perp);
    const Result res = evaluate(pair.bonds, pair.particles);
    // Mid frame unturned: no shear beyond rounding (1e-12 of the force of a 1-rad shear).
    CHECK(res.f_i.norm() <= 1e-12 * th.ks * L);
    CHECK((res.t_j + th.kb * phi * perp).norm() <= 1e-9 * th.kb * phi);
    CHECK((res.t_i - th.kb * phi * perp).norm() <= 1e-9 * th.kb * phi);
    CHECK(rel(res.terms[2], th.kb * phi / th.mb_max) < 1e-9);
  }
  SUBCASE("twisting: opposite rotations about the bond axis") {
    auto pair = bonded_pair(axis, r);
    const double psi = 1e-6;
    pair.particles.q[0] = rotation(-0.5 * psi * axis);
    pair.particles.q[1] = rotation(0.5 * psi * axis);
    const Result res = evaluate(pair.bonds, pair.particles);
    CHECK(res.f_i.norm() <= 1e-12 * th.ks * L);
    CHECK((res.t_j + th.kt * psi * axis).norm() <= 1e-9 * th.kt * psi);
    CHECK(rel(res.terms[3], th.kt * psi / th.mt_max) < 1e-9);
  }
  SUBCASE("rotation of one particle: bending plus the rotation-induced shear") {
    auto pair = bonded_pair(axis, r);
    const double phi = 1e-5;  // second-order terms are 1e-10 of the first-order ones, rounding ~1e-11
    pair.particles.q[1] = rotation(phi * perp);
    const Result res = evaluate(pair.bonds, pair.particles);
    // The mid frame turns by φ/2: F_j = k_s L (φ/2) perp × n; moment on j −(k_b + k_s L²/4) φ.
    const Vec3 fj = th.ks * L * 0.5 * phi * perp.cross(axis);
    CHECK((res.f_i + fj).norm() <= 1e-9 * fj.norm());
    const Vec3 tj = -(th.kb + th.ks * L * L / 4) * phi * perp;
    CHECK((res.t_j - tj).norm() <= 1e-9 * tj.norm());
  }
}

TEST_CASE("bond: breaks exactly when the criterion reaches 1, in each mode and combined") {
  const double r = 0.75e-3;
  const double L = 2 * r;
  const Vec3 axis = Vec3::UnitY();
  const Vec3 perp = Vec3::UnitZ();
  const BondTheory th(L, r);

  // Each case deforms the pair by `s` times the deformation that theory says breaks it.
  struct Case {
    const char* name;
    void (*deform)(rdea::dem::Particles&, double, const BondTheory&);
  };
  const Case cases[] = {
      {"tension", [](rdea::dem::Particles& p, double s, const BondTheory& t) {
         p.x[1] += s * (t.fn_max / t.kn) * Vec3::UnitY();
       }},
      {"bending", [](rdea::dem::Particles& p, double s, const BondTheory& t) {
         const double phi = s * t.mb_max / t.kb;
         p.q[0] = rotation(-0.5 * phi * Vec3::UnitZ());
         p.q[1] = rotation(0.5 * phi * Vec3::UnitZ());
       }},
      {"twisting", [](rdea::dem::Particles& p, double s, const BondTheory& t) {
         const double psi = s * t.mt_max / t.kt;
         p.q[0] = rotation(-0.5 * psi * Vec3::UnitY());
         p.q[1] = rotation(0.5 * psi * Vec3::UnitY());
       }},
      {"tension 40% + twisting 60%", [](rdea::dem::Particles& p, double s, const BondTheory& t) {
         p.x[1] += s * 0.4 * (t.fn_max / t.kn) * Vec3::UnitY();
         const double psi = s * 0.6 * t.mt_max / t.kt;
         p.q[0] = rotation(-0.5 * psi * Vec3::UnitY());
         p.q[1] = rotation(0.5 * psi * Vec3::UnitY());
       }},
      {"compression 50% raises bending capacity to 150%", [](rdea::dem::Particles& p, double s, const BondTheory& t) {
         // Signed F_n: −0.5 + 1.5 = 1 at s = 1.
         p.x[1] -= 0.5 * (t.fn_max / t.kn) * Vec3::UnitY();
         const double phi = s * 1.5 * t.mb_max / t.kb;
         p.q[0] = rotation(-0.5 * phi * Vec3::UnitZ());
         p.q[1] = rotation(0.5 * phi * Vec3::UnitZ());
       }},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    for (double s : {1 - 1e-6, 1 + 1e-6}) {
      auto pair = bonded_pair(axis, r);
      c.deform(pair.particles, s, th);
      rdea::dem::Simulation sim(pair.particles, pair.bonds, bonded_only());
      sim.compute_forces();
      CHECK(sim.bonds().n_broken == (s > 1 ? 1U : 0U));
      if (s > 1) {
        REQUIRE(sim.breaks().size() == 1);
        const auto& e = sim.breaks()[0];
        const double sum = e.terms[0] + e.terms[1] + e.terms[2] + e.terms[3];
        CHECK(sum == doctest::Approx(1.0).epsilon(2e-6));
        CHECK(e.energy > 0);
        CHECK(sim.particles().f[0].norm() == 0.0);  // a broken bond applies no force
      }
    }
  }
  SUBCASE("pure shear: criterion includes the second-order normal extension") {
    // u breaks the bond when k_n(√(L²+u²) − L)/F_n,max + k_s u/F_s,max = 1 (bisection on theory).
    const auto crit = [&](double u) { return th.kn * (std::hypot(L, u) - L) / th.fn_max + th.ks * u / th.fs_max; };
    double lo = 0, hi = 2 * th.fs_max / th.ks;
    for (int it = 0; it < 200; ++it) (crit(0.5 * (lo + hi)) < 1 ? lo : hi) = 0.5 * (lo + hi);
    for (double s : {1 - 1e-6, 1 + 1e-6}) {
      auto pair = bonded_pair(axis, r);
      pair.particles.x[1] += s * lo * perp;
      rdea::dem::Simulation sim(pair.particles, pair.bonds, bonded_only());
      sim.compute_forces();
      CHECK(sim.bonds().n_broken == (s > 1 ? 1U : 0U));
    }
  }
}

TEST_CASE("bond set: bonded(a, b) is true for both orders of an intact bond's ends, false otherwise and once broken") {
  const double r = 0.75e-3;
  std::vector<Vec3> x;
  for (int k = 0; k < 5; ++k) x.emplace_back(2 * r * k, 0, 0);
  auto p = spheres(x, {r, r, r, r, r});
  auto bonds = rdea::dem::make_bonds(p, {{0, 1}, {2, 1}, {2, 3}, {4, 3}, {0, 2}}, {});
  const std::set<std::pair<std::uint32_t, std::uint32_t>> pairs = {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {0, 2}};
  auto check = [&](const std::set<std::pair<std::uint32_t, std::uint32_t>>& intact) {
    for (std::uint32_t a = 0; a < 5; ++a) {
      for (std::uint32_t b = 0; b < 5; ++b) {
        CAPTURE(a);
        CAPTURE(b);
        CHECK(bonds.bonded(a, b) == (intact.count({std::min(a, b), std::max(a, b)}) == 1));
      }
    }
  };
  check(pairs);
  for (std::size_t k = 0; k < bonds.size(); ++k) {  // break the bond (2, 1), wherever make_bonds put it
    if (std::min(bonds.constants[k].i, bonds.constants[k].j) == 1 && std::max(bonds.constants[k].i, bonds.constants[k].j) == 2) {
      bonds.broken[k] = 1;
    }
  }
  auto left = pairs;
  left.erase({1, 2});
  check(left);
}

TEST_CASE("bond: rigid motions give no force, at any angle about any axis") {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> N01;
  const double r = 0.75e-3;
  // A bonded tetrahedron of four particles (six bonds).
  const double a = 2 * r;
  std::vector<Vec3> x = {Vec3(0, 0, 0), Vec3(a, 0, 0), Vec3(a / 2, a * std::sqrt(3.0) / 2, 0),
                         Vec3(a / 2, a * std::sqrt(3.0) / 6, a * std::sqrt(2.0 / 3.0))};
  auto p = spheres(x, {r, r, r, r});
  auto bonds = rdea::dem::make_bonds(p, {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}, {});
  const BondTheory th(a, r);
  for (double angle : {0.3, 1.7, 3.0, 3.14159}) {
    const Vec3 axis = Vec3(N01(rng), N01(rng), N01(rng)).normalized();
    const Quat R = rotation(angle * axis);
    const Vec3 shift(N01(rng), N01(rng), N01(rng));
    rdea::dem::Particles moved = p;
    for (std::size_t i = 0; i < 4; ++i) {
      moved.x[i] = R * p.x[i] + shift * 1e-2;
      moved.q[i] = R * p.q[i];
    }
    for (std::size_t k = 0; k < bonds.size(); ++k) {
      const Result res = evaluate(bonds, moved, k);
      CAPTURE(angle);
      CHECK(res.f_i.norm() <= 1e-12 * th.kn * a);
      CHECK(res.t_i.norm() <= 1e-12 * th.kn * a * a);
      CHECK(res.t_j.norm() <= 1e-12 * th.kn * a * a);
      CHECK(std::abs(res.criterion) < 1e-9);
    }
  }
}

TEST_CASE("bond: a deformed pair rotated rigidly gives the rotated forces — swapping the particles changes nothing") {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> N01;
  const double r = 0.9e-3;
  auto pair = bonded_pair(Vec3(0.3, -0.2, 0.9), r);
  // A general small deformation: displacement and rotations of both particles.
  pair.particles.x[1] += 1e-6 * Vec3(N01(rng), N01(rng), N01(rng));
  pair.particles.q[0] = rotation(1e-3 * Vec3(N01(rng), N01(rng), N01(rng)));
  pair.particles.q[1] = rotation(1e-3 * Vec3(N01(rng), N01(rng), N01(rng)));
  const Result base = evaluate(pair.bonds, pair.particles);
  const double fscale = base.f_i.norm();
  const double tscale = std::max(base.t_i.norm(), base.t_j.norm());
  REQUIRE(fscale > 0);

  const Quat R = rotation(2.4 * Vec3(1, 1, -1).normalized());
  rdea::dem::Particles moved = pair.particles;
  for (std::size_t i = 0; i < 2; ++i) {
    moved.x[i] = R * pair.particles.x[i];
    moved.q[i] = R * pair.particles.q[i];
  }
  // The bond was made in the original frame: build it there, then evaluate the rotated state.
  const Result rot = evaluate(pair.bonds, moved);
  CHECK((rot.f_i - R * base.f_i).norm() <= 1e-9 * fscale);
  CHECK((rot.t_i - R * base.t_i).norm() <= 1e-9 * tscale);
  CHECK((rot.t_j - R * base.t_j).norm() <= 1e-9 * tscale);
  CHECK(rot.criterion == doctest::Approx(base.criterion).epsilon(1e-9));

  // Same physical pair with the particle indices swapped (bond built before deforming).
  auto swapped = rdea::test::Pair{spheres({pair.particles.x[1], Vec3::Zero()}, {r, r}), {}};
  swapped.particles.x[0] = 2 * r * Vec3(0.3, -0.2, 0.9).normalized();
  swapped.bonds = rdea::dem::make_bonds(swapped.particles, {{0, 1}}, {});
  swapped.particles.x[0] = pair.particles.x[1];
  swapped.particles.q[0] = pair.particles.q[1];
  swapped.particles.q[1] = pair.particles.q[0];
  const Result sw = evaluate(swapped.bonds, swapped.particles);
  // Bond (0,1) now has i = old particle 1: its force on i is the old force on j.
  CHECK((sw.f_i + base.f_i).norm() <= 1e-12 * fscale);
  CHECK((sw.t_i - base.t_j).norm() <= 1e-12 * tscale);
  CHECK((sw.t_j - base.t_i).norm() <= 1e-12 * tscale);
  CHECK(sw.criterion == doctest::Approx(base.criterion).epsilon(1e-12));
}

#ifdef RDEA_DEM_AVX2_GATHER
[[gnu::target("avx2,fma")]] static void gather_avx2(const rdea::dem::BondLoop& l, const rdea::dem::BondPack& P,
                                           rdea::dem::BondEnds<8>& e) {
  rdea::dem::gather4_avx2(l, P, 0, 0, e);
  rdea::dem::gather4_avx2(l, P, 0, 4, e);
}
#endif

TEST_CASE("SIMD block: each lane equals the scalar bond kernel, and large rotations and near-breaking bonds are flagged") {
  // A chain of 13 bonded particles (12 bonds: one block of 8 and a partial one of 4), each
  // displaced and rotated at random by amounts far below breaking, then one bond rotated by 10°
  // (outside the series' range) and one stretched to 2 × its tensile strength.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double r = 0.75e-3;
  std::vector<Vec3> x;
  std::vector<double> radii;
  std::vector<std::array<std::uint32_t, 2>> pairs;
  for (std::uint32_t k = 0; k < 13; ++k) {
    x.emplace_back(2.0 * r * k, 0.0, 0.0);
    radii.push_back(r * (1.0 + 0.2 * u(rng)));
    if (k > 0) pairs.push_back({k - 1, k});
  }
  auto p = spheres(x, radii);
  const auto bonds = rdea::dem::make_bonds(p, pairs, {});
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.x[k] += 1e-7 * Vec3(u(rng), u(rng), u(rng));
    p.q[k] = rdea::dem::quaternion_from_rotation_vector(2e-4 * Vec3(u(rng), u(rng), u(rng))) * p.q[k];
  }
  p.q[5] = rdea::dem::quaternion_from_rotation_vector(Vec3(0, 0.1745, 0)) * p.q[5];  // bonds 4 and 5
  const BondTheory th(2.0 * r, r);
  p.x[10].x() += 2.0 * th.fn_max / bonds.constants[9].kn;  // bond 9 far past its tensile strength
  for (std::size_t k = 11; k < p.size(); ++k) p.x[k].x() += 2.0 * th.fn_max / bonds.constants[9].kn;

  std::vector<std::uint8_t> broken(bonds.size(), 0);
  std::vector<std::uint32_t> candidates;
  const rdea::dem::BondLoop loop{bonds.constants.data(), bonds.packs.data(), bonds.law, broken.data(), p.x.data(),
                                 p.q.data(), 0, bonds.size(), &candidates};
  const auto check = [&](auto& block, std::size_t width) {
    for (std::size_t k0 = 0; k0 < bonds.size(); k0 += width) {
      rdea::dem::bond_block(loop, k0, block);
      for (std::size_t w = 0; w < width && k0 + w < bonds.size(); ++w) {
        const std::size_t k = k0 + w;
        const auto& c = bonds.constants[k];
        Vec3 fi, ti, tj;
        const double crit = rdea::dem::bond_force<true>(c, p.x[c.i], p.x[c.j], p.q[c.i], p.q[c.j], fi, ti, tj);
        const bool big_rotation = k == 4 || k == 5;
        CAPTURE(k);
        CHECK((block.exact[w] != 0.0) == (big_rotation || crit >= 1.0));
        if (big_rotation) continue;  // the series does not hold there: the scalar kernel takes over
        // Rounding differs (other operation order, FMAs): the force is k_n (dist − rest), so its
        // error is a few ulps of k_n·dist, the moments' of k_n·dist² (64 ulps allowed).
        const double dist = (p.x[c.j] - p.x[c.i]).norm();
        const double fscale = 64.0 * 1.1e-16 / 1e-12 * c.kn * dist, tscale = fscale * dist;
        CHECK((Vec3(block.fx[w], block.fy[w], block.fz[w]) - fi).norm() <= 1e-12 * fscale);
        CHECK((Vec3(block.tix[w], block.tiy[w], block.tiz[w]) - ti).norm() <= 1e-12 * tscale);
        CHECK((Vec3(block.tjx[w], block.tjy[w], block.tjz[w]) - tj).norm() <= 1e-12 * tscale);
      }
    }
  };
  rdea::dem::BondBlock<4> four;
  rdea::dem::BondBlock<8> eight;
  check(four, 4);
  check(eight, 8);
#ifdef RDEA_DEM_AVX2_GATHER
  // The AVX2 build's gather (row loads and a transpose) reads exactly what the scalar one does,
  // including the last particle's x (bond 11 ends on it: the masked load reads no byte past it).
  if (rdea::dem::bond_loops_fma()) {
    for (std::size_t pk = 0; pk < bonds.packs.size(); ++pk) {
      rdea::dem::BondEnds<8> scalar, avx2;
      rdea::dem::gather_ends<8>(loop, bonds.packs[pk], 0, scalar);
      gather_avx2(loop, bonds.packs[pk], avx2);
      CAPTURE(pk);
      CHECK(std::memcmp(&scalar, &avx2, sizeof scalar) == 0);
    }
  }
#endif
}

TEST_CASE("bond scatter: T threads' shares add bitwise the one-thread sums, each only into its own particles") {
  // What makes 1 and T threads bitwise equal (Simulation::bond_pass, pair_shares.hpp): every
  // particle must receive the same terms in the same order, whichever thread owns it. 40 particles
  // in a chain with skips and five long bonds that cross every thread boundary; a bond rotated by
  // 10° (a flagged lane, the scalar kernel), bonds past their strength (break candidates, not
  // added), one broken and compacted out, one broken and left in its pack; f and t start at random
  // values, ±0 among them. The threads run one after another, the last first.
  const double r = 0.75e-3;
  const std::uint32_t n = 40;
  Chain chain = wavy_chain(n, 6, {{0, 39}, {3, 30}, {5, 22}, {11, 37}, {20, 35}});
  auto& p = chain.p;
  rdea::dem::BondSet& bonds = chain.bonds;
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  p.q[4] = rdea::dem::quaternion_from_rotation_vector(Vec3(0, 0.1745, 0)) * p.q[4];
  const BondTheory th(2.0 * r, r);
  for (std::size_t k = 26; k < p.size(); ++k) p.x[k].x() += 2.0 * th.fn_max / bonds.constants[0].kn;  // (25, 26) ... break
  bonds.broken[2] = 1;
  bonds.n_broken = 1;
  rdea::dem::BondSet held = bonds;
  rdea::dem::LiveBonds live(held);  // bond 2 left out
  live.mark_broken(7);              // and one broken lane in a pack

  std::vector<Vec3> f0(n), t0(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    f0[k] = Vec3(u(rng), u(rng), u(rng));
    t0[k] = Vec3(u(rng), u(rng), u(rng));
  }
  f0[3].x() = -0.0;
  f0[5].x() = 0.0;
  f0[29].x() = -0.0;
  t0[3].x() = -0.0;
  t0[30].x() = 0.0;

  using rdea::dem::BondIsa;
  for (const BondIsa isa : {BondIsa::base, BondIsa::avx2_fma, BondIsa::avx512}) {
    if (isa > rdea::dem::bond_loops_isa()) continue;  // what this CPU (and the environment) allows
    CAPTURE(static_cast<int>(isa));
    std::vector<std::uint32_t> candidates;
    auto f_ref = f0, t_ref = t0;
    const rdea::dem::BondLoop one{bonds.constants.data(), live.packs(), bonds.law, live.broken(), p.x.data(),
                                  p.q.data(), 0, live.size(), &candidates, live.bonds()};
    rdea::dem::scatter_bond_forces<true>(one, f_ref.data(), t_ref.data(), isa);
    CHECK(!candidates.empty());  // (25, 26) at least
    for (const int T : {2, 3, 5, 7}) {
      CAPTURE(T);
      rdea::dem::PairShares shares;
      live.share(shares, n, T);
      // The shares: particle ranges that cover all, own slots that cover all, incoming slots
      // whose j end (only) is the thread's.
      CHECK(shares.first(0) == 0);
      CHECK(shares.end(T - 1) == n);
      CHECK(shares.pair_begin(0) == 0);
      CHECK(shares.pair_end(T - 1) == live.size());
      std::size_t crossing = 0;
      for (int k = 0; k < T; ++k) {
        if (k > 0) CHECK(shares.pair_begin(k) == shares.pair_end(k - 1));
        for (const std::uint32_t s : shares.incoming(k)) {
          const auto& c = bonds.constants[live.bond(s)];
          CHECK(c.i < shares.first(k));
          CHECK((c.j >= shares.first(k) && c.j < shares.end(k)));
        }
        crossing += shares.incoming(k).size();
      }
      CHECK(crossing >= static_cast<std::size_t>(T) - 1);  // the chain crosses every boundary
      auto f = f0, t = t0;
      std::vector<std::uint32_t> shared;
      rdea::test::scatter_in_shares(bonds, live, p, T, f, t, shared, isa);
      CHECK(shared == candidates);
      CHECK(std::memcmp(f.data(), f_ref.data(), n * sizeof(Vec3)) == 0);
      CHECK(std::memcmp(t.data(), t_ref.data(), n * sizeof(Vec3)) == 0);
      CHECK(std::signbit(f[3].x()) == std::signbit(f_ref[3].x()));
    }
  }
}

TEST_CASE("bond loops: the AVX-512 build gives bitwise the AVX2 + FMA build's sums and candidates") {
  // 400 particles on a jittered line, each bonded to the next three: 1,197 bonds (149 full blocks
  // of 8 and a partial one), displaced and rotated at random over four decades of amplitude, three
  // of them turned by 0.23 rad, so lanes run the block kernel, are flagged (rotations past the
  // series' range) or break.
  using rdea::dem::BondIsa;
  if (rdea::dem::bond_loops_isa() != BondIsa::avx512) {
    MESSAGE("this CPU has no AVX-512 (or RDEA_DEM_NO_AVX512 is set): nothing to compare");
    return;
  }
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double r = 0.75e-3;
  const std::uint32_t n = 400;
  std::vector<Vec3> x;
  std::vector<double> radii;
  std::vector<std::array<std::uint32_t, 2>> pairs;
  for (std::uint32_t k = 0; k < n; ++k) {
    x.emplace_back(1.2 * r * k, 0.3 * r * u(rng), 0.3 * r * u(rng));
    radii.push_back(r * (1.0 + 0.2 * u(rng)));
    for (std::uint32_t d = 1; d <= 3 && k + d < n; ++d) pairs.push_back({k, k + d});
  }
  auto p = spheres(x, radii);
  const auto bonds = rdea::dem::make_bonds(p, pairs, {});
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double amp = std::pow(10.0, -3.0 - 4.0 * (0.5 + 0.5 * u(rng)));  // 1e-7 .. 1e-3
    p.x[k] += amp * r * Vec3(u(rng), u(rng), u(rng));
    p.q[k] = rdea::dem::quaternion_from_rotation_vector(2.0 * amp * Vec3(u(rng), u(rng), u(rng))) * p.q[k];
  }
  for (const std::size_t k : {50, 51, 300}) {  // past the series' range: flagged lanes
    p.q[k] = rdea::dem::quaternion_from_rotation_vector(Vec3(0.05, 0.2, -0.1)) * p.q[k];
  }
  std::vector<std::uint8_t> broken(bonds.size(), 0);
  broken[17] = broken[500] = 1;
  // The one-thread scatter of both builds, into the same random start.
  std::vector<Vec3> f0(n), t0(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    f0[k] = Vec3(u(rng), u(rng), u(rng));
    t0[k] = Vec3(u(rng), u(rng), u(rng));
  }
  std::vector<std::uint32_t> ca, cb;
  auto scatter = [&](BondIsa isa) {
    auto f = f0, t = t0;
    std::vector<std::uint32_t>& cand = isa == BondIsa::avx512 ? cb : ca;
    const rdea::dem::BondLoop loop{bonds.constants.data(), bonds.packs.data(), bonds.law, broken.data(), p.x.data(),
                                   p.q.data(), 0, bonds.size(), &cand};
    rdea::dem::scatter_bond_forces<true>(loop, f.data(), t.data(), isa);
    f.insert(f.end(), t.begin(), t.end());
    return f;
  };
  const auto fa = scatter(BondIsa::avx2_fma), fb = scatter(BondIsa::avx512);
  CHECK(ca == cb);
  CHECK(!ca.empty());                 // some bonds break ...
  CHECK(ca.size() < bonds.size() / 2);  // ... most do not
  CHECK(std::memcmp(fa.data(), fb.data(), fa.size() * sizeof(Vec3)) == 0);
}
