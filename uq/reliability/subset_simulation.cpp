#include "uq/reliability/subset_simulation.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace rdea::uq {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A population: its germs and g, and for chain-made ones the states of each chain in order.
struct Population {
  std::vector<Germ> germs;
  std::vector<double> g;
  std::vector<std::vector<std::size_t>> chains;  ///< indices into germs; empty for level 0
  std::size_t failed = 0;
  double acceptance = kNaN, spread = kNaN;
};

/// b = the mean of the (N p0)-th and next smallest g (Au & Beck), or 0 once that reaches 0.
double next_threshold(const std::vector<double>& g, double p0, bool last) {
  std::vector<double> sorted(g);
  std::sort(sorted.begin(), sorted.end());
  const std::size_t n = sorted.size();
  const std::size_t nc = std::clamp<std::size_t>(static_cast<std::size_t>(std::llround(p0 * static_cast<double>(n))), 1, n - 1);
  const double b = 0.5 * (sorted[nc - 1] + sorted[nc]);
  return last || b <= 0.0 ? 0.0 : b;
}

/// γ of Au & Beck (2001, eq. 29) from the chains' indicator sequences I = [g ≤ b].
double chain_gamma(const Population& pop, double b, double p) {
  if (pop.chains.empty() || p <= 0.0 || p >= 1.0) return 0.0;
  std::size_t longest = 0;
  for (const auto& c : pop.chains) longest = std::max(longest, c.size());
  const double r0 = p * (1.0 - p);
  double gamma = 0.0;
  const double ns = static_cast<double>(pop.g.size()) / static_cast<double>(pop.chains.size());
  for (std::size_t k = 1; k < longest; ++k) {
    double sum = 0.0;
    std::size_t pairs = 0;
    for (const auto& c : pop.chains) {
      for (std::size_t t = 0; t + k < c.size(); ++t) {
        sum += (pop.g[c[t]] <= b ? 1.0 : 0.0) * (pop.g[c[t + k]] <= b ? 1.0 : 0.0);
        ++pairs;
      }
    }
    if (pairs == 0) break;
    const double rk = sum / static_cast<double>(pairs) - p * p;
    gamma += 2.0 * std::max(0.0, 1.0 - static_cast<double>(k) / ns) * rk / r0;
  }
  return std::max(0.0, gamma);
}

/// The next population: one chain from each sample of `from` with g ≤ b, N states in all, moved
/// by adaptive conditional sampling. Returns false when the evaluator stopped.
bool grow_chains(const SubsetOptions& o, const Population& from, double b, std::size_t level, std::uint64_t& next_base,
                 const GermBatchEvaluator& evaluate, Population& to, std::size_t& evaluations) {
  std::vector<std::size_t> seeds;
  for (std::size_t i = 0; i < from.g.size(); ++i) {
    if (from.g[i] <= b) seeds.push_back(i);
  }
  const std::size_t n = o.samples_per_level, nc = seeds.size();
  to = Population{};
  to.chains.resize(nc);
  std::vector<std::size_t> length(nc, n / nc);
  for (std::size_t c = 0; c < n % nc; ++c) ++length[c];
  std::vector<Germ> state(nc);
  std::vector<double> state_g(nc);
  for (std::size_t c = 0; c < nc; ++c) {
    state[c] = from.germs[seeds[c]];
    state_g[c] = from.g[seeds[c]];
  }
  auto record = [&](std::size_t c) {
    to.chains[c].push_back(to.germs.size());
    to.germs.push_back(state[c]);
    to.g.push_back(state_g[c]);
  };
  for (std::size_t c = 0; c < nc; ++c) record(c);
  double log_lambda = std::log(o.initial_spread);
  std::size_t accepted = 0, proposed = 0;
  const std::size_t longest = *std::max_element(length.begin(), length.end());
  for (std::size_t step = 1; step < longest; ++step) {
    const double sigma = std::min(1.0, std::exp(log_lambda));
    const double rho = std::sqrt(1.0 - sigma * sigma);
    std::vector<std::size_t> active;
    std::vector<Germ> proposals;
    for (std::size_t c = 0; c < nc; ++c) {
      if (length[c] <= step) continue;
      active.push_back(c);
      proposals.push_back(germ_step(state[c], rho, next_base++));
    }
    const std::optional<std::vector<double>> g = evaluate(proposals, level, step);
    if (!g) return false;
    evaluations += proposals.size();
    std::size_t step_accepted = 0;
    for (std::size_t a = 0; a < active.size(); ++a) {
      const std::size_t c = active[a];
      const double v = (*g)[a];
      if (!std::isfinite(v)) ++to.failed;
      if (std::isfinite(v) && v <= b) {
        state[c] = std::move(proposals[a]);
        state_g[c] = v;
        ++step_accepted;
      }
      record(c);
    }
    accepted += step_accepted;
    proposed += active.size();
    to.spread = sigma;
    // Papaioannou et al. (2015), eq. 35: log λ moves by (â − a*)/√(steps so far).
    const double rate = static_cast<double>(step_accepted) / static_cast<double>(active.size());
    log_lambda += (rate - o.target_acceptance) / std::sqrt(static_cast<double>(step));
  }
  to.acceptance = proposed > 0 ? static_cast<double>(accepted) / static_cast<double>(proposed) : kNaN;
  return true;
}

