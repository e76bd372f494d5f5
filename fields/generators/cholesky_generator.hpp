#pragma once

#include <Eigen/Dense>

#include "uq/core/field.hpp"
#include "uq/core/registry.hpp"

namespace rdea::fields {

/// Exact sampling on the points: g = L z / √(1 + ε) with L Lᵀ = R + ε I (adaptive jitter ε,
/// reported). O(n³/3) set-up, n² doubles of memory, O(n²) per realization: the reference for
/// tests and the right choice up to a few thousand points.
class CholeskyGenerator final : public uq::FieldGenerator {
 public:
  explicit CholeskyGenerator(std::size_t max_points) : max_points_(max_points) {}
  static uq::ComponentInfo info();

  void check(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel) const override;
  void prepare(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel,
               uq::FieldReport& report) override;
  void generate(uq::Stream& stream, std::span<double> out, uq::FieldReport& report) const override;
  [[nodiscard]] std::vector<double> implied_covariance() const override;

 private:
  std::size_t max_points_;
  Eigen::MatrixXd lower_;
  double scale_ = 1.0;  ///< 1/√(1 + ε): keeps unit variance despite the jitter
};

}  // namespace rdea::fields
