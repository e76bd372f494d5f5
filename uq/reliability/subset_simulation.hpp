#pragma once
/// Subset simulation (Au & Beck 2001) in a study's standard-normal germ space: P(g ≤ 0) as the
/// product of conditional probabilities of nested domains g ≤ b₁ > b₂ > … > 0, each level's
/// samples drawn by Markov chains started from the previous level's hits. The chains move by
/// adaptive conditional sampling (Papaioannou et al. 2015): the proposal ρ·u + √(1−ρ²)·ξ keeps the
/// standard normal invariant, so it is accepted exactly when it stays in the level's domain, and
/// its spread σ = √(1−ρ²) is tuned towards a target acceptance rate after every step. One σ serves
/// every coordinate (the isotropic form: a field's thousands of normals have no per-coordinate
/// spread worth estimating), which keeps each germ a short combination of plain samples' germs
/// (uq/core/germ.hpp). No numerics of a study live here: g comes from a batch callback.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "uq/core/germ.hpp"

namespace rdea::uq {

struct SubsetOptions {
  std::size_t samples_per_level = 1000;  ///< N
  double p0 = 0.1;                      ///< conditional probability of each intermediate level
  std::size_t max_levels = 10;          ///< the last level's threshold is 0 whatever its samples
  double target_acceptance = 0.44;      ///< of the chains' proposals (Papaioannou et al. 2015)
  double initial_spread = 0.6;          ///< σ of each level's first step
  double level = 0.95;                  ///< of the interval of the probability
};

/// g at every germ of a batch (NaN where that evaluation failed), in order; std::nullopt when the
/// run was stopped (Ctrl-C, --max-wall): the algorithm then stops too. `level` and `step` name the
/// batch (level 0: the plain samples; step ≥ 1: the chains' step-th proposals).
using GermBatchEvaluator =
    std::function<std::optional<std::vector<double>>(const std::vector<Germ>& germs, std::size_t level, std::size_t step)>;

/// One population of samples and the threshold chosen from it.
struct SubsetLevel {
  double threshold = 0.0;     ///< b: the next domain is g ≤ b (0 at the last level)
  double probability = 0.0;   ///< the fraction of this population with g ≤ b
  std::size_t samples = 0;    ///< population size (valid samples)
  std::size_t failed = 0;     ///< evaluations that failed (level 0: dropped; chains: rejected)
  std::size_t hits = 0;       ///< samples with g ≤ b
  double acceptance = 0.0;    ///< of the proposals that made this population (NaN at level 0)
  double spread = 0.0;        ///< σ of its last step (NaN at level 0)
  double gamma = 0.0;         ///< the chains' correlation factor γ (Au & Beck 2001, eq. 29)
  double cov = 0.0;           ///< δ = √((1 − p)(1 + γ)/(N p))
  std::vector<double> g;      ///< every sample's g, chain by chain
  std::vector<Germ> germs;    ///< and its germ
};

struct SubsetResult {
  std::vector<SubsetLevel> levels;
  double probability = 0.0;  ///< Π p_j
  double cov = 0.0;          ///< √Σ δ_j² (levels taken as uncorrelated, as Au & Beck)
  double cov_correlated = 0.0;  ///< Σ δ_j: the bound for fully correlated levels
  double lower = 0.0, upper = 0.0;  ///< lognormal interval at options.level (upper: a bound when no hit)
  std::size_t evaluations = 0, failed_evaluations = 0;
  bool reached = false;      ///< the last level's threshold was the failure threshold 0 with hits
  bool interrupted = false;  ///< the evaluator stopped: nothing above is final
  std::vector<Germ> failure_germs;  ///< the last population's samples with g ≤ 0
  std::vector<double> failure_g;
};

/// Runs subset simulation. Germ bases 0..N−1 are the plain samples of level 0; the chains' fresh
/// germs take the next bases in order (level, step, chain), so a run is a deterministic function
/// of its options and g (resuming replays it). Throws InputError-free std::runtime_error when a
/// level keeps fewer than 10 valid samples.
SubsetResult subset_simulation(const SubsetOptions& options, const GermBatchEvaluator& evaluate);

/// The lognormal interval [p·e^{−zs}, p·e^{zs}], s² = ln(1 + cov²), z the two-sided normal quantile.
std::pair<double, double> lognormal_interval(double probability, double cov, double level);

}  // namespace rdea::uq
