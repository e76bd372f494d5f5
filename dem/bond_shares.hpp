#pragma once
/// How T threads share the bond loop and stay bitwise equal to one thread (bond_loops.hpp). The
/// threads split the particles into index ranges, balanced by bonds; thread t adds exactly the
/// terms of its own particles. The slots are sorted by i, then j > i, so a particle p of thread t
/// receives, in bond order, first the j terms of the bonds whose i end belongs to an earlier
/// thread (t's `incoming` slots: their block is computed again by t, the same bits), then the
/// terms of t's own slots (the bonds whose i end is t's). No term is added by two threads, no
/// thread writes another's particles, and every sum runs in the one-thread order.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/live_bonds.hpp"

namespace rdea::dem {

class BondShares {
 public:
  /// For T ≥ 1 threads over the live slots of `live`, whose bonds join n particles.
  void plan(const LiveBonds& live, std::size_t n, int T);
  /// Whether plan() was made for this slot layout (no compaction since) and thread count.
  [[nodiscard]] bool current(const LiveBonds& live, int T) const {
    return T == threads_ && live.generation() == generation_ && live.size() == slots_;
  }
  /// Thread t's particles [first, end) and own slots [slot_begin, slot_end).
  [[nodiscard]] std::uint32_t first(int t) const { return particle_[static_cast<std::size_t>(t)]; }
  [[nodiscard]] std::uint32_t end(int t) const { return particle_[static_cast<std::size_t>(t) + 1]; }
  [[nodiscard]] std::size_t slot_begin(int t) const { return slot_[static_cast<std::size_t>(t)]; }
  [[nodiscard]] std::size_t slot_end(int t) const { return slot_[static_cast<std::size_t>(t) + 1]; }
  /// Slots before slot_begin(t) whose j end is t's, ascending.
  [[nodiscard]] const std::vector<std::uint32_t>& incoming(int t) const {
    return incoming_[static_cast<std::size_t>(t)];
  }
  [[nodiscard]] std::size_t memory_bytes() const;

 private:
  int threads_ = 0;
  std::uint64_t generation_ = 0;
  std::size_t slots_ = 0;
  std::vector<std::uint32_t> particle_;  // T + 1 bounds
  std::vector<std::size_t> slot_;        // T + 1 bounds
  std::vector<std::vector<std::uint32_t>> incoming_;
};

}  // namespace rdea::dem
