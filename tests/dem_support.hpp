#pragma once
// Small scenes for the DEM verification tests, with the paper's material (E = 3.1 GPa,
// c = 13 MPa, ρ = 2650 kg/m³) unless a test says otherwise.

#include <array>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "dem/bonds.hpp"
#include "dem/particles.hpp"
#include "dem/simulation.hpp"

namespace rdea::test {

inline constexpr double kYoung = 3.1e9;
inline constexpr double kStrength = 13e6;
inline constexpr double kDensity = 2650.0;
inline constexpr double kFriction = 0.577;

/// Particles of the given centres and radii with the paper's material.
inline dem::Particles spheres(const std::vector<dem::Vec3>& x, const std::vector<double>& r) {
  return dem::Particles::spheres(x, r, kDensity, kYoung, kStrength, kFriction);
}

/// Scene options for bonded tests: no contacts, no platens, no damping.
inline dem::SceneOptions bonded_only(bool rotation = true) {
  dem::SceneOptions o;
  o.rotation = rotation;
  o.contacts.enabled = false;
  return o;
}

/// A bonded pair along unit axis `axis`, radius r each, touching.
struct Pair {
  dem::Particles particles;
  dem::BondSet bonds;
};
inline Pair bonded_pair(const dem::Vec3& axis, double r = 0.75e-3, const dem::BondOptions& options = {}) {
  Pair p{spheres({dem::Vec3::Zero(), 2.0 * r * axis.normalized()}, {r, r}), {}};
  p.bonds = dem::make_bonds(p.particles, {{0, 1}}, options);
  return p;
}

/// Theory of one bond (docs/theory.md): the stiffnesses and strengths of the ESyS formulas.
struct BondTheory {
  double L, R, A, I, J, E, G, kn, ks, kb, kt, fn_max, fs_max, mb_max, mt_max;
  BondTheory(double length, double radius, const dem::BondOptions& o = {}, double E_ = kYoung, double c = kStrength)
      : L(length), R(radius), E(E_) {
    const double pi = std::numbers::pi;
    A = pi * R * R;
    I = pi * R * R * R * R / 4.0;
    J = 2.0 * I;
    G = E / (2.0 * (1.0 + o.poisson));
    kn = E * A / L;
    ks = G * A / L;
    kb = o.bending_factor * E * I / L;
    kt = G * J / L;
    fn_max = A * c / o.tan_phi;
    fs_max = A * c;
    mb_max = I * c / (R * o.tan_phi);
    mt_max = J * c / R;
  }
};

/// n particles of radius ≈ 0.75 mm (± 20 %) in a wavy chain along x, each bonded to the next and
/// every third to the one after that (and the `extra` pairs), then displaced and rotated at random
/// far below breaking.
struct Chain {
  dem::Particles p;
  dem::BondSet bonds;
};
inline Chain wavy_chain(std::uint32_t n, unsigned seed, const std::vector<std::array<std::uint32_t, 2>>& extra = {}) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double r = 0.75e-3;
  std::vector<dem::Vec3> x;
  std::vector<double> radii;
  std::vector<std::array<std::uint32_t, 2>> pairs;
  for (std::uint32_t k = 0; k < n; ++k) {
    x.emplace_back(2.0 * r * k, 0.3 * r * (k % 2), 0.0);
    radii.push_back(r * (1.0 + 0.2 * u(rng)));
  }
  for (std::uint32_t k = 0; k + 1 < n; ++k) {
    pairs.push_back({k, k + 1});
    if (k % 3 == 0 && k + 2 < n) pairs.push_back({k, k + 2});
  }
  pairs.insert(pairs.end(), extra.begin(), extra.end());
  Chain c{spheres(x, radii), {}};
  c.bonds = dem::make_bonds(c.p, pairs, {});
  for (std::size_t k = 0; k < c.p.size(); ++k) {
    c.p.x[k] += 1e-7 * dem::Vec3(u(rng), u(rng), u(rng));
    c.p.q[k] = dem::quaternion_from_rotation_vector(2e-4 * dem::Vec3(u(rng), u(rng), u(rng))) * c.p.q[k];
  }
  return c;
}

/// The bond loop as Simulation::bond_pass splits it over T threads (pair_shares.hpp), the threads
/// run one after another, the last first: each may only add its own particles' terms. The
/// candidates come out as the threads' lists in thread order.
inline void scatter_in_shares(const dem::BondSet& set, const dem::LiveBonds& live, const dem::Particles& p, int T,
                              std::vector<dem::Vec3>& f, std::vector<dem::Vec3>& t,
                              std::vector<std::uint32_t>& candidates, dem::BondIsa isa) {
  dem::PairShares shares;
  live.share(shares, p.size(), T);
  std::vector<std::vector<std::uint32_t>> cand(static_cast<std::size_t>(T));
  for (int k = T - 1; k >= 0; --k) {
    dem::BondLoop loop{set.constants.data(), live.packs(), set.law, live.broken(), p.x.data(), p.q.data(),
                       shares.pair_begin(k), shares.pair_end(k), &cand[static_cast<std::size_t>(k)], live.bonds()};
    loop.j_end = shares.end(k);
    loop.incoming = shares.incoming(k).data();
    loop.n_incoming = shares.incoming(k).size();
    dem::scatter_bond_forces<true>(loop, f.data(), t.data(), isa);
  }
  candidates.clear();
  for (const auto& c : cand) candidates.insert(candidates.end(), c.begin(), c.end());
}

}  // namespace rdea::test
