#pragma once
/// The element loop of W damaged flat joints at once (flat_joint_loops.cpp runs the damaged joints
/// of a thread's share through it in batches, ahead of the scatter): flat_joint_force's law with
/// Update (flat_joint_kernels.hpp, docs/theory.md "Flat joint"), one joint per SIMD lane, every
/// branch a select. A lane computes the same operations whichever joints share its batch, so a
/// joint's bits do not depend on the thread count.
///
/// The measures are the block kernel's (flat_joint_block.hpp: the relative rotation by its series).
/// A lane past the series' range (|θ|/2 ≥ 0.05 rad: a joint bent or twisted past 5.7°, a fragment
/// rolling off) is flagged `exact` = 0 and its joint runs flat_joint_force instead, state untouched.
///
/// Why: a damaged joint's scalar element loop took ~90 ns at 4 elements (the measures' three
/// divisions and two square roots in one dependency chain, then the elements'); near a UCS test's
/// peak one joint in 12 is damaged, and that loop was a third of the pass.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "dem/flat_joint.hpp"

namespace rdea::dem {

/// One batch's lanes: the caller gathers the inputs, the kernel writes the outputs; per-element
/// arrays at `el` (FlatJointBatch::kArrays arrays of N·W doubles, element e of lane w at e·W + w).
template <std::size_t W>
struct FlatJointBatch {
  // In: the pair (d = x_j − x_i, q_i = a, q_j = b), BondConstants' rest length and reference,
  // FlatJointConstants.
  double dx[W], dy[W], dz[W];
  double aw[W], ax[W], ay[W], az[W], bw[W], bx[W], by[W], bz[W];
  double rest[W], rx[W], ry[W], rz[W];
  double kn[W], ks[W], radius[W], tensile[W], cohesion[W], mu[W], gap0[W], sx[W], sy[W], sz[W];
  // Out: force on i, torques on i and j, the pass's friction work and released energy, spent and
  // exact (1 or 0), the interface axes (for the break events' offsets).
  double fx[W], fy[W], fz[W], tix[W], tiy[W], tiz[W], tjx[W], tjy[W], tjz[W];
  double friction[W], released[W], spent[W], exact[W];
  double s_x[W], s_y[W], s_z[W], t_x[W], t_y[W], t_z[W];
  double* el = nullptr;
  // Between the kernel's three loops: the measures, and the sums over the elements.
  double dist[W], dn[W], nx[W], ny[W], nz[W], th_s[W], th_t[W], ds_s[W], ds_t[W], tw[W], hinge[W], far[W];
  double fn_sum[W], fs_s[W], fs_t[W], m_s[W], m_t[W], m_n[W], all_broken[W], any_closed[W];

