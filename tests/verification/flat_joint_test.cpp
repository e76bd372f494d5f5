// Flat-joint bond (docs/theory.md "Flat joint"; Itasca PFC 7.0 "Flat-Joint Model"): two-particle
// closed forms — intact stiffnesses as the element sums over the disc, tension at σ_t × area,
// bending breaking the elements from the outer fibre inward along the element-sum moment curve,
// broken elements sliding at μF_n, objectivity, the stable step — and whole scenes: the energy
// balance, bitwise equality over thread counts, the field scaling, the JSON parameter.
// The expected values come from an independent closed form of the element layout (FjTheory):
// sector centroids at ρ̄ = (2/3)(r₂³ − r₁³)/(r₂² − r₁²) · sin(Δα/2)/(Δα/2) and angle (J + ½)Δα.

#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <tuple>
#include <vector>

#include "dem/flat_joint_block.hpp"
#include "dem/flat_joint_kernels.hpp"
#include "dem/flat_joint_loops.hpp"
#include "dem/locality.hpp"
#include "dem/packing.hpp"
#include "tests/dem_support.hpp"
#include "tests/study_support.hpp"
#include "tests/support.hpp"

using rdea::dem::Quat;
using rdea::dem::Vec3;
using namespace rdea::test;

namespace {

namespace dem = rdea::dem;

constexpr double kTanPhi = 0.5;  // σ_t = c / tanφ = 26 MPa with the paper's c = 13 MPa

dem::BondOptions fj_options(int radial, int angular) {
  dem::BondOptions o;
  o.model = dem::BondModel::flat_joint;
  o.flat_joint.radial = radial;
  o.flat_joint.angular = angular;
  o.tan_phi = kTanPhi;
  return o;
}

/// The closed form of an N_r × N_α layout of radius R (unit R unless scaled) and its stiffnesses.
struct FjTheory {
  std::vector<double> area, s, t;  // per element, e = I·N_α + J
  double bend = 0, twist = 0;      // Σ A η² about an in-plane axis (= ½ Σ A ρ̄², N_α ≥ 3), Σ A ρ̄²
  FjTheory(int radial, int angular, double R) {
    const double pi = std::numbers::pi, da = 2 * pi / angular;
    for (int I = 0; I < radial; ++I) {
      const double r1 = R * I / radial, r2 = R * (I + 1) / radial;
      const double rho = (2.0 / 3.0) * (r2 * r2 * r2 - r1 * r1 * r1) / (r2 * r2 - r1 * r1) * std::sin(da / 2) / (da / 2);
      for (int J = 0; J < angular; ++J) {
        const double a = 0.5 * da * (r2 * r2 - r1 * r1), ac = (J + 0.5) * da;
        area.push_back(a);
        s.push_back(rho * std::cos(ac));
        t.push_back(rho * std::sin(ac));
        twist += a * rho * rho;
      }
    }
    bend = 0.5 * twist;
  }
};

/// The pair's per-area stiffnesses E/L and G/L (L = 2r, touching) [Pa/m].
double kn_area(double r) { return kYoung / (2 * r); }
double ks_area(double r) { return kYoung / (2 * (1 + 0.25)) / (2 * r); }

struct Eval {
  dem::FlatJointResult r;
  std::vector<dem::ElementBreak> breaks;
};

/// The joint's forces at the particles' state, updating its element state (Update) or not.
template <bool Update = true>
Eval evaluate(dem::BondSet& b, const dem::Particles& p) {
  Eval out;
  const auto& c = b.constants[0];
  auto& fj = b.fj;
  out.r = dem::flat_joint_force<true, Update>(c, fj.constants[0], fj.layout, fj.tan_phi_b, p.x[c.i], p.x[c.j], p.q[c.i],
                                              p.q[c.j], fj.state.data(), fj.slip.data(),
                                              [&](const dem::ElementBreak& e) { out.breaks.push_back(e); });
  return out;
}

Quat turn(const Vec3& phi) { return dem::quaternion_from_rotation_vector(phi); }

double relerr(double got, double want) { return std::abs(got - want) / std::abs(want); }

/// The interface's s-axis of bond 0 in the pair's current state.
Vec3 s_axis(const dem::BondSet& b, const dem::Particles& p) {
  const auto& c = b.constants[0];
  return dem::flat_joint_strain<true>(c, b.fj.constants[0], p.x[c.i], p.x[c.j], p.q[c.i], p.q[c.j]).s_axis;
}

}  // namespace

TEST_CASE("flat joint: the layout's areas, centroids and stiffness sums are the disc's closed forms") {
  for (auto [nr, na] : {std::pair{1, 4}, {2, 4}, {2, 8}, {3, 5}}) {
    const auto L = dem::flat_joint_layout(nr, na);
    const FjTheory th(nr, na, 1.0);
    double area = 0;
    for (std::size_t e = 0; e < L.size(); ++e) {
      area += L.area[e];
      CHECK(std::abs(L.area[e] - th.area[e]) < 1e-15);
      CHECK(std::abs(L.s[e] - th.s[e]) < 1e-15);
      CHECK(std::abs(L.t[e] - th.t[e]) < 1e-15);
    }
    CHECK(relerr(area, std::numbers::pi) < 1e-15);  // Σ A_e = πR²
    CHECK(relerr(L.bend, th.bend) < 1e-14);
    CHECK(relerr(L.twist, th.twist) < 1e-14);
  }
  // The lumped bending stiffness as a fraction of the disc's πR⁴/4 (docs/research/flat_joint.md
  // §1.5, three digits, rounded or cut: within 1e-3).
  CHECK(std::abs(dem::flat_joint_layout(1, 4).bend / (std::numbers::pi / 4) - 0.721) < 5e-4);
  CHECK(std::abs(dem::flat_joint_layout(2, 4).bend / (std::numbers::pi / 4) - 0.781) < 5e-4);
  CHECK(std::abs(dem::flat_joint_layout(2, 8).bend / (std::numbers::pi / 4) - 0.915) < 1e-3);
  CHECK_THROWS_AS(dem::flat_joint_layout(1, 2), std::invalid_argument);
  CHECK_THROWS_AS(dem::flat_joint_layout(0, 4), std::invalid_argument);
}

TEST_CASE("flat joint: intact normal, shear, bending and twisting stiffness equal the integrals over the elements") {
  const double r = 0.75e-3, L = 2 * r;
  const Vec3 axis = Vec3(1, 2, -0.5).normalized();
  const Vec3 perp = axis.cross(Vec3::UnitZ()).normalized();
  // Small load: the ~1e-3 m coordinates' rounding stays ~1e-10 of it, second-order terms 1e-12.
  const double eps = 1e-6 * L;
  for (const auto& layout : {std::pair{1, 4}, {2, 4}, {2, 8}}) {
    const int nr = layout.first, na = layout.second;  // not bindings: CAPTURE's lambda takes them (clang)
    CAPTURE(nr);
    CAPTURE(na);
    const FjTheory th(nr, na, r);
    const double A = std::numbers::pi * r * r;
    const double Kn = kn_area(r) * A, Ks = ks_area(r) * A, Kb = kn_area(r) * th.bend, Kt = ks_area(r) * th.twist;
    {
      auto pair = bonded_pair(axis, r, fj_options(nr, na));
      pair.particles.x[1] += eps * axis;
      const auto res = evaluate(pair.bonds, pair.particles).r;
      CHECK((res.f_i - Kn * eps * axis).norm() <= 1e-9 * Kn * eps);
      CHECK(res.t_i.norm() <= 1e-9 * Kn * eps * L);
    }
    {
      auto pair = bonded_pair(axis, r, fj_options(nr, na));
      pair.particles.x[1] += eps * perp;
      const auto res = evaluate(pair.bonds, pair.particles).r;
      CHECK(relerr(res.f_i.dot(perp), Ks * eps) < 1e-9);
      // The shear couple −(d/2) n × F_j, as the parallel bond's (arm and direction tilt by u/L).
      const Vec3 couple = -(0.5 * L) * axis.cross(-Ks * eps * perp);
      CHECK((res.t_j - couple).norm() <= 1e-6 * couple.norm());
    }
    {
      auto pair = bonded_pair(axis, r, fj_options(nr, na));
      const double phi = 1e-6;
      pair.particles.q[0] = turn(-0.5 * phi * perp);
      pair.particles.q[1] = turn(0.5 * phi * perp);
      const auto res = evaluate(pair.bonds, pair.particles).r;
      CHECK((res.t_j + Kb * phi * perp).norm() <= 1e-9 * Kb * phi);
      CHECK((res.t_i - Kb * phi * perp).norm() <= 1e-9 * Kb * phi);
      CHECK(std::abs(res.f_i.dot(axis)) <= 1e-9 * Kn * r * phi);  // Σ A_e η_e = 0: no net normal force
    }
    {
      auto pair = bonded_pair(axis, r, fj_options(nr, na));
      const double psi = 1e-6;
      pair.particles.q[0] = turn(-0.5 * psi * axis);
      pair.particles.q[1] = turn(0.5 * psi * axis);
      const auto res = evaluate(pair.bonds, pair.particles).r;
      CHECK((res.t_j + Kt * psi * axis).norm() <= 1e-9 * Kt * psi);
      CHECK(res.f_i.norm() <= 1e-9 * Ks * r * psi);
    }
  }
}

