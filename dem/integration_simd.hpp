#pragma once
/// The particle pass (integration.hpp) on L particles per register, written once for any width:
/// integration.cpp instantiates it for AVX2 (4 lanes), integration_avx512.cpp for AVX-512 (8
/// lanes). Each includes this header after defining RDEA_PASS_TARGET (the functions' target) and
/// RDEA_PASS_NS (a namespace of its own, so the two builds are different functions), and passes
/// a traits struct S with the vector type V, the width L and the primitives (mul, add, sub, set,
/// bit operations, comparisons, row loads and stores). The same multiplications and additions in
/// the same order as the per-particle code and no fused multiply-add (integration_avx512.cpp is
/// compiled with -ffp-contract=off; AVX2 has no FMA), so every build gives the same bits.

#include <cstddef>

#include "dem/particle_pass.hpp"


#if !defined(RDEA_PASS_TARGET) || !defined(RDEA_PASS_NS)
#error "define RDEA_PASS_TARGET and RDEA_PASS_NS before including dem/integration_simd.hpp"
#endif

#define RDEA_PASS_FN [[gnu::target(RDEA_PASS_TARGET), gnu::always_inline]] inline

namespace rdea::dem::RDEA_PASS_NS {

// Templates on the traits S, not on its vector type (a vector type as a template argument loses
// its attributes: -Wignored-attributes).
template <class S>
using VecOf = typename S::V;  ///< the traits' vector type
template <class S>
struct V3 {
  VecOf<S> x, y, z;
};
template <class S>
struct Q4 {
  VecOf<S> x, y, z, w;
};
template <class S>
struct Lanes {
  VecOf<S> h, dt, zero, one, sign;
};

/// (a·b) as Eigen evaluates a Vec3 dot product: (a_x b_x + a_y b_y) + a_z b_z.
template <class S>
RDEA_PASS_FN VecOf<S> dot(const V3<S>& a, const V3<S>& b) {
  return S::add(S::add(S::mul(a.x, b.x), S::mul(a.y, b.y)), S::mul(a.z, b.z));
}
template <class S>
RDEA_PASS_FN V3<S> scale(VecOf<S> s, const V3<S>& a) {
  return {S::mul(s, a.x), S::mul(s, a.y), S::mul(s, a.z)};
}
template <class S>
RDEA_PASS_FN V3<S> plus(const V3<S>& a, const V3<S>& b) {
  return {S::add(a.x, b.x), S::add(a.y, b.y), S::add(a.z, b.z)};
}

/// Cundall's local damping of one component, as BodyForces::apply: d = (−λ |l|) sign(u).
template <class S>
RDEA_PASS_FN VecOf<S> local_term(VecOf<S> load, VecOf<S> u, VecOf<S> lambda, const Lanes<S>& c) {
  const VecOf<S> sg = S::sub(S::ones_where_gt(u, c.zero, c.one), S::ones_where_lt(u, c.zero, c.one));
  return S::mul(S::mul(lambda, S::andnot(c.sign, load)), sg);
}
/// l + d for the three components, and work − (d·u) in Eigen's sum order.
template <class S>
RDEA_PASS_FN V3<S> local_damp(const V3<S>& l, const V3<S>& u, VecOf<S> lambda, VecOf<S>& work,
                              const Lanes<S>& c) {
  const V3<S> d{local_term<S>(l.x, u.x, lambda, c), local_term<S>(l.y, u.y, lambda, c),
                local_term<S>(l.z, u.z, lambda, c)};
  work = S::sub(work, dot<S>(d, u));
  return plus<S>(l, d);
}

/// BodyForces::apply on L particles (f, t in registers; the damping work stored).
template <class S>
RDEA_PASS_FN void body(const BodyForces& b, std::size_t i, V3<S>& f, V3<S>& t, const V3<S>& v, const V3<S>& w,
                       const Lanes<S>& c) {
  const VecOf<S> m = S::load(b.mass + i);
  if (b.has_gravity) {
    f = plus<S>(f, {S::mul(m, S::set(b.gravity.x())), S::mul(m, S::set(b.gravity.y())),
                    S::mul(m, S::set(b.gravity.z()))});
  }
  VecOf<S> work;
  if (b.damping == DampingType::viscous) {
    const V3<S> fd = scale<S>(S::mul(S::set(-b.nu), m), v);
    f = plus<S>(f, fd);
    work = S::xor_(dot<S>(fd, v), c.sign);  // −(f_d·v)
    if (b.rotation) {
      const V3<S> td = scale<S>(S::mul(S::set(-b.nu), S::load(b.inertia + i)), w);
      t = plus<S>(t, td);
      work = S::sub(work, dot<S>(td, w));
    }
  } else if (b.damping == DampingType::local) {
    const VecOf<S> lambda = S::set(-b.nu);
    work = c.zero;
    f = local_damp<S>(f, v, lambda, work, c);
    if (b.rotation) t = local_damp<S>(t, w, lambda, work, c);
  } else {
    return;
  }
  S::store(b.damping_work + i, S::add(S::load(b.damping_work + i), S::mul(work, c.dt)));
}

/// The product r q of Eigen's SSE2 quaternion product (Geometry_SIMD.h), term by term.
template <class S>
RDEA_PASS_FN Q4<S> product(const Q4<S>& r, const Q4<S>& b) {
  using s = S;
  return {s::sub(s::add(s::mul(r.w, b.x), s::mul(r.y, b.z)), s::sub(s::mul(r.z, b.y), s::mul(r.x, b.w))),
          s::add(s::add(s::mul(r.w, b.y), s::mul(r.y, b.w)), s::sub(s::mul(r.z, b.x), s::mul(r.x, b.z))),
          s::add(s::sub(s::mul(r.w, b.z), s::mul(r.y, b.x)), s::add(s::mul(r.z, b.w), s::mul(r.x, b.y))),
          s::sub(s::sub(s::mul(r.w, b.w), s::mul(r.y, b.y)), s::add(s::mul(r.z, b.z), s::mul(r.x, b.x)))};
}

/// 1 − h2 (c1 − h2 (c2 − h2 c3)): cos h and sin(h)/h of the half angle by their series, in the
/// per-particle code's order (quaternion_from_rotation_vector).
template <class S>
RDEA_PASS_FN VecOf<S> series(VecOf<S> h2, const Lanes<S>& c, double c1, double c2, double c3) {
  return S::sub(c.one, S::mul(h2, S::sub(S::set(c1), S::mul(h2, S::sub(S::set(c2), S::mul(h2, S::set(c3)))))));
}

/// The rotation of L particles; false (nothing stored) when a lane needs the per-particle path:
/// |ω dt|/2 outside the series (quaternion_from_rotation_vector) or |q|² off 1 by > 1e-8.
template <class S>
RDEA_PASS_FN bool rotate(const ParticlePass& p, std::size_t i, const V3<S>& t, V3<S> w, const Lanes<S>& c) {
  const VecOf<S> s = S::mul(c.h, S::load(p.inv_inertia + i));
  if (p.pending) w = plus<S>(w, scale<S>(s, t));
  w = plus<S>(w, scale<S>(s, t));
  const V3<S> phi = scale<S>(c.dt, w);
  const VecOf<S> h2 = S::mul(S::set(0.25), dot<S>(phi, phi));
  if (!S::all_lt(h2, S::set(kRotationSeriesH2))) return false;
  const VecOf<S> cs = series<S>(h2, c, 0.5, 1.0 / 24.0, 1.0 / 720.0);
  const VecOf<S> sh = series<S>(h2, c, 1.0 / 6.0, 1.0 / 120.0, 1.0 / 5040.0);
  const V3<S> u = scale<S>(S::mul(S::set(0.5), sh), phi);
  const Q4<S> r = product<S>({u.x, u.y, u.z, cs}, S::load4(p.q + i));
  // |r|² as Eigen sums a 4-vector: (x² + z²) + (y² + w²).
  const VecOf<S> n2 =
      S::add(S::add(S::mul(r.x, r.x), S::mul(r.z, r.z)), S::add(S::mul(r.y, r.y), S::mul(r.w, r.w)));
  const VecOf<S> off = S::andnot(c.sign, S::sub(n2, c.one));
  if (S::any_nle(off, S::set(kRenormaliseLimit))) return false;
  const VecOf<S> k = S::sub(S::set(1.5), S::mul(S::set(0.5), n2));
  S::store3(p.w + i, w);
  S::store4(p.q + i, {S::mul(k, r.x), S::mul(k, r.y), S::mul(k, r.z), S::mul(k, r.w)});
  return true;
}

/// Body forces, both half kicks, the drift and the rotation of particles i .. i + L − 1.
template <class S>
RDEA_PASS_FN void group(const ParticlePass& p, std::size_t i, const Lanes<S>& c) {
  V3<S> f = S::load3(p.f + i), v = S::load3(p.v + i);
  V3<S> t{}, w{};  // torques and ω exist only with rotations (BodyForces::rotation is the scene's)
  if (p.rotation) {
    t = S::load3(p.t + i);
    w = S::load3(p.w + i);
  }
  if (p.body_on) {
    body<S>(p.body, i, f, t, v, w, c);
    S::store3(p.f + i, f);
    if (p.rotation) S::store3(p.t + i, t);
  }
  const VecOf<S> s = S::mul(c.h, S::load(p.inv_mass + i));
  if (p.pending) v = plus<S>(v, scale<S>(s, f));
  v = plus<S>(v, scale<S>(s, f));
  S::store3(p.v + i, v);
  S::store3(p.x + i, plus<S>(S::load3(p.x + i), scale<S>(c.dt, v)));
  if (p.rotation && !rotate<S>(p, i, t, w, c)) {
    for (std::size_t k = i; k < i + S::L; ++k) detail::rotate_scalar(p, k);
  }
}

/// Particles [begin, end): groups of L, the rest per particle.
template <class S>
RDEA_PASS_FN void pass(const ParticlePass& p, std::size_t begin, std::size_t end) {
  const Lanes<S> c{S::set(p.h), S::set(p.dt), S::set(0.0), S::set(1.0), S::set(-0.0)};
  std::size_t i = begin;
  for (; i + S::L <= end; i += S::L) group<S>(p, i, c);
  detail::pass_scalar(p, i, end);
}

}  // namespace rdea::dem::RDEA_PASS_NS

#undef RDEA_PASS_FN
