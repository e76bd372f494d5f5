#pragma once
/// Per-sample random streams. Sample i of a study draws only from streams derived from
/// (study seed, i, purpose), so results do not depend on threads, ranks or resumption.

#include <cstdint>
#include <random>
#include <span>

namespace rdea::uq {

/// Independent substreams of one sample: the sampler's coordinates, the random fields and the
/// model's own draws never share numbers, so adding a field does not change the parameters.
enum class StreamPurpose : std::uint32_t { sampler = 1, fields = 2, model = 3 };

/// A 64-bit seed identifying sample `index` of a study (SplitMix64 finaliser of both); stored in
/// results.h5 so one realization can be rerun alone.
std::uint64_t sample_seed(std::uint64_t study_seed, std::uint64_t index);

/// Mersenne Twister (mt19937_64, fully specified by the C++ standard, so streams are the same on
/// every platform) seeded through std::seed_seq from (study seed, index, purpose).
class Stream {
 public:
  Stream(std::uint64_t study_seed, std::uint64_t index, StreamPurpose purpose);

  std::uint64_t next_u64() { return engine_(); }
  /// Uniform on the open interval (0, 1): 53 random bits, offset by half a step, so neither 0
  /// nor 1 ever comes out and a quantile function never sees them.
  double uniform() {
    return (static_cast<double>(engine_() >> 11) + 0.5) * 0x1.0p-53;
  }
  /// Standard normal by inversion, Φ⁻¹(uniform()); inversion keeps one draw per number, which
  /// stratified samplers rely on. After stratify(), Latin-hypercube stratified (below).
  double normal();

  /// Latin-hypercube stratification of this stream's normal draws across the `n_samples` samples
  /// of a study: the d-th normal() of sample `index` becomes Φ⁻¹((π_d(index) + v)/n) with v the
  /// next uniform() and π_d a pseudo-random permutation of 0..n−1 keyed by (key, d), so over the
  /// study each coordinate d of the germ has exactly one draw in each of n equal-probability
  /// strata, whatever code draws them and in whatever number.
  void stratify(std::uint64_t key, std::uint64_t index, std::uint64_t n_samples);

  /// From now on normal() returns `normals` in order (and throws std::logic_error past their end):
  /// a germ given explicitly (uq/core/germ.hpp). The field generators draw only normal(), so a field at
  /// an explicit germ comes out of the same code as a sampled one. `normals` must outlive the draws.
  void replay(std::span<const double> normals) {
    replay_ = normals;
    replaying_ = true;
    normals_drawn_ = 0;
  }
  /// normal() draws so far: the dimension of what a generator drew from this stream.
  [[nodiscard]] std::uint64_t normals_drawn() const { return normals_drawn_; }

 private:
  std::mt19937_64 engine_;
  std::uint64_t strata_ = 0;  // 0: plain draws
  std::uint64_t key_ = 0, index_ = 0, drawn_ = 0;
  std::span<const double> replay_;
  bool replaying_ = false;
  std::uint64_t normals_drawn_ = 0;
};

/// A pseudo-random permutation of 0..n−1 evaluated at x < n in O(1): a 4-round Feistel network
/// over the smallest even number of bits covering n, cycle-walked back into range.
std::uint64_t permute(std::uint64_t x, std::uint64_t n, std::uint64_t key);

}  // namespace rdea::uq