TEST_CASE("flat joint: a pull breaks every element together at σ_t × the disc's area") {
  const double r = 0.75e-3;
  const double sigma_t = kStrength / kTanPhi, A = std::numbers::pi * r * r;
  for (auto [nr, na] : {std::pair{1, 4}, {2, 4}, {2, 8}}) {
    auto pair = bonded_pair(Vec3::UnitY(), r, fj_options(nr, na));
    const double d_break = sigma_t / kn_area(r);  // σ = k_n δ in every element
    // Just below: intact, at (1 − 1e-6) σ_t A (the 1e-6 margin is 1e-11 m, far above rounding).
    pair.particles.x[1] = Vec3(0, 2 * r + (1 - 1e-6) * d_break, 0);
    auto below = evaluate(pair.bonds, pair.particles);
    CHECK(below.breaks.empty());
    CHECK(relerr(below.r.f_i.y(), (1 - 1e-6) * sigma_t * A) < 1e-9);
    // Just above: every element breaks in tension in this pass and carries nothing.
    pair.particles.x[1] = Vec3(0, 2 * r + (1 + 1e-6) * d_break, 0);
    auto above = evaluate(pair.bonds, pair.particles);
    CHECK(above.breaks.size() == static_cast<std::size_t>(nr * na));
    for (const auto& b : above.breaks) CHECK(b.mode == dem::ElementState::tension);
    CHECK(above.r.f_i.norm() == 0.0);
    CHECK(above.r.released > 0);
    for (auto st : pair.bonds.fj.state) CHECK((st & dem::kElementMode) == 1);
  }
}

TEST_CASE("flat joint: under bending the elements break from the outer fibre inward along the element-sum moment") {
  const double r = 0.75e-3;
  const int nr = 2, na = 4;
  auto pair = bonded_pair(Vec3(0.3, -1, 0.4).normalized(), r, fj_options(nr, na));
  const FjTheory th(nr, na, r);
  const double kn = kn_area(r), sigma_t = kStrength / kTanPhi;
  // Bending about the interface's s-axis ξ: element e opens by g_e = θ η_e with η_e = t_e, and
  // with δ_n held at 0 only the elements with η_e > 0 reach σ_t, at θ_e = σ_t/(k_n η_e). The
  // opposite rotations leave the mid frame (and so shear and twist) at zero.
  const Vec3 xi = s_axis(pair.bonds, pair.particles);
  double eta_min = 1e300, eta_max = 0;
  for (double t : th.t) {
    if (t > 0) eta_min = std::min(eta_min, t), eta_max = std::max(eta_max, t);
  }
  const double theta_last = sigma_t / (kn * eta_min);
  const int steps = 400;
  const double dtheta = 1.3 * theta_last / steps;
  std::vector<double> broke_at(th.t.size(), -1);
  double max_err = 0;
  for (int k = 1; k <= steps; ++k) {
    const double theta = k * dtheta;
    pair.particles.q[0] = turn(-0.5 * theta * xi);
    pair.particles.q[1] = turn(0.5 * theta * xi);
    const auto ev = evaluate(pair.bonds, pair.particles);
    for (const auto& b : ev.breaks) {
      CHECK(b.mode == dem::ElementState::tension);
      broke_at[static_cast<std::size_t>(b.element)] = theta;
    }
    double want = 0;
    for (std::size_t e = 0; e < th.t.size(); ++e) {
      const bool open = th.t[e] > 0 && theta > sigma_t / (kn * th.t[e]);
      if (!open) want -= kn * theta * th.area[e] * th.t[e] * th.t[e];
    }
    // The elements' moments only; rounding of the rotation vector (1e-16) and of the sums.
    max_err = std::max(max_err, std::abs(ev.r.t_j.dot(xi) - want) / std::abs(want));
  }
  CHECK(max_err < 1e-9);
  for (std::size_t e = 0; e < th.t.size(); ++e) {
    CAPTURE(e);
    if (th.t[e] > 0) {
      // Within the step where its σ passes σ_t, outer ring (I = 1) first.
      const double theta_e = sigma_t / (kn * th.t[e]);
      CHECK(broke_at[e] >= theta_e);
      CHECK(broke_at[e] < theta_e + dtheta);
    } else {
      CHECK(broke_at[e] < 0);  // the compressed side never breaks
    }
  }
  CHECK(broke_at[na] < broke_at[0]);  // ring 1 (outer) before ring 0 (inner), same sector
  CHECK(eta_max > eta_min);
}

TEST_CASE("flat joint: bent past the validity of its first-order gaps, the joint cracks through, its compression kept") {
  // Bending as above, on to large rotations: the compressed side's elements never reach σ_t, but
  // the gaps g_e = δ_n + η_e θ drop the R θ²/2 of a finite rotation. Past θ* = √(2σ_t/(k_n R)),
  // where that error passes the tensile break opening σ_t/k_n, the joint is cracked through: every
  // bonded element breaks in tension within the step, its compression kept (no energy released,
  // the moment continuous), and the fully broken joint goes. Without the bound a hinge held to ~2 rad and its break released 11 J
  // in a 1,000-particle UCS scene that had stored 1 J (docs/theory.md "Flat joint").
  const double r = 0.75e-3;
  const int nr = 2, na = 4;
  auto pair = bonded_pair(Vec3(0.3, -1, 0.4).normalized(), r, fj_options(nr, na));
  const FjTheory th(nr, na, r);
  const double kn = kn_area(r), sigma_t = kStrength / kTanPhi;
  const double theta_star = std::sqrt(2 * sigma_t / (kn * r));
  double eta_min = 1e300, compressed = 0;  // Σ A η² of the compressed side
  for (std::size_t e = 0; e < th.t.size(); ++e) {
    if (th.t[e] > 0) eta_min = std::min(eta_min, th.t[e]);
    if (th.t[e] < 0) compressed += th.area[e] * th.t[e] * th.t[e];
  }
  const double theta_tension = sigma_t / (kn * eta_min);  // the tension side is open from here
  REQUIRE(theta_star > 2 * theta_tension);                 // so the two stages are apart
  const Vec3 xi = s_axis(pair.bonds, pair.particles);
  const int steps = 601;  // θ* falls inside a step, not on its end
  const double dtheta = 1.5 * theta_star / steps;
  std::vector<double> broke_at(th.t.size(), -1);
  double released = 0, max_err = 0, spent_at = -1;
  for (int k = 1; k <= steps; ++k) {
    const double theta = k * dtheta;
    pair.particles.q[0] = turn(-0.5 * theta * xi);
    pair.particles.q[1] = turn(0.5 * theta * xi);
    const auto ev = evaluate(pair.bonds, pair.particles);
    if (ev.r.spent && spent_at < 0) spent_at = theta;
    for (const auto& b : ev.breaks) {
      CHECK(b.mode == dem::ElementState::tension);
      broke_at[static_cast<std::size_t>(b.element)] = theta;
      if (th.t[static_cast<std::size_t>(b.element)] < 0) released += b.energy;
    }
    // Only the compressed side carries, bonded before θ* and broken but closed after it.
    if (theta > theta_tension + dtheta) {
      max_err = std::max(max_err, relerr(ev.r.t_j.dot(xi), -kn * theta * compressed));
    }
  }
  for (std::size_t e = 0; e < th.t.size(); ++e) {
    CAPTURE(e);
    if (th.t[e] < 0) {  // compressed: cracked through at θ*, within the step
      CHECK(broke_at[e] >= theta_star);
      CHECK(broke_at[e] < theta_star + dtheta);
    }
  }
  CHECK(released == 0.0);  // pure bending: no shear, and the compression is kept
  CHECK(max_err < 1e-9);   // the moment does not jump at θ* (the kernel's own forces)
  // Fully broken and bent past θ*, the joint goes (the scene makes the pair a sphere contact):
  // in the pass that cracked it through.
  CHECK(spent_at >= theta_star);
  CHECK(spent_at < theta_star + dtheta);
}

