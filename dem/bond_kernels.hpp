#pragma once
/// The parallel-bond force law for one bond, inlined into the force loop (simulation.cpp).
/// docs/theory.md ("Parallel bond") derives each line.
///
/// Frame-free formulation: every quantity is built from world-frame vectors, so a rigid
/// motion of the pair gives exactly no force and swapping the two particles gives the same
/// forces. The shear reference direction turns with the pair's mid rotation
/// q_m = (q_i + q_j)/|q_i + q_j| (the half-way rotation between the two particles, which needs
/// no square root of a quaternion), and bending/twisting come from the rotation vector of the
/// relative rotation q_j q_i*, split along and across the current bond axis.
///
/// Cost: ~170 flops, one division, three square roots, no transcendental function for relative rotations
/// below 5.7° (a bond breaks far below that); all constants precomputed per bond.

#include <array>
#include <cmath>

#include "dem/bonds.hpp"
#include "dem/types.hpp"

namespace rdea::dem {

/// Deformation measures of a bond in its current state.
struct BondStrain {
  Vec3 n;          ///< unit bond axis, i → j
  double dist;     ///< current centre distance [m]
  double dn;       ///< normal extension dist − rest (tension +) [m]
  Vec3 shear;      ///< shear displacement of j relative to i, ⊥ n: −dist·(a − (a·n)n) [m]
  Vec3 bend;       ///< bending rotation of j relative to i, ⊥ n [rad]
  double twist;    ///< twisting rotation of j relative to i about n [rad]
};

template <bool Rotation>
[[gnu::always_inline]] inline BondStrain bond_strain(const BondConstants& c, const Vec3& xi, const Vec3& xj, const Quat& qi,
                              const Quat& qj) {
  BondStrain s;
  const Vec3 d = xj - xi;
  s.dist = d.norm();
  s.dn = s.dist - c.rest;
  if constexpr (Rotation) {
    // Mid frame: q_i ± q_j, the sign taking the shorter arc (q and −q are the same rotation).
    const double dot = qi.coeffs().dot(qj.coeffs());
    Quat qm;
    if (dot >= 0.0) {
      qm.coeffs() = qi.coeffs() + qj.coeffs();
    } else {
      qm.coeffs() = qi.coeffs() - qj.coeffs();
    }
    // One division for both 1/dist and 1/|q_m|².
    const double n2 = qm.coeffs().squaredNorm();
    const double r = 1.0 / (s.dist * n2);
    s.n = d * (r * n2);
    const Vec3 a = rotate_scaled(qm, c.ref, r * s.dist);
    s.shear = -s.dist * (a - a.dot(s.n) * s.n);
    const Vec3 theta = rotation_vector(qj * qi.conjugate());
    s.twist = theta.dot(s.n);
    s.bend = theta - s.twist * s.n;
  } else {
    s.n = d * (1.0 / s.dist);
    s.shear = -s.dist * (c.ref - c.ref.dot(s.n) * s.n);
    s.bend.setZero();
    s.twist = 0.0;
  }
  return s;
}

/// Forces and torques of one bond and its breakage criterion
/// F_n/F_n,max + |F_s|/F_s,max + |M_b|/M_b,max + |M_t|/M_t,max (F_n signed, tension +).
/// Writes the force on i (j gets −f_i) and the torques on i and j. With `terms` it fills them and
/// returns the exact criterion; without, it may return an upper bound of it when that is below 1
/// (the bond is intact either way) and the exact value otherwise.
template <bool Rotation>
[[gnu::always_inline]] inline double bond_force(const BondConstants& c, const Vec3& xi, const Vec3& xj, const Quat& qi,
                         const Quat& qj, Vec3& f_i, Vec3& t_i, Vec3& t_j,
                         std::array<double, 4>* terms = nullptr) {
  const BondStrain s = bond_strain<Rotation>(c, xi, xj, qi, qj);
  const double fn = c.kn * s.dn;            // tension +
  const Vec3 fs_j = -c.ks * s.shear;        // shear force on j, restoring
  // Normal force on i: tension pulls i towards j.
  f_i = fn * s.n - fs_j;
  if constexpr (Rotation) {
    // Shear couple: the force acts at the contact point, half-way along the current axis
    // (arms dist/2 for both particles, so the moment of momentum is conserved exactly).
    const Vec3 ms = (-0.5 * s.dist) * s.n.cross(fs_j);
    const Vec3 mbend = c.kb * s.bend;         // on i; j gets −mbend
    const Vec3 mtwist = (c.kt * s.twist) * s.n;
    t_i = ms + mbend + mtwist;
    t_j = ms - mbend - mtwist;
  } else {
    t_i.setZero();
    t_j.setZero();
  }
  const double tn = fn * c.inv_fn_max;
  const double tt = c.kt * std::abs(s.twist) * c.inv_mt_max;
  if (terms == nullptr) {
    // Far from breaking (the common case) an upper bound decides without the two square roots:
    // |v|₂ ≤ |v|₁. NaN fails the comparison and falls through to the exact sum.
    const double bound = tn + c.ks * s.shear.cwiseAbs().sum() * c.inv_fs_max +
                         c.kb * s.bend.cwiseAbs().sum() * c.inv_mb_max + tt;
    if (bound < 1.0) return bound;
  }
  const double ts = c.ks * s.shear.norm() * c.inv_fs_max;
  const double tb = c.kb * s.bend.norm() * c.inv_mb_max;
  if (terms != nullptr) *terms = {tn, ts, tb, tt};
  return tn + ts + tb + tt;
}

/// Elastic energy ½k_n δ_n² + ½k_s|δ_s|² + ½k_b|θ_b|² + ½k_t θ_t² [J] (k_b with the bending factor,
/// so the energy is the one the applied moments derive from).
template <bool Rotation>
[[gnu::always_inline]] inline double bond_energy(const BondConstants& c, const Vec3& xi, const Vec3& xj, const Quat& qi,
                          const Quat& qj) {
  const BondStrain s = bond_strain<Rotation>(c, xi, xj, qi, qj);
  return 0.5 * (c.kn * s.dn * s.dn + c.ks * s.shear.squaredNorm() + c.kb * s.bend.squaredNorm() +
                c.kt * s.twist * s.twist);
}

}  // namespace rdea::dem
