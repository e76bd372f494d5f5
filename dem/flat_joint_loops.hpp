#pragma once
/// The flat joints' force loop (Simulation::flat_joint_pass), one thread's share of it, compiled
/// for the baseline ISA, AVX2 + FMA and AVX-512 as the parallel bond's loops (bond_loops.hpp).
///
/// An intact joint far from breaking takes the fast path (flat_joint_block.hpp: the closed form, 8
/// joints per SIMD block); a damaged joint runs its element loop 8 (SSE2: 4) at a time
/// (flat_joint_batch.hpp), and an intact one that the block flags its own (flat_joint_force with
/// Update); both break elements and slide broken ones.
///
/// The loop runs over the packs' slots (flat_joint_packs.hpp: the joints not yet gone, in bond
/// order); flags, outbox, ranges and lists below are by slot, the joints' own arrays (constants,
/// element state) by the slot's joint.
///
/// Threads split the particles as the parallel bond does (pair_shares.hpp): thread t adds exactly
/// the terms of its particles, in ascending bond order. The fast path has no state, so a joint
/// whose j end is another thread's is computed again by that thread (the same function, the same
/// bits). The element loop writes the joint's state, so it runs once, by the thread of the joint's
/// i end: for such a crossing joint before a barrier (phase `outgoing`, its terms into the outbox),
/// for the others in order (phase `own`). What the element loops release, dissipate and log is
/// kept per thread (FlatJointLog) and applied by the scene serially in bond order, so 1 and T
/// threads give the same bits, break log included.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/bond_loop.hpp"
#include "dem/bond_loops.hpp"
#include "dem/bonds.hpp"
#include "dem/flat_joint_kernels.hpp"
#include "dem/flat_joint_packs.hpp"
#include "dem/pair_shares.hpp"
#include "dem/types.hpp"

namespace rdea::dem {

/// Per-slot bits of the flat-joint pass (FlatJointLoop::flags).
inline constexpr std::uint8_t kJointGone = 1;     ///< deleted (BondSet::broken): skipped until compacted out
inline constexpr std::uint8_t kJointDamaged = 2;  ///< some element not bonded: always the element loop
inline constexpr std::uint8_t kJointDone = 4;     ///< element loop run in this pass's outgoing phase
inline constexpr std::uint8_t kJointSpent = 8;    ///< ... and the joint is spent (no terms)

/// A crossing joint's terms from the outgoing phase.
struct FlatJointTerms {
  Vec3 f_i, t_i, t_j;
};

/// One joint's element loop in a pass: what the scene books for it, in bond order.
struct FlatJointRecord {
  std::uint32_t bond;
  std::uint32_t slot;    ///< its slot in the pass's packs and flags
  std::uint32_t events;  ///< its BreakEvents, next in its phase's `events`
  double released;       ///< elastic energy its breaking elements released [J]
  double friction;       ///< slip work of its broken elements [J]
  bool spent;
};

/// A fault the pass found: a non-finite force, or (smooth_only) an element reaching its strength.
struct FlatJointFault {
  std::uint32_t bond = ~std::uint32_t{0};
  bool not_smooth = false;
};

/// A damaged joint's element loop run ahead of the scatter (flat_joint_batch.hpp): its terms and
/// totals, and its BreakEvents, next in FlatJointLog::staged_events.
struct FlatJointStaged {
  FlatJointResult r;
  std::uint32_t events;
};

/// One thread's records and break events of a pass, by phase (0: outgoing, 1: own), each ascending
/// in bond order; and the scratch of its batches (kept for their capacity: no allocation per step).
struct FlatJointLog {
  std::vector<FlatJointRecord> records[2];
  std::vector<BreakEvent> events[2];
  FlatJointFault fault;  ///< the first (lowest bond) of this thread's, if bond is set
  /// A phase's damaged joints, their element loops run in batches before its scatter, which takes
  /// them in the same (slot) order and books them as it reaches them.
  std::vector<std::uint32_t> batch;
  std::vector<FlatJointStaged> staged;
  std::vector<BreakEvent> staged_events;
  std::vector<double> elements;  ///< a batch's per-element arrays
  std::size_t next_staged = 0, next_event = 0;
  void clear() {
    for (int p = 0; p < 2; ++p) {
      records[p].clear();
      events[p].clear();
    }
    fault = {};
  }
};

/// What one thread's share of the pass reads and writes.
struct FlatJointLoop {
  const FlatJointPacks* packs;
  const BondConstants* bonds;  ///< the element loop's record, by bond
  FlatJoints* fj;              ///< element state, slip, broken-element counts
  std::uint8_t* flags;         ///< kJoint* per slot
  FlatJointTerms* outbox;      ///< by slot (threads > 1 only)
  const Vec3* x;
  const Quat* q;
  std::size_t begin, end;      ///< own slots [begin, end): those whose i end is ours
  std::uint32_t j_end = ~std::uint32_t{0};  ///< particles from j_end on are another thread's
  const std::uint32_t* incoming = nullptr;  ///< earlier threads' slots whose j end is ours (ascending)
  std::size_t n_incoming = 0;
  const std::uint32_t* outgoing = nullptr;  ///< own slots whose j end is another thread's (ascending)
  std::size_t n_outgoing = 0;
  FlatJointLog* log = nullptr;
  double time = 0.0;        ///< for the break events [s]
  bool log_breaks = true;
  bool smooth_only = false;  ///< an element reaching its strength is a fault (reference integration)
  bool fast = true;    ///< false: every joint through its element loop (the tests' reference)
};

/// What a scene keeps for its flat-joint pass between steps (Simulation::flat_joint_pass).
struct FlatJointWork {
  FlatJointPacks packs;
  std::vector<std::uint8_t> flags;     ///< kJoint* per slot
  std::vector<FlatJointTerms> outbox;  ///< per slot (a scene with threads > 1)
  std::vector<FlatJointLog> logs;      ///< per thread
  std::vector<PairShares> shares;      ///< by thread count
  std::vector<std::vector<std::vector<std::uint32_t>>> outgoing;  ///< by thread count, by thread
  std::size_t gone = 0;         ///< slots flagged kJointGone, not yet compacted out
  std::uint64_t generation = 0;  ///< counts the compactions: a plan over the slots holds while it does

  /// Flags slot s's joint gone (the pass skips it until the next compaction).
  void mark_gone(std::size_t s);
  /// Compacts the gone slots out once at least 1/128 of them (and 8) are gone, as LiveBonds does.
  void compact_if_due();
  [[nodiscard]] std::size_t memory_bytes() const;
};

enum class FlatJointPhase : std::uint8_t { outgoing, own };

/// Phase outgoing: the element loops of the crossing joints that need one (into the outbox, flags
/// kJointDone). Phase own: the incoming joints' j terms, then the own joints' (those below j_end
/// only for the j end), into f and t, which the caller has zeroed over the thread's particles.
template <bool Rotation>
void flat_joint_share(FlatJointLoop& loop, Vec3* f, Vec3* t, FlatJointPhase phase, BondIsa isa);

}  // namespace rdea::dem
