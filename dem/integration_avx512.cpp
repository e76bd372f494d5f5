// The particle pass on 8 particles per AVX-512 register (integration_simd.hpp). This file is
// compiled with -ffp-contract=off (dem/CMakeLists.txt): AVX-512 has fused multiply-adds, and
// contracting a multiplication and an addition into one would change the bits against the AVX2
// and per-particle builds.
#include "dem/integration.hpp"

#ifdef RDEA_DEM_AVX512_PASS
#include <immintrin.h>

#define RDEA_PASS_TARGET "avx512f,avx512dq,avx512vl,avx2"
#define RDEA_PASS_NS pass_avx512_build
#include "dem/integration_simd.hpp"

namespace rdea::dem {
namespace {

namespace b = pass_avx512_build;
#define RDEA_AVX512_FN [[gnu::target(RDEA_PASS_TARGET), gnu::always_inline]] static inline

/// The AVX-512 primitives of integration_simd.hpp: 8 particles per register. The row loads and
/// stores move 8 consecutive Vec3 (24 doubles) or quaternions (32) to one register per component
/// and back by two-source permutes; GCC 12's plain 512-bit shuffles start from an undefined
/// register and trip -Wuninitialized, the permutes do not.
struct Avx512 {
  using V = __m512d;
  static constexpr std::size_t L = 8;
  RDEA_AVX512_FN V mul(V a, V c) { return _mm512_mul_pd(a, c); }
  RDEA_AVX512_FN V add(V a, V c) { return _mm512_add_pd(a, c); }
  RDEA_AVX512_FN V sub(V a, V c) { return _mm512_sub_pd(a, c); }
  RDEA_AVX512_FN V set(double a) { return _mm512_set1_pd(a); }
  RDEA_AVX512_FN V andnot(V a, V c) { return _mm512_andnot_pd(a, c); }
  RDEA_AVX512_FN V xor_(V a, V c) { return _mm512_xor_pd(a, c); }
  RDEA_AVX512_FN V ones_where_gt(V a, V c, V one) {
    return _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(a, c, _CMP_GT_OQ), one);
  }
  RDEA_AVX512_FN V ones_where_lt(V a, V c, V one) {
    return _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(a, c, _CMP_LT_OQ), one);
  }
  RDEA_AVX512_FN bool all_lt(V a, V c) { return _mm512_cmp_pd_mask(a, c, _CMP_LT_OQ) == 0xFF; }
  RDEA_AVX512_FN bool any_nle(V a, V c) { return _mm512_cmp_pd_mask(a, c, _CMP_NLE_UQ) != 0; }
  RDEA_AVX512_FN V load(const double* p) { return _mm512_loadu_pd(p); }
  RDEA_AVX512_FN void store(double* p, V a) { _mm512_storeu_pd(p, a); }
  /// Lanes of two sources: index k < 8 picks a[k], k ≥ 8 picks c[k − 8].
  RDEA_AVX512_FN V pick(V a, __m512i k, V c) { return _mm512_permutex2var_pd(a, k, c); }
  RDEA_AVX512_FN __m512i idx(long long i0, long long i1, long long i2, long long i3, long long i4, long long i5,
                             long long i6, long long i7) {
    return _mm512_setr_epi64(i0, i1, i2, i3, i4, i5, i6, i7);
  }

