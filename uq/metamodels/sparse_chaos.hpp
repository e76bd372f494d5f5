#pragma once
/// Sparse polynomial chaos by hybrid least-angle regression (Blatman & Sudret 2011): at each degree
/// LAR (Efron et al. 2004) orders the candidate terms of the hyperbolic truncation — there may be
/// more of them than samples — and ordinary least squares on each leading set of that order is
/// scored by the corrected leave-one-out error (Chapelle, Vapnik & Bengio 2002); the best set of
/// the best degree is kept. docs/theory.md "Metamodels".

#include <vector>

#include <Eigen/Dense>

#include "uq/metamodels/polynomial_chaos.hpp"

namespace rdea::uq {

/// The order in which least-angle regression brings the columns of `x` (n × P; a constant column
/// never enters) into its active set, at most `max_steps` of them.
std::vector<Eigen::Index> lar_order(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, Eigen::Index max_steps);

/// The sparse expansion: degrees 1..max_degree (stopping after two degrees that do not improve the
/// corrected error), candidates capped at `max_candidates` terms per degree. Throws
/// std::invalid_argument when nothing can be fitted (fewer than 3 samples).
PceFit fit_pce_lars(const Eigen::MatrixXd& xi, const Eigen::VectorXd& y, const std::vector<PolyFamily>& families,
                    int max_degree, double q, std::size_t max_candidates = 20000);

}  // namespace rdea::uq
