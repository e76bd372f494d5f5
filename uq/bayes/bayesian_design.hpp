#pragma once
/// Design points of a Bayesian calibration in the unit cube of its scaled parameters: a maximin
/// Latin hypercube for the first round, and a maximin subset of the previous posterior's draws for
/// the rounds that refine the emulators where the posterior lies.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rdea::uq {

/// n points in [0, 1]^d, one per stratum of every axis (strata centres jittered), the design of
/// largest minimum pairwise distance among 200 random Latin hypercubes from `seed`.
std::vector<std::vector<double>> maximin_lhs(std::size_t n, std::size_t d, std::uint64_t seed);

/// k of `candidates`, chosen one at a time, each the candidate farthest from `existing` and the
/// ones already chosen (greedy maximin): points spread over the candidates' support, none on top
/// of a design point there is already.
std::vector<std::vector<double>> maximin_subset(const std::vector<std::vector<double>>& candidates,
                                                const std::vector<std::vector<double>>& existing,
                                                std::size_t k);

}  // namespace rdea::uq
