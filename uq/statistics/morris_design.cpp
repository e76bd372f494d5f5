#include "uq/statistics/morris_design.hpp"

#include <numeric>
#include <stdexcept>

#include "uq/core/stream.hpp"

namespace rdea::uq {

MorrisDesign::MorrisDesign(std::uint64_t seed, std::size_t trajectories, std::size_t dim, int levels, double edge)
    : r_(trajectories), d_(dim), p_(levels), edge_(edge), base_(trajectories * dim), order_(trajectories * dim) {
  if (levels < 2 || levels % 2 != 0) throw std::invalid_argument("Morris levels must be even and at least 2");
  if (!(edge > 0.0 && edge < 0.5)) throw std::invalid_argument("Morris edge must lie in (0, 0.5)");
  for (std::size_t t = 0; t < r_; ++t) {
    Stream s(seed, t, StreamPurpose::sampler);
    for (std::size_t i = 0; i < d_; ++i) {
      base_[t * d_ + i] = std::min(static_cast<int>(s.uniform() * p_), p_ - 1);
    }
    // A uniformly random order (Fisher–Yates).
    std::uint32_t* order = order_.data() + t * d_;
    std::iota(order, order + d_, 0U);
    for (std::size_t i = d_; i > 1; --i) {
      const auto j = std::min(static_cast<std::size_t>(s.uniform() * static_cast<double>(i)), i - 1);
      std::swap(order[i - 1], order[j]);
    }
  }
}

double MorrisDesign::delta() const { return static_cast<double>(p_) / (2.0 * (p_ - 1)); }

double MorrisDesign::probability(int level) const {
  return edge_ + (1.0 - 2.0 * edge_) * static_cast<double>(level) / static_cast<double>(p_ - 1);
}

void MorrisDesign::coordinates(std::size_t index, std::span<double> u) const {
  const std::size_t t = index / (d_ + 1), point = index % (d_ + 1);
  const int* base = base_.data() + t * d_;
  for (std::size_t i = 0; i < d_; ++i) u[i] = probability(base[i]);
  const int jump = p_ / 2;
  for (std::size_t j = 0; j < point; ++j) {
    const std::uint32_t i = order_[t * d_ + j];
    u[i] = probability(base[i] < jump ? base[i] + jump : base[i] - jump);
  }
}

MorrisDesign::Step MorrisDesign::step(std::size_t t, std::size_t j) const {
  const std::uint32_t i = order_[t * d_ + j];
  return {i, base_[t * d_ + i] < p_ / 2 ? delta() : -delta()};
}

}  // namespace rdea::uq