TEST_CASE("flat joint: broken elements under a normal load slide at μ F_n and book μ F_n × slip as friction") {
  const double r = 0.75e-3, L = 2 * r;
  const Vec3 axis = Vec3::UnitX(), perp = Vec3::UnitZ();
  auto pair = bonded_pair(axis, r, fj_options(2, 4));
  const double A = std::numbers::pi * r * r, Kn = kn_area(r) * A, Ks = ks_area(r) * A;
  const double d_break = kStrength / kTanPhi / kn_area(r);
  pair.particles.x[1] = (L + 1.01 * d_break) * axis;  // break every element
  REQUIRE(evaluate(pair.bonds, pair.particles).breaks.size() == 8);
  // Press back: a normal load N = k_n π R² d₀, the elements closed with no shear stored.
  const double d0 = 1e-3 * d_break;
  const double N = Kn * d0, mu = kFriction;
  const double u_lim = mu * N / Ks;
  const int steps = 300;
  const double du = 3 * u_lim / steps;
  double friction = 0;
  for (int k = 0; k <= steps; ++k) {
    const double u = k * du;
    pair.particles.x[1] = (L - d0) * axis + u * perp;
    const auto ev = evaluate(pair.bonds, pair.particles).r;
    friction += ev.friction;
    // Second order in u/L: the normal extension changes by u²/2L ≤ 9.3 d₀²/L... of d₀ (< 1e-4)
    // and the axis tilts by u/L (< 1e-4): 1e-3 relative.
    CHECK(relerr(ev.f_i.dot(axis), -N) < 1e-3);
    if (u > 0) CHECK(relerr(ev.f_i.dot(perp), std::min(Ks * u, mu * N)) < 1e-3);
  }
  CHECK(relerr(friction, mu * N * (3 * u_lim - u_lim)) < 1e-3);
  // Unloading the shear (back to u = 0): the elements slide back at −μN, again booked.
  pair.particles.x[1] = (L - d0) * axis;
  const auto back = evaluate(pair.bonds, pair.particles).r;
  CHECK(relerr(back.f_i.dot(perp), -mu * N) < 1e-3);
}

TEST_CASE("flat joint: fj_slit_fraction installs that share of joints slit, by a hash of the pair") {
  // Binomial: over 10⁵ pairs the share is within 5 sd (0.0072 at 0.3) of the fraction.
  for (const double f : {0.0, 0.05, 0.3, 0.7}) {
    CAPTURE(f);
    int slit = 0, n = 0;
    for (std::uint32_t i = 0; i < 400; ++i) {
      for (std::uint32_t j = i + 1; j < i + 251; ++j, ++n) slit += dem::slit_joint(i, j, f, 7) ? 1 : 0;
    }
    const double share = static_cast<double>(slit) / n;
    CHECK(std::abs(share - f) <= 5 * std::sqrt(f * (1 - f) / n) + 1e-12);
  }
  // Nested in the fraction (a slit joint at 0.3 is slit at 0.5) and changed by the seed.
  int moved = 0;
  for (std::uint32_t j = 1; j < 2000; ++j) {
    if (dem::slit_joint(0, j, 0.3, 7)) CHECK(dem::slit_joint(0, j, 0.5, 7));
    moved += dem::slit_joint(0, j, 0.3, 7) != dem::slit_joint(0, j, 0.3, 8) ? 1 : 0;
  }
  CHECK(moved > 600);  // 2 × 0.3 × 0.7 × 1999 ≈ 840 expected for independent draws
}

TEST_CASE("flat joint: a slit joint carries compression and friction, no tension, and stays while open") {
  const double r = 0.75e-3, L = 2 * r;
  const Vec3 axis = Vec3::UnitX(), perp = Vec3::UnitZ();
  auto options = fj_options(2, 4);
  options.flat_joint.slit_fraction = 0.5;
  while (!dem::slit_joint(0, 1, 0.5, options.flat_joint.slit_seed)) ++options.flat_joint.slit_seed;
  auto pair = bonded_pair(axis, r, options);
  REQUIRE(pair.bonds.fj.slit_joints == 1);
  CHECK(pair.bonds.fj.broken_elements[0] == 8);
  const double A = std::numbers::pi * r * r, Kn = kn_area(r) * A, Ks = ks_area(r) * A;
  // Pulled by ten times the intact joint's break opening: no force, no break, not deleted.
  const double d_break = kStrength / kTanPhi / kn_area(r);
  pair.particles.x[1] = (L + 10 * d_break) * axis;
  auto ev = evaluate(pair.bonds, pair.particles);
  CHECK(ev.breaks.empty());
  CHECK(ev.r.f_i.norm() == 0.0);
  CHECK_FALSE(ev.r.spent);
  // Pressed: the intact normal stiffness k_n πR²; sheared: it slides at μ F_n.
  const double d0 = 1e-3 * d_break, N = Kn * d0;
  pair.particles.x[1] = (L - d0) * axis;
  ev = evaluate(pair.bonds, pair.particles);
  CHECK(relerr(ev.r.f_i.dot(axis), -N) < 1e-9);
  const double u = 3 * kFriction * N / Ks;
  pair.particles.x[1] = (L - d0) * axis + u * perp;
  ev = evaluate(pair.bonds, pair.particles);
  CHECK(relerr(ev.r.f_i.dot(perp), kFriction * N) < 1e-3);  // second order in u/L as above
  CHECK(ev.r.friction > 0);
  // Its faces 2R apart: deleted, as any joint.
  pair.particles.x[1] = (L + 2.01 * r) * axis;
  CHECK(evaluate(pair.bonds, pair.particles).r.spent);
  // make_bonds refuses a fraction outside [0, 1).
  options.flat_joint.slit_fraction = 1.0;
  CHECK_THROWS_AS(bonded_pair(axis, r, options), std::invalid_argument);
}

TEST_CASE("flat joint: a gapped joint carries nothing until its gap g_o closes, then compression and friction") {
  const double r = 0.75e-3, L = 2 * r, ratio = 0.02;
  const Vec3 axis = Vec3::UnitX(), perp = Vec3::UnitZ();
  auto options = fj_options(2, 4);
  options.flat_joint.gapped_fraction = 0.5;
  options.flat_joint.gap_ratio = ratio;
  while (!(dem::joint_draw(0, 1, options.flat_joint.slit_seed) < 0.5)) ++options.flat_joint.slit_seed;
  auto pair = bonded_pair(axis, r, options);
  REQUIRE(pair.bonds.fj.gapped_joints == 1);
  CHECK(pair.bonds.fj.slit_joints == 0);
  CHECK(pair.bonds.fj.broken_elements[0] == 8);
  const double g0 = ratio * r;  // R = min(r1, r2) = r
  CHECK(pair.bonds.fj.constants[0].gap0 == g0);
  const double A = std::numbers::pi * r * r, Kn = kn_area(r) * A, Ks = ks_area(r) * A;
  // Pressed by half its gap: still open, no force, not deleted.
  pair.particles.x[1] = (L - 0.5 * g0) * axis;
  auto ev = evaluate(pair.bonds, pair.particles);
  CHECK(ev.r.f_i.norm() == 0.0);
  CHECK_FALSE(ev.r.spent);
  // Pressed by g_o + d: the intact normal stiffness on d alone, and the energy ½ K_n d².
  const double d = 1e-3 * g0, N = Kn * d;  // small: the shear below opens the gap by u²/2L, second order
  pair.particles.x[1] = (L - g0 - d) * axis;
  ev = evaluate(pair.bonds, pair.particles);
  CHECK(relerr(ev.r.f_i.dot(axis), -N) < 1e-9);
  CHECK(ev.breaks.empty());
  const auto& c = pair.bonds.constants[0];
  const auto& fj = pair.bonds.fj;
  const double energy = dem::flat_joint_energy<true>(c, fj.constants[0], fj.layout, pair.particles.x[0], pair.particles.x[1],
                                                     pair.particles.q[0], pair.particles.q[1], fj.state.data(), fj.slip.data());
  CHECK(relerr(energy, 0.5 * Kn * d * d) < 1e-9);
  // Sheared while closed: slides at μ F_n.
  pair.particles.x[1] = (L - g0 - d) * axis + (3 * kFriction * N / Ks) * perp;
  ev = evaluate(pair.bonds, pair.particles);
  CHECK(relerr(ev.r.f_i.dot(perp), kFriction * N) < 1e-3);
}

TEST_CASE("flat joint: a slit joint pulled apart goes without counting as a broken bond, a bonded one counts once") {
  // A slit joint was never bonded: its going is not damage (n_broken, the damage ratio and the
  // break log leave it out), while an intact joint pulled apart logs its 8 element breaks and
  // counts as one broken bond.
  for (const bool slit : {true, false}) {
    CAPTURE(slit);
    const double r = 0.75e-3;
    auto options = fj_options(2, 4);
    if (slit) {
      options.flat_joint.slit_fraction = 0.5;
      while (!dem::slit_joint(0, 1, 0.5, options.flat_joint.slit_seed)) ++options.flat_joint.slit_seed;
    }
    auto pair = bonded_pair(Vec3::UnitX(), r, options);
    REQUIRE(pair.bonds.fj.slit_joints == (slit ? 1U : 0U));
    dem::Simulation sim(pair.particles, pair.bonds, bonded_only());
    // Apart at 40 m/s: the kinetic energy m v² is several times the intact joint's at its break, (σ_t A)²/2K_n.
    sim.particles().v[1] = Vec3(20.0, 0.0, 0.0);
    sim.particles().v[0] = -sim.particles().v[1];
    sim.start();
    for (int k = 0; k < 100000 && sim.bonds().broken[0] == 0; ++k) sim.run(10);
    CAPTURE(sim.breaks().size());
    CAPTURE((sim.particles().x[1] - sim.particles().x[0]).norm() / r);
    CAPTURE(sim.time());
    REQUIRE(sim.bonds().broken[0] != 0);
    CHECK(sim.bonds().n_broken == (slit ? 0U : 1U));
    CHECK(sim.breaks().size() == (slit ? 0U : 8U));
  }
}

