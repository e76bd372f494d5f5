// The force loops' compacted bonds (dem/live_bonds.hpp): compaction keeps the intact bonds in
// ascending order with their own constants, and the loops over the compacted slots give bitwise
// the sums, per-bond results and break candidates of the loops over every bond with broken flags.

#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <set>

#include "dem/bond_loops.hpp"
#include "dem/live_bonds.hpp"
#include "tests/dem_support.hpp"

using rdea::dem::BondPack;
using rdea::dem::BondSet;
using rdea::dem::kBondPack;
using rdea::dem::LiveBonds;
using rdea::dem::Vec3;
using namespace rdea::test;

namespace {

/// The lane of `a` equals the lane of `b`, every constant bit for bit.
bool same_lane(const BondPack& a, std::size_t la, const BondPack& b, std::size_t lb) {
  const auto eq = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  return a.i[la] == b.i[lb] && a.j[la] == b.j[lb] && eq(a.rest[la], b.rest[lb]) && eq(a.kn[la], b.kn[lb]) &&
         eq(a.radius[la], b.radius[lb]) && eq(a.kn_per_strength[la], b.kn_per_strength[lb]) &&
         eq(a.ref_x[la], b.ref_x[lb]) && eq(a.ref_y[la], b.ref_y[lb]) && eq(a.ref_z[la], b.ref_z[lb]);
}

}  // namespace

TEST_CASE("live bonds: compaction keeps the intact bonds in order with their constants, the tail repeating the last") {
  Chain s = wavy_chain(31, 3);
  const std::size_t m = s.bonds.size();  // 30 + 10 = 40 bonds: 5 packs
  REQUIRE(m == 40);
  const std::vector<BondPack> packs = s.bonds.packs;
  BondSet copy = s.bonds;
  LiveBonds live(copy);
  CHECK(copy.packs.empty());  // moved into the live set
  REQUIRE(live.size() == m);

  const std::set<std::size_t> broken{0, 5, 6, 7, 19, 39};
  for (const std::size_t k : broken) live.mark_broken(k);
  live.mark_broken(5);  // twice: counted once
  CHECK(live.broken_slots() == broken.size());
  CHECK(live.broken()[6] == 1);
  live.compact_if_due();  // 6 < 8 broken: not yet
  CHECK(live.size() == m);
  live.compact();
  REQUIRE(live.size() == m - broken.size());
  CHECK(live.broken_slots() == 0);
  std::size_t prev = 0;
  for (std::size_t slot = 0; slot < live.size(); ++slot) {
    const std::size_t k = live.bond(slot);
    CAPTURE(slot);
    CHECK(broken.count(k) == 0);
    if (slot > 0) CHECK(k > prev);
    prev = k;
    CHECK(live.broken()[slot] == 0);
    CHECK(same_lane(live.packs()[slot / kBondPack], slot % kBondPack, packs[k / kBondPack], k % kBondPack));
  }
  // 34 slots: the last pack holds 2, its other 6 lanes repeat slot 33.
  const std::size_t last = live.size() - 1;
  for (std::size_t lane = last % kBondPack + 1; lane < kBondPack; ++lane) {
    CHECK(same_lane(live.packs()[last / kBondPack], lane, live.packs()[last / kBondPack], last % kBondPack));
  }

  // Bonds already broken when the live set is made are left out at once.
  BondSet pre = s.bonds;
  pre.broken[3] = 1;
  const LiveBonds from_broken(pre);
  CHECK(from_broken.size() == m - 1);
  CHECK(from_broken.bond(3) == 4);

  // Every bond broken: nothing left to visit.
  BondSet all = s.bonds;
  LiveBonds none(all);
  for (std::size_t k = 0; k < m; ++k) none.mark_broken(k);
  none.compact_if_due();
  CHECK(none.size() == 0);
}

TEST_CASE("live bonds: loops over compacted slots give bitwise the results over all bonds with broken flags") {
  // 41 particles, 53 bonds; 9 broken (one whole pack's worth spread over four packs), one bond
  // rotated by 10° (a flagged lane) and the chain pulled apart past particle 20 (break
  // candidates); f and t start at random values.
  Chain s = wavy_chain(41, 9);
  const std::size_t m = s.bonds.size();
  const std::uint32_t n = static_cast<std::uint32_t>(s.p.size());
  s.p.q[4] = rdea::dem::quaternion_from_rotation_vector(Vec3(0, 0.1745, 0)) * s.p.q[4];
  const BondTheory th(1.5e-3, 0.75e-3);
  for (std::size_t k = 21; k < n; ++k) s.p.x[k].x() += 2.0 * th.fn_max / s.bonds.constants[0].kn;
  std::vector<std::uint8_t> broken(m, 0);
  for (const std::size_t k : {1, 2, 3, 9, 10, 17, 30, 31, 52}) broken[k] = 1;

  BondSet copy = s.bonds;
  LiveBonds live(copy);
  for (std::size_t k = 0; k < m; ++k) {
    if (broken[k] != 0U) live.mark_broken(k);
  }
  live.compact_if_due();  // 9 of 53: due
  REQUIRE(live.size() == m - 9);

  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> f0(n), t0(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    f0[k] = Vec3(u(rng), u(rng), u(rng));
    t0[k] = Vec3(u(rng), u(rng), u(rng));
  }

  using rdea::dem::BondIsa;
  for (const BondIsa isa : {BondIsa::base, BondIsa::avx2_fma, BondIsa::avx512}) {
    if (isa > rdea::dem::bond_loops_isa()) continue;
    CAPTURE(static_cast<int>(isa));
    std::vector<std::uint32_t> c_all, c_live;
    const rdea::dem::BondLoop all{s.bonds.constants.data(), s.bonds.packs.data(), s.bonds.law, broken.data(),
                                  s.p.x.data(), s.p.q.data(), 0, m, &c_all};
    const rdea::dem::BondLoop compacted{s.bonds.constants.data(), live.packs(), s.bonds.law, live.broken(),
                                        s.p.x.data(), s.p.q.data(), 0, live.size(), &c_live, live.bonds()};
    // One thread: sums straight into f and t.
    auto f_all = f0, t_all = t0, f_live = f0, t_live = t0;
    rdea::dem::scatter_bond_forces<true>(all, f_all.data(), t_all.data(), isa);
    rdea::dem::scatter_bond_forces<true>(compacted, f_live.data(), t_live.data(), isa);
    CHECK(!c_all.empty());
    std::vector<std::uint32_t> mapped;
    for (const std::uint32_t slot : c_live) mapped.push_back(live.bond(slot));
    CHECK(mapped == c_all);
    CHECK(std::memcmp(f_all.data(), f_live.data(), n * sizeof(Vec3)) == 0);
    CHECK(std::memcmp(t_all.data(), t_live.data(), n * sizeof(Vec3)) == 0);
    // Threads: each its own particles' terms over the compacted slots (pair_shares.hpp).
    for (const int T : {2, 3}) {
      CAPTURE(T);
      auto f = f0, t = t0;
      std::vector<std::uint32_t> c_shared;
      rdea::test::scatter_in_shares(s.bonds, live, s.p, T, f, t, c_shared, isa);
      CHECK(c_shared == c_live);
      CHECK(std::memcmp(f.data(), f_all.data(), n * sizeof(Vec3)) == 0);
      CHECK(std::memcmp(t.data(), t_all.data(), n * sizeof(Vec3)) == 0);
    }
  }
}
