#pragma once
/// AVX2 shuffles shared by the SIMD loops (bond_block.hpp, integration.cpp): 4 particles' Vec3
/// or Quat rows to one register per component and back. Plain AVX2, no FMA, so any caller built
/// for AVX2 (with or without FMA) can inline them; shuffles only, so the values are unchanged.

#if defined(__x86_64__) && defined(__GNUC__)
#define RDEA_DEM_AVX2 1
#include <immintrin.h>

#include "dem/types.hpp"

namespace rdea::dem::avx2 {

/// Rows r0..r3 (4 doubles each) to columns c0..c3.
[[gnu::target("avx2"), gnu::always_inline]] inline void transpose4(__m256d r0, __m256d r1, __m256d r2, __m256d r3,
                                                                 __m256d& c0, __m256d& c1, __m256d& c2, __m256d& c3) {
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1);  // r0[0] r1[0] r0[2] r1[2]
  const __m256d t1 = _mm256_unpackhi_pd(r0, r1);  // r0[1] r1[1] r0[3] r1[3]
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3);
  const __m256d t3 = _mm256_unpackhi_pd(r2, r3);
  c0 = _mm256_permute2f128_pd(t0, t2, 0x20);  // r0[0] r1[0] r2[0] r3[0]
  c1 = _mm256_permute2f128_pd(t1, t3, 0x20);
  c2 = _mm256_permute2f128_pd(t0, t2, 0x31);
  c3 = _mm256_permute2f128_pd(t1, t3, 0x31);
}

/// Four consecutive Vec3 (12 doubles, a0 a1 a2 b0 | b1 b2 c0 c1 | c2 d0 d1 d2) as x, y, z lanes.
struct V3 {
  __m256d x, y, z;
};
[[gnu::target("avx2"), gnu::always_inline]] inline V3 load3(const Vec3* p) {
  const double* d = p->data();
  const __m256d r0 = _mm256_loadu_pd(d), r1 = _mm256_loadu_pd(d + 4), r2 = _mm256_loadu_pd(d + 8);
  const __m256d a = _mm256_permute2f128_pd(r0, r1, 0x30);  // a0 a1 c0 c1
  const __m256d b = _mm256_permute2f128_pd(r0, r2, 0x21);  // a2 b0 c2 d0
  const __m256d c = _mm256_permute2f128_pd(r1, r2, 0x30);  // b1 b2 d1 d2
  return {_mm256_shuffle_pd(a, b, 0xA), _mm256_shuffle_pd(a, c, 0x5), _mm256_shuffle_pd(b, c, 0xA)};
}
[[gnu::target("avx2"), gnu::always_inline]] inline void store3(Vec3* p, const V3& v) {
  double* d = p->data();
  const __m256d a = _mm256_unpacklo_pd(v.x, v.y);       // a0 a1 c0 c1
  const __m256d b = _mm256_shuffle_pd(v.z, v.x, 0xA);   // a2 b0 c2 d0
  const __m256d c = _mm256_unpackhi_pd(v.y, v.z);       // b1 b2 d1 d2
  _mm256_storeu_pd(d, _mm256_permute2f128_pd(a, b, 0x20));
  _mm256_storeu_pd(d + 4, _mm256_permute2f128_pd(c, a, 0x30));
  _mm256_storeu_pd(d + 8, _mm256_permute2f128_pd(b, c, 0x31));
}

/// Four consecutive quaternions (coefficients x y z w each) as x, y, z, w lanes.
struct Q4 {
  __m256d x, y, z, w;
};
[[gnu::target("avx2"), gnu::always_inline]] inline Q4 load4(const Quat* p) {
  const double* d = p->coeffs().data();
  Q4 q;
  transpose4(_mm256_loadu_pd(d), _mm256_loadu_pd(d + 4), _mm256_loadu_pd(d + 8), _mm256_loadu_pd(d + 12), q.x, q.y,
             q.z, q.w);
  return q;
}
[[gnu::target("avx2"), gnu::always_inline]] inline void store4(Quat* p, const Q4& q) {
  double* d = p->coeffs().data();
  __m256d r0, r1, r2, r3;
  transpose4(q.x, q.y, q.z, q.w, r0, r1, r2, r3);
  _mm256_storeu_pd(d, r0);
  _mm256_storeu_pd(d + 4, r1);
  _mm256_storeu_pd(d + 8, r2);
  _mm256_storeu_pd(d + 12, r3);
}

}  // namespace rdea::dem::avx2
#endif