TEST_CASE("flat joint: a rigid rotation of the pair gives no force, and rotates a damaged joint's forces") {
  const double r = 0.75e-3;
  const Vec3 axis = Vec3(1, 2, -0.5).normalized();
  const Vec3 perp = axis.cross(Vec3::UnitZ()).normalized();
  const Quat Q = turn(0.5 * std::numbers::pi * Vec3(0.2, -1, 0.7).normalized());  // 90° about an arbitrary axis
  const double A = std::numbers::pi * r * r, Kn = kn_area(r) * A;
  SUBCASE("intact, undeformed") {
    auto pair = bonded_pair(axis, r, fj_options(2, 4));
    const Vec3 mid = 0.5 * (pair.particles.x[0] + pair.particles.x[1]);
    for (int k = 0; k < 2; ++k) {
      pair.particles.x[k] = mid + Q * (pair.particles.x[k] - mid);
      pair.particles.q[k] = Q * pair.particles.q[k];
    }
    const auto res = evaluate(pair.bonds, pair.particles).r;
    // Rounding of 1e-3 m coordinates (1e-19 m) against a force scale of k_n A × 1 μm.
    CHECK(res.f_i.norm() <= 1e-12 * Kn * 1e-6);
    CHECK(res.t_i.norm() <= 1e-12 * Kn * 1e-6 * r);
  }
  SUBCASE("damaged: bent past the outer elements' strength, sheared and compressed") {
    auto pair = bonded_pair(axis, r, fj_options(2, 4));
    const double theta = 1.5 * (kStrength / kTanPhi) / (kn_area(r) * 0.5 * r);  // breaks the outer tension side
    pair.particles.q[0] = turn(-0.5 * theta * perp);
    pair.particles.q[1] = turn(0.5 * theta * perp);
    pair.particles.x[1] += -2e-7 * axis + 3e-8 * perp;
    const auto first = evaluate(pair.bonds, pair.particles);
    REQUIRE(!first.breaks.empty());
    const auto before = evaluate<false>(pair.bonds, pair.particles).r;
    const auto state = pair.bonds.fj.state;
    const auto slip = pair.bonds.fj.slip;
    for (int k = 0; k < 2; ++k) {
      pair.particles.x[k] = Q * pair.particles.x[k];
      pair.particles.q[k] = Q * pair.particles.q[k];
    }
    const auto after = evaluate(pair.bonds, pair.particles).r;
    CHECK(pair.bonds.fj.state == state);
    CHECK((after.f_i - Q * before.f_i).norm() <= 1e-9 * before.f_i.norm());
    CHECK((after.t_i - Q * before.t_i).norm() <= 1e-9 * before.t_i.norm());
    CHECK((after.t_j - Q * before.t_j).norm() <= 1e-9 * before.t_j.norm());
    for (std::size_t k = 0; k < slip.size(); ++k) CHECK(std::abs(pair.bonds.fj.slip[k] - slip[k]) <= 1e-12 * r);
  }
}

TEST_CASE("flat joint: the stable step covers the joint's stiffness, intact and damaged") {
  // ω_max of the linearised pair from a finite-difference stiffness matrix of the kernel (12 dof:
  // positions and small world-frame rotations), against the scene's Gershgorin limit 2/ω ≥ Δt_crit.
  const double r = 0.75e-3;
  for (bool damaged : {false, true}) {
    CAPTURE(damaged);
    auto pair = bonded_pair(Vec3(1, 0.3, -0.2).normalized(), r, fj_options(2, 4));
    if (damaged) {
      // Break the elements on one side (bending about the s-axis), then return to rest.
      const Vec3 xi = s_axis(pair.bonds, pair.particles);
      const double theta = 1.2 * (kStrength / kTanPhi) / (kn_area(r) * 0.45 * r);
      pair.particles.q[0] = turn(-0.5 * theta * xi);
      pair.particles.q[1] = turn(0.5 * theta * xi);
      REQUIRE(!evaluate(pair.bonds, pair.particles).breaks.empty());
      pair.particles.q[0] = pair.particles.q[1] = Quat::Identity();
      pair.particles.x[1] += -1e-9 * pair.bonds.constants[0].ref;  // closed, so the broken elements carry load
    }
    const auto p0 = pair.particles;
    Eigen::Matrix<double, 12, 12> K;
    const auto generalized = [&](const dem::Particles& p) {
      const auto res = evaluate<false>(pair.bonds, p).r;
      Eigen::Matrix<double, 12, 1> g;
      g << res.f_i, -res.f_i, res.t_i, res.t_j;
      return g;
    };
    const double hx = 1e-10, hq = 1e-10 / r;
    for (int d = 0; d < 12; ++d) {
      auto plus = p0, minus = p0;
      const int part = (d % 6) / 3, comp = d % 3;
      Vec3 e = Vec3::Zero();
      e[comp] = 1;
      if (d < 6) {
        plus.x[part] += hx * e;
        minus.x[part] -= hx * e;
      } else {
        plus.q[part] = turn(hq * e) * p0.q[part];
        minus.q[part] = turn(-hq * e) * p0.q[part];
      }
      // Columns (x_i, x_j, φ_i, φ_j) as the rows of generalized() (f_i, f_j, t_i, t_j).
      K.col(d) = -(generalized(plus) - generalized(minus)) / (2 * (d < 6 ? hx : hq));
    }
    Eigen::Matrix<double, 12, 1> m;
    const double mass = pair.particles.mass[0], inertia = pair.particles.inertia[0];
    for (int d = 0; d < 12; ++d) m[d] = d < 6 ? mass : inertia;
    Eigen::Matrix<double, 12, 12> S;
    for (int a = 0; a < 12; ++a) {
      for (int b = 0; b < 12; ++b) S(a, b) = K(a, b) / std::sqrt(m[a] * m[b]);
    }
    const Eigen::Matrix<double, 12, 12> sym = 0.5 * (S + S.transpose());
    const double lambda_max = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>>(sym).eigenvalues().maxCoeff();
    dem::Simulation sim(pair.particles, pair.bonds, bonded_only());
    // The finite differences are exact for the linear law to ~1e-6 (rounding over h).
    CHECK(sim.critical_time_step() <= 2.0 / std::sqrt(lambda_max) * (1 + 1e-6));
  }
}

TEST_CASE("flat joint: the energy balance closes over loading-unloading cycles that break and slide elements") {
  const double r = 0.75e-3;
  const Vec3 axis = Vec3::UnitX();
  auto pair = bonded_pair(axis, r, fj_options(2, 4));
  auto opts = bonded_only();
  dem::Simulation sim(pair.particles, pair.bonds, opts);
  // Opposite spins bend the joint past its outer elements' strength; a push and a shear velocity
  // close and slide the broken ones. The pair then vibrates freely.
  sim.particles().v[1] = Vec3(-0.3, 0.4, 0.1);
  sim.particles().v[0] = -sim.particles().v[1];
  sim.particles().w[1] = 1.5e4 * Vec3(0, 0.6, 0.8);
  sim.particles().w[0] = -sim.particles().w[1];
  // ω_max Δt ≤ 0.004 (Δt_crit = 2/ω_max bounds it). Leapfrog's energy error is bounded by
  // (ω_max Δt)²/8 = 2e-6 of the energy in motion. An element breaking between two steps takes its
  // force out for the whole last step: the work F_e Δg ≤ 2 E_e ġΔt/g of its energy E_e is missed,
  // and at the break ġ/g = ω √((A/g)² − 1) ≤ 2ω for oscillations of amplitude A ≤ √5 g: at most
  // 4 ω_max Δt = 1.6 % of the energy released. A slip step's return mapping misses
  // ½(Δslip)² k_s A, second order.
  const double omega_dt = 0.004;
  sim.set_time_step(0.5 * omega_dt * sim.critical_time_step());
  sim.start();
  const double e0 = sim.energy().kinetic;
  sim.run(50000);
  const auto e = sim.energy();
  CAPTURE(e.kinetic);
  CAPTURE(e.bonds);
  CAPTURE(e.broken);
  CAPTURE(e.friction);
  CAPTURE(e.residual);
  CHECK(!sim.breaks().empty());
  CHECK(e.broken > 0);
  CHECK(e.friction > 0);
  CHECK(std::abs(e.residual) < omega_dt * omega_dt / 8 * e0 + 4 * omega_dt * e.broken);
  // Each logged element break names its mode by its largest term (tension 0, shear 1).
  for (const auto& b : sim.breaks()) CHECK((b.terms[0] >= 1.0 || b.terms[1] >= 1.0));
}

