#pragma once
/// Small vector and quaternion types of the DEM engine and the quaternion helpers its hot
/// loops share. All quantities SI (docs/theory.md, "DEM units").

#include <cmath>
#include <cstdint>

#include <Eigen/Geometry>

namespace rdea::dem {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

/// Rotates v by the (not necessarily unit) quaternion q, given 1/|q|²: q v q* / |q|². The bond
/// kernel's mid frame is a sum of unit quaternions, and it shares the division with 1/dist.
[[gnu::always_inline]] inline Vec3 rotate_scaled(const Quat& q, const Vec3& v, double inv_n2) {
  const Vec3 u = q.vec();
  const double w = q.w();
  const Vec3 t = 2.0 * u.cross(v);
  // Unit-quaternion formula v + w t + u × t, generalised by |q|² = w² + |u|².
  return inv_n2 * ((w * w - u.squaredNorm()) * v + 2.0 * u.dot(v) * u + w * t);
}

/// Rotation vector θ = angle·axis of the unit quaternion q (sign chosen so the angle is in
/// [0, π]). For small angles a series replaces atan2: |v| < 0.05 (θ < 5.7°) keeps the
/// truncation error below 1e-15 relative, and bonds break far below that angle.
[[gnu::always_inline]] inline Vec3 rotation_vector(const Quat& q) {
  double w = q.w();
  Vec3 v = q.vec();
  if (w < 0.0) {
    w = -w;
    v = -v;
  }
  const double s2 = v.squaredNorm();
  if (s2 < 0.0025) {
    // θ/|v| = 2 asin(s)/s for w = cos(θ/2) ≥ 0, s = sin(θ/2).
    const double factor =
        2.0 * (1.0 + s2 * (1.0 / 6.0 + s2 * (3.0 / 40.0 + s2 * (5.0 / 112.0 + s2 * (35.0 / 1152.0)))));
    return factor * v;
  }
  const double s = std::sqrt(s2);
  return (2.0 * std::atan2(s, w) / s) * v;
}

/// (|φ|/2)² below which quaternion_from_rotation_vector uses its series (|φ| < 0.02), and the
/// |q|² − 1 beyond which renormalised() normalises exactly: the AVX2 particle pass
/// (integration.cpp) takes the same branches.
inline constexpr double kRotationSeriesH2 = 1e-4;
inline constexpr double kRenormaliseLimit = 1e-8;

/// The unit quaternion of a rotation by the rotation vector phi: (cos(|φ|/2), sin(|φ|/2) φ̂).
/// Series for |φ| < 0.02 (the per-step rotation of any DEM particle is far smaller).
[[gnu::always_inline]] inline Quat quaternion_from_rotation_vector(const Vec3& phi) {
  const double h2 = 0.25 * phi.squaredNorm();  // (|φ|/2)²
  double c;
  double s_over_h;  // sin(h)/h
  if (h2 < kRotationSeriesH2) {
    // Products with the reciprocals, not divisions (which the compiler must keep: a division
    // in the step's integration loop: 6 % of the integration, bench/ab_dem_bench.sh).
    c = 1.0 - h2 * (0.5 - h2 * (1.0 / 24.0 - h2 * (1.0 / 720.0)));
    s_over_h = 1.0 - h2 * (1.0 / 6.0 - h2 * (1.0 / 120.0 - h2 * (1.0 / 5040.0)));
  } else {
    const double h = std::sqrt(h2);
    c = std::cos(h);
    s_over_h = std::sin(h) / h;
  }
  const Vec3 v = (0.5 * s_over_h) * phi;
  return Quat(c, v.x(), v.y(), v.z());
}

/// q scaled to unit length. For the |q|² = 1 ± 1e-15 that one rotation step leaves, one Newton
/// step for 1/√(q·q) is exact to round-off (its error is 3/8 δ²) and has none of the square root
/// and divisions of Quat::normalize, which were a quarter of the integration's time.
[[gnu::always_inline]] inline Quat renormalised(const Quat& q) {
  const double n2 = q.squaredNorm();
  if (std::abs(n2 - 1.0) > kRenormaliseLimit) return q.normalized();  // set from outside, not by a step
  const double s = 1.5 - 0.5 * n2;
  return Quat(s * q.w(), s * q.x(), s * q.y(), s * q.z());
}

}  // namespace rdea::dem
