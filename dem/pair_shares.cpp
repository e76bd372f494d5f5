#include "dem/pair_shares.hpp"

namespace rdea::dem {

std::size_t PairShares::memory_bytes() const {
  std::size_t b = particle_.capacity() * sizeof(std::uint32_t) + pair_.capacity() * sizeof(std::size_t);
  for (const auto& in : incoming_) b += in.capacity() * sizeof(std::uint32_t);
  return b;
}

}  // namespace rdea::dem
