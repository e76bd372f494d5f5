#pragma once
/// The parallel-bond force law (bond_kernels.hpp) for a block of W bonds at once, written lane by
/// lane over flat arrays so the compiler turns it into SIMD code (W doubles per operation).
/// Branch-free: the short-arc sign and the rotation-vector sign are selects, and the rotation
/// vector always uses its series. A lane whose relative rotation is outside the series' range
/// (θ ≥ 5.7°) or whose L1 bound of the breakage criterion reaches 1 is flagged `exact`: the loop
/// then computes that bond with the scalar kernel, which decides breakage exactly. Same formulas
/// as bond_force<true>, on the constants of a BondPack (bonds.hpp); docs/theory.md ("Parallel
/// bond"). The ends' x and q are gathered first (scalar, or by row loads and a transpose in the
/// AVX2 build), then the lanes are computed.

#include <cmath>
#include <cstddef>

#include "dem/bond_loop.hpp"
#include "dem/simd_avx2.hpp"

namespace rdea::dem {

/// The two ends of W bonds, per lane: x_j − x_i and both orientations.
template <std::size_t W>
struct BondEnds {
  alignas(64) double dx[W], dy[W], dz[W];
  alignas(64) double aw[W], ax[W], ay[W], az[W];  // q_i
  alignas(64) double bw[W], bx[W], by[W], bz[W];  // q_j
};

/// Scalar gather of lanes o0 .. o0 + W − 1 of pack P.
template <std::size_t W>
[[gnu::always_inline]] inline void gather_ends(const BondLoop& l, const BondPack& P, std::size_t o0, BondEnds<W>& e) {
  for (std::size_t w = 0; w < W; ++w) {
    const Vec3& xi = l.x[P.i[o0 + w]];
    const Vec3& xj = l.x[P.j[o0 + w]];
    e.dx[w] = xj.x() - xi.x();
    e.dy[w] = xj.y() - xi.y();
    e.dz[w] = xj.z() - xi.z();
    const Quat& qi = l.q[P.i[o0 + w]];
    const Quat& qj = l.q[P.j[o0 + w]];
    e.aw[w] = qi.w(); e.ax[w] = qi.x(); e.ay[w] = qi.y(); e.az[w] = qi.z();
    e.bw[w] = qj.w(); e.bx[w] = qj.x(); e.by[w] = qj.y(); e.bz[w] = qj.z();
  }
}

#ifdef RDEA_DEM_AVX2
#define RDEA_DEM_AVX2_GATHER 1
using avx2::transpose4;
// The AVX2 gather (bond_loops.cpp's AVX2 build): 4 lanes by 256-bit row loads and a 4 × 4
// transpose in registers instead of 56 scalar loads and stores — the same values as the scalar
// gather, so the same results to the last bit.
// x is 3 doubles: a masked load reads x, y, z and no byte past them (the last particle's too).
[[gnu::target("avx2,fma"), gnu::always_inline]] inline __m256d row_x(const Vec3& x) {
  return _mm256_maskload_pd(x.data(), _mm256_set_epi64x(0, -1, -1, -1));
}
[[gnu::target("avx2,fma"), gnu::always_inline]] inline __m256d row_q(const Quat& q) {
  return _mm256_loadu_pd(q.coeffs().data());  // x y z w
}
/// Lanes w .. w + 3 of e from lanes o0 + w .. o0 + w + 3 of pack P.
template <std::size_t W>
[[gnu::target("avx2,fma"), gnu::always_inline]] inline void gather4_avx2(const BondLoop& l, const BondPack& P,
                                                                       std::size_t o0, std::size_t w, BondEnds<W>& e) {
  const std::uint32_t* const I = P.i + o0 + w;
  const std::uint32_t* const J = P.j + o0 + w;
  __m256d ix, iy, iz, iw, jx, jy, jz, jw;
  transpose4(row_x(l.x[I[0]]), row_x(l.x[I[1]]), row_x(l.x[I[2]]), row_x(l.x[I[3]]), ix, iy, iz, iw);
  transpose4(row_x(l.x[J[0]]), row_x(l.x[J[1]]), row_x(l.x[J[2]]), row_x(l.x[J[3]]), jx, jy, jz, jw);
  _mm256_store_pd(e.dx + w, _mm256_sub_pd(jx, ix));
  _mm256_store_pd(e.dy + w, _mm256_sub_pd(jy, iy));
  _mm256_store_pd(e.dz + w, _mm256_sub_pd(jz, iz));
  transpose4(row_q(l.q[I[0]]), row_q(l.q[I[1]]), row_q(l.q[I[2]]), row_q(l.q[I[3]]), ix, iy, iz, iw);
  _mm256_store_pd(e.ax + w, ix);
  _mm256_store_pd(e.ay + w, iy);
  _mm256_store_pd(e.az + w, iz);
  _mm256_store_pd(e.aw + w, iw);
  transpose4(row_q(l.q[J[0]]), row_q(l.q[J[1]]), row_q(l.q[J[2]]), row_q(l.q[J[3]]), jx, jy, jz, jw);
  _mm256_store_pd(e.bx + w, jx);
  _mm256_store_pd(e.by + w, jy);
  _mm256_store_pd(e.bz + w, jz);
  _mm256_store_pd(e.bw + w, jw);
}

// The AVX-512 build's gather: the same values for all 8 lanes in 512-bit registers, lanes w and
// w + 4 of a row in one register, so a transpose gives 8 lanes per component with half the
// shuffles, and each component is written by one 64-byte store — the block kernel's 64-byte load
// then takes it straight from the store (two 32-byte stores under one load cannot be forwarded,
// and `perf annotate` put 10 % of the block kernel's samples on those loads).
#define RDEA_AVX512_GATHER_TARGET "avx512f,avx512dq,avx512vl,avx2,fma"
/// Rows r0..r3, each two 4-double rows (lanes w | w + 4), to columns: c_k holds component k of
/// lanes 0 1 2 3 | 4 5 6 7 (the AVX2 transpose4 in each 256-bit half).
[[gnu::target(RDEA_AVX512_GATHER_TARGET), gnu::always_inline]] inline void transpose4x2(
    __m512d r0, __m512d r1, __m512d r2, __m512d r3, __m512d& c0, __m512d& c1, __m512d& c2, __m512d& c3) {
  // (the maskz forms with a full mask: GCC 12's plain forms start from an undefined register and
  // trip -Wuninitialized; the same instructions)
  const __m512d t0 = _mm512_maskz_unpacklo_pd(0xFF, r0, r1);  // r0[0] r1[0] r0[2] r1[2] | r0[4] r1[4] ...
  const __m512d t1 = _mm512_maskz_unpackhi_pd(0xFF, r0, r1);
  const __m512d t2 = _mm512_maskz_unpacklo_pd(0xFF, r2, r3);
  const __m512d t3 = _mm512_maskz_unpackhi_pd(0xFF, r2, r3);
  const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);  // (index ≥ 8: the second operand)
  const __m512i hi = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  c0 = _mm512_permutex2var_pd(t0, lo, t2);
  c1 = _mm512_permutex2var_pd(t1, lo, t3);
  c2 = _mm512_permutex2var_pd(t0, hi, t2);
  c3 = _mm512_permutex2var_pd(t1, hi, t3);
}
/// a | b in one register.
[[gnu::target(RDEA_AVX512_GATHER_TARGET), gnu::always_inline]] inline __m512d rows2(__m256d a, __m256d b) {
  return _mm512_maskz_insertf64x4(0xFF, _mm512_maskz_insertf64x4(0xFF, _mm512_setzero_pd(), a, 0), b, 1);
}
/// x of particles a | b, masked as in row_x (no byte past z).
[[gnu::target(RDEA_AVX512_GATHER_TARGET), gnu::always_inline]] inline __m512d rows_x(const Vec3& a, const Vec3& b) {
  return rows2(_mm256_maskz_loadu_pd(0x7, a.data()), _mm256_maskz_loadu_pd(0x7, b.data()));
}
[[gnu::target(RDEA_AVX512_GATHER_TARGET), gnu::always_inline]] inline __m512d rows_q(const Quat& a, const Quat& b) {
  return rows2(_mm256_loadu_pd(a.coeffs().data()), _mm256_loadu_pd(b.coeffs().data()));
}
/// All 8 lanes of e from pack P (a block of 8 is a whole pack).
[[gnu::target(RDEA_AVX512_GATHER_TARGET), gnu::always_inline]] inline void gather8_avx512(const BondLoop& l,
                                                                                         const BondPack& P,
                                                                                         BondEnds<8>& e) {
  static_assert(kBondPack == 8, "one block of 8 is one pack");
  const std::uint32_t* const I = P.i;
  const std::uint32_t* const J = P.j;
  const Vec3* const x = l.x;
  const Quat* const q = l.q;
  __m512d ix, iy, iz, iw, jx, jy, jz, jw;
  transpose4x2(rows_x(x[I[0]], x[I[4]]), rows_x(x[I[1]], x[I[5]]), rows_x(x[I[2]], x[I[6]]),
               rows_x(x[I[3]], x[I[7]]), ix, iy, iz, iw);
  transpose4x2(rows_x(x[J[0]], x[J[4]]), rows_x(x[J[1]], x[J[5]]), rows_x(x[J[2]], x[J[6]]),
               rows_x(x[J[3]], x[J[7]]), jx, jy, jz, jw);
  _mm512_store_pd(e.dx, _mm512_sub_pd(jx, ix));
  _mm512_store_pd(e.dy, _mm512_sub_pd(jy, iy));
  _mm512_store_pd(e.dz, _mm512_sub_pd(jz, iz));
  transpose4x2(rows_q(q[I[0]], q[I[4]]), rows_q(q[I[1]], q[I[5]]), rows_q(q[I[2]], q[I[6]]),
               rows_q(q[I[3]], q[I[7]]), ix, iy, iz, iw);
  _mm512_store_pd(e.ax, ix);
  _mm512_store_pd(e.ay, iy);
  _mm512_store_pd(e.az, iz);
  _mm512_store_pd(e.aw, iw);
  transpose4x2(rows_q(q[J[0]], q[J[4]]), rows_q(q[J[1]], q[J[5]]), rows_q(q[J[2]], q[J[6]]),
               rows_q(q[J[3]], q[J[7]]), jx, jy, jz, jw);
  _mm512_store_pd(e.bx, jx);
  _mm512_store_pd(e.by, jy);
  _mm512_store_pd(e.bz, jz);
  _mm512_store_pd(e.bw, jw);
}
#endif

