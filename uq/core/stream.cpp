#include "uq/core/stream.hpp"

#include <gsl/gsl_cdf.h>

#include <stdexcept>
#include <string>

namespace rdea::uq {

namespace {
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
std::uint32_t low(std::uint64_t x) { return static_cast<std::uint32_t>(x); }
std::uint32_t high(std::uint64_t x) { return static_cast<std::uint32_t>(x >> 32); }
}  // namespace

std::uint64_t sample_seed(std::uint64_t study_seed, std::uint64_t index) {
  return splitmix64(splitmix64(study_seed) ^ index);
}

Stream::Stream(std::uint64_t study_seed, std::uint64_t index, StreamPurpose purpose) {
  std::seed_seq seq{low(study_seed), high(study_seed), low(index), high(index),
                    static_cast<std::uint32_t>(purpose)};
  engine_.seed(seq);
}

namespace {

std::uint64_t splitmix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30U)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27U)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31U);
}

}  // namespace

std::uint64_t permute(std::uint64_t x, std::uint64_t n, std::uint64_t key) {
  if (n <= 1) return 0;
  unsigned bits = 2;
  while ((std::uint64_t{1} << bits) < n) bits += 2;
  const unsigned half = bits / 2;
  const std::uint64_t mask = (std::uint64_t{1} << half) - 1;
  // Cycle walking: a bijection of [0, 2^bits) applied until the value falls in [0, n) is a
  // bijection of [0, n); at most ~4 rounds on average since n > 2^bits / 4.
  do {
    std::uint64_t left = x >> half, right = x & mask;
    for (std::uint64_t round = 0; round < 4; ++round) {
      const std::uint64_t f = splitmix(key ^ (round * 0x632be59bd9b4e019ULL) ^ right) & mask;
      const std::uint64_t next = left ^ f;
      left = right;
      right = next;
    }
    x = (left << half) | right;
  } while (x >= n);
  return x;
}

void Stream::stratify(std::uint64_t key, std::uint64_t index, std::uint64_t n_samples) {
  strata_ = n_samples;
  key_ = key;
  index_ = index;
  drawn_ = 0;
}

double Stream::normal() {
  if (replaying_) {
    if (normals_drawn_ >= replay_.size()) {
      throw std::logic_error("Stream::replay: a draw beyond the " + std::to_string(replay_.size()) + " normals given");
    }
    return replay_[normals_drawn_++];
  }
  ++normals_drawn_;
  if (strata_ == 0) return gsl_cdf_ugaussian_Pinv(uniform());
  const std::uint64_t stratum = permute(index_, strata_, splitmix(key_ + splitmix(drawn_++)));
  return gsl_cdf_ugaussian_Pinv((static_cast<double>(stratum) + uniform()) / static_cast<double>(strata_));
}

}  // namespace rdea::uq
