#pragma once
/// The parallel-bond force law (bond_kernels.hpp) for a block of W bonds at once, written lane by
/// lane over flat arrays so the compiler turns it into SIMD code (W doubles per operation).
/// Branch-free: the short-arc sign and the rotation-vector sign are selects, and the rotation
/// vector always uses its series. A lane whose relative rotation is outside the series' range
/// (θ ≥ 5.7°) or whose L1 bound of the breakage criterion reaches 1 is flagged `exact`: the loop
/// then computes that bond with the scalar kernel, which decides breakage exactly. Same formulas
/// as bond_force<true>; docs/theory.md ("Parallel bond").

#include <cmath>
#include <cstddef>

#include "dem/bond_loops.hpp"

namespace rdea::dem {

template <std::size_t W>
struct BondBlock {
  // Per-bond results: force on i (j gets −f), torques on i and j, and the flag.
  double fx[W], fy[W], fz[W];
  double tix[W], tiy[W], tiz[W];
  double tjx[W], tjy[W], tjz[W];
  double exact[W];  // 1: compute this bond with the scalar kernel (a double, so the whole block is one vector width)
};

/// Bonds k0 .. k0 + W − 1 (lanes past l.end repeat the last bond and are ignored).
template <std::size_t W>
[[gnu::always_inline]] inline void bond_block(const BondLoop& l, std::size_t k0, BondBlock<W>& o) {
  alignas(64) double dx[W], dy[W], dz[W];
  alignas(64) double aw[W], ax[W], ay[W], az[W];  // q_i
  alignas(64) double bw[W], bx[W], by[W], bz[W];  // q_j
  alignas(64) double rest[W], kn[W], ks[W], kb[W], kt[W], ifn[W], ifs[W], imb[W], imt[W], rx[W], ry[W], rz[W];
  for (std::size_t w = 0; w < W; ++w) {  // gather (scalar loads)
    const std::size_t k = k0 + w < l.end ? k0 + w : l.end - 1;
    const BondConstants& c = l.bonds[k];
    const Vec3& xi = l.x[c.i];
    const Vec3& xj = l.x[c.j];
    dx[w] = xj.x() - xi.x();
    dy[w] = xj.y() - xi.y();
    dz[w] = xj.z() - xi.z();
    const Quat& qi = l.q[c.i];
    const Quat& qj = l.q[c.j];
    aw[w] = qi.w(); ax[w] = qi.x(); ay[w] = qi.y(); az[w] = qi.z();
    bw[w] = qj.w(); bx[w] = qj.x(); by[w] = qj.y(); bz[w] = qj.z();
    rest[w] = c.rest; kn[w] = c.kn; ks[w] = c.ks; kb[w] = c.kb; kt[w] = c.kt;
    ifn[w] = c.inv_fn_max; ifs[w] = c.inv_fs_max; imb[w] = c.inv_mb_max; imt[w] = c.inv_mt_max;
    rx[w] = c.ref.x(); ry[w] = c.ref.y(); rz[w] = c.ref.z();
  }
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
    // Forces and moments.
    const double fn = kn[w] * dn;
    const double fsx = -ks[w] * sx, fsy = -ks[w] * sy, fsz = -ks[w] * sz;  // shear force on j
    o.fx[w] = fn * nx - fsx;
    o.fy[w] = fn * ny - fsy;
    o.fz[w] = fn * nz - fsz;
    const double h = -0.5 * dist;
    const double msx = h * (ny * fsz - nz * fsy), msy = h * (nz * fsx - nx * fsz), msz = h * (nx * fsy - ny * fsx);
    const double mtw = kt[w] * twist;
    const double mbx = kb[w] * bnx + mtw * nx, mby = kb[w] * bny + mtw * ny, mbz = kb[w] * bnz + mtw * nz;
    o.tix[w] = msx + mbx;
    o.tiy[w] = msy + mby;
    o.tiz[w] = msz + mbz;
    o.tjx[w] = msx - mbx;
    o.tjy[w] = msy - mby;
    o.tjz[w] = msz - mbz;
    // L1 bound of the criterion (|v|₂ ≤ |v|₁); NaN fails both comparisons and flags the lane.
    const double bound = fn * ifn[w] + ks[w] * (std::abs(sx) + std::abs(sy) + std::abs(sz)) * ifs[w] +
                         kb[w] * (std::abs(bnx) + std::abs(bny) + std::abs(bnz)) * imb[w] +
                         kt[w] * std::abs(twist) * imt[w];
    o.exact[w] = (bound < 1.0 && s2 < 0.0025) ? 0.0 : 1.0;
  }
}

}  // namespace rdea::dem
