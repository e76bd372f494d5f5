#pragma once

#include "uq/core/registry.hpp"
#include "uq/core/sampler.hpp"

namespace rdea::samplers {

/// Plain Monte Carlo: sample i's coordinates are the first draws of its own stream, so they do
/// not depend on the sample count and a study can be extended keeping its samples.
class MonteCarloSampler final : public uq::Sampler {
 public:
  explicit MonteCarloSampler(std::size_t samples) : samples_(samples) {}
  static uq::ComponentInfo info();

  [[nodiscard]] std::size_t size() const override { return samples_; }
  void coordinates(std::uint64_t seed, std::size_t index, std::span<double> u) const override;
  [[nodiscard]] bool extensible() const override { return true; }

 private:
  std::size_t samples_;
};

}  // namespace rdea::samplers
