#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Dense>

#include "uq/core/field.hpp"
#include "uq/core/registry.hpp"

namespace rdea::fields {

/// Modified linear estimation method (Liu, Lee, Quek & Beer, Probabilistic Engineering Mechanics
/// 2014), as documented in docs/theory.md: points are ordered coarse to fine; the first
/// `coarse_points` are drawn exactly (jittered Cholesky); every further point is the best linear
/// estimate from its k nearest already-generated points plus an independent residual with the
/// conditional variance, g_p = wᵀ g_N(p) + σ_p z_p. Weights and σ_p depend only on geometry and are
/// computed once: set-up O(n k³/3), each realization O(m²/2 + n k).
class MlemGenerator final : public uq::FieldGenerator {
 public:
  MlemGenerator(std::size_t neighbours, std::size_t coarse_points, double nugget)
      : k_(neighbours), m_(coarse_points), nugget_(nugget) {}
  static uq::ComponentInfo info();

  void prepare(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel,
               uq::FieldReport& report) override;
  void generate(uq::Stream& stream, std::span<double> out, uq::FieldReport& report) const override;
  /// By the recursion K_pq = Σ_a w_a K_N(p)_a,q over earlier q, K_pp = wᵀ K_NN w + σ_p²: O(n² k).
  [[nodiscard]] std::vector<double> implied_covariance() const override;

 private:
  std::size_t k_, m_;
  double nugget_;  ///< relative regularisation of the neighbour systems
  std::vector<std::uint32_t> order_;       ///< point indices, coarse to fine
  Eigen::MatrixXd coarse_lower_;           ///< Cholesky factor on the first m points of order_
  double coarse_scale_ = 1.0;              ///< 1/√(1 + jitter)
  std::vector<std::uint32_t> neighbour_;   ///< k per remaining point (point indices), padded
  std::vector<double> weight_;             ///< k per remaining point
  std::vector<std::uint8_t> count_;        ///< neighbours actually used per point
  std::vector<double> sigma_;              ///< conditional std per remaining point
};

}  // namespace rdea::fields
