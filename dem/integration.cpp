#include "dem/integration.hpp"

#include "dem/env_flag.hpp"
#include "dem/simd_avx2.hpp"

namespace rdea::dem {

namespace {

/// Body forces, both half kicks and the drift of particle i: the reference for the AVX2 build.
[[gnu::always_inline]] inline void translate(const ParticlePass& p, std::size_t i) {
  if (p.body_on) p.body.apply(i);
  const double s = p.h * p.inv_mass[i];
  if (p.pending) p.v[i] += s * p.f[i];
  p.v[i] += s * p.f[i];
  p.x[i] += p.dt * p.v[i];
}

/// Both half kicks of ω and the exact rotation by the half-step ω dt (spheres: no gyroscopic
/// term), renormalised; after translate(i), which applied the body torques.
[[gnu::always_inline]] inline void rotate(const ParticlePass& p, std::size_t i) {
  const double s = p.h * p.inv_inertia[i];
  if (p.pending) p.w[i] += s * p.t[i];
  p.w[i] += s * p.t[i];
  p.q[i] = renormalised(quaternion_from_rotation_vector(p.dt * p.w[i]) * p.q[i]);
}

void pass_scalar(const ParticlePass& p, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) translate(p, i);
  if (p.rotation) {
    for (std::size_t i = begin; i < end; ++i) rotate(p, i);
  }
}

#ifdef RDEA_DEM_AVX2
using avx2::Q4;
using avx2::V3;

struct Lanes {
  __m256d h, dt, zero, one, sign;
};

[[gnu::target("avx2"), gnu::always_inline]] inline __m256d mul(__m256d a, __m256d b) { return _mm256_mul_pd(a, b); }
[[gnu::target("avx2"), gnu::always_inline]] inline __m256d add(__m256d a, __m256d b) { return _mm256_add_pd(a, b); }
[[gnu::target("avx2"), gnu::always_inline]] inline __m256d sub(__m256d a, __m256d b) { return _mm256_sub_pd(a, b); }
[[gnu::target("avx2"), gnu::always_inline]] inline __m256d set(double a) { return _mm256_set1_pd(a); }
/// (a·b) as Eigen evaluates a Vec3 dot product: (a_x b_x + a_y b_y) + a_z b_z.
[[gnu::target("avx2"), gnu::always_inline]] inline __m256d dot(const V3& a, const V3& b) {
  return add(add(mul(a.x, b.x), mul(a.y, b.y)), mul(a.z, b.z));
}
[[gnu::target("avx2"), gnu::always_inline]] inline V3 scale(__m256d s, const V3& a) {
  return {mul(s, a.x), mul(s, a.y), mul(s, a.z)};
}
[[gnu::target("avx2"), gnu::always_inline]] inline V3 plus(const V3& a, const V3& b) {
  return {add(a.x, b.x), add(a.y, b.y), add(a.z, b.z)};
}

/// Cundall's local damping of one component, as BodyForces::apply: d = (−λ |l|) sign(u).
[[gnu::target("avx2"), gnu::always_inline]] inline __m256d local_term(__m256d load, __m256d u, __m256d lambda,
                                                                     const Lanes& c) {
  const __m256d sg = sub(_mm256_and_pd(_mm256_cmp_pd(u, c.zero, _CMP_GT_OQ), c.one),
                         _mm256_and_pd(_mm256_cmp_pd(u, c.zero, _CMP_LT_OQ), c.one));
  return mul(mul(lambda, _mm256_andnot_pd(c.sign, load)), sg);
}
/// l + d for the three components, and work − (d·u) in Eigen's sum order.
[[gnu::target("avx2"), gnu::always_inline]] inline V3 local_damp(const V3& l, const V3& u, __m256d lambda, __m256d& work,
                                                                const Lanes& c) {
  const V3 d{local_term(l.x, u.x, lambda, c), local_term(l.y, u.y, lambda, c), local_term(l.z, u.z, lambda, c)};
  work = sub(work, dot(d, u));
  return plus(l, d);
}

/// BodyForces::apply on 4 particles (f, t in registers; the damping work stored).
[[gnu::target("avx2"), gnu::always_inline]] inline void body_avx2(const BodyForces& b, std::size_t i, V3& f, V3& t,
                                                                 const V3& v, const V3& w, const Lanes& c) {
  const __m256d m = _mm256_loadu_pd(b.mass + i);
  if (b.has_gravity) f = plus(f, {mul(m, set(b.gravity.x())), mul(m, set(b.gravity.y())), mul(m, set(b.gravity.z()))});
  __m256d work;
  if (b.damping == DampingType::viscous) {
    const V3 fd = scale(mul(set(-b.nu), m), v);
    f = plus(f, fd);
    work = _mm256_xor_pd(dot(fd, v), c.sign);  // −(f_d·v)
    if (b.rotation) {
      const V3 td = scale(mul(set(-b.nu), _mm256_loadu_pd(b.inertia + i)), w);
      t = plus(t, td);
      work = sub(work, dot(td, w));
    }
  } else if (b.damping == DampingType::local) {
    const __m256d lambda = set(-b.nu);
    work = c.zero;
    f = local_damp(f, v, lambda, work, c);
    if (b.rotation) t = local_damp(t, w, lambda, work, c);
  } else {
    return;
  }
  _mm256_storeu_pd(b.damping_work + i, add(_mm256_loadu_pd(b.damping_work + i), mul(work, c.dt)));
}

/// The product r q of Eigen's SSE2 quaternion product (Geometry_SIMD.h), term by term.
[[gnu::target("avx2"), gnu::always_inline]] inline Q4 product(const Q4& r, const Q4& b) {
  return {sub(add(mul(r.w, b.x), mul(r.y, b.z)), sub(mul(r.z, b.y), mul(r.x, b.w))),
          add(add(mul(r.w, b.y), mul(r.y, b.w)), sub(mul(r.z, b.x), mul(r.x, b.z))),
          add(sub(mul(r.w, b.z), mul(r.y, b.x)), add(mul(r.z, b.w), mul(r.x, b.y))),
          sub(sub(mul(r.w, b.w), mul(r.y, b.y)), add(mul(r.z, b.z), mul(r.x, b.x)))};
}

/// rotate() on 4 particles; false (nothing stored) when a lane needs the per-particle path:
/// |ω dt|/2 outside the series (quaternion_from_rotation_vector) or |q|² off 1 by > 1e-8.
[[gnu::target("avx2"), gnu::always_inline]] inline bool rotate_avx2(const ParticlePass& p, std::size_t i, const V3& t,
                                                                   V3 w, const Lanes& c) {
  const __m256d s = mul(c.h, _mm256_loadu_pd(p.inv_inertia + i));
  if (p.pending) w = plus(w, scale(s, t));
  w = plus(w, scale(s, t));
  const V3 phi = scale(c.dt, w);
  const __m256d h2 = mul(set(0.25), dot(phi, phi));
  if (_mm256_movemask_pd(_mm256_cmp_pd(h2, set(kRotationSeriesH2), _CMP_LT_OQ)) != 0xF) return false;
  const __m256d cs = sub(c.one, mul(h2, sub(set(0.5), mul(h2, sub(set(1.0 / 24.0), mul(h2, set(1.0 / 720.0)))))));
  const __m256d sh = sub(c.one, mul(h2, sub(set(1.0 / 6.0), mul(h2, sub(set(1.0 / 120.0), mul(h2, set(1.0 / 5040.0)))))));
  const V3 u = scale(mul(set(0.5), sh), phi);
  const Q4 r = product({u.x, u.y, u.z, cs}, avx2::load4(p.q + i));
  // |r|² as Eigen sums a 4-vector: (x² + z²) + (y² + w²).
  const __m256d n2 = add(add(mul(r.x, r.x), mul(r.z, r.z)), add(mul(r.y, r.y), mul(r.w, r.w)));
  const __m256d off = _mm256_andnot_pd(c.sign, sub(n2, c.one));
  if (_mm256_movemask_pd(_mm256_cmp_pd(off, set(kRenormaliseLimit), _CMP_NLE_UQ)) != 0) return false;
  const __m256d k = sub(set(1.5), mul(set(0.5), n2));
  avx2::store3(p.w + i, w);
  avx2::store4(p.q + i, {mul(k, r.x), mul(k, r.y), mul(k, r.z), mul(k, r.w)});
  return true;
}

/// translate() and rotate() on particles i .. i + 3.
[[gnu::target("avx2")]] void group_avx2(const ParticlePass& p, std::size_t i, const Lanes& c) {
  V3 f = avx2::load3(p.f + i), v = avx2::load3(p.v + i);
  V3 t{}, w{};  // torques and ω exist only with rotations (BodyForces::rotation is the scene's)
  if (p.rotation) {
    t = avx2::load3(p.t + i);
    w = avx2::load3(p.w + i);
  }
  if (p.body_on) {
    body_avx2(p.body, i, f, t, v, w, c);
    avx2::store3(p.f + i, f);
    if (p.rotation) avx2::store3(p.t + i, t);
  }
  const __m256d s = mul(c.h, _mm256_loadu_pd(p.inv_mass + i));
  if (p.pending) v = plus(v, scale(s, f));
  v = plus(v, scale(s, f));
  avx2::store3(p.v + i, v);
  avx2::store3(p.x + i, plus(avx2::load3(p.x + i), scale(c.dt, v)));
  if (p.rotation && !rotate_avx2(p, i, t, w, c)) {
    for (std::size_t k = i; k < i + 4; ++k) rotate(p, k);
  }
}

[[gnu::target("avx2")]] void pass_avx2(const ParticlePass& p, std::size_t begin, std::size_t end) {
  const Lanes c{set(p.h), set(p.dt), _mm256_setzero_pd(), set(1.0), set(-0.0)};
  std::size_t i = begin;
  for (; i + 4 <= end; i += 4) group_avx2(p, i, c);
  pass_scalar(p, i, end);
}
#endif

}  // namespace

bool particle_pass_avx2() {
#ifdef RDEA_DEM_AVX2
  static const bool on = [] {
    if (env_flag("RDEA_DEM_NO_AVX2")) return false;
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return on;
#else
  return false;
#endif
}

void run_particle_pass(const ParticlePass& p, std::size_t begin, std::size_t end, bool avx2) {
#ifdef RDEA_DEM_AVX2
  if (avx2) return pass_avx2(p, begin, end);
#endif
  (void)avx2;
  pass_scalar(p, begin, end);
}

}  // namespace rdea::dem
