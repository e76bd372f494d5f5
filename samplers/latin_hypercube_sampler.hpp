#pragma once

#include <vector>

#include "uq/core/registry.hpp"
#include "uq/core/sampler.hpp"

namespace rdea::samplers {

/// Latin hypercube: in every dimension the N samples fall one in each of the N equal strata,
/// u_ij = (π_j(i) + v_ij)/N with π_j a random permutation (from the study seed) and v_ij uniform
/// from sample i's own stream. With `maximin_iterations` > 0 the permutations are improved by
/// random swaps within a column, kept when they do not lower the smallest distance between two
/// sample points (the maximin criterion, on the strata centres); with `discrepancy_iterations` > 0
/// kept when they lower the centred L2 discrepancy (Hickernell 1998; scipy's `random-cd`), each try
/// O(N dim). The design depends on N, so a finished study cannot be extended.
class LatinHypercubeSampler final : public uq::Sampler {
 public:
  LatinHypercubeSampler(std::size_t samples, std::size_t maximin_iterations, std::size_t discrepancy_iterations = 0)
      : samples_(samples), iterations_(maximin_iterations), cd_iterations_(discrepancy_iterations) {}
  static uq::ComponentInfo info();

  [[nodiscard]] std::size_t size() const override { return samples_; }
  void prepare(std::uint64_t seed, std::size_t dim) override;
  void coordinates(std::uint64_t seed, std::size_t index, std::span<double> u) const override;
  [[nodiscard]] bool extensible() const override { return false; }

  /// Smallest distance between two strata centres (units of the unit cube) of the prepared design.
  [[nodiscard]] double min_distance() const;
  /// Hickernell's centred L2 discrepancy CD₂ of the strata centres (i + ½)/N of the prepared design.
  [[nodiscard]] double centered_discrepancy() const;

 private:
  std::size_t samples_, iterations_, cd_iterations_;
  std::size_t dim_ = 0;
  std::vector<std::uint32_t> stratum_;  ///< stratum_[i·dim + j] = π_j(i)
};

}  // namespace rdea::samplers