  /// The per-element arrays: in and out the mode (ElementState as a double), open (1/0) and slip
  /// (p_s, p_t); out whether it broke in this pass (1/0) and the break's σ, τ, strength and energy.
  enum Array : std::size_t { mode, open, slip_s, slip_t, broke, sigma, tau, strength, energy, kArrays };
  [[nodiscard]] double* at(Array a, std::size_t N) const { return el + a * N * W; }
};

template <bool Rotation, std::size_t W>
[[gnu::always_inline]] inline void flat_joint_batch(FlatJointBatch<W>& b, const FlatJointLayout& L, double tan_phi_b) {
  using B = FlatJointBatch<W>;
  const std::size_t N = L.size();
  double* const mode = b.at(B::mode, N);
  double* const open = b.at(B::open, N);
  double* const ps = b.at(B::slip_s, N);
  double* const pt = b.at(B::slip_t, N);
  double* const broke = b.at(B::broke, N);
  double* const bsig = b.at(B::sigma, N);
  double* const btau = b.at(B::tau, N);
  double* const bstr = b.at(B::strength, N);
  double* const bene = b.at(B::energy, N);
  const double* const area = L.area.data();
  const double* const es = L.s.data();
  const double* const et = L.t.data();
  const double bonded = static_cast<double>(ElementState::bonded);
  const double tension_mode = static_cast<double>(ElementState::tension);
  const double shear_mode = static_cast<double>(ElementState::shear);
  const double slit = static_cast<double>(ElementState::slit);
#pragma omp simd
  for (std::size_t w = 0; w < W; ++w) {
    // The measures (flat_joint_strain; as flat_joint_block_ends computes them).
    const double dist = std::sqrt(b.dx[w] * b.dx[w] + b.dy[w] * b.dy[w] + b.dz[w] * b.dz[w]);
    const double dn = dist - b.rest[w];
    double nx, ny, nz, shx, shy, shz, bnx = 0.0, bny = 0.0, bnz = 0.0, tw = 0.0, ax_, ay_, az_, ok = 1.0;
    if constexpr (Rotation) {
      const double aw = b.aw[w], ax = b.ax[w], ay = b.ay[w], az = b.az[w];
      const double bw = b.bw[w], bx = b.bx[w], by = b.by[w], bz = b.bz[w];
      const double dot = aw * bw + ax * bx + ay * by + az * bz;
      const double sg = dot >= 0.0 ? 1.0 : -1.0;
      const double mw = aw + sg * bw, mx = ax + sg * bx, my = ay + sg * by, mz = az + sg * bz;
      const double uu = mx * mx + my * my + mz * mz;
      const double n2 = mw * mw + uu;
      const double r = 1.0 / (dist * n2);
      const double id = r * n2, in2 = r * dist;
      nx = b.dx[w] * id;
      ny = b.dy[w] * id;
      nz = b.dz[w] * id;
      const double c0 = mw * mw - uu;
      // The reference and the s-axis turned by the mid rotation (rotate_scaled).
      const double rx = b.rx[w], ry = b.ry[w], rz = b.rz[w];
      const double c1 = 2.0 * (mx * rx + my * ry + mz * rz);
      const double vx = in2 * (c0 * rx + c1 * mx + mw * 2.0 * (my * rz - mz * ry));
      const double vy = in2 * (c0 * ry + c1 * my + mw * 2.0 * (mz * rx - mx * rz));
      const double vz = in2 * (c0 * rz + c1 * mz + mw * 2.0 * (mx * ry - my * rx));
      const double vn = vx * nx + vy * ny + vz * nz;
      shx = -dist * (vx - vn * nx);
      shy = -dist * (vy - vn * ny);
      shz = -dist * (vz - vn * nz);
      const double sx = b.sx[w], sy = b.sy[w], sz = b.sz[w];
      const double c2 = 2.0 * (mx * sx + my * sy + mz * sz);
      ax_ = in2 * (c0 * sx + c2 * mx + mw * 2.0 * (my * sz - mz * sy));
      ay_ = in2 * (c0 * sy + c2 * my + mw * 2.0 * (mz * sx - mx * sz));
      az_ = in2 * (c0 * sz + c2 * mz + mw * 2.0 * (mx * sy - my * sx));
      // θ of q_j q_i*, by the series of rotation_vector (|v| < 0.05).
      const double pw = bw * aw + bx * ax + by * ay + bz * az;
      const double px = aw * bx - bw * ax - (by * az - bz * ay);
      const double py = aw * by - bw * ay - (bz * ax - bx * az);
      const double pz = aw * bz - bw * az - (bx * ay - by * ax);
      const double s2 = px * px + py * py + pz * pz;
      ok = s2 < 0.0025 ? 1.0 : 0.0;
      const double f = (pw < 0.0 ? -2.0 : 2.0) *
                       (1.0 + s2 * (1.0 / 6.0 + s2 * (3.0 / 40.0 + s2 * (5.0 / 112.0 + s2 * (35.0 / 1152.0)))));
      const double thx = f * px, thy = f * py, thz = f * pz;
      tw = thx * nx + thy * ny + thz * nz;
      bnx = thx - tw * nx;
      bny = thy - tw * ny;
      bnz = thz - tw * nz;
    } else {
      const double id = 1.0 / dist;
      nx = b.dx[w] * id;
      ny = b.dy[w] * id;
      nz = b.dz[w] * id;
      const double rn = b.rx[w] * nx + b.ry[w] * ny + b.rz[w] * nz;
      shx = -dist * (b.rx[w] - rn * nx);
      shy = -dist * (b.ry[w] - rn * ny);
      shz = -dist * (b.rz[w] - rn * nz);
      ax_ = b.sx[w];
      ay_ = b.sy[w];
      az_ = b.sz[w];
    }
    // ŝ: the turned s-axis projected onto the interface plane, normalised; t̂ = n × ŝ.
    const double an = ax_ * nx + ay_ * ny + az_ * nz;
    double ux = ax_ - an * nx, uy = ay_ - an * ny, uz = az_ - an * nz;
    const double iu = 1.0 / std::sqrt(ux * ux + uy * uy + uz * uz);
    ux *= iu;
    uy *= iu;
    uz *= iu;
    const double vx = ny * uz - nz * uy, vy = nz * ux - nx * uz, vz = nx * uy - ny * ux;
    const double R = b.radius[w];
    const double th_s = bnx * ux + bny * uy + bnz * uz, th_t = bnx * vx + bny * vy + bnz * vz;
    const double ds_s = shx * ux + shy * uy + shz * uz, ds_t = shx * vx + shy * vy + shz * vz;
    b.hinge[w] = b.kn[w] * R * (th_s * th_s + th_t * th_t) > 2.0 * b.tensile[w] ? 1.0 : 0.0;
    b.far[w] = dn * dn + (shx * shx + shy * shy + shz * shz) > 4.0 * R * R ? 1.0 : 0.0;
    b.dist[w] = dist;
    b.dn[w] = dn;
    b.nx[w] = nx;
    b.ny[w] = ny;
    b.nz[w] = nz;
    b.th_s[w] = th_s;
    b.th_t[w] = th_t;
    b.ds_s[w] = ds_s;
    b.ds_t[w] = ds_t;
    b.tw[w] = tw;
    b.exact[w] = ok;
    b.s_x[w] = ux;
    b.s_y[w] = uy;
    b.s_z[w] = uz;
    b.t_x[w] = vx;
    b.t_y[w] = vy;
    b.t_z[w] = vz;
    b.fn_sum[w] = b.fs_s[w] = b.fs_t[w] = b.m_s[w] = b.m_t[w] = b.m_n[w] = 0.0;
    b.friction[w] = b.released[w] = 0.0;
    b.all_broken[w] = 1.0;
    b.any_closed[w] = 0.0;
  }
  // The elements, each for all lanes (GCC vectorizes no loop over lanes with a loop inside).
  for (std::size_t e = 0; e < N; ++e) {
#pragma omp simd
    for (std::size_t w = 0; w < W; ++w) {
      const std::size_t i = e * W + w;
      const double R = b.radius[w];
      const double kn = b.kn[w], ks = b.ks[w], tens = b.tensile[w], coh = b.cohesion[w], mu = b.mu[w];
      const bool hinge_open = b.hinge[w] != 0.0;
      const double A = area[e] * R * R, se = es[e] * R, te = et[e] * R;
      const double g = b.dn[w] + b.gap0[w] + te * b.th_s[w] - se * b.th_t[w];
      const double us = b.ds_s[w] - b.tw[w] * te, ut = b.ds_t[w] + b.tw[w] * se;
      const double kna = kn * A, ksa = ks * A;
      const double st = mode[i];
      const bool is_bonded = st == bonded, closed = g < 0.0, broken_closed = !is_bonded & closed;
      // Bonded: breaks in tension first, else in shear (τ > c − σ tanφ_b; τ_c < 0 breaks any).
      const double sigma = kn * g;
      const double u2 = us * us + ut * ut;
      const double tau2 = ks * ks * u2;
      const double tau_c = coh - sigma * tan_phi_b;
      const bool tension = (sigma > tens) | hinge_open;
      const bool breaks = is_bonded & (tension | (tau_c < 0.0) | (tau2 > tau_c * tau_c));
      const bool holds = is_bonded & !breaks;
      const double kept = closed ? 0.5 * kna * g * g : 0.0;
      const double energy = 0.5 * kna * g * g + 0.5 * ksa * u2 - kept;
      // Broken and closed: compression and Coulomb friction on the stored offset.
      const double p_s = ps[i], p_t = pt[i];
      double e_s = us - p_s, e_t = ut - p_t;
      const double fn_closed = kna * g;
      const double trial = ksa * std::sqrt(e_s * e_s + e_t * e_t);
      const double limit = mu * (-fn_closed);
      const bool slides = broken_closed & (trial > limit);
      // Every lane divides (a division under a select is a branch to GCC); a lane not sliding drops it.
      const double ratio = limit / trial, slip_work = limit * (trial - limit) / ksa;
      const double scale = trial > 0.0 ? ratio : 0.0;
      e_s = slides ? e_s * scale : e_s;
      e_t = slides ? e_t * scale : e_t;
      // Broken and open: the shear spring lets go once, on opening (its energy dissipated).
      const bool opens = !is_bonded & !closed & (open[i] == 0.0);
      b.friction[w] += slides ? slip_work : 0.0;
      b.friction[w] += opens ? 0.5 * ksa * ((us - p_s) * (us - p_s) + (ut - p_t) * (ut - p_t)) : 0.0;
      b.released[w] += breaks ? energy : 0.0;
      const double fn = (holds | closed) ? fn_closed : 0.0;
      const double fss = holds ? -ksa * us : (broken_closed ? -ksa * e_s : 0.0);
      const double fst = holds ? -ksa * ut : (broken_closed ? -ksa * e_t : 0.0);
      b.all_broken[w] = holds ? 0.0 : b.all_broken[w];
      b.any_closed[w] = (!holds & closed) ? 1.0 : b.any_closed[w];
      // The element's new state.
      mode[i] = breaks ? (tension ? tension_mode : shear_mode) : st;
      open[i] = holds ? open[i] : (closed ? 0.0 : 1.0);
      ps[i] = (breaks | (!is_bonded & !closed)) ? us : (slides ? us - e_s : p_s);
      pt[i] = (breaks | (!is_bonded & !closed)) ? ut : (slides ? ut - e_t : p_t);
      broke[i] = breaks ? 1.0 : 0.0;
      bsig[i] = sigma;
      btau[i] = std::sqrt(tau2);
      bstr[i] = tension ? tens : tau_c;
      bene[i] = energy;
      b.fn_sum[w] += fn;
      b.fs_s[w] += fss;
      b.fs_t[w] += fst;
      b.m_s[w] -= fn * te;
      b.m_t[w] += fn * se;
      b.m_n[w] += se * fst - te * fss;
    }
  }
  // The joint's terms from the sums.
#pragma omp simd
  for (std::size_t w = 0; w < W; ++w) {
    const double nx = b.nx[w], ny = b.ny[w], nz = b.nz[w];
    const double ux = b.s_x[w], uy = b.s_y[w], uz = b.s_z[w], vx = b.t_x[w], vy = b.t_y[w], vz = b.t_z[w];
    const double fn_sum = b.fn_sum[w], fs_s = b.fs_s[w], fs_t = b.fs_t[w], m_s = b.m_s[w], m_t = b.m_t[w],
                 m_n = b.m_n[w];
    const double fjx = -fn_sum * nx + fs_s * ux + fs_t * vx;
    const double fjy = -fn_sum * ny + fs_s * uy + fs_t * vy;
    const double fjz = -fn_sum * nz + fs_s * uz + fs_t * vz;
    b.fx[w] = -fjx;
    b.fy[w] = -fjy;
    b.fz[w] = -fjz;
    if constexpr (Rotation) {
      const double h = -0.5 * b.dist[w];
      const double cx = h * (ny * fjz - nz * fjy), cy = h * (nz * fjx - nx * fjz), cz = h * (nx * fjy - ny * fjx);
      const double mx = m_s * ux + m_t * vx + m_n * nx, my = m_s * uy + m_t * vy + m_n * ny,
                   mz = m_s * uz + m_t * vz + m_n * nz;
      b.tix[w] = cx - mx;
      b.tiy[w] = cy - my;
      b.tiz[w] = cz - mz;
      b.tjx[w] = cx + mx;
      b.tjy[w] = cy + my;
      b.tjz[w] = cz + mz;
    } else {
      b.tix[w] = b.tiy[w] = b.tiz[w] = b.tjx[w] = b.tjy[w] = b.tjz[w] = 0.0;
    }
    // Spent as flat_joint_force decides it: a slit or gapped joint (element 0 slit) stays while open.
    const bool never_bonded_joint = mode[w] == slit;
    b.spent[w] = b.all_broken[w] != 0.0 &&
                         ((b.any_closed[w] == 0.0 && !never_bonded_joint) || b.far[w] != 0.0 || b.hinge[w] != 0.0)
                     ? 1.0
                     : 0.0;
  }
}

}  // namespace rdea::dem
