#pragma once
/// Morris' elementary-effects design (Morris 1991; Saltelli et al. 2008 §3.3), shared by the
/// `morris` sampler, which places its points, and the `morris` statistic, which reads back which
/// input each step moved and by how much.
///
/// r trajectories of d + 1 points each on a grid of p levels (p even) per input: level k at the
/// probability u_k = edge + (1 − 2 edge) k/(p − 1), so the quantiles of every input's own
/// distribution span its [edge, 1 − edge] range (a normal input ±2.58σ at edge 0.005). A trajectory
/// starts at a random level in each input and moves the inputs one at a time, in a random order,
/// by Morris' Δ = p/(2(p − 1)) of that range (p/2 levels: up from the lower half, down from the
/// upper), so every step changes exactly one input. Sample s is point s mod (d + 1) of trajectory
/// s / (d + 1); trajectory t depends only on (seed, t), so more trajectories keep the first ones.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace rdea::uq {

class MorrisDesign {
 public:
  MorrisDesign(std::uint64_t seed, std::size_t trajectories, std::size_t dim, int levels, double edge);

  [[nodiscard]] std::size_t trajectories() const { return r_; }
  [[nodiscard]] std::size_t dim() const { return d_; }
  [[nodiscard]] std::size_t size() const { return r_ * (d_ + 1); }
  /// Morris' Δ in the [0, 1]-scaled range of the levels: p/(2(p − 1)).
  [[nodiscard]] double delta() const;
  /// u ∈ (0, 1)^d of sample `index` < size().
  void coordinates(std::size_t index, std::span<double> u) const;
  /// Step j (0 ≤ j < d) of trajectory t, from point j to point j + 1: the input it moves and the
  /// signed step in the scaled range (±Δ).
  struct Step {
    std::size_t input;
    double step;
  };
  [[nodiscard]] Step step(std::size_t t, std::size_t j) const;

 private:
  [[nodiscard]] double probability(int level) const;
  std::size_t r_, d_;
  int p_;
  double edge_;
  std::vector<int> base_;            ///< r × d starting levels
  std::vector<std::uint32_t> order_; ///< r × d: the input moved at each step
};

}  // namespace rdea::uq
