#pragma once

#include <span>
#include <vector>

#include "dem/models/lab_test.hpp"
#include "dem/models/brazilian_recorder.hpp"
#include "dem/models/specimen_params.hpp"
#include "uq/core/model.hpp"
#include "uq/core/registry.hpp"

namespace rdea::dem {

/// `dem.brazilian`: the Brazilian (diametral compression) test of a disc cut from a packing
/// (brazilian_geometry.hpp), loaded across a diameter by the platens, flat or with curved jaws
/// (the particles of the rim within the jaw arc glued to them); tensile strength 2F/(πDt) at the
/// peak force, the hoop stress measured across the centre against Hondros' solution, the fracture
/// pattern, with the same material, fields and conventions as dem.ucs (specimen_params.hpp).
/// docs/theory.md ("Brazilian test").
class BrazilianModel final : public LabTestModel {
 public:
  explicit BrazilianModel(const uq::BuildContext& context);
  static uq::ComponentInfo info();

 protected:
  void evaluate_impl(const uq::SampleInput& input, uq::Outputs& outputs) const override;

 private:
  /// 2F/(πDt) at the peak, the peak force and strain, the centre's hoop stress and its theory.
  void write_strength(const BrazilianRecorder& rec, const Simulation& sim, uq::Outputs& out) const;
  /// Refuses (InputError at /model/particles, or packing_file) a disc fewer than `min_across` mean
  /// particle diameters across; `particles` the box's count, to say how many would do.
  void check_disc_size(double min_across, std::size_t particles, bool from_file) const;

  // packing_: the disc, axis along y; scene_: config_'s, with the platens (and jaws)
  DiscShape disc_;
  double jaw_alpha_;  ///< half the jaw arc [rad]
  LabTestLoading loading_;
  RunControl run_;  ///< stop_fraction, max_strain, strain_step
};

}  // namespace rdea::dem
