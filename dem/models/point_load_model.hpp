#pragma once

#include <span>
#include <vector>

#include "dem/models/lab_test.hpp"
#include "dem/models/specimen_params.hpp"
#include "uq/core/model.hpp"
#include "uq/core/registry.hpp"

namespace rdea::dem {

/// `dem.point_load`: the ISRM point-load (block) test of the dem.ucs prism between two rigid
/// spherical tips on its axis (PointIndenters, point_load_indenters.hpp), closing at a rate: the
/// peak force P, the point-load index I_s = P / D_e² with D_e² = 4 W D / π and its size-corrected
/// I_s(50). The example of a lab test added by its own files (a boundary, a protocol-free loading,
/// a recorder) and one registration line. docs/theory.md ("Point-load test").
class PointLoadModel final : public LabTestModel {
 public:
  explicit PointLoadModel(const uq::BuildContext& context);
  static uq::ComponentInfo info();

 protected:
  void evaluate_impl(const uq::SampleInput& input, uq::Outputs& outputs) const override;

 private:
  // scene_: config_'s, with the two tips
  LabTestLoading loading_;
  double tip_radius_ = 0.0;  ///< [m]
  double width_ = 0.0;       ///< W: the specimen's smaller lateral extent [m]
  RunControl run_;  ///< stop_fraction, max_strain, strain_step
};

}  // namespace rdea::dem