namespace {

/// 400 particles on a jittered line, each joined by a flat joint to the next three (1,197 joints:
/// 149 full packs and a partial one), displaced and rotated at random over five decades of
/// amplitude, up to past their elements' strength: most joints far from breaking, some near, some
/// breaking elements.
struct FjChain {
  dem::Particles p;
  dem::BondSet bonds;
};
FjChain fj_chain(int radial, int angular, double phi_b_deg, unsigned seed) {
  std::mt19937_64 rng(seed);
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
  auto o = fj_options(radial, angular);
  o.flat_joint.friction_angle_deg = phi_b_deg;
  FjChain c{spheres(x, radii), {}};
  c.bonds = dem::make_bonds(c.p, pairs, o);
  for (std::size_t k = 0; k < c.p.size(); ++k) {
    const double amp = std::pow(10.0, -7.0 + 5.5 * (0.5 + 0.5 * u(rng)));  // 1e-7 .. 3e-2 of r
    c.p.x[k] += amp * r * Vec3(u(rng), u(rng), u(rng));
    c.p.q[k] = dem::quaternion_from_rotation_vector(2.0 * amp * Vec3(u(rng), u(rng), u(rng))) * c.p.q[k];
  }
  return c;
}

/// One pass of flat_joint_share over the chain's joints on `state` (its element state is updated),
/// split as Simulation::flat_joint_pass splits it over T threads (pair_shares.hpp), the threads
/// run one after another, the last first, each phase for all threads before the next: each may
/// only add its own particles' terms. Returns f and t and, in bond order, the break events.
struct PassOut {
  std::vector<Vec3> f, t;
  std::vector<dem::BreakEvent> events;
};
PassOut pass_in_shares(const FjChain& c, dem::BondSet& state, int T, bool fast, dem::BondIsa isa) {
  const std::size_t m = state.size(), n = c.p.size();
  const dem::FlatJointPacks fp = dem::pack_flat_joints(state);
  // As the scene flags them: a joint with an element not bonded runs the damaged joints' batch.
  std::vector<std::uint8_t> flags(m, 0);
  for (std::size_t k = 0; k < m; ++k) {
    if (state.fj.broken_elements[k] != 0U) flags[k] = dem::kJointDamaged;
  }
  std::vector<dem::FlatJointTerms> outbox(m);
  std::vector<dem::FlatJointLog> logs(static_cast<std::size_t>(T));
  dem::PairShares shares;
  const auto* bc = state.constants.data();
  shares.plan(m, n, T, 0, [bc](std::size_t k) { return bc[k].i; }, [bc](std::size_t k) { return bc[k].j; });
  std::vector<std::vector<std::uint32_t>> outgoing(static_cast<std::size_t>(T));
  PassOut out{std::vector<Vec3>(n, Vec3::Zero()), std::vector<Vec3>(n, Vec3::Zero()), {}};
  for (const auto phase : {dem::FlatJointPhase::outgoing, dem::FlatJointPhase::own}) {
    for (int t = T - 1; t >= 0; --t) {
      const auto ut = static_cast<std::size_t>(t);
      dem::FlatJointLoop l{&fp, bc, &state.fj, flags.data(), outbox.data(), c.p.x.data(), c.p.q.data(),
                           shares.pair_begin(t), shares.pair_end(t)};
      if (T > 1) {
        l.j_end = shares.end(t);
        l.incoming = shares.incoming(t).data();
        l.n_incoming = shares.incoming(t).size();
        outgoing[ut].clear();
        for (std::size_t k = l.begin; k < l.end; ++k) {
          if (bc[k].j >= l.j_end) outgoing[ut].push_back(static_cast<std::uint32_t>(k));
        }
        l.outgoing = outgoing[ut].data();
        l.n_outgoing = outgoing[ut].size();
      }
      l.log = &logs[ut];
      l.fast = fast;
      dem::flat_joint_share<true>(l, out.f.data(), out.t.data(), phase, isa);
    }
  }
  for (const auto& log : logs) {
    for (const auto& e : log.events) out.events.insert(out.events.end(), e.begin(), e.end());
    CHECK(log.fault.bond == dem::FlatJointFault{}.bond);
  }
  // A joint's events are contiguous and in element order: a stable sort by bond is bond order.
  std::stable_sort(out.events.begin(), out.events.end(),
                   [](const dem::BreakEvent& a, const dem::BreakEvent& b) { return a.bond < b.bond; });
  return out;
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}
bool same_events(const std::vector<dem::BreakEvent>& a, const std::vector<dem::BreakEvent>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const auto &x = a[k], &y = b[k];
    if (std::memcmp(&x.time, &y.time, sizeof x.time) != 0 || x.bond != y.bond ||
        std::memcmp(x.position.data(), y.position.data(), sizeof(Vec3)) != 0 ||
        std::memcmp(x.terms.data(), y.terms.data(), sizeof x.terms) != 0 ||
        std::memcmp(&x.energy, &y.energy, sizeof x.energy) != 0) {
      return false;
    }
  }
  return true;
}
bool same_state(const dem::FlatJoints& a, const dem::FlatJoints& b) {
  return a.state == b.state && a.broken_elements == b.broken_elements && a.slip.size() == b.slip.size() &&
         std::memcmp(a.slip.data(), b.slip.data(), a.slip.size() * sizeof(double)) == 0;
}

// The pass from `start` split over 2, 3, 5 and 7 shares gives one share's terms, state and events
// bitwise.
void check_split_is_one(const FjChain& c, const dem::BondSet& start, const PassOut& one, const dem::BondSet& one_state,
                        bool fast, dem::BondIsa isa) {
  for (const int T : {2, 3, 5, 7}) {
    CAPTURE(T);
    dem::BondSet state = start;
    const PassOut split = pass_in_shares(c, state, T, fast, isa);
    CHECK(same_bits(split.f, one.f));
    CHECK(same_bits(split.t, one.t));
    CHECK(same_state(state.fj, one_state.fj));
    CHECK(same_events(split.events, one.events));
  }
}

// The AVX-512 build forms the AVX2 + FMA build's operations per lane: the same bits (by_isa: the
// base, FMA and AVX-512 passes, as many as the host runs).
void check_avx512_is_fma(const std::vector<PassOut>& by_isa) {
  if (by_isa.size() != 3) return;
  CHECK(same_bits(by_isa[1].f, by_isa[2].f));
  CHECK(same_bits(by_isa[1].t, by_isa[2].t));
  CHECK(same_events(by_isa[1].events, by_isa[2].events));
}

}  // namespace

namespace {

dem::Packing fj_packing() {
  dem::PackingSpec spec;
  spec.particles = 400;
  spec.porosity = 0.45;
  spec.seed = 3;
  auto packing = dem::generate_packing(spec);
  dem::reorder_for_locality(packing);
  return packing;
}

dem::Simulation fj_ucs_scene(const dem::Packing& packing, int threads, double strain_rate = 10.0, bool fast = true,
                             bool compaction = true) {
  auto p = spheres(packing.centre, packing.radius);
  std::vector<double> alpha(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) alpha[i] = 0.7 + 0.6 * std::fmod(0.618034 * static_cast<double>(i), 1.0);
  p.set_material(alpha, alpha, alpha, kYoung, kStrength, kFriction);
  auto bonds = dem::make_bonds(p, packing.bonds, fj_options(2, 4));
  dem::SceneOptions o;
  o.platens.enabled = true;
  o.platens.strain_rate = strain_rate;
  o.damping = {dem::DampingType::viscous, 0.01};
  o.threads = threads;
  o.flat_joint_fast_path = fast;
  o.flat_joint_compaction = compaction;
  dem::Simulation sim(std::move(p), std::move(bonds), o);
  sim.set_time_step(0.5 * sim.critical_time_step());
  return sim;
}

}  // namespace

TEST_CASE("flat joint: a failing UCS scene is bitwise the same with 1, 2 and 3 threads, its break log and energies included") {
  // The fast path and the element loop both (the element loop alone: to 1 % broken, it is slower).
  const auto packing = fj_packing();
  for (const bool fast : {true, false}) {
    CAPTURE(fast);
    auto one = fj_ucs_scene(packing, 1, 10.0, fast);
    auto two = fj_ucs_scene(packing, 2, 10.0, fast);
    auto three = fj_ucs_scene(packing, 3, 10.0, fast);
    const std::size_t elements = one.bonds().size() * one.bonds().fj.elements();
    while (one.breaks().size() < elements / (fast ? 50 : 100) &&
           one.boundary<dem::Platens>().state().strain() < 0.05) {
      one.run(200);
      two.run(200);
      three.run(200);
    }
    REQUIRE(one.breaks().size() >= elements / (fast ? 50 : 100));
    const auto& a = one.particles();
    const auto ea = one.energy();
    for (const auto* other : {&two, &three}) {
      CHECK(same_events(one.breaks(), other->breaks()));
      CHECK(one.bonds().broken == other->bonds().broken);
      const auto eb = other->energy();
      CHECK(std::memcmp(&ea.broken, &eb.broken, sizeof ea.broken) == 0);
      CHECK(std::memcmp(&ea.friction, &eb.friction, sizeof ea.friction) == 0);
      const auto& b = other->particles();
      CHECK(std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(Vec3)) == 0);
      CHECK(std::memcmp(a.v.data(), b.v.data(), a.v.size() * sizeof(Vec3)) == 0);
      CHECK(std::memcmp(a.w.data(), b.w.data(), a.w.size() * sizeof(Vec3)) == 0);
      CHECK(one.bonds().fj.state == other->bonds().fj.state);
      CHECK(std::memcmp(one.bonds().fj.slip.data(), other->bonds().fj.slip.data(),
                        one.bonds().fj.slip.size() * sizeof(double)) == 0);
    }
  }
}

