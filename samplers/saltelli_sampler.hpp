#pragma once

#include <memory>
#include <vector>

#include "uq/core/registry.hpp"
#include "uq/core/sampler.hpp"

namespace rdea::samplers {

/// The design for Sobol' sensitivity indices (Saltelli 2002/2010): two base matrices A and B of N
/// rows each (the first and last d coordinates of a 2d-dimensional Sobol' or Monte Carlo design) and,
/// for each input i, A_B^(i) = A with column i taken from B: N (d + 2) samples in all, in blocks
/// [A, B, A_B^(1), ..., A_B^(d)] of N rows (sample s is row s mod N of block s / N); with
/// `second_order`, d more blocks B_A^(i) (B with column i from A), N (2d + 2) in all (Saltelli
/// 2002). The `sobol_indices` statistic reads the blocks back from that order.
class SaltelliSampler final : public uq::Sampler {
 public:
  SaltelliSampler(std::size_t base_samples, std::size_t dim, std::unique_ptr<uq::Sampler> base, bool second_order = false)
      : n_(base_samples), dim_(dim), second_order_(second_order), base_(std::move(base)) {}
  static uq::ComponentInfo info();

  /// Blocks [A, B, A_B^(1..d)] and, with second order, [B_A^(1..d)] (B with column i from A).
  [[nodiscard]] std::size_t size() const override { return n_ * (second_order_ ? 2 * dim_ + 2 : dim_ + 2); }
  void prepare(std::uint64_t seed, std::size_t dim) override;
  void coordinates(std::uint64_t seed, std::size_t index, std::span<double> u) const override;
  [[nodiscard]] bool extensible() const override { return false; }

 private:
  std::size_t n_, dim_;
  bool second_order_;
  std::unique_ptr<uq::Sampler> base_;  ///< 2d-dimensional design of N points
  std::vector<double> points_;         ///< N × 2d
};

}  // namespace rdea::samplers
