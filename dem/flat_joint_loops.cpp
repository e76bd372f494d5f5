#include "dem/flat_joint_loops.hpp"

#include <algorithm>
#include <cassert>
#include <cstring>

#include "dem/flat_joint_batch.hpp"
#include "dem/flat_joint_block.hpp"
#include "dem/flat_joint_kernels.hpp"

namespace rdea::dem {

namespace {

constexpr std::size_t kNoBlock = ~std::size_t{0};

// The gathers of bond_block.hpp read only x, q and the pack.
BondLoop gather_view(const FlatJointLoop& l) {
  BondLoop g{};
  g.x = l.x;
  g.q = l.q;
  g.packs = l.packs->geometry.data();
  return g;
}

void note_fault(FlatJointLog& log, std::uint32_t bond, bool not_smooth) {
  // The one-thread pass stopped at the first: the lowest bond, its element break before its force.
  if (bond < log.fault.bond) {
    log.fault = {bond, not_smooth};
  } else if (bond == log.fault.bond) {
    log.fault.not_smooth = log.fault.not_smooth || not_smooth;
  }
}

// The element break's event (one crack per element, [IM]).
BreakEvent element_event(const FlatJointLoop& l, std::uint32_t bond, const ElementBreak& b) {
  const BondConstants& c = l.bonds[bond];
  std::array<double, 4> terms{};
  if (b.mode == ElementState::tension) {
    terms[0] = b.sigma / b.strength;
  } else {
    terms[1] = b.strength > 0.0 ? b.tau / b.strength : 1.0;  // c − σ tanφ_b ≤ 0: any shear breaks it
  }
  return {l.time, bond, 0.5 * (l.x[c.i] + l.x[c.j]) + b.offset, terms, b.energy};
}

// Slot s's joint's element loop (flat_joint_force with Update): breaks and slides its elements,
// counts its breaks, appends their events to `events` and returns how many.
template <bool Rotation>
[[gnu::always_inline]] inline FlatJointResult scalar_element_loop(FlatJointLoop& l, std::size_t s,
                                                                  std::vector<BreakEvent>& events,
                                                                  std::uint32_t& n_events) {
  const std::size_t k = l.packs->bond[s];
  const BondConstants& c = l.bonds[k];
  FlatJoints& fj = *l.fj;
  const std::size_t N = fj.elements();
  const auto bond = static_cast<std::uint32_t>(k);
  n_events = 0;
  const auto on_break = [&](const ElementBreak& b) {
    ++fj.broken_elements[k];
    if (l.smooth_only) note_fault(*l.log, bond, true);
    if (!l.log_breaks) return;
    events.push_back(element_event(l, bond, b));
    ++n_events;
  };
  const FlatJointResult r =
      flat_joint_force<Rotation, true>(c, fj.constants[k], fj.layout, fj.tan_phi_b, l.x[c.i], l.x[c.j], l.q[c.i],
                                       l.q[c.j], fj.state.data() + k * N, fj.slip.data() + 2 * k * N, on_break);
  if (!r.f_i.allFinite() || !r.t_i.allFinite() || !r.t_j.allFinite()) note_fault(*l.log, bond, false);
  return r;
}

// The element loop of slot s's joint with Update (an intact joint the block flagged, or any with
// the fast path off): its breaks and record go straight into the phase's lists. Each build calls it
// out of line from both phases, so a joint gives the same bits whichever phase (and thread count)
// runs it.
template <bool Rotation>
[[gnu::always_inline]] inline FlatJointResult element_loop_body(FlatJointLoop& l, std::size_t s, int phase) {
  FlatJointLog& log = *l.log;
  std::uint32_t events = 0;
  const FlatJointResult r = scalar_element_loop<Rotation>(l, s, log.events[phase], events);
  const std::size_t k = l.packs->bond[s];
  if (l.fj->broken_elements[k] != 0U) l.flags[s] |= kJointDamaged;
  log.records[phase].push_back({static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(s), events, r.released,
                                r.friction, r.spent});
  return r;
}

// The damaged joints a phase's scatter will reach, in its order: the outgoing list's (phase
// outgoing) or the own range's not run before the barrier (phase own).
void collect_damaged(FlatJointLoop& l, FlatJointPhase phase) {
  std::vector<std::uint32_t>& out = l.log->batch;
  out.clear();
  const std::uint8_t* const flags = l.flags;
  if (phase == FlatJointPhase::outgoing) {
    for (std::size_t n = 0; n < l.n_outgoing; ++n) {
      const std::uint32_t s = l.outgoing[n];
      if ((flags[s] & (kJointGone | kJointDamaged)) == kJointDamaged) out.push_back(s);
    }
    return;
  }
  // Eight flags at a time: most words of a failing scene hold no damaged joint.
  constexpr std::uint64_t kAnyDamaged = 0x0101010101010101ULL * kJointDamaged;
  std::size_t s = l.begin;
  for (; s + 8 <= l.end; s += 8) {
    std::uint64_t word;
    std::memcpy(&word, flags + s, sizeof word);
    if ((word & kAnyDamaged) == 0U) continue;
    for (std::size_t w = s; w < s + 8; ++w) {
      if ((flags[w] & (kJointGone | kJointDone | kJointDamaged)) == kJointDamaged) out.push_back(static_cast<std::uint32_t>(w));
    }
  }
  for (; s < l.end; ++s) {
    if ((flags[s] & (kJointGone | kJointDone | kJointDamaged)) == kJointDamaged) out.push_back(static_cast<std::uint32_t>(s));
  }
}

// Lane w of the batch from slot s's joint: its ends, constants and element state.
template <bool Rotation, std::size_t W>
void gather_lane(const FlatJointLoop& l, std::size_t s, std::size_t w, FlatJointBatch<W>& b) {
  using B = FlatJointBatch<W>;
  const std::size_t k = l.packs->bond[s];
  const BondConstants& c = l.bonds[k];
  const FlatJoints& fj = *l.fj;
  const FlatJointConstants& fc = fj.constants[k];
  const std::size_t N = fj.elements();
  const Vec3 d = l.x[c.j] - l.x[c.i];
  b.dx[w] = d.x();
  b.dy[w] = d.y();
  b.dz[w] = d.z();
  if constexpr (Rotation) {
    const Quat& qa = l.q[c.i];
    const Quat& qb = l.q[c.j];
    b.aw[w] = qa.w();
    b.ax[w] = qa.x();
    b.ay[w] = qa.y();
    b.az[w] = qa.z();
    b.bw[w] = qb.w();
    b.bx[w] = qb.x();
    b.by[w] = qb.y();
    b.bz[w] = qb.z();
  }
  b.rest[w] = c.rest;
  b.rx[w] = c.ref.x();
  b.ry[w] = c.ref.y();
  b.rz[w] = c.ref.z();
  b.kn[w] = fc.kn;
  b.ks[w] = fc.ks;
  b.radius[w] = fc.radius;
  b.tensile[w] = fc.tensile;
  b.cohesion[w] = fc.cohesion;
  b.mu[w] = fc.mu;
  b.gap0[w] = fc.gap0;
  b.sx[w] = fc.s_ref.x();
  b.sy[w] = fc.s_ref.y();
  b.sz[w] = fc.s_ref.z();
  const std::uint8_t* const st = fj.state.data() + k * N;
  const double* const sl = fj.slip.data() + 2 * k * N;
  double* const mode = b.at(B::mode, N);
  double* const open = b.at(B::open, N);
  double* const ps = b.at(B::slip_s, N);
  double* const pt = b.at(B::slip_t, N);
  for (std::size_t e = 0; e < N; ++e) {
    mode[e * W + w] = static_cast<double>(st[e] & kElementMode);
    open[e * W + w] = (st[e] & kElementOpen) != 0U ? 1.0 : 0.0;
    ps[e * W + w] = sl[2 * e];
    pt[e * W + w] = sl[2 * e + 1];
  }
}

// Lane w's outcome for slot s's joint: its element state written back, its breaks counted and
// logged (into staged_events), staged in the scatter's order. A lane past the series' range runs
// the joint's scalar element loop instead.
template <bool Rotation, std::size_t W>
void stage_lane(FlatJointLoop& l, std::size_t s, std::size_t w, const FlatJointBatch<W>& b) {
  using B = FlatJointBatch<W>;
  FlatJointLog& log = *l.log;
  FlatJointStaged out{};
  if (b.exact[w] == 0.0) {
    out.r = scalar_element_loop<Rotation>(l, s, log.staged_events, out.events);
    log.staged.push_back(out);
    return;
  }
  const std::size_t k = l.packs->bond[s];
  const auto bond = static_cast<std::uint32_t>(k);
  FlatJoints& fj = *l.fj;
  const FlatJointLayout& L = fj.layout;
  const std::size_t N = fj.elements();
  std::uint8_t* const st = fj.state.data() + k * N;
  double* const sl = fj.slip.data() + 2 * k * N;
  const double* const mode = b.at(B::mode, N);
  const double* const open = b.at(B::open, N);
  const double* const ps = b.at(B::slip_s, N);
  const double* const pt = b.at(B::slip_t, N);
  const double* const broke = b.at(B::broke, N);
  const double R = fj.constants[k].radius;
  const Vec3 s_axis{b.s_x[w], b.s_y[w], b.s_z[w]}, t_axis{b.t_x[w], b.t_y[w], b.t_z[w]};
  for (std::size_t e = 0; e < N; ++e) {
    const std::size_t i = e * W + w;
    const auto m = static_cast<std::uint8_t>(mode[i]);
    st[e] = static_cast<std::uint8_t>(m | (open[i] != 0.0 ? kElementOpen : 0U));
    sl[2 * e] = ps[i];
    sl[2 * e + 1] = pt[i];
    if (broke[i] == 0.0) continue;
    ++fj.broken_elements[k];
    if (l.smooth_only) note_fault(log, bond, true);
    if (!l.log_breaks) continue;
    const ElementBreak br{static_cast<int>(e), static_cast<ElementState>(m), b.at(B::sigma, N)[i], b.at(B::tau, N)[i],
                          b.at(B::strength, N)[i], b.at(B::energy, N)[i],
                          (L.s[e] * R) * s_axis + (L.t[e] * R) * t_axis};
    log.staged_events.push_back(element_event(l, bond, br));
    ++out.events;
  }
  out.r.f_i = {b.fx[w], b.fy[w], b.fz[w]};
  out.r.t_i = {b.tix[w], b.tiy[w], b.tiz[w]};
  out.r.t_j = {b.tjx[w], b.tjy[w], b.tjz[w]};
  out.r.friction = b.friction[w];
  out.r.released = b.released[w];
  out.r.spent = b.spent[w] != 0.0;
  if (!out.r.f_i.allFinite() || !out.r.t_i.allFinite() || !out.r.t_j.allFinite()) note_fault(log, bond, false);
  log.staged.push_back(out);
}

// The phase's damaged joints through `kernel` W at a time, staged for the scatter (a last partial
// batch repeats its last joint in the spare lanes, their outcome dropped).
template <bool Rotation, std::size_t W, auto kernel>
[[gnu::always_inline]] inline void stage_damaged(FlatJointLoop& l, FlatJointPhase phase) {
  FlatJointLog& log = *l.log;
  log.staged.clear();
  log.staged_events.clear();
  log.next_staged = 0;
  log.next_event = 0;
  collect_damaged(l, phase);
  const std::vector<std::uint32_t>& list = log.batch;
  if (list.empty()) return;
  const std::size_t N = l.fj->elements();
  FlatJointBatch<W> b;
  log.elements.resize(FlatJointBatch<W>::kArrays * N * W);
  b.el = log.elements.data();
  // The damaged joints are a scattered few: their constants and ends miss the cache. The next
  // batch's constants and element state are fetched ahead, and the ends of the one after it.
  const auto prefetch = [&](std::size_t n0, bool ends) {
    for (std::size_t n = n0; n < std::min(n0 + W, list.size()); ++n) {
      const std::size_t k = l.packs->bond[list[n]];
      const BondConstants& c = l.bonds[k];
      if (ends) {
        __builtin_prefetch(&l.x[c.i]);
        __builtin_prefetch(&l.x[c.j]);
        if constexpr (Rotation) {
          __builtin_prefetch(&l.q[c.i]);
          __builtin_prefetch(&l.q[c.j]);
        }
        continue;
      }
      __builtin_prefetch(&c);
      __builtin_prefetch(reinterpret_cast<const char*>(&c) + 64);
      __builtin_prefetch(&l.fj->constants[k]);
      __builtin_prefetch(reinterpret_cast<const char*>(&l.fj->constants[k]) + 64);
      __builtin_prefetch(l.fj->slip.data() + 2 * k * N);
      __builtin_prefetch(l.fj->state.data() + k * N);
    }
  };
  prefetch(0, false);
  prefetch(W, false);
  prefetch(0, true);
  for (std::size_t n0 = 0; n0 < list.size(); n0 += W) {
    prefetch(n0 + 2 * W, false);
    prefetch(n0 + W, true);
    const std::size_t lanes = std::min(W, list.size() - n0);
    for (std::size_t w = 0; w < W; ++w) gather_lane<Rotation>(l, list[n0 + std::min(w, lanes - 1)], w, b);
    kernel(b, l.fj->layout, l.fj->tan_phi_b);
    for (std::size_t w = 0; w < lanes; ++w) stage_lane<Rotation>(l, list[n0 + w], w, b);
  }
}

// The next staged joint (slot s, the scatter's next damaged one): its events and record booked in
// the phase's lists, as element_loop_body books them.
FlatJointResult take_staged(FlatJointLoop& l, std::size_t s, int phase) {
  FlatJointLog& log = *l.log;
  // collect_damaged and the scatter visit the same slots in the same order (by construction).
  assert(log.next_staged < log.staged.size() && log.batch[log.next_staged] == s);
  const FlatJointStaged& st = log.staged[log.next_staged++];
  const auto e0 = log.staged_events.begin() + static_cast<std::ptrdiff_t>(log.next_event);
  log.events[phase].insert(log.events[phase].end(), e0, e0 + st.events);
  log.next_event += st.events;
  log.records[phase].push_back({l.packs->bond[s], static_cast<std::uint32_t>(s), st.events, st.r.released,
                                st.r.friction, st.r.spent});
  return st.r;
}

// Hot loop. Cost per joint: the block kernel (~9 ns with AVX-512 on the 5,000-particle bench, the
// parallel bond's ~8); for a damaged one its share of a batch (staged before the scatter, which
// takes them in order); for the few intact ones the block flags, ~90 ns more for the element loop.
// Blocks whose 8 joints are all intact, unflagged and ours scatter without a branch per lane.
template <bool Rotation, std::size_t W, auto block, auto element, auto batch>
[[gnu::always_inline]] inline void share_loop(FlatJointLoop& l, Vec3* f, Vec3* t, FlatJointPhase phase) {
  static_assert(kBondPack % W == 0, "a block lies inside one pack");
  const FlatJointPacks& fp = *l.packs;
  const BondPack* const G = fp.geometry.data();
  std::uint8_t* const flags = l.flags;
  const bool fast = Rotation && l.fast;
  FlatJointBlock<W> o;
  std::size_t have = kNoBlock;
  const auto block_at = [&](std::size_t k0) {
    if (have == k0) return;
    block(l, k0, o);
    have = k0;
  };
  stage_damaged<Rotation, W, batch>(l, phase);
  if (phase == FlatJointPhase::outgoing) {
    for (std::size_t n = 0; n < l.n_outgoing; ++n) {
      const std::size_t k = l.outgoing[n];
      if ((flags[k] & kJointGone) != 0U) continue;
      const bool damaged = (flags[k] & kJointDamaged) != 0U;
      bool general = !fast || damaged;
      if (!general) {
        block_at(k - k % W);
        general = o.general[k % W] != 0.0;
      }
      if (!general) continue;  // the fast path: both threads compute it again
      const FlatJointResult r = damaged ? take_staged(l, k, 0) : element(l, k, 0);
      flags[k] |= r.spent ? kJointDone | kJointSpent : kJointDone;
      l.outbox[k] = {r.f_i, r.t_i, r.t_j};
    }
    return;
  }
  // The j terms of the earlier threads' crossing joints, in bond order.
  for (std::size_t n = 0; n < l.n_incoming; ++n) {
    const std::size_t k = l.incoming[n];
    const std::uint8_t fl = flags[k];
    if ((fl & kJointGone) != 0U) continue;
    const std::uint32_t j = G[k / kBondPack].j[k % kBondPack];
    if ((fl & kJointDone) != 0U) {
      if ((fl & kJointSpent) != 0U) continue;
      f[j] -= l.outbox[k].f_i;
      if constexpr (Rotation) t[j] += l.outbox[k].t_j;
      continue;
    }
    // Not run by its owner: intact and unflagged, the fast path.
    block_at(k - k % W);
    const std::size_t w = k % W;
    f[j] -= Vec3{o.fx[w], o.fy[w], o.fz[w]};
    if constexpr (Rotation) t[j] += Vec3{o.tjx[w], o.tjy[w], o.tjz[w]};
  }
  // Own joints, block by block.
  const bool all_j = l.j_end == ~std::uint32_t{0};
  for (std::size_t k0 = l.begin - l.begin % W; k0 < l.end; k0 += W) {
    const BondPack& P = G[k0 / kBondPack];
    const std::size_t o0 = k0 % kBondPack;
    const std::size_t lo = l.begin > k0 ? l.begin - k0 : 0;
    const std::size_t lanes = std::min<std::size_t>(W, l.end - k0);
    if (fast) {
      block(l, k0, o);
      have = k0;
      // The common case: a whole block of intact, unflagged joints whose ends are all ours,
      // without a branch per lane (the same additions in the same order as below).
      if (lo == 0 && lanes == W) {
        std::uint64_t any = 0, gen = 0;
        std::memcpy(&any, flags + k0, W);
        std::uint32_t j_max = 0;
        for (std::size_t w = 0; w < W; ++w) {
          std::uint64_t bits;
          std::memcpy(&bits, &o.general[w], sizeof bits);
          gen |= bits;
          j_max = std::max(j_max, P.j[o0 + w]);
        }
        if (any == 0 && gen == 0 && (all_j || j_max < l.j_end)) {
          for (std::size_t w = 0; w < W; ++w) {
            const std::uint32_t i = P.i[o0 + w], j = P.j[o0 + w];
            const Vec3 fi{o.fx[w], o.fy[w], o.fz[w]};
            f[i] += fi;
            f[j] -= fi;
            if constexpr (Rotation) {
              t[i] += Vec3{o.tix[w], o.tiy[w], o.tiz[w]};
              t[j] += Vec3{o.tjx[w], o.tjy[w], o.tjz[w]};
            }
          }
          continue;
        }
      }
    }
    for (std::size_t w = lo; w < lanes; ++w) {
      const std::size_t k = k0 + w;
      const std::uint8_t fl = flags[k];
      if ((fl & kJointGone) != 0U) continue;
      const std::uint32_t i = P.i[o0 + w], j = P.j[o0 + w];
      if ((fl & kJointDone) != 0U) {  // a crossing joint, run before the barrier
        if ((fl & kJointSpent) != 0U) continue;
        f[i] += l.outbox[k].f_i;
        if constexpr (Rotation) t[i] += l.outbox[k].t_i;
        continue;
      }
      Vec3 fi, ti, tj;
      const bool damaged = (fl & kJointDamaged) != 0U;
      if (!fast || damaged || o.general[w] != 0.0) {
        const FlatJointResult r = damaged ? take_staged(l, k, 1) : element(l, k, 1);
        if (r.spent) continue;  // the scene deletes it: no terms
        fi = r.f_i;
        ti = r.t_i;
        tj = r.t_j;
      } else {
        fi = {o.fx[w], o.fy[w], o.fz[w]};
        ti = {o.tix[w], o.tiy[w], o.tiz[w]};
        tj = {o.tjx[w], o.tjy[w], o.tjz[w]};
      }
      f[i] += fi;
      if constexpr (Rotation) t[i] += ti;
      if (j < l.j_end) {
        f[j] -= fi;
        if constexpr (Rotation) t[j] += tj;
      }
    }
  }
}

// Block widths as the parallel bond's (bond_loops.cpp): 4 joints for SSE2, 8 for AVX2 and AVX-512.
constexpr std::size_t kBaseBlock = 4, kFmaBlock = 8;

[[gnu::noinline]] void block_base(const FlatJointLoop& l, std::size_t k0, FlatJointBlock<kBaseBlock>& o) {
  BondEnds<kBaseBlock> e;
  gather_ends<kBaseBlock>(gather_view(l), l.packs->geometry[k0 / kBondPack], k0 % kBondPack, e);
  flat_joint_block_ends<kBaseBlock>(*l.packs, k0, e, o);
}
template <bool Rotation>
[[gnu::noinline]] FlatJointResult element_base(FlatJointLoop& l, std::size_t k, int phase) {
  return element_loop_body<Rotation>(l, k, phase);
}
template <bool Rotation>
[[gnu::noinline]] void batch_base(FlatJointBatch<kBaseBlock>& b, const FlatJointLayout& L, double tan_phi_b) {
  flat_joint_batch<Rotation, kBaseBlock>(b, L, tan_phi_b);
}
template <bool Rotation>
void share_base(FlatJointLoop& l, Vec3* f, Vec3* t, FlatJointPhase phase) {
  share_loop<Rotation, kBaseBlock, block_base, element_base<Rotation>, batch_base<Rotation>>(l, f, t, phase);
}

#if defined(__x86_64__) && defined(__GNUC__)
#define RDEA_FJ_FMA_BUILD 1
template <bool Rotation>
[[gnu::target("avx2,fma"), gnu::noinline]] FlatJointResult element_fma(FlatJointLoop& l, std::size_t k, int phase) {
  return element_loop_body<Rotation>(l, k, phase);
}
[[gnu::target("avx2,fma"), gnu::noinline]] void block_fma(const FlatJointLoop& l, std::size_t k0,
                                                          FlatJointBlock<kFmaBlock>& o) {
  BondEnds<kFmaBlock> e;
  const BondLoop g = gather_view(l);
  const BondPack& P = l.packs->geometry[k0 / kBondPack];
  for (std::size_t w = 0; w < kFmaBlock; w += 4) gather4_avx2(g, P, k0 % kBondPack, w, e);
  flat_joint_block_ends<kFmaBlock>(*l.packs, k0, e, o);
}
template <bool Rotation>
[[gnu::target("avx2,fma"), gnu::noinline]] void batch_fma(FlatJointBatch<kFmaBlock>& b, const FlatJointLayout& L,
                                                          double tan_phi_b) {
  flat_joint_batch<Rotation, kFmaBlock>(b, L, tan_phi_b);
}
template <bool Rotation>
[[gnu::target("avx2,fma")]] void share_fma(FlatJointLoop& l, Vec3* f, Vec3* t, FlatJointPhase phase) {
  share_loop<Rotation, kFmaBlock, block_fma, element_fma<Rotation>, batch_fma<Rotation>>(l, f, t, phase);
}

// The AVX-512 build: the block's 8 lanes in one register and its 512-bit gather; the element loop
// is the AVX2 build's (as the parallel bond's scalar kernel), the same FMAs per lane in the block.
#ifdef __clang__
#define RDEA_FJ_AVX512 "avx512f,avx512dq,avx512vl,avx2,fma"
#else
#define RDEA_FJ_AVX512 "avx512f,avx512dq,avx512vl,avx2,fma,prefer-vector-width=512"
#endif
[[gnu::target(RDEA_FJ_AVX512), gnu::noinline]] void block_avx512(const FlatJointLoop& l, std::size_t k0,
                                                                  FlatJointBlock<kFmaBlock>& o) {
  static_assert(kFmaBlock == kBondPack, "the 512-bit gather reads a whole pack");
  BondEnds<kFmaBlock> e;
  gather8_avx512(gather_view(l), l.packs->geometry[k0 / kBondPack], e);
  flat_joint_block_ends<kFmaBlock>(*l.packs, k0, e, o);
}
template <bool Rotation>
[[gnu::target(RDEA_FJ_AVX512), gnu::noinline]] void batch_avx512(FlatJointBatch<kFmaBlock>& b,
                                                                  const FlatJointLayout& L, double tan_phi_b) {
  flat_joint_batch<Rotation, kFmaBlock>(b, L, tan_phi_b);
}
template <bool Rotation>
[[gnu::target(RDEA_FJ_AVX512)]] void share_avx512(FlatJointLoop& l, Vec3* f, Vec3* t, FlatJointPhase phase) {
  share_loop<Rotation, kFmaBlock, block_avx512, element_fma<Rotation>, batch_avx512<Rotation>>(l, f, t, phase);
}
#endif

}  // namespace

void FlatJointWork::mark_gone(std::size_t s) {
  if ((flags[s] & kJointGone) != 0U) return;
  flags[s] |= kJointGone;
  ++gone;
}

void FlatJointWork::compact_if_due() {
  if (gone < 8 || gone * 128 < packs.size()) return;
  ++generation;
  const std::uint8_t* const f = flags.data();
  const std::size_t kept = compact_flat_joint_packs(packs, [f](std::size_t s) { return (f[s] & kJointGone) == 0U; });
  // The flags move as the slots did (only kJointDamaged is set between passes).
  std::size_t w = 0;
  for (std::size_t s = 0; s < flags.size(); ++s) {
    if ((flags[s] & kJointGone) == 0U) flags[w++] = flags[s];
  }
  flags.resize(kept);
  if (!outbox.empty()) outbox.resize(kept);
  gone = 0;
}

std::size_t FlatJointWork::memory_bytes() const {
  std::size_t b = packs.memory_bytes() + flags.capacity() + outbox.capacity() * sizeof(FlatJointTerms);
  for (const FlatJointLog& l : logs) {
    for (int p = 0; p < 2; ++p) {
      b += l.records[p].capacity() * sizeof(FlatJointRecord) + l.events[p].capacity() * sizeof(BreakEvent);
    }
  }
  for (const PairShares& s : shares) b += s.memory_bytes();
  for (const auto& by_thread : outgoing) {
    for (const auto& o : by_thread) b += o.capacity() * sizeof(std::uint32_t);
  }
  return b;
}

template <bool Rotation>
void flat_joint_share(FlatJointLoop& loop, Vec3* f, Vec3* t, FlatJointPhase phase, BondIsa isa) {
#ifdef RDEA_FJ_FMA_BUILD
  if (isa == BondIsa::avx512) return share_avx512<Rotation>(loop, f, t, phase);
  if (isa == BondIsa::avx2_fma) return share_fma<Rotation>(loop, f, t, phase);
#endif
  (void)isa;
  share_base<Rotation>(loop, f, t, phase);
}

template void flat_joint_share<true>(FlatJointLoop&, Vec3*, Vec3*, FlatJointPhase, BondIsa);
template void flat_joint_share<false>(FlatJointLoop&, Vec3*, Vec3*, FlatJointPhase, BondIsa);

}  // namespace rdea::dem
