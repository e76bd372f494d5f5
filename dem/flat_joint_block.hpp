#pragma once
/// The intact flat joint's fast path for a block of W joints at once (flat_joint_packs.hpp has the
/// closed forms): the parallel bond's block kernel (bond_block.hpp: the same measures, branch-free,
/// the rotation vector's series) with the joint's four stiffnesses, and instead of the parallel
/// bond's criterion the elements' break bound. A lane whose bound reaches σ_t or c − σ tanφ_b
/// (less a margin), whose relative rotation is past the series' range (θ ≥ 5.7°) or that is NaN is
/// flagged `general`: the loop then runs that joint's element loop (flat_joint_kernels.hpp), which
/// decides every element's break exactly, so the break log is the element loop's.
///
/// A copy of bond_block_ends' measures rather than a shared function: the parallel bond's kernel,
/// its bits and its speed stay untouched by the flat joint (issue 39's constraint).
///
/// Cost: bond_block's ~170 flops per joint and 20 for the bound, whatever the element count.

#include <cmath>
#include <cstddef>

#include "dem/bond_block.hpp"
#include "dem/flat_joint_packs.hpp"

namespace rdea::dem {

template <std::size_t W>
struct FlatJointBlock {
  // Per joint: force on i (j gets −f), torques on i and j, and the flag.
  double fx[W], fy[W], fz[W];
  double tix[W], tiy[W], tiz[W];
  double tjx[W], tjy[W], tjz[W];
  double general[W];  // 1: run this joint's element loop (a double: the block is one vector width)
};

/// Joints k0 .. k0 + W − 1 of pack k0 / kBondPack (k0 a multiple of W), their ends gathered.
template <std::size_t W>
[[gnu::always_inline]] inline void flat_joint_block_ends(const FlatJointPacks& fp, std::size_t k0,
                                                         const BondEnds<W>& ends, FlatJointBlock<W>& o) {
  static_assert(kBondPack % W == 0, "a block lies inside one pack");
  const BondPack& P = fp.geometry[k0 / kBondPack];
  const FlatJointStrengthPack& S = fp.strength[k0 / kBondPack];
  const std::size_t o0 = k0 % kBondPack;
  const double *dx = ends.dx, *dy = ends.dy, *dz = ends.dz;
  const double *aw = ends.aw, *ax = ends.ax, *ay = ends.ay, *az = ends.az;
  const double *bw = ends.bw, *bx = ends.bx, *by = ends.by, *bz = ends.bz;
  const double* const rest = P.rest + o0;
  const double* const kn = P.kn + o0;
  const double* const rad = P.radius + o0;
  const double* const tgap = S.tensile_gap + o0;
  const double* const cgap = S.cohesion_gap + o0;
  const double* const rx = P.ref_x + o0;
  const double* const ry = P.ref_y + o0;
  const double* const rz = P.ref_z + o0;
  const double g = fp.law.shear_ratio, kb_r = fp.law.bend_ratio, kt_r = fp.law.twist_ratio;
  const double rho = fp.law.rho, tpb = fp.law.tan_phi_b;
#pragma omp simd
  for (std::size_t w = 0; w < W; ++w) {
    // The measures, as bond_block_ends computes them.
    const double dist = std::sqrt(dx[w] * dx[w] + dy[w] * dy[w] + dz[w] * dz[w]);
    const double dn = dist - rest[w];
    const double dot = aw[w] * bw[w] + ax[w] * bx[w] + ay[w] * by[w] + az[w] * bz[w];
    const double sg = dot >= 0.0 ? 1.0 : -1.0;
    const double mw = aw[w] + sg * bw[w], mx = ax[w] + sg * bx[w], my = ay[w] + sg * by[w], mz = az[w] + sg * bz[w];
    const double uu = mx * mx + my * my + mz * mz;
    const double n2 = mw * mw + uu;
    const double r = 1.0 / (dist * n2);
    const double id = r * n2, in2 = r * dist;
    const double nx = dx[w] * id, ny = dy[w] * id, nz = dz[w] * id;
    const double tx = 2.0 * (my * rz[w] - mz * ry[w]);
    const double ty = 2.0 * (mz * rx[w] - mx * rz[w]);
    const double tz = 2.0 * (mx * ry[w] - my * rx[w]);
    const double c0 = mw * mw - uu, c1 = 2.0 * (mx * rx[w] + my * ry[w] + mz * rz[w]);
    const double ax_ = in2 * (c0 * rx[w] + c1 * mx + mw * tx);
    const double ay_ = in2 * (c0 * ry[w] + c1 * my + mw * ty);
    const double az_ = in2 * (c0 * rz[w] + c1 * mz + mw * tz);
    const double an = ax_ * nx + ay_ * ny + az_ * nz;
    const double sx = -dist * (ax_ - an * nx), sy = -dist * (ay_ - an * ny), sz = -dist * (az_ - an * nz);
    const double pw = bw[w] * aw[w] + bx[w] * ax[w] + by[w] * ay[w] + bz[w] * az[w];
    const double px = aw[w] * bx[w] - bw[w] * ax[w] - (by[w] * az[w] - bz[w] * ay[w]);
    const double py = aw[w] * by[w] - bw[w] * ay[w] - (bz[w] * ax[w] - bx[w] * az[w]);
    const double pz = aw[w] * bz[w] - bw[w] * az[w] - (bx[w] * ay[w] - by[w] * ax[w]);
    const double s2 = px * px + py * py + pz * pz;
    const double f = (pw < 0.0 ? -2.0 : 2.0) *
                     (1.0 + s2 * (1.0 / 6.0 + s2 * (3.0 / 40.0 + s2 * (5.0 / 112.0 + s2 * (35.0 / 1152.0)))));
    const double thx = f * px, thy = f * py, thz = f * pz;
    const double twist = thx * nx + thy * ny + thz * nz;
    const double bnx = thx - twist * nx, bny = thy - twist * ny, bnz = thz - twist * nz;
    // The intact joint's closed form: K_n, K_s = (G/E)K_n, k_b = (B/Σa) K_n R², k_t = (G/E)(2B/Σa) K_n R².
    const double fn = kn[w] * dn;
    const double ks = g * kn[w];
    const double r2kn = kn[w] * rad[w] * rad[w];
    const double kb = kb_r * r2kn, kt = kt_r * r2kn;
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
    // The elements' bounds: every gap g_e ≤ X = δ_n + ρR|θ_b| and every shear |u_e| ≤ |δ_s| +
    // ρR|θ_t|. No element breaks while k_n X < σ_t and k_s|u| < c − k_n X tanφ_b (k_n X bounds
    // every σ_e, so c − σ_e tanφ_b ≥ c − k_n X tanφ_b, compression included): per area, X below
    // the tensile gap σ_t/k_n and (G/E)|δ_s| below D = c/k_n − X tanφ_b − (G/E)ρR|θ_t|. Compared
    // squared, without a square root; the L1 norms the parallel bond uses flagged 50 × more lanes
    // of a failing scene. tanφ_b X takes the L1 norm (no square root; 0 at φ_b = 0). NaN fails
    // the comparisons. The margin covers this bound's rounding against the element loop's own.
    const double rr = rho * rad[w];
    const double tension_room = (1.0 - 1e-9) * tgap[w] - dn;  // > ρR|θ_b| needed
    const double b2 = bnx * bnx + bny * bny + bnz * bnz;
    const double x1 = dn + rr * (std::abs(bnx) + std::abs(bny) + std::abs(bnz));
    const double shear_room = (1.0 - 1e-9) * cgap[w] - tpb * x1 - g * rr * std::abs(twist);  // > (G/E)|δ_s|
    const double s2n = g * g * (sx * sx + sy * sy + sz * sz);
    // Bent past θ* (k_n R θ² > 2σ_t: the first-order gaps no longer hold) the element loop cracks
    // the joint through (flat_joint_kernels.hpp); a strongly compressed joint can get there intact.
    const bool hinge_ok = rad[w] * b2 < 2.0 * (1.0 - 1e-9) * tgap[w];
    const bool intact = tension_room > 0.0 && rr * rr * b2 < tension_room * tension_room && shear_room > 0.0 &&
                        s2n < shear_room * shear_room && hinge_ok;
    o.general[w] = (intact && s2 < 0.0025) ? 0.0 : 1.0;
  }
}

}  // namespace rdea::dem
