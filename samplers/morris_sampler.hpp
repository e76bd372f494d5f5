#pragma once

#include <optional>

#include "uq/core/registry.hpp"
#include "uq/core/sampler.hpp"
#include "uq/statistics/morris_design.hpp"

namespace rdea::samplers {

/// Morris' one-at-a-time trajectories (uq/statistics/morris_design.hpp): `trajectories` × (d + 1)
/// samples, read back by the `morris` statistic as elementary effects.
class MorrisSampler final : public uq::Sampler {
 public:
  MorrisSampler(std::size_t trajectories, std::size_t dim, int levels, double edge)
      : r_(trajectories), dim_(dim), levels_(levels), edge_(edge) {}
  static uq::ComponentInfo info();

  [[nodiscard]] std::size_t size() const override { return r_ * (dim_ + 1); }
  void prepare(std::uint64_t seed, std::size_t dim) override;
  void coordinates(std::uint64_t seed, std::size_t index, std::span<double> u) const override;
  /// Trajectory t depends only on (seed, t): more trajectories keep the first ones.
  [[nodiscard]] bool extensible() const override { return true; }

 private:
  std::size_t r_, dim_;
  int levels_;
  double edge_;
  std::optional<uq::MorrisDesign> design_;
};

}  // namespace rdea::samplers
