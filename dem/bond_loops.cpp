#include "dem/bond_loops.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "dem/bond_block.hpp"
#include "dem/cpu_features.hpp"
#include "dem/env_flag.hpp"

namespace rdea::dem {

namespace {

// The kernel the loops call: inlined in the baseline build; in the FMA build one out-of-line copy
// that every loop calls, because contraction into FMAs may differ between two inlined copies and
// the incoming and own loops (one thread or many) must give the same bits.
template <bool Rotation>
[[gnu::always_inline]] inline double base_kernel(const BondConstants& c, const Vec3& xi, const Vec3& xj,
                                                 const Quat& qi, const Quat& qj, Vec3& fi, Vec3& ti, Vec3& tj) {
  return bond_force<Rotation>(c, xi, xj, qi, qj, fi, ti, tj);
}

// Without rotations: bond by bond through the scalar kernel.
template <bool Rotation, auto kernel>
[[gnu::always_inline]] inline void scatter_loop(const BondLoop& l, Vec3* f, Vec3* t) {
  for (std::size_t n = 0; n < l.n_incoming; ++n) {
    const std::size_t s = l.incoming[n];
    if (l.broken[s] != 0U) continue;
    const BondConstants& c = l.bonds[l.bond_of(s)];
    Vec3 fi, ti, tj;
    if (!(kernel(c, l.x[c.i], l.x[c.j], l.q[c.i], l.q[c.j], fi, ti, tj) < 1.0)) continue;  // its i end's owner reports it
    f[c.j] -= fi;
    if constexpr (Rotation) t[c.j] += tj;
  }
  for (std::size_t s = l.begin; s < l.end; ++s) {
    if (l.broken[s] != 0U) continue;
    const BondConstants& c = l.bonds[l.bond_of(s)];
    Vec3 fi, ti, tj;
    const double crit = kernel(c, l.x[c.i], l.x[c.j], l.q[c.i], l.q[c.j], fi, ti, tj);
    // `!(crit < 1)` also catches NaN: the break pass then reports the non-finite force.
    if (!(crit < 1.0)) {
      l.candidates->push_back(static_cast<std::uint32_t>(s));
      continue;
    }
    f[c.i] += fi;
    if constexpr (Rotation) t[c.i] += ti;
    if (c.j < l.j_end) {
      f[c.j] -= fi;
      if constexpr (Rotation) t[c.j] += tj;
    }
  }
}

/// Whether any of the W bonds from `broken` on is broken, and whether an intact one is flagged
/// (o.exact is 0.0 or 1.0, so OR-ing bit patterns tests all lanes at once).
struct BlockState {
  bool broken, flagged;
};
template <std::size_t W>
[[gnu::always_inline]] inline BlockState block_state(const std::uint8_t* broken, const BondBlock<W>& o) {
  std::uint64_t b = 0;
  for (std::size_t w = 0; w < W; w += 8) {
    std::uint64_t word = 0;
    std::memcpy(&word, broken + w, std::min<std::size_t>(8, W - w));
    b |= word;
  }
  std::uint64_t e = 0;
  if (b == 0) {
    for (std::size_t w = 0; w < W; ++w) {
      std::uint64_t bits;
      std::memcpy(&bits, &o.exact[w], sizeof bits);
      e |= bits;
    }
  } else {
    for (std::size_t w = 0; w < W; ++w) e |= (broken[w] == 0U && o.exact[w] != 0.0) ? 1U : 0U;
  }
  return {b != 0, e != 0};
}

/// The terms of lane w (slot s, an intact bond): the block's, or the scalar kernel's for a lane
/// it flagged; false when the bond is at or past its criterion (then it is a candidate, which
/// only the loop that owns its i end reports).
template <std::size_t W, auto kernel>
[[gnu::always_inline]] inline bool lane_terms(const BondLoop& l, const BondBlock<W>& o, std::size_t w, std::size_t s,
                                              std::uint32_t i, std::uint32_t j, Vec3& fi, Vec3& tI, Vec3& tJ) {
  if (o.exact[w] != 0.0) {
    const double crit = kernel(l.bonds[l.bond_of(s)], l.x[i], l.x[j], l.q[i], l.q[j], fi, tI, tJ);
    return crit < 1.0;
  }
  fi = {o.fx[w], o.fy[w], o.fz[w]};
  tI = {o.tix[w], o.tiy[w], o.tiz[w]};
  tJ = {o.tjx[w], o.tjy[w], o.tjz[w]};
  return true;
}

// With rotations: blocks of W bonds through the SIMD kernel (bond_block.hpp); the lanes it flags
// go through the scalar kernel, which decides breakage exactly. `block_kernel` is one out-of-line
// function per build, shared by the incoming and own loops (bitwise agreement, as above).
template <std::size_t W, auto block_kernel, auto kernel>
[[gnu::always_inline]] inline void blocked_loop(const BondLoop& l, Vec3* f, Vec3* t) {
  static_assert(kBondPack % W == 0, "a block lies inside one pack");
  BondBlock<W> in;
  // The incoming slots' j terms, a block each time the slots enter a new one.
  for (std::size_t n = 0; n < l.n_incoming;) {
    const std::size_t k0 = l.incoming[n] - l.incoming[n] % W;
    block_kernel(l, k0, in);
    const BondPack& P = l.packs[k0 / kBondPack];
    const std::size_t o0 = k0 % kBondPack;
    for (; n < l.n_incoming && l.incoming[n] < k0 + W; ++n) {
      const std::size_t s = l.incoming[n], w = s - k0;
      if (l.broken[s] != 0U) continue;
      const std::uint32_t i = P.i[o0 + w], j = P.j[o0 + w];
      Vec3 fi, tI, tJ;
      if (!lane_terms<W, kernel>(l, in, w, s, i, j, fi, tI, tJ)) continue;
      f[j] -= fi;
      t[j] += tJ;
    }
  }
  const bool all_j = l.j_end == ~std::uint32_t{0};  // one thread: every j end is ours
  BondBlock<W> pipe[2];
  const std::size_t first = l.begin - l.begin % W;
  if (first < l.end) block_kernel(l, first, pipe[0]);
  std::size_t cur = 0;
  for (std::size_t k0 = first; k0 < l.end; k0 += W, cur ^= 1U) {
    // The next block's kernel before this block's scatter: its square root and division can run
    // while this block's terms are added (they do not depend on them); the same work and order.
    if (k0 + W < l.end) block_kernel(l, k0 + W, pipe[cur ^ 1U]);
    const BondBlock<W>& o = pipe[cur];
    const BondPack& P = l.packs[k0 / kBondPack];
    const std::size_t o0 = k0 % kBondPack;
    const std::size_t lo = l.begin > k0 ? l.begin - k0 : 0;  // a range starts inside a block
    const std::size_t lanes = std::min<std::size_t>(W, l.end - k0);
    // The common cases — a whole block, every j end ours, no intact lane flagged — without the
    // scalar kernel and, when no lane is broken either, without a branch per lane: the same
    // additions in the same order as the general loop below.
    const auto add = [&](std::size_t w) {
      const std::uint32_t i = P.i[o0 + w], j = P.j[o0 + w];
      const Vec3 fi{o.fx[w], o.fy[w], o.fz[w]};
      f[i] += fi;
      f[j] -= fi;
      t[i] += Vec3{o.tix[w], o.tiy[w], o.tiz[w]};
      t[j] += Vec3{o.tjx[w], o.tjy[w], o.tjz[w]};
    };
    if (lo == 0 && lanes == W) {
      std::uint32_t j_max = 0;
      if (!all_j) {
        for (std::size_t w = 0; w < W; ++w) j_max = std::max(j_max, P.j[o0 + w]);
      }
      const BlockState b = block_state<W>(l.broken + k0, o);
      if (!b.flagged && (all_j || j_max < l.j_end)) {
        if (b.broken) {
          for (std::size_t w = 0; w < W; ++w) {
            if (l.broken[k0 + w] == 0U) add(w);
          }
        } else {
          for (std::size_t w = 0; w < W; ++w) add(w);
        }
        continue;
      }
    }
    for (std::size_t w = lo; w < lanes; ++w) {
      const std::size_t s = k0 + w;  // the slot; its bond is l.bond_of(s)
      if (l.broken[s] != 0U) continue;
      const std::uint32_t i = P.i[o0 + w], j = P.j[o0 + w];
      Vec3 fi, tI, tJ;
      if (!lane_terms<W, kernel>(l, o, w, s, i, j, fi, tI, tJ)) {
        l.candidates->push_back(static_cast<std::uint32_t>(s));
        continue;
      }
      f[i] += fi;
      t[i] += tI;
      if (j < l.j_end) {
        f[j] -= fi;
        t[j] += tJ;
      }
    }
  }
}

// Block widths measured best (docs/accuracy-cost.md): 4 bonds for SSE2 (two 2-wide vectors per
// operation), 8 for AVX2 (two 4-wide ones).
constexpr std::size_t kBaseBlock = 4, kFmaBlock = 8;

[[gnu::noinline]] void block_base(const BondLoop& l, std::size_t k0, BondBlock<kBaseBlock>& o) {
  bond_block<kBaseBlock>(l, k0, o);
}

template <bool Rotation>
void scatter_base(const BondLoop& l, Vec3* f, Vec3* t) {
  if constexpr (Rotation) {
    blocked_loop<kBaseBlock, block_base, base_kernel<true>>(l, f, t);
  } else {
    scatter_loop<Rotation, base_kernel<Rotation>>(l, f, t);
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
#define RDEA_DEM_FMA_BUILD 1
// The same loops for AVX2 + FMA; the library is compiled with -ffp-contract=fast, which only
// changes code where the ISA has fused multiply-adds, i.e. here.
template <bool Rotation>
[[gnu::target("avx2,fma"), gnu::noinline]] double fma_kernel(const BondConstants& c, const Vec3& xi, const Vec3& xj,
                                                             const Quat& qi, const Quat& qj, Vec3& fi, Vec3& ti,
                                                             Vec3& tj) {
  return bond_force<Rotation>(c, xi, xj, qi, qj, fi, ti, tj);
}
// The AVX2 gather and the block kernel; inlined into each build's block function, so its loop is
// vectorised for that build's registers.
[[gnu::target("avx2,fma"), gnu::always_inline]] inline void gathered_block(const BondLoop& l, std::size_t k0,
                                                                         BondBlock<kFmaBlock>& o) {
  BondEnds<kFmaBlock> e;
  const BondPack& P = l.packs[k0 / kBondPack];
  for (std::size_t w = 0; w < kFmaBlock; w += 4) gather4_avx2(l, P, k0 % kBondPack, w, e);
  bond_block_ends<kFmaBlock>(l, k0, e, o);
}
[[gnu::target("avx2,fma"), gnu::noinline]] void block_fma(const BondLoop& l, std::size_t k0,
                                                          BondBlock<kFmaBlock>& o) {
  gathered_block(l, k0, o);
}
template <bool Rotation>
[[gnu::target("avx2,fma")]] void scatter_fma(const BondLoop& l, Vec3* f, Vec3* t) {
  if constexpr (Rotation) {
    blocked_loop<kFmaBlock, block_fma, fma_kernel<true>>(l, f, t);
  } else {
    scatter_loop<Rotation, fma_kernel<Rotation>>(l, f, t);
  }
}

// The AVX-512 build: the block kernel's 8 lanes in one 512-bit register instead of two 256-bit
// ones — fewer instructions for the same operations per lane — and its gather in 512-bit rows
// (bond_block.hpp gather8_avx512: the same values). The scalar kernel of the flagged lanes
// (fma_kernel, the same function) and the scatter are the AVX2 build's. FMAs are formed from the
// same expressions in both, so both give the same bits (bond_test.cpp).
#define RDEA_DEM_AVX512_BUILD 1
#ifdef __clang__
#define RDEA_AVX512 "avx512f,avx512dq,avx512vl,avx2,fma"  // (clang takes no vector-width preference here)
#else
#define RDEA_AVX512 "avx512f,avx512dq,avx512vl,avx2,fma,prefer-vector-width=512"
#endif
[[gnu::target(RDEA_AVX512), gnu::noinline]] void block_avx512(const BondLoop& l, std::size_t k0,
                                                               BondBlock<kFmaBlock>& o) {
  static_assert(kFmaBlock == kBondPack, "the 512-bit gather reads a whole pack");
  BondEnds<kFmaBlock> e;
  gather8_avx512(l, l.packs[k0 / kBondPack], e);
  bond_block_ends<kFmaBlock>(l, k0, e, o);
}
template <bool Rotation>
[[gnu::target(RDEA_AVX512)]] void scatter_avx512(const BondLoop& l, Vec3* f, Vec3* t) {
  if constexpr (Rotation) {
    blocked_loop<kFmaBlock, block_avx512, fma_kernel<true>>(l, f, t);
  } else {
    scatter_loop<Rotation, fma_kernel<Rotation>>(l, f, t);
  }
}
#endif

}  // namespace

BondIsa bond_loops_isa() {
#ifdef RDEA_DEM_FMA_BUILD
  static const BondIsa isa = [] {
    if (env_flag("RDEA_DEM_NO_FMA") || !cpu_has_avx2_fma()) return BondIsa::base;
    if (env_flag("RDEA_DEM_NO_AVX512") || !cpu_has_avx512()) return BondIsa::avx2_fma;
    return BondIsa::avx512;
  }();
  return isa;
#else
  return BondIsa::base;
#endif
}

bool bond_loops_fma() { return bond_loops_isa() != BondIsa::base; }

template <bool Rotation>
void scatter_bond_forces(const BondLoop& loop, Vec3* f, Vec3* t, BondIsa isa) {
#ifdef RDEA_DEM_FMA_BUILD
  if (isa == BondIsa::avx512) return scatter_avx512<Rotation>(loop, f, t);
  if (isa == BondIsa::avx2_fma) return scatter_fma<Rotation>(loop, f, t);
#endif
  (void)isa;
  scatter_base<Rotation>(loop, f, t);
}

template void scatter_bond_forces<true>(const BondLoop&, Vec3*, Vec3*, BondIsa);
template void scatter_bond_forces<false>(const BondLoop&, Vec3*, Vec3*, BondIsa);

}  // namespace rdea::dem