template <std::size_t W>
struct BondBlock {
  // Per-bond results: force on i (j gets −f), torques on i and j, and the flag.
  double fx[W], fy[W], fz[W];
  double tix[W], tiy[W], tiz[W];
  double tjx[W], tjy[W], tjz[W];
  double exact[W];  // 1: compute this bond with the scalar kernel (a double, so the whole block is one vector width)
};

/// Bonds k0 .. k0 + W − 1 of pack k0 / kBondPack (k0 a multiple of W; lanes past the last bond
/// repeat it and are ignored), their ends already gathered into `ends`.
template <std::size_t W>
[[gnu::always_inline]] inline void bond_block_ends(const BondLoop& l, std::size_t k0, const BondEnds<W>& ends,
                                                   BondBlock<W>& o) {
  static_assert(kBondPack % W == 0, "a block lies inside one pack");
  const BondPack& P = l.packs[k0 / kBondPack];
  const std::size_t o0 = k0 % kBondPack;
  const double *dx = ends.dx, *dy = ends.dy, *dz = ends.dz;
  const double *aw = ends.aw, *ax = ends.ax, *ay = ends.ay, *az = ends.az;
  const double *bw = ends.bw, *bx = ends.bx, *by = ends.by, *bz = ends.bz;
  const double* const rest = P.rest + o0;
  const double* const kn = P.kn + o0;
  const double* const rad = P.radius + o0;
  const double* const e = P.kn_per_strength + o0;
  const double* const rx = P.ref_x + o0;
  const double* const ry = P.ref_y + o0;
  const double* const rz = P.ref_z + o0;
  const double g = l.law.shear_ratio, bq = l.law.bend_quarter, tphi = l.law.tan_phi;
  const double bend_bound = 4.0 * bq * tphi;  // f_b tanφ
#pragma omp simd
  for (std::size_t w = 0; w < W; ++w) {
    const double dist = std::sqrt(dx[w] * dx[w] + dy[w] * dy[w] + dz[w] * dz[w]);
    const double dn = dist - rest[w];
    // Mid frame q_m = q_i ± q_j (shorter arc) and one division for 1/dist and 1/|q_m|².
    const double dot = aw[w] * bw[w] + ax[w] * bx[w] + ay[w] * by[w] + az[w] * bz[w];
    const double sg = dot >= 0.0 ? 1.0 : -1.0;
    const double mw = aw[w] + sg * bw[w], mx = ax[w] + sg * bx[w], my = ay[w] + sg * by[w], mz = az[w] + sg * bz[w];
    const double uu = mx * mx + my * my + mz * mz;
    const double n2 = mw * mw + uu;
    const double r = 1.0 / (dist * n2);
    const double id = r * n2, in2 = r * dist;
    const double nx = dx[w] * id, ny = dy[w] * id, nz = dz[w] * id;
    // a = q_m ref q_m* / |q_m|²
    const double tx = 2.0 * (my * rz[w] - mz * ry[w]);
    const double ty = 2.0 * (mz * rx[w] - mx * rz[w]);
    const double tz = 2.0 * (mx * ry[w] - my * rx[w]);
    const double c0 = mw * mw - uu, c1 = 2.0 * (mx * rx[w] + my * ry[w] + mz * rz[w]);
    const double ax_ = in2 * (c0 * rx[w] + c1 * mx + mw * tx);
    const double ay_ = in2 * (c0 * ry[w] + c1 * my + mw * ty);
    const double az_ = in2 * (c0 * rz[w] + c1 * mz + mw * tz);
    const double an = ax_ * nx + ay_ * ny + az_ * nz;
    const double sx = -dist * (ax_ - an * nx), sy = -dist * (ay_ - an * ny), sz = -dist * (az_ - an * nz);
    // Relative rotation p = q_j q_i*: w = b_w a_w + b·a, v = a_w b − b_w a − b × a.
    double pw = bw[w] * aw[w] + bx[w] * ax[w] + by[w] * ay[w] + bz[w] * az[w];
    double px = aw[w] * bx[w] - bw[w] * ax[w] - (by[w] * az[w] - bz[w] * ay[w]);
    double py = aw[w] * by[w] - bw[w] * ay[w] - (bz[w] * ax[w] - bx[w] * az[w]);
    double pz = aw[w] * bz[w] - bw[w] * az[w] - (bx[w] * ay[w] - by[w] * ax[w]);
    const double s2 = px * px + py * py + pz * pz;
    const double f = (pw < 0.0 ? -2.0 : 2.0) *
                     (1.0 + s2 * (1.0 / 6.0 + s2 * (3.0 / 40.0 + s2 * (5.0 / 112.0 + s2 * (35.0 / 1152.0)))));
    const double thx = f * px, thy = f * py, thz = f * pz;
    const double twist = thx * nx + thy * ny + thz * nz;
    const double bnx = thx - twist * nx, bny = thy - twist * ny, bnz = thz - twist * nz;
    // Forces and moments (k_s, k_b, k_t from k_n, R̄ and BondLaw: bonds.hpp BondPack).
    const double fn = kn[w] * dn;
    const double ks = g * kn[w];
    const double r2kn = kn[w] * rad[w] * rad[w];
    const double kb = bq * r2kn, kt = 0.5 * g * r2kn;
    const double fsx = -ks * sx, fsy = -ks * sy, fsz = -ks * sz;  // shear force on j
    o.fx[w] = fn * nx - fsx;
    o.fy[w] = fn * ny - fsy;
    o.fz[w] = fn * nz - fsz;
    const double h = -0.5 * dist;
    const double msx = h * (ny * fsz - nz * fsy), msy = h * (nz * fsx - nx * fsz), msz = h * (nx * fsy - ny * fsx);
    const double mtw = kt * twist;
    const double mbx = kb * bnx + mtw * nx, mby = kb * bny + mtw * ny, mbz = kb * bnz + mtw * nz;
    o.tix[w] = msx + mbx;
    o.tiy[w] = msy + mby;
    o.tiz[w] = msz + mbz;
    o.tjx[w] = msx - mbx;
    o.tjy[w] = msy - mby;
    o.tjz[w] = msz - mbz;
    // L1 bound of the criterion (|v|₂ ≤ |v|₁), its four terms over e = k_n/(A c); NaN fails both
    // comparisons and flags the lane. The margin covers the rounding of this bound against the
    // scalar kernel's exact criterion, which decides every flagged lane.
    const double bound =
        e[w] * (tphi * dn + g * (std::abs(sx) + std::abs(sy) + std::abs(sz)) +
                rad[w] * (bend_bound * (std::abs(bnx) + std::abs(bny) + std::abs(bnz)) + g * std::abs(twist)));
    o.exact[w] = (bound < 1.0 - 1e-9 && s2 < 0.0025) ? 0.0 : 1.0;
  }
}

/// The same with the scalar gather.
template <std::size_t W>
[[gnu::always_inline]] inline void bond_block(const BondLoop& l, std::size_t k0, BondBlock<W>& o) {
  BondEnds<W> e;
  gather_ends<W>(l, l.packs[k0 / kBondPack], k0 % kBondPack, e);
  bond_block_ends<W>(l, k0, e, o);
}

}  // namespace rdea::dem
