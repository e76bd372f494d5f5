#pragma once

#include <optional>
#include <string>
#include <vector>

#include "uq/core/registry.hpp"
#include "uq/core/statistic.hpp"
#include "uq/statistics/morris_design.hpp"

namespace rdea::uq {

/// Morris' elementary effects from a `morris` design: for each step of each trajectory, the input
/// it moved and EE = (f(after) − f(before))/(±Δ); per input μ = mean EE, μ* = mean |EE|
/// (Campolongo et al. 2007), σ = their standard deviation (non-linearity or interactions), with a
/// bootstrap percentile interval of μ* over the input's effects, and the inputs ranked by μ*. A
/// step next to a failed sample is left out and counted (`effects_dropped`).
class MorrisStatistic final : public Statistic {
 public:
  MorrisStatistic(MorrisDesign design, std::vector<std::string> parameters, std::size_t bootstrap, double level,
                  std::uint64_t seed)
      : design_(std::move(design)), parameters_(std::move(parameters)), bootstrap_(bootstrap), level_(level), seed_(seed) {}
  static ComponentInfo info();

  [[nodiscard]] nlohmann::json compute(std::span<const double> values) const override;
  [[nodiscard]] nlohmann::json compute_samples(std::span<const double> by_sample) const override;

 private:
  MorrisDesign design_;
  std::vector<std::string> parameters_;
  std::size_t bootstrap_;
  double level_;
  std::uint64_t seed_;
};

}  // namespace rdea::uq