TEST_CASE("flat joint: compacting gone joints out of the pass changes no bit, on 1 and 2 threads") {
  // The pass visits slots, the joints not yet gone in bond order (flat_joint_packs.hpp): every
  // particle receives its terms in the same order as when gone joints stay in the packs, skipped.
  const auto packing = fj_packing();
  for (const int threads : {1, 2}) {
    CAPTURE(threads);
    auto kept = fj_ucs_scene(packing, threads, 20.0, true, false);
    auto compacted = fj_ucs_scene(packing, threads, 20.0, true, true);
    const std::size_t joints = kept.bonds().size();
    // Past the peak: some joints have gone, and been compacted out (at 1/128 of the slots).
    while (compacted.flat_joint_slots() + joints / 20 > joints &&
           compacted.boundary<dem::Platens>().state().strain() < 0.05) {
      kept.run(200);
      compacted.run(200);
    }
    REQUIRE(compacted.flat_joint_slots() + joints / 20 <= joints);
    CHECK(kept.flat_joint_slots() == joints);
    // Every joint gone (none was never bonded here) is out but for fewer than the next compaction's
    // due: 8, or 1/128 of the slots.
    const std::size_t standing = joints - kept.bonds().n_broken;
    CHECK(compacted.flat_joint_slots() >= standing);
    CHECK(compacted.flat_joint_slots() - standing < std::max<std::size_t>(8, compacted.flat_joint_slots() / 128));
    CHECK(same_events(kept.breaks(), compacted.breaks()));
    CHECK(kept.bonds().broken == compacted.bonds().broken);
    const auto ea = kept.energy(), eb = compacted.energy();
    CHECK(std::memcmp(&ea.broken, &eb.broken, sizeof ea.broken) == 0);
    CHECK(std::memcmp(&ea.friction, &eb.friction, sizeof ea.friction) == 0);
    const auto &a = kept.particles(), &b = compacted.particles();
    CHECK(std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(Vec3)) == 0);
    CHECK(std::memcmp(a.v.data(), b.v.data(), a.v.size() * sizeof(Vec3)) == 0);
    CHECK(std::memcmp(a.w.data(), b.w.data(), a.w.size() * sizeof(Vec3)) == 0);
    CHECK(kept.bonds().fj.state == compacted.bonds().fj.state);
    CHECK(std::memcmp(kept.bonds().fj.slip.data(), compacted.bonds().fj.slip.data(),
                      kept.bonds().fj.slip.size() * sizeof(double)) == 0);
  }
}

TEST_CASE("flat joint: platen work equals stored + kinetic + dissipated energy through failure") {
  const auto packing = fj_packing();
  auto sim = fj_ucs_scene(packing, 1);
  double peak = 0;
  while (sim.boundary<dem::Platens>().state().strain() < 0.03) {
    sim.run(100);
    peak = std::max(peak, sim.boundary<dem::Platens>().state().stress());
    if (sim.boundary<dem::Platens>().state().stress() < 0.5 * peak) break;
  }
  const auto e = sim.energy();
  CAPTURE(e.platen_work);
  CAPTURE(e.bonds);
  CAPTURE(e.broken);
  CAPTURE(e.friction);
  REQUIRE(sim.breaks().size() > sim.bonds().size() / 10);
  CHECK(e.broken > 0);
  CHECK(e.friction > 0);
  // The parallel bond's bound (dem_scene_test.cpp): first-order terms of the rotation coupling,
  // the breaks and the slip return mapping leave a residual of order 1e-3 of the work.
  // The parallel bond's bound (first-order terms of the rotation coupling and the breaks, of order
  // 1e-3), plus a damaged joint's own first-order term: its bending is measured by the rotation
  // vector θ of q_j q_i*, whose rate differs from the relative angular velocity ω by ½ θ × ω + O(θ²);
  // an intact (isotropic) interface's moment is parallel to θ_b and does no work on that term, a
  // damaged one's is not: at most |θ_b|/2 of its bending work, with |θ_b| the largest of the
  // damaged joints still standing.
  const auto& p = sim.particles();
  const auto& bonds = sim.bonds();
  double theta_b = 0;
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    if (bonds.broken[k] != 0U || bonds.fj.broken_elements[k] == 0) continue;
    const auto& c = bonds.constants[k];
    theta_b = std::max(theta_b, dem::bond_strain<true>(c, p.x[c.i], p.x[c.j], p.q[c.i], p.q[c.j]).bend.norm());
  }
  CAPTURE(theta_b);
  CAPTURE(e.relative_residual);
  CHECK(e.relative_residual < 5e-3 + 0.5 * theta_b);
}

TEST_CASE("flat joint: a field scales the joint's stiffness, strength and friction as the paper's rule E = αĒ, c = αc̄") {
  const double r = 0.75e-3;
  auto ref = bonded_pair(Vec3::UnitX(), r, fj_options(2, 4));
  const double alpha = 1.37;
  auto p = spheres({Vec3::Zero(), 2 * r * Vec3::UnitX()}, {r, r});
  p.set_material({alpha, alpha}, {alpha, alpha}, {alpha, alpha}, kYoung, kStrength, kFriction);
  auto scaled = dem::make_bonds(p, {{0, 1}}, fj_options(2, 4));
  const auto& a = ref.bonds.fj.constants[0];
  const auto& b = scaled.fj.constants[0];
  CHECK(relerr(b.kn, alpha * a.kn) < 1e-15);
  CHECK(relerr(b.ks, alpha * a.ks) < 1e-15);
  CHECK(relerr(b.cohesion, alpha * a.cohesion) < 1e-15);
  CHECK(relerr(b.tensile, alpha * a.tensile) < 1e-15);
  CHECK(relerr(b.mu, alpha * a.mu) < 1e-15);
  CHECK(relerr(scaled.constants[0].kn, alpha * ref.bonds.constants[0].kn) < 1e-15);
  // The pull strength scales too: intact at 0.999 α σ_t A, every element broken at 1.001 α σ_t A.
  const double d_break = a.tensile / a.kn;  // σ_t/k_n is α-free
  p.x[1] = Vec3(2 * r + 0.999 * d_break, 0, 0);
  auto below = evaluate(scaled, p);
  CHECK(below.breaks.empty());
  CHECK(relerr(below.r.f_i.x(), 0.999 * alpha * a.tensile * std::numbers::pi * r * r) < 1e-9);
  p.x[1] = Vec3(2 * r + 1.001 * d_break, 0, 0);
  CHECK(evaluate(scaled, p).breaks.size() == 8);
}

