#pragma once
/// The flat-joint force law of one bond (docs/theory.md "Flat joint"; Itasca PFC 7.0 "Flat-Joint
/// Model" eqs 1–24 on rdea's frame-free deformation measures of bond_kernels.hpp).
///
/// The interface is a disc of radius R centred half-way along the bond axis, split into elements
/// (flat_joint.hpp). Its frame (n, ŝ, t̂) follows the bond axis and the pair's mid rotation q_m, so a
/// rigid motion of the pair gives exactly no force. Element e at centroid r_e = s_e ŝ + t_e t̂ has
///   gap     g_e = δ_n + t_e θ_s − s_e θ_t        (θ_b = θ_s ŝ + θ_t t̂; PFC eq 9)
///   shear   u_e = δ_s + θ_tw n × r_e             (in (ŝ, t̂) components; PFC eq 1)
/// and carries, bonded: F_n = k_n A_e g_e (tension +), F_s = −k_s A_e u_e; broken: F_n = k_n A_e g_e
/// only when closed (g_e < 0), F_s = −k_s A_e (u_e − p_e) with |F_s| ≤ μ|F_n| (p_e slides).
/// A bonded element breaks in tension when σ = k_n g_e > σ_t, in shear when τ = k_s|u_e| > c − σ tanφ_b.
/// The forces act at the centroids: the interface's moment M = Σ r_e × F_e, so bending and twisting
/// come from the elements and survive partial breakage.
///
/// Cost: the parallel bond's measures (bond_strain) plus ~40 flops per element, ~90 ns at 4 elements
/// (scalar; one dependency chain). The scene runs it for intact joints near breaking and for damaged
/// joints turned past 5.7°; other damaged joints run the same law 8 at a time (flat_joint_batch.hpp),
/// and an intact joint far from breaking takes the closed form (flat_joint_block.hpp,
/// flat_joint_loops.hpp).

#include <cmath>

#include "dem/bond_kernels.hpp"
#include "dem/bonds.hpp"
#include "dem/flat_joint.hpp"

