#pragma once
/// Frictional contact between two unbonded spheres (paper eqs 5–7), inlined into the force loop.
/// Linear normal spring on the overlap; incremental shear spring with a Coulomb limit μF_n;
/// the stored shear force is turned into the current tangent plane every step (so a rotating
/// pair does not grow a spurious normal component); moments from the shear force at the
/// contact point. docs/theory.md ("Contacts").

#include <cmath>
#include <cstdint>

#include "dem/types.hpp"

namespace rdea::dem {

struct Contact {
  std::uint32_t i, j;  ///< particle indices, i < j
  double kn;           ///< normal stiffness [N/m]
  double ks;           ///< shear stiffness [N/m]
  double mu;           ///< friction coefficient [-]
  Vec3 ft;             ///< stored shear force on j [N]
  double dissipated;   ///< friction work and shear energy lost at separation, so far [J]
  [[nodiscard]] std::uint64_t key() const { return (std::uint64_t{i} << 32U) | j; }
};

struct ContactKinematics {
  const Vec3& xi;
  const Vec3& xj;
  const Vec3& vi;
  const Vec3& vj;
  const Vec3& wi;
  const Vec3& wj;
  double ri;
  double rj;
};

/// Updates c.ft and writes the force on i (j gets −f_i) and the torques; returns false (and
/// zero outputs) when the spheres do not overlap.
template <bool Rotation, bool Friction>
[[gnu::always_inline]] inline bool contact_force(Contact& c, const ContactKinematics& k, double dt, bool rotate_history, Vec3& f_i,
                          Vec3& t_i, Vec3& t_j) {
  const Vec3 d = k.xj - k.xi;
  const double dist2 = d.squaredNorm();
  const double reach = k.ri + k.rj;
  if (dist2 >= reach * reach) {
    if constexpr (Friction) {
      if (c.ft.squaredNorm() > 0.0) {
        c.dissipated += 0.5 * c.ft.squaredNorm() / c.ks;  // the shear spring lets go
        c.ft.setZero();
      }
    }
    f_i.setZero();
    t_i.setZero();
    t_j.setZero();
    return false;
  }
  const double dist = std::sqrt(dist2);
  const Vec3 n = d / dist;
  const double fn = c.kn * (reach - dist);  // compressive, pushes j along +n
  Vec3 f_j = fn * n;
  if constexpr (Friction) {
    // Contact point splits the centre line in the radius ratio (ESyS).
    const double li = dist * k.ri / reach;
    const double lj = dist - li;
    Vec3 vrel = k.vj - k.vi;
    if constexpr (Rotation) vrel += k.wj.cross(-lj * n) - k.wi.cross(li * n);
    const Vec3 vt = vrel - vrel.dot(n) * n;
    if (rotate_history) {
      // Turn the stored force into the new tangent plane, keeping its magnitude.
      const double old2 = c.ft.squaredNorm();
      c.ft -= c.ft.dot(n) * n;
      const double new2 = c.ft.squaredNorm();
      if (new2 > 0.0) c.ft *= std::sqrt(old2 / new2);
    }
    c.ft -= (c.ks * dt) * vt;
    const double limit = c.mu * fn;
    const double ft2 = c.ft.squaredNorm();
    if (ft2 > limit * limit) {
      const double ftn = std::sqrt(ft2);
      // Slip by (|F_t| − μF_n)/k_s against the friction force μF_n.
      c.dissipated += limit * (ftn - limit) / c.ks;
      c.ft *= limit / ftn;
    }
    f_j += c.ft;
    if constexpr (Rotation) {
      t_i = (li * n).cross(-c.ft);
      t_j = (-lj * n).cross(c.ft);
    } else {
      t_i.setZero();
      t_j.setZero();
    }
  } else {
    t_i.setZero();
    t_j.setZero();
  }
  f_i = -f_j;
  return true;
}

/// Elastic energy held by a contact: ½F_n²/k_n + ½|F_t|²/k_s [J].
inline double contact_energy(const Contact& c, const Vec3& xi, const Vec3& xj, double ri, double rj) {
  const double dist = (xj - xi).norm();
  const double overlap = ri + rj - dist;
  double e = c.ft.squaredNorm() > 0.0 ? 0.5 * c.ft.squaredNorm() / c.ks : 0.0;
  if (overlap > 0.0) e += 0.5 * c.kn * overlap * overlap;
  return e;
}

}  // namespace rdea::dem
