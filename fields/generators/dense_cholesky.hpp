#pragma once
/// Dense Cholesky factor of a correlation matrix on a point set, with the adaptive diagonal jitter
/// that squared-exponential matrices need (numerically singular once the spacing is below ~0.2 θ).

#include <span>

#include <Eigen/Dense>

#include "uq/core/field.hpp"

namespace rdea::fields {

struct JitteredCholesky {
  Eigen::MatrixXd lower;  ///< L with L Lᵀ = R + jitter·I
  double jitter = 0.0;    ///< added to the unit diagonal (relative to the largest eigenvalue estimate)
  double lambda_max = 0.0;  ///< estimate of the largest eigenvalue of R
  int attempts = 0;         ///< factorisations tried
};

/// Factors R_ij = ρ(x_i − x_j) + ε δ_ij, trying ε = 0, then 1e-13 λmax, ×10 each time up to
/// 1e-4 λmax; throws InputError naming `what` if even that fails (never a silent clamp).
JitteredCholesky factor_correlation(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel,
                                    const std::string& what);

}  // namespace rdea::fields