namespace rdea::dem {

/// The interface's kinematics: the parallel bond's measures and the interface frame's s-axis.
struct FlatJointStrain {
  BondStrain s;
  Vec3 s_axis, t_axis;  ///< ŝ ⊥ n and t̂ = n × ŝ (unit)
};

template <bool Rotation>
[[gnu::always_inline]] inline FlatJointStrain flat_joint_strain(const BondConstants& c, const FlatJointConstants& fc,
                                                                const Vec3& xi, const Vec3& xj, const Quat& qi,
                                                                const Quat& qj) {
  FlatJointStrain k;
  k.s = bond_strain<Rotation>(c, xi, xj, qi, qj);
  Vec3 a = fc.s_ref;
  if constexpr (Rotation) {
    // The s-axis at creation turned by the mid rotation q_m (the same as bond_strain's).
    Quat qm;
    if (qi.coeffs().dot(qj.coeffs()) >= 0.0) {
      qm.coeffs() = qi.coeffs() + qj.coeffs();
    } else {
      qm.coeffs() = qi.coeffs() - qj.coeffs();
    }
    a = rotate_scaled(qm, fc.s_ref, 1.0 / qm.coeffs().squaredNorm());
  }
  // Projected onto the current interface plane (it turns with n to first order already).
  k.s_axis = (a - a.dot(k.s.n) * k.s.n).normalized();
  k.t_axis = k.s.n.cross(k.s_axis);
  return k;
}

/// What one element did in a force pass (the scene logs it: one crack per element, [IM]).
struct ElementBreak {
  int element;
  ElementState mode;   ///< tension or shear
  double sigma;        ///< normal stress k_n g at the break (tension +) [Pa]
  double tau;          ///< shear stress k_s |u| at the break [Pa]
  double strength;     ///< σ_t (tension) or c − σ tanφ_b (shear) [Pa]
  double energy;       ///< elastic energy the element released [J]
  Vec3 offset;         ///< centroid r_e from the interface centre [m]
};

/// The totals of one bond's force pass.
struct FlatJointResult {
  Vec3 f_i, t_i, t_j;      ///< force on i (j gets −f_i), torques on i and j
  double friction = 0.0;   ///< slip work of broken elements in this pass [J]
  double released = 0.0;   ///< elastic energy released by elements breaking in this pass [J]
  /// Every element broken, and none closed or the faces moved more than 2R apart (PFC's deletion):
  /// the joint carries nothing more than a contact would, and goes (docs/theory.md "Flat joint").
  bool spent = false;
};

/// Forces of one flat joint. With Update it breaks elements (calling on_break for each) and moves the
/// broken elements' slip offsets (`state`, `slip`: this bond's N entries and 2N values); without, it
/// leaves them as they are and reports what the stored state gives (force_across, tests).
template <bool Rotation, bool Update, class OnBreak>
inline FlatJointResult flat_joint_force(const BondConstants& c, const FlatJointConstants& fc, const FlatJointLayout& L,
                                        double tan_phi_b, const Vec3& xi, const Vec3& xj, const Quat& qi,
                                        const Quat& qj, std::uint8_t* state, double* slip, OnBreak&& on_break) {
  const FlatJointStrain k = flat_joint_strain<Rotation>(c, fc, xi, xj, qi, qj);
  const BondStrain& s = k.s;
  const double R = fc.radius;
  const double th_s = s.bend.dot(k.s_axis), th_t = s.bend.dot(k.t_axis);
  const double ds_s = s.shear.dot(k.s_axis), ds_t = s.shear.dot(k.t_axis);
  const double tw = s.twist;
  // The element gaps are first order in θ_b: a hinge about the interface's rim that far open
  // (the neglected R θ²/2 beyond the tensile break opening σ_t/k_n) has cracked through; its
  // bonded elements break in tension (docs/theory.md "Flat joint", "Large rotations").
  const bool hinge_open = fc.kn * R * (th_s * th_s + th_t * th_t) > 2.0 * fc.tensile;
  double fn_sum = 0.0, fs_s = 0.0, fs_t = 0.0;  // on j: −fn_sum n + fs_s ŝ + fs_t t̂
  double m_s = 0.0, m_t = 0.0, m_n = 0.0;       // Σ r_e × F_e on j, in (ŝ, t̂, n)
  FlatJointResult out;
  bool all_broken = true, any_closed = false;
  const std::size_t N = L.size();
  for (std::size_t e = 0; e < N; ++e) {
    const double A = L.area[e] * R * R, se = L.s[e] * R, te = L.t[e] * R;
    const double g = s.dn + fc.gap0 + te * th_s - se * th_t;
    const double us = ds_s - tw * te, ut = ds_t + tw * se;
    const double kna = fc.kn * A, ksa = fc.ks * A;
    double fn = 0.0, fss = 0.0, fst = 0.0;
    auto st = static_cast<ElementState>(state[e] & kElementMode);
    if (st == ElementState::bonded) {
      const double sigma = fc.kn * g;
      const double tau2 = fc.ks * fc.ks * (us * us + ut * ut);
      const double tau_c = fc.cohesion - sigma * tan_phi_b;
      // τ > τ_c without the square root unless it breaks (τ_c < 0: any shear, even none, breaks it).
      if (sigma > fc.tensile || hinge_open || tau_c < 0.0 || tau2 > tau_c * tau_c) {
        const double tau = std::sqrt(tau2);
        // Breaks in this pass: tension first (PFC skips the shear check then). The shear spring
        // lets go (p = u); a closed element keeps its compression.
        const bool tension = sigma > fc.tensile || hinge_open;
        const double kept = g < 0.0 ? 0.5 * kna * g * g : 0.0;
        const double energy = 0.5 * kna * g * g + 0.5 * ksa * (us * us + ut * ut) - kept;
        if constexpr (Update) {
          st = tension ? ElementState::tension : ElementState::shear;
          state[e] = static_cast<std::uint8_t>(static_cast<std::uint8_t>(st) | (g < 0.0 ? 0U : kElementOpen));
          slip[2 * e] = us;
          slip[2 * e + 1] = ut;
          out.released += energy;
          on_break(ElementBreak{static_cast<int>(e), st, sigma, tau, tension ? fc.tensile : tau_c, energy,
                                se * k.s_axis + te * k.t_axis});
          if (g < 0.0) {
            fn = kna * g;
            any_closed = true;
          }
        } else {
          fn = kna * g;  // as stored: bonded
          fss = -ksa * us;
          fst = -ksa * ut;
          all_broken = false;
        }
      } else {
        fn = kna * g;
        fss = -ksa * us;
        fst = -ksa * ut;
        all_broken = false;
      }
    } else if (g < 0.0) {
      // Broken and closed: compression and Coulomb friction on the stored offset.
      any_closed = true;
      if constexpr (Update) state[e] = static_cast<std::uint8_t>(st);
      fn = kna * g;
      double es = us - slip[2 * e], et = ut - slip[2 * e + 1];
      const double trial = ksa * std::sqrt(es * es + et * et);
      const double limit = fc.mu * (-fn);
      if (trial > limit) {
        // Slides: scale the spring back to the limit; the slip (trial − limit)/k_s A at force
        // `limit` is the friction work (as contacts book it).
        const double scale = trial > 0.0 ? limit / trial : 0.0;
        es *= scale;
        et *= scale;
        out.friction += limit * (trial - limit) / ksa;
        if constexpr (Update) {
          slip[2 * e] = us - es;
          slip[2 * e + 1] = ut - et;
        }
      }
      fss = -ksa * es;
      fst = -ksa * et;
    } else {
      // Broken and open: no force, and the shear spring follows (p = u). On opening, the spring's
      // stretch lets go: its energy is dissipated (as a contact's at separation), from the current
      // u — the one step's increment of u is a first-order error, once per opening.
      if ((state[e] & kElementOpen) == 0U) {
        const double es = us - slip[2 * e], et = ut - slip[2 * e + 1];
        out.friction += 0.5 * ksa * (es * es + et * et);
      }
      if constexpr (Update) {
        state[e] = static_cast<std::uint8_t>(static_cast<std::uint8_t>(st) | kElementOpen);
        slip[2 * e] = us;
        slip[2 * e + 1] = ut;
      }
    }
    fn_sum += fn;
    fs_s += fss;
    fs_t += fst;
    // r_e × (−fn n + fss ŝ + fst t̂), with r × n = t ŝ − s t̂, r × ŝ = −t n, r × t̂ = s n.
    m_s -= fn * te;
    m_t += fn * se;
    m_n += se * fst - te * fss;
  }
  const Vec3 f_j = (-fn_sum) * s.n + fs_s * k.s_axis + fs_t * k.t_axis;
  out.f_i = -f_j;
  if constexpr (Rotation) {
    // The element forces act at x_c + r_e, x_c half-way along the current axis (arms d/2 as the
    // parallel bond's): Σ(x × F) + ΣM = 0 exactly.
    const Vec3 couple = (-0.5 * s.dist) * s.n.cross(f_j);
    const Vec3 mc = m_s * k.s_axis + m_t * k.t_axis + m_n * s.n;
    out.t_i = couple - mc;
    out.t_j = couple + mc;
  } else {
    out.t_i.setZero();
    out.t_j.setZero();
  }
  // A slit or gapped joint (its elements never bonded) stays while open: a flat face that recloses.
  // Any broken joint goes when its faces are 2R apart (PFC) or it is bent past θ*, where its
  // closed elements' first-order gaps no longer hold: the pair rolls on as a sphere contact.
  const bool never_bonded_joint = never_bonded(state);
  const bool far = s.dn * s.dn + s.shear.squaredNorm() > 4.0 * R * R;
  out.spent = all_broken && ((!any_closed && !never_bonded_joint) || far || hinge_open);
  return out;
}

/// Elastic energy of one flat joint in its stored state: Σ ½k_n A g² (bonded or closed) +
/// ½k_s A |u − p|² (p = 0 while bonded; an open broken element holds none) [J].
template <bool Rotation>
inline double flat_joint_energy(const BondConstants& c, const FlatJointConstants& fc, const FlatJointLayout& L,
                                const Vec3& xi, const Vec3& xj, const Quat& qi, const Quat& qj,
                                const std::uint8_t* state, const double* slip) {
  const FlatJointStrain k = flat_joint_strain<Rotation>(c, fc, xi, xj, qi, qj);
  const BondStrain& s = k.s;
  const double R = fc.radius;
  const double th_s = s.bend.dot(k.s_axis), th_t = s.bend.dot(k.t_axis);
  const double ds_s = s.shear.dot(k.s_axis), ds_t = s.shear.dot(k.t_axis);
  double energy = 0.0;
  for (std::size_t e = 0; e < L.size(); ++e) {
    const double A = L.area[e] * R * R, se = L.s[e] * R, te = L.t[e] * R;
    const double g = s.dn + fc.gap0 + te * th_s - se * th_t;
    double us = ds_s - s.twist * te, ut = ds_t + s.twist * se;
    if ((state[e] & kElementMode) != static_cast<std::uint8_t>(ElementState::bonded)) {
      if (!(g < 0.0)) continue;
      us -= slip[2 * e];
      ut -= slip[2 * e + 1];
    }
    energy += 0.5 * A * (fc.kn * g * g + fc.ks * (us * us + ut * ut));
  }
  return energy;
}

}  // namespace rdea::dem
