#pragma once

#include <span>
#include <vector>

#include "dem/models/lab_test.hpp"
#include "dem/models/modulus_fit.hpp"
#include "dem/models/specimen_params.hpp"
#include "uq/core/model.hpp"
#include "uq/core/registry.hpp"

namespace rdea::dem {

/// `dem.tension`: direct tension of the dem.ucs prism through end platens glued to its end layers
/// (PlatenOptions::glue_band), pulled apart at a strain rate; tensile strength (the peak tensile
/// stress), strain there, Young's modulus in tension and the break log, with the same material,
/// fields and conventions as dem.ucs (specimen_params.hpp). docs/theory.md ("Direct tension").
class TensionModel final : public LabTestModel {
 public:
  explicit TensionModel(const uq::BuildContext& context);
  static uq::ComponentInfo info();

 protected:
  void evaluate_impl(const uq::SampleInput& input, uq::Outputs& outputs) const override;

 private:
  // scene_: config_'s, with the glued platens moving apart
  ModulusRule modulus_;
  LabTestLoading loading_;
  RunControl run_;  ///< stop_fraction, max_strain, strain_step
};

/// The particles of `packing` lying wholly between trim × the largest radius below its box's top
/// face and above its bottom face, with the bonds among them; the box shrunk to match.
Packing trim_ends(const Packing& packing, double trim);

}  // namespace rdea::dem