TEST_CASE("flat joint: dem.ucs takes bond_model and the fj_ keys and a bad value is an input error at its path") {
  const auto dir = fresh_dir("flat-joint-json");
  nlohmann::json model = {{"type", "dem.ucs"}, {"particles", 400}, {"porosity", 0.45}, {"bond_model", "flat_joint"},
                          {"fj_elements_radial", 1}, {"fj_elements_angular", 4}, {"fj_friction_angle", 20.0},
                          {"fj_slit_fraction", 0.2}, {"cache_dir", (dir / "cache").string()}};
  const auto s = model_study("fj", model, dir / "ok");
  CHECK_NOTHROW(rdea::uq::build_study(s, app_registry()));
  const std::vector<std::pair<std::string, nlohmann::json>> bad = {
      {"bond_model", "flat"}, {"fj_elements_angular", 2}, {"fj_friction_angle", 90.0}, {"fj_radius_multiplier", 0.0},
      {"fj_slit_fraction", 1.0}, {"fj_slit_fraction", -0.1}, {"fj_gapped_fraction", 0.8}, {"fj_gap_ratio", 0.0}};
  for (const auto& entry : bad) {
    const std::string& key = entry.first;  // not a binding: CAPTURE's lambda takes it (clang)
    CAPTURE(key);
    auto m = model;
    m[key] = entry.second;
    try {
      rdea::uq::build_study(model_study("fj", m, dir / "bad"), app_registry());
      FAIL("expected an InputError");
    } catch (const rdea::uq::InputError& e) {
      REQUIRE(!e.issues().empty());
      CHECK(e.issues()[0].path == "/model/" + key);
    }
  }
  // The other law's keys are refused, not ignored.
  for (const auto& entry : std::vector<std::tuple<std::string, double, std::string>>{
           {"fj_friction_angle", 20.0, "parallel"}, {"fj_slit_fraction", 0.3, "parallel"},
           {"fj_gapped_fraction", 0.1, "parallel"}, {"bending_factor", 1.0, "flat_joint"}}) {
    const auto& [key_, value, law] = entry;
    const std::string& key = key_;  // not a binding: CAPTURE's lambda takes it (clang)
    CAPTURE(key);
    auto m = model;
    m["bond_model"] = law;
    m[key] = value;
    if (law == "parallel") {
      for (const char* other : {"fj_elements_radial", "fj_elements_angular", "fj_friction_angle", "fj_slit_fraction"}) {
        if (key != other) m.erase(other);
      }
    }
    try {
      rdea::uq::build_study(model_study("fj", m, dir / "bad"), app_registry());
      FAIL("expected an InputError");
    } catch (const rdea::uq::InputError& e) {
      REQUIRE(e.issues().size() == 1);
      CHECK(e.issues()[0].path == "/model/" + key);
    }
  }
  auto many = model;
  many["fj_elements_radial"] = 8;
  many["fj_elements_angular"] = 16;
  try {
    rdea::uq::build_study(model_study("fj", many, dir / "bad"), app_registry());
    FAIL("expected an InputError");
  } catch (const rdea::uq::InputError& e) {
    REQUIRE(!e.issues().empty());
    CHECK(e.issues()[0].path == "/model/fj_elements_angular");
  }
}

TEST_CASE("flat joint: the intact joint's closed form is the element loop's forces to rounding, and no joint it takes breaks an element") {
  // The fast path (flat_joint_block.hpp) sums the element integrals in closed form (Σ A_e s_e = 0
  // exactly, not to rounding) from measures rounded in another order, so it equals the element
  // loop to rounding, not bitwise: normwise on (F, M/R), to 1e-12 of the terms or 16 ε K_n L, the
  // rounding of δ_n = d − L that both share (ε L of d), whichever is larger (measured: 1.2 ε K_n L,
  // i.e. 1e-12 of the terms from a strain of 2.7e-4 on). A joint it does not flag must break no
  // element in the element loop.
  for (const auto& layout : {std::tuple{1, 3, 0.0}, {1, 4, 0.0}, {2, 4, 20.0}, {2, 8, 0.0}, {1, 4, 35.0}}) {
    const int nr = std::get<0>(layout), na = std::get<1>(layout);
    const double phi_b = std::get<2>(layout);
    CAPTURE(nr);
    CAPTURE(na);
    CAPTURE(phi_b);
    const FjChain c = fj_chain(nr, na, phi_b, 29);
    const auto& fj = c.bonds.fj;
    const std::size_t m = c.bonds.size(), N = fj.elements();
    const dem::FlatJointPacks fp = dem::pack_flat_joints(c.bonds);
    dem::BondLoop ends{};
    ends.x = c.p.x.data();
    ends.q = c.p.q.data();
    std::size_t fast = 0, flagged = 0, breaking = 0;
    double worst = 0.0, worst_floor = 0.0;
    for (std::size_t k0 = 0; k0 < m; k0 += 4) {
      dem::BondEnds<4> e;
      dem::gather_ends<4>(ends, fp.geometry[k0 / dem::kBondPack], k0 % dem::kBondPack, e);
      dem::FlatJointBlock<4> o;
      dem::flat_joint_block_ends<4>(fp, k0, e, o);
      for (std::size_t w = 0; w < 4 && k0 + w < m; ++w) {
        const std::size_t k = k0 + w;
        const auto& bc = c.bonds.constants[k];
        std::vector<std::uint8_t> state(N, 0);
        std::vector<double> slip(2 * N, 0.0);
        int breaks = 0;
        const auto r = dem::flat_joint_force<true, true>(bc, fj.constants[k], fj.layout, fj.tan_phi_b, c.p.x[bc.i],
                                                         c.p.x[bc.j], c.p.q[bc.i], c.p.q[bc.j], state.data(),
                                                         slip.data(), [&](const dem::ElementBreak&) { ++breaks; });
        if (breaks > 0) ++breaking;
        if (o.general[w] != 0.0) {
          ++flagged;
          continue;
        }
        ++fast;
        CHECK(breaks == 0);
        const double R = fj.constants[k].radius;
        const double scale = r.f_i.norm() + (r.t_i.norm() + r.t_j.norm()) / R;
        const double err = std::max({(Vec3(o.fx[w], o.fy[w], o.fz[w]) - r.f_i).norm(),
                                     (Vec3(o.tix[w], o.tiy[w], o.tiz[w]) - r.t_i).norm() / R,
                                     (Vec3(o.tjx[w], o.tjy[w], o.tjz[w]) - r.t_j).norm() / R});
        const double floor = std::numeric_limits<double>::epsilon() * fp.geometry[k / 8].kn[k % 8] * bc.rest;
        worst = std::max(worst, err / scale);
        worst_floor = std::max(worst_floor, err / floor);
        CHECK(err <= 1e-12 * scale + 16 * floor);
      }
    }
    CHECK(fast > m / 2);       // most joints take the fast path ...
    CHECK(flagged > m / 20);   // ... some are flagged ...
    CHECK(breaking > m / 50);  // ... and some of those break elements
    MESSAGE("layout ", nr, "x", na, ", phi_b ", phi_b, ": ", fast, " fast, ", flagged, " flagged, ", breaking,
            " breaking; worst difference ", worst, " of the terms, ", worst_floor, " eps K_n L");
  }
}

TEST_CASE("flat joint: the pass split over 2, 3, 5, 7 threads is bitwise one thread's, fast path or element loop, and the fast path's state and break log are the element loop's") {
  using rdea::dem::BondIsa;
  const FjChain c = fj_chain(2, 4, 20.0, 31);
  std::vector<PassOut> by_isa;
  for (const BondIsa isa : {BondIsa::base, BondIsa::avx2_fma, BondIsa::avx512}) {
    if (isa > dem::bond_loops_isa()) continue;  // what this CPU (and the environment) allows
    CAPTURE(static_cast<int>(isa));
    dem::BondSet general_state = c.bonds;
    const PassOut general = pass_in_shares(c, general_state, 1, false, isa);
    dem::BondSet fast_state = c.bonds;
    const PassOut fast = pass_in_shares(c, fast_state, 1, true, isa);
    REQUIRE(!general.events.empty());
    // The same elements break and slide, logged the same: the element loop decides both.
    CHECK(same_state(fast_state.fj, general_state.fj));
    CHECK(same_events(fast.events, general.events));
    // The forces to rounding (the closed form): per particle against the sum of its terms' sizes.
    std::vector<double> scale(c.p.size(), 0.0);
    for (std::size_t k = 0; k < c.bonds.size(); ++k) {
      const auto& bc = c.bonds.constants[k];
      const auto& fj = c.bonds.fj;
      std::vector<std::uint8_t> st(fj.elements(), 0);
      std::vector<double> sl(2 * fj.elements(), 0.0);
      const auto r = dem::flat_joint_force<true, false>(bc, fj.constants[k], fj.layout, fj.tan_phi_b, c.p.x[bc.i],
                                                        c.p.x[bc.j], c.p.q[bc.i], c.p.q[bc.j], st.data(), sl.data(),
                                                        [](const dem::ElementBreak&) {});
      // The terms' sizes on (F, M/R), and the rounding of the measures (ε L of δ_n) times K_n.
      const double R = fj.constants[k].radius;
      const double s = r.f_i.norm() + (r.t_i.norm() + r.t_j.norm()) / R +
                       16e12 * std::numeric_limits<double>::epsilon() * bc.kn * bc.rest;
      scale[bc.i] += s;
      scale[bc.j] += s;
    }
    double worst = 0.0;
    for (std::size_t p = 0; p < c.p.size(); ++p) {
      const double R = c.p.radius[p];
      worst = std::max({worst, (fast.f[p] - general.f[p]).norm() / scale[p],
                        (fast.t[p] - general.t[p]).norm() / (R * scale[p])});
    }
    CAPTURE(worst);
    CHECK(worst < 1e-12);
    for (const bool use_fast : {true, false}) {
      CAPTURE(use_fast);
      const PassOut& one = use_fast ? fast : general;
      const dem::BondSet& one_state = use_fast ? fast_state : general_state;
      check_split_is_one(c, c.bonds, one, one_state, use_fast, isa);
    }
    by_isa.push_back(fast);
  }
  check_avx512_is_fma(by_isa);
}

