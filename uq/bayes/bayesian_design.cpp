#include "uq/bayes/bayesian_design.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

namespace rdea::uq {

namespace {

double squared_distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t j = 0; j < a.size(); ++j) s += (a[j] - b[j]) * (a[j] - b[j]);
  return s;
}

double min_pair_distance(const std::vector<std::vector<double>>& x) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < x.size(); ++a) {
    for (std::size_t b = a + 1; b < x.size(); ++b) best = std::min(best, squared_distance(x[a], x[b]));
  }
  return best;
}

}  // namespace

std::vector<std::vector<double>> maximin_lhs(std::size_t n, std::size_t d, std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x5DEECE66DULL);
  std::uniform_real_distribution<double> jitter(0.0, 1.0);
  std::vector<std::vector<double>> best;
  double best_distance = -1.0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::vector<double>> x(n, std::vector<double>(d));
    std::vector<std::size_t> perm(n);
    for (std::size_t j = 0; j < d; ++j) {
      std::iota(perm.begin(), perm.end(), 0);
      std::shuffle(perm.begin(), perm.end(), rng);
      for (std::size_t i = 0; i < n; ++i)
        x[i][j] = (static_cast<double>(perm[i]) + jitter(rng)) / static_cast<double>(n);
    }
    const double dist = min_pair_distance(x);
    if (dist > best_distance) {
      best_distance = dist;
      best = std::move(x);
    }
  }
  return best;
}

std::vector<std::vector<double>> maximin_subset(const std::vector<std::vector<double>>& candidates,
                                                const std::vector<std::vector<double>>& existing,
                                                std::size_t k) {
  std::vector<double> nearest(candidates.size(), std::numeric_limits<double>::infinity());
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    for (const auto& e : existing) nearest[c] = std::min(nearest[c], squared_distance(candidates[c], e));
  }
  std::vector<std::vector<double>> chosen;
  for (std::size_t round = 0; round < k && round < candidates.size(); ++round) {
    const auto pick =
        static_cast<std::size_t>(std::max_element(nearest.begin(), nearest.end()) - nearest.begin());
    if (!(nearest[pick] > 0.0)) break;  // every candidate sits on a design point already
    chosen.push_back(candidates[pick]);
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      nearest[c] = std::min(nearest[c], squared_distance(candidates[c], candidates[pick]));
    }
  }
  return chosen;
}

}  // namespace rdea::uq