  /// d[0..23] = x0 y0 z0 x1 … z7 in rows r0 = d[0..7], r1 = d[8..15], r2 = d[16..23].
  RDEA_AVX512_FN b::V3<Avx512> load3(const Vec3* p) {
    const double* d = p->data();
    const V r0 = _mm512_loadu_pd(d), r1 = _mm512_loadu_pd(d + 8), r2 = _mm512_loadu_pd(d + 16);
    return {pick(pick(r0, idx(0, 3, 6, 9, 12, 15, 0, 0), r1), idx(0, 1, 2, 3, 4, 5, 10, 13), r2),
            pick(pick(r0, idx(1, 4, 7, 10, 13, 0, 0, 0), r1), idx(0, 1, 2, 3, 4, 8, 11, 14), r2),
            pick(pick(r0, idx(2, 5, 8, 11, 14, 0, 0, 0), r1), idx(0, 1, 2, 3, 4, 9, 12, 15), r2)};
  }
  RDEA_AVX512_FN void store3(Vec3* p, const b::V3<Avx512>& a) {
    double* d = p->data();
    // r0 = x0 y0 z0 x1 y1 z1 x2 y2, r1 = z2 x3 y3 z3 x4 y4 z4 x5, r2 = y5 z5 x6 y6 z6 x7 y7 z7
    _mm512_storeu_pd(d, pick(pick(a.x, idx(0, 8, 0, 1, 9, 0, 2, 10), a.y), idx(0, 1, 8, 3, 4, 9, 6, 7), a.z));
    _mm512_storeu_pd(d + 8, pick(pick(a.x, idx(0, 3, 11, 0, 4, 12, 0, 5), a.y), idx(10, 1, 2, 11, 4, 5, 12, 7), a.z));
    _mm512_storeu_pd(d + 16,
                     pick(pick(a.x, idx(13, 0, 6, 14, 0, 7, 15, 0), a.y), idx(0, 13, 2, 3, 14, 5, 6, 15), a.z));
  }
  /// Quaternions (coefficients x y z w) in rows r0 = q0 q1, r1 = q2 q3, r2 = q4 q5, r3 = q6 q7.
  RDEA_AVX512_FN b::Q4<Avx512> load4(const Quat* p) {
    const double* d = p->coeffs().data();
    const V r0 = _mm512_loadu_pd(d), r1 = _mm512_loadu_pd(d + 8), r2 = _mm512_loadu_pd(d + 16),
            r3 = _mm512_loadu_pd(d + 24);
    const __m512i xy = idx(0, 4, 8, 12, 1, 5, 9, 13), zw = idx(2, 6, 10, 14, 3, 7, 11, 15);
    const V a = pick(r0, xy, r1), c = pick(r2, xy, r3);  // x0..x3 y0..y3 | x4..x7 y4..y7
    const V e = pick(r0, zw, r1), g = pick(r2, zw, r3);  // z0..z3 w0..w3 | z4..z7 w4..w7
    const __m512i lo = idx(0, 1, 2, 3, 8, 9, 10, 11), hi = idx(4, 5, 6, 7, 12, 13, 14, 15);
    return {pick(a, lo, c), pick(a, hi, c), pick(e, lo, g), pick(e, hi, g)};
  }
  RDEA_AVX512_FN void store4(Quat* p, const b::Q4<Avx512>& q) {
    double* d = p->coeffs().data();
    const __m512i lo = idx(0, 1, 2, 3, 8, 9, 10, 11), hi = idx(4, 5, 6, 7, 12, 13, 14, 15);
    const V a = pick(q.x, lo, q.y), c = pick(q.x, hi, q.y);  // x0..x3 y0..y3 | x4..x7 y4..y7
    const V e = pick(q.z, lo, q.w), g = pick(q.z, hi, q.w);
    const __m512i r01 = idx(0, 4, 8, 12, 1, 5, 9, 13), r23 = idx(2, 6, 10, 14, 3, 7, 11, 15);
    _mm512_storeu_pd(d, pick(a, r01, e));
    _mm512_storeu_pd(d + 8, pick(a, r23, e));
    _mm512_storeu_pd(d + 16, pick(c, r01, g));
    _mm512_storeu_pd(d + 24, pick(c, r23, g));
  }
};
#undef RDEA_AVX512_FN

}  // namespace

namespace detail {
[[gnu::target(RDEA_PASS_TARGET)]] void pass_avx512(const ParticlePass& p, std::size_t begin, std::size_t end) {
  pass_avx512_build::pass<Avx512>(p, begin, end);
}
}  // namespace detail

}  // namespace rdea::dem
#endif
