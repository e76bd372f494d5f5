#pragma once

#include <vector>

#include "uq/core/model.hpp"
#include "uq/core/registry.hpp"

namespace rdea::fields {

/// Evaluates the study's random fields on a regular grid of points and returns them, so field
/// statistics go through the normal study pipeline: per field F the scalars F_mean, F_std, F_min,
/// F_max (over the grid points of one realization) and F_first (the value at the first point),
/// and, if `series` is on, the series F of all values (x fastest: index (k·ny + j)·nx + i).
class ProbeModel final : public uq::Model {
 public:
  explicit ProbeModel(const uq::BuildContext& context);
  static uq::ComponentInfo info();

  [[nodiscard]] std::span<const uq::Point3> field_points() const override { return points_; }

 protected:
  void evaluate_impl(const uq::SampleInput& input, uq::Outputs& outputs) const override;

 private:
  /// FIELD_mean, _std (not for a single point), _min, _max, _first and the series of each field.
  static std::vector<uq::OutputSpec> outputs_for(const std::vector<std::string>& fields, bool series, bool one_point);

  std::vector<std::string> fields_;
  std::vector<uq::Point3> points_;
  bool series_;
};

}  // namespace rdea::fields