TEST_CASE("flat joint: the damaged joints' batch is the element loop's law: the same breaks, slides and state to rounding, and bitwise the same over threads and ISAs") {
  // A first pass breaks elements; the chain is then moved on (every particle by up to 1e-2 of r,
  // turned by up to 2e-2 rad), so that the second pass, where those joints are damaged and run
  // the batch (flat_joint_batch.hpp), breaks more elements, closes, slides and opens broken ones
  // (some joints bent past the batch's series: see below).
  // Its reference: flat_joint_force with Update on each joint, one at a time. The batch forms the
  // measures as the block kernel does (the rotation by its series), so the forces and slips equal
  // the reference to rounding, normwise as the closed-form test above; the modes bitwise.
  using rdea::dem::BondIsa;
  FjChain c = fj_chain(2, 4, 20.0, 37);
  dem::BondSet first = c.bonds;
  (void)pass_in_shares(c, first, 1, true, BondIsa::base);
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t k = 0; k < c.p.size(); ++k) {
    c.p.x[k] += 1e-2 * c.p.radius[k] * Vec3(u(rng), u(rng), u(rng));
    // One particle in 40 turned by up to 0.3 rad: its joints are past the series' range and run
    // the scalar element loop from within the batch.
    const double turn = k % 40 == 0 ? 0.3 : 2e-2;
    c.p.q[k] = dem::quaternion_from_rotation_vector(turn * Vec3(u(rng), u(rng), u(rng))) * c.p.q[k];
  }
  const auto& fj0 = first.fj;
  const std::size_t m = first.size(), N = fj0.elements();
  std::size_t damaged = 0;
  for (std::size_t k = 0; k < m; ++k) damaged += fj0.broken_elements[k] != 0U ? 1 : 0;
  // The reference, joint by joint, and the per-particle scale of its terms.
  dem::FlatJoints ref = fj0;
  std::vector<Vec3> f_ref(c.p.size(), Vec3::Zero()), t_ref(c.p.size(), Vec3::Zero());
  std::vector<double> scale(c.p.size(), 0.0);
  std::size_t ref_breaks = 0, slides = 0;
  for (std::size_t k = 0; k < m; ++k) {
    const auto& bc = first.constants[k];
    const auto r = dem::flat_joint_force<true, true>(bc, ref.constants[k], ref.layout, ref.tan_phi_b, c.p.x[bc.i],
                                                     c.p.x[bc.j], c.p.q[bc.i], c.p.q[bc.j],
                                                     ref.state.data() + k * N, ref.slip.data() + 2 * k * N,
                                                     [&](const dem::ElementBreak&) {
                                                       ++ref.broken_elements[k];
                                                       ++ref_breaks;
                                                     });
    if (fj0.broken_elements[k] != 0U && r.friction > 0.0) ++slides;
    if (r.spent) continue;
    f_ref[bc.i] += r.f_i;
    f_ref[bc.j] -= r.f_i;
    t_ref[bc.i] += r.t_i;
    t_ref[bc.j] += r.t_j;
    const double R = ref.constants[k].radius;
    const double sz = r.f_i.norm() + (r.t_i.norm() + r.t_j.norm()) / R +
                      16e12 * std::numeric_limits<double>::epsilon() * bc.kn * bc.rest;
    scale[bc.i] += sz;
    scale[bc.j] += sz;
  }
  REQUIRE(damaged > m / 20);
  std::vector<PassOut> by_isa;
  for (const BondIsa isa : {BondIsa::base, BondIsa::avx2_fma, BondIsa::avx512}) {
    if (isa > dem::bond_loops_isa()) continue;
    CAPTURE(static_cast<int>(isa));
    dem::BondSet second = first;
    const PassOut one = pass_in_shares(c, second, 1, true, isa);
    CHECK(second.fj.state == ref.state);
    CHECK(second.fj.broken_elements == ref.broken_elements);
    double slip_err = 0.0, slip_scale = 0.0;
    for (std::size_t i = 0; i < ref.slip.size(); ++i) {
      slip_err = std::max(slip_err, std::abs(second.fj.slip[i] - ref.slip[i]));
      slip_scale = std::max(slip_scale, std::abs(ref.slip[i]));
    }
    CHECK(slip_err <= 1e-12 * slip_scale);
    double worst = 0.0;
    for (std::size_t p = 0; p < c.p.size(); ++p) {
      if (scale[p] == 0.0) continue;
      worst = std::max({worst, (one.f[p] - f_ref[p]).norm() / scale[p],
                        (one.t[p] - t_ref[p]).norm() / (c.p.radius[p] * scale[p])});
    }
    CAPTURE(worst);
    CHECK(worst < 1e-12);
    check_split_is_one(c, first, one, second, true, isa);
    by_isa.push_back(one);
    MESSAGE("isa ", static_cast<int>(isa), ": ", damaged, " damaged joints of ", m, ", ", one.events.size(),
            " breaks (reference ", ref_breaks, "), ", slides, " sliding; worst force difference ", worst,
            " of the terms, slip ", slip_err / slip_scale);
    CHECK(one.events.size() == ref_breaks);
  }
  REQUIRE(ref_breaks > 0);
  REQUIRE(slides > 0);
  check_avx512_is_fma(by_isa);
}

TEST_CASE("flat joint: a UCS scene with the fast path follows the element loop's run: to rounding while intact, and its strength") {
  // The two differ by the closed form's rounding (~1e-16 of each force) per step. Intact, the
  // scene is linear and damped: the difference stays at rounding. Past the first element break
  // the order of breaks can diverge, as any rounding change (threads, ISA) of a brittle scene.
  const auto packing = fj_packing();
  auto fast = fj_ucs_scene(packing, 1, 10.0, true);
  auto slow = fj_ucs_scene(packing, 1, 10.0, false);
  const std::vector<Vec3> x0 = fast.particles().x;
  while (fast.breaks().empty() && slow.breaks().empty()) {
    fast.run(100);
    slow.run(100);
  }
  const auto& a = fast.particles();
  const auto& b = slow.particles();
  double moved = 0.0, apart = 0.0;
  for (std::size_t p = 0; p < a.size(); ++p) {
    moved = std::max(moved, (a.x[p] - x0[p]).norm());
    apart = std::max(apart, (a.x[p] - b.x[p]).norm());
  }
  CAPTURE(fast.steps());
  CAPTURE(moved);
  CAPTURE(apart);
  CHECK(apart < 1e-9 * moved);
  double peak_fast = 0.0, peak_slow = 0.0;
  for (auto* sim : {&fast, &slow}) {
    double& peak = sim == &fast ? peak_fast : peak_slow;
    while (sim->boundary<dem::Platens>().state().strain() < 0.03) {
      sim->run(100);
      peak = std::max(peak, sim->boundary<dem::Platens>().state().stress());
      if (sim->boundary<dem::Platens>().state().stress() < 0.7 * peak) break;
    }
  }
  MESSAGE("intact to step ", fast.steps(), ": apart/moved ", apart / moved, "; peak stress fast ", peak_fast,
          " Pa, element loop ", peak_slow, " Pa");
  CHECK(relerr(peak_fast, peak_slow) < 1e-2);
}

TEST_CASE("flat joint: fj_gapped_fraction takes the next share of the hash after the slit joints") {
  // 1,197 joints of a chain: with phi_S 0.3 the slit ones are the same with or without phi_G 0.2,
  // and the gapped ones number 0.2 x 1,197 within 5 sd.
  auto slit_only = fj_options(2, 4);
  slit_only.flat_joint.slit_fraction = 0.3;
  slit_only.flat_joint.slit_seed = 11;
  auto both = slit_only;
  both.flat_joint.gapped_fraction = 0.2;
  both.flat_joint.gap_ratio = 0.01;
  const FjChain chain = fj_chain(2, 4, 0.0, 5);
  std::vector<std::array<std::uint32_t, 2>> pairs;
  for (const auto& b : chain.bonds.constants) pairs.push_back({b.i, b.j});
  const auto a = dem::make_bonds(chain.p, pairs, slit_only), g = dem::make_bonds(chain.p, pairs, both);
  CHECK(a.fj.slit_joints == g.fj.slit_joints);
  const auto slit = static_cast<std::uint8_t>(dem::ElementState::slit);
  std::size_t kept = 0;  // joints whose type phi_G leaves as it was, or turns from bonded to gapped
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const bool was_slit = a.fj.state[k * 8] == slit, turned = g.fj.constants[k].gap0 > 0.0;
    kept += (was_slit ? g.fj.state[k * 8] == slit && !turned : !turned || g.fj.state[k * 8] == slit) ? 1 : 0;
  }
  CHECK(kept == pairs.size());
  const double n = static_cast<double>(pairs.size());
  CHECK(std::abs(static_cast<double>(g.fj.gapped_joints) - 0.2 * n) <= 5 * std::sqrt(0.2 * 0.8 * n));
  // slit + gapped must leave bonded joints.
  both.flat_joint.gapped_fraction = 0.7;
  CHECK_THROWS_AS(dem::make_bonds(chain.p, pairs, both), std::invalid_argument);
}
