#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "uq/core/registry.hpp"
#include "uq/core/statistic.hpp"

namespace rdea::uq {

/// Which estimator gives the first-order indices (docs/theory.md "Sobol' indices").
enum class FirstOrderEstimator : std::uint8_t { saltelli, jansen, martinez, janon };

/// First-order, total and (with the sampler's second_order) second-order Sobol' indices from a
/// `saltelli` design: with f_A, f_B, f_ABi, f_BAi the outputs of the blocks and V the variance of
/// all f_A and f_B values,
///   S_i = mean((f_B − f̄)(f_ABi − f_A)) / V   (Saltelli et al. 2010; or Jansen, Martinez, Janon),
///   ST_i = mean((f_A − f_ABi)²) / (2V)       (Jansen 1999),
///   S_ij = mean(f_BAi f_ABj − f_A f_B) / V − S_i − S_j   (Saltelli 2002, as SALib),
/// with bootstrap percentile intervals over the design rows. A row with any failed sample is left
/// out of every estimate and counted (`rows_dropped`), never silently.
class SobolIndicesStatistic final : public Statistic {
 public:
  SobolIndicesStatistic(std::size_t base_samples, std::vector<std::string> parameters, std::size_t bootstrap,
                        double level, std::uint64_t seed, FirstOrderEstimator estimator = FirstOrderEstimator::saltelli,
                        bool second_order = false)
      : n_(base_samples), parameters_(std::move(parameters)), bootstrap_(bootstrap), level_(level), seed_(seed),
        estimator_(estimator), second_order_(second_order) {}
  static ComponentInfo info();

  [[nodiscard]] nlohmann::json compute(std::span<const double> values) const override;
  [[nodiscard]] nlohmann::json compute_samples(std::span<const double> by_sample) const override;

 private:
  std::size_t n_;
  std::vector<std::string> parameters_;
  std::size_t bootstrap_;
  double level_;
  std::uint64_t seed_;
  FirstOrderEstimator estimator_;
  bool second_order_;
};

}  // namespace rdea::uq