void estimate(const SubsetOptions& o, SubsetResult& r) {
  double p = 1.0, var = 0.0, sum = 0.0;
  for (const auto& l : r.levels) {
    p *= l.probability;
    var += l.cov * l.cov;
    sum += l.cov;
  }
  r.probability = p;
  r.cov = std::sqrt(var);
  r.cov_correlated = sum;
  if (p > 0.0) {
    std::tie(r.lower, r.upper) = lognormal_interval(p, r.cov, o.level);
  } else {
    // No hit at the last level: the product of the levels before it times the one-sided bound
    // −ln(1 − level)/N on a fraction of which none of N samples was seen.
    double before = 1.0;
    for (std::size_t j = 0; j + 1 < r.levels.size(); ++j) before *= r.levels[j].probability;
    r.lower = 0.0;
    r.upper = before * -std::log(1.0 - o.level) / static_cast<double>(r.levels.back().samples);
  }
}

}  // namespace

std::pair<double, double> lognormal_interval(double probability, double cov, double level) {
  const double z = gsl_cdf_ugaussian_Pinv(0.5 + 0.5 * level);
  const double s = std::sqrt(std::log1p(cov * cov));
  return {probability * std::exp(-z * s), probability * std::exp(z * s)};
}

SubsetResult subset_simulation(const SubsetOptions& o, const GermBatchEvaluator& evaluate) {
  SubsetResult r;
  Population pop;
  pop.germs.reserve(o.samples_per_level);
  for (std::size_t i = 0; i < o.samples_per_level; ++i) pop.germs.push_back(Germ::plain(i));
  std::optional<std::vector<double>> g0 = evaluate(pop.germs, 0, 0);
  if (!g0) {
    r.interrupted = true;
    return r;
  }
  r.evaluations = pop.germs.size();
  // A failed plain sample is dropped: the estimate is then over the samples that ran.
  for (std::size_t i = 0; i < g0->size(); ++i) {
    if (std::isfinite((*g0)[i])) {
      pop.g.push_back((*g0)[i]);
      pop.germs[pop.g.size() - 1] = pop.germs[i];
    } else {
      ++pop.failed;
    }
  }
  pop.germs.resize(pop.g.size());
  std::uint64_t next_base = o.samples_per_level;
  for (std::size_t level = 0;; ++level) {
    if (pop.g.size() < 10) {
      throw std::runtime_error("subset simulation: level " + std::to_string(level) + " has " +
                               std::to_string(pop.g.size()) + " valid samples (at least 10 are needed): " +
                               std::to_string(pop.failed) + " evaluations failed");
    }
    const bool last = level + 1 == o.max_levels;
    SubsetLevel l;
    l.threshold = next_threshold(pop.g, o.p0, last);
    l.samples = pop.g.size();
    l.hits = static_cast<std::size_t>(std::count_if(pop.g.begin(), pop.g.end(), [&](double v) { return v <= l.threshold; }));
    l.probability = static_cast<double>(l.hits) / static_cast<double>(l.samples);
    l.failed = pop.failed;
    l.acceptance = pop.acceptance;
    l.spread = pop.spread;
    l.gamma = chain_gamma(pop, l.threshold, l.probability);
    l.cov = l.hits > 0 ? std::sqrt((1.0 - l.probability) * (1.0 + l.gamma) /
                                   (static_cast<double>(l.samples) * l.probability))
                       : std::numeric_limits<double>::infinity();
    l.g = pop.g;
    l.germs = pop.germs;
    r.failed_evaluations += pop.failed;
    r.levels.push_back(std::move(l));
    const SubsetLevel& done = r.levels.back();
    if (done.threshold <= 0.0) {
      r.reached = done.hits > 0;
      for (std::size_t i = 0; i < pop.g.size(); ++i) {
        if (pop.g[i] <= 0.0) {
          r.failure_germs.push_back(pop.germs[i]);
          r.failure_g.push_back(pop.g[i]);
        }
      }
      break;
    }
    Population next;
    if (!grow_chains(o, pop, done.threshold, level + 1, next_base, evaluate, next, r.evaluations)) {
      r.interrupted = true;
      return r;
    }
    pop = std::move(next);
  }
  estimate(o, r);
  return r;
}

}  // namespace rdea::uq
