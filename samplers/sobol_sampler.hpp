#pragma once

#include <vector>

#include "uq/core/registry.hpp"
#include "uq/core/sampler.hpp"

namespace rdea::samplers {

/// How the Sobol' points are randomised (docs/theory.md "Samplers"). Each keeps the net's
/// stratification and makes every point uniform on the cube, so estimates are unbiased.
enum class SobolRandomization {
  none,           ///< the raw sequence
  digital_shift,  ///< XOR with one random 30-bit word per input
  lms,            ///< a random linear matrix scramble (lower triangular, unit diagonal) + a shift
  owen,           ///< nested uniform scrambling: each digit flipped by a random bit of its prefix
};

/// Sobol' quasi-Monte Carlo (GSL's gsl_qrng_sobol, up to 40 inputs), randomised from the study
/// seed on the points' 30-bit integers; then u = (k + ½)/2³⁰, so u is never 0 or 1 (the raw first
/// Sobol' point is 0, whose Φ⁻¹ is −∞). Sample i is the i-th point of the sequence whatever N is,
/// so studies can be extended.
class SobolSampler final : public uq::Sampler {
 public:
  static constexpr std::size_t kMaxDimension = 40;  ///< GSL's table of direction numbers
  SobolSampler(std::size_t samples, SobolRandomization randomization)
      : samples_(samples), randomization_(randomization) {}
  static uq::ComponentInfo info();

  [[nodiscard]] std::size_t size() const override { return samples_; }
  void prepare(std::uint64_t seed, std::size_t dim) override;
  void coordinates(std::uint64_t seed, std::size_t index, std::span<double> u) const override;
  [[nodiscard]] bool extensible() const override { return true; }

 private:
  std::size_t samples_;
  SobolRandomization randomization_;
  std::size_t dim_ = 0;
  std::vector<std::uint32_t> points_;  ///< samples × dim 30-bit integers, shifted
};

}  // namespace rdea::samplers
