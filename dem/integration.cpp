#include "dem/integration.hpp"

#include "dem/cpu_features.hpp"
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

}  // namespace

namespace detail {
void pass_scalar(const ParticlePass& p, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) translate(p, i);
  if (p.rotation) {
    for (std::size_t i = begin; i < end; ++i) rotate(p, i);
  }
}
void rotate_scalar(const ParticlePass& p, std::size_t i) { rotate(p, i); }
}  // namespace detail

}  // namespace rdea::dem

#ifdef RDEA_DEM_AVX2
#define RDEA_PASS_TARGET "avx2"
#define RDEA_PASS_NS pass_avx2_build
#include "dem/integration_simd.hpp"
#undef RDEA_PASS_TARGET
#undef RDEA_PASS_NS

namespace rdea::dem {
namespace {

/// The AVX2 primitives of integration_simd.hpp: 4 particles per register.
struct Avx2 {
  using V = __m256d;
  static constexpr std::size_t L = 4;
#define RDEA_AVX2_FN [[gnu::target("avx2"), gnu::always_inline]] static inline
  RDEA_AVX2_FN V mul(V a, V b) { return _mm256_mul_pd(a, b); }
  RDEA_AVX2_FN V add(V a, V b) { return _mm256_add_pd(a, b); }
  RDEA_AVX2_FN V sub(V a, V b) { return _mm256_sub_pd(a, b); }
  RDEA_AVX2_FN V set(double a) { return _mm256_set1_pd(a); }
  RDEA_AVX2_FN V andnot(V a, V b) { return _mm256_andnot_pd(a, b); }
  RDEA_AVX2_FN V xor_(V a, V b) { return _mm256_xor_pd(a, b); }
  RDEA_AVX2_FN V ones_where_gt(V a, V b, V one) { return _mm256_and_pd(_mm256_cmp_pd(a, b, _CMP_GT_OQ), one); }
  RDEA_AVX2_FN V ones_where_lt(V a, V b, V one) { return _mm256_and_pd(_mm256_cmp_pd(a, b, _CMP_LT_OQ), one); }
  RDEA_AVX2_FN bool all_lt(V a, V b) { return _mm256_movemask_pd(_mm256_cmp_pd(a, b, _CMP_LT_OQ)) == 0xF; }
  RDEA_AVX2_FN bool any_nle(V a, V b) { return _mm256_movemask_pd(_mm256_cmp_pd(a, b, _CMP_NLE_UQ)) != 0; }
  RDEA_AVX2_FN V load(const double* p) { return _mm256_loadu_pd(p); }
  RDEA_AVX2_FN void store(double* p, V a) { _mm256_storeu_pd(p, a); }
  RDEA_AVX2_FN pass_avx2_build::V3<Avx2> load3(const Vec3* p) {
    const avx2::V3 r = avx2::load3(p);
    return {r.x, r.y, r.z};
  }
  RDEA_AVX2_FN void store3(Vec3* p, const pass_avx2_build::V3<Avx2>& a) { avx2::store3(p, {a.x, a.y, a.z}); }
  RDEA_AVX2_FN pass_avx2_build::Q4<Avx2> load4(const Quat* p) {
    const avx2::Q4 r = avx2::load4(p);
    return {r.x, r.y, r.z, r.w};
  }
  RDEA_AVX2_FN void store4(Quat* p, const pass_avx2_build::Q4<Avx2>& a) { avx2::store4(p, {a.x, a.y, a.z, a.w}); }
#undef RDEA_AVX2_FN
};

[[gnu::target("avx2")]] void pass_avx2(const ParticlePass& p, std::size_t begin, std::size_t end) {
  pass_avx2_build::pass<Avx2>(p, begin, end);
}

}  // namespace
#endif

namespace detail {
#ifdef RDEA_DEM_AVX512_PASS
void pass_avx512(const ParticlePass& p, std::size_t begin, std::size_t end);  // integration_avx512.cpp
#endif
}  // namespace detail

bool particle_pass_supported(PassIsa isa) {
  if (isa == PassIsa::scalar) return true;
#ifdef RDEA_DEM_AVX2
  if (isa == PassIsa::avx2) return cpu_has_avx2();
#ifdef RDEA_DEM_AVX512_PASS
  return cpu_has_avx512();
#endif
#endif
  return false;
}

PassIsa particle_pass_isa() {
  static const PassIsa isa = [] {
    if (env_flag("RDEA_DEM_NO_AVX2") || !particle_pass_supported(PassIsa::avx2)) return PassIsa::scalar;
    if (env_flag("RDEA_DEM_NO_AVX512") || !particle_pass_supported(PassIsa::avx512)) return PassIsa::avx2;
    return PassIsa::avx512;
  }();
  return isa;
}

void run_particle_pass(const ParticlePass& p, std::size_t begin, std::size_t end, PassIsa isa) {
#ifdef RDEA_DEM_AVX512_PASS
  if (isa == PassIsa::avx512) return detail::pass_avx512(p, begin, end);
#endif
#ifdef RDEA_DEM_AVX2
  if (isa != PassIsa::scalar) return pass_avx2(p, begin, end);
#endif
  (void)isa;
  detail::pass_scalar(p, begin, end);
}

}  // namespace rdea::dem
