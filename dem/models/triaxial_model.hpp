#pragma once

#include <span>
#include <vector>

#include "dem/models/lab_test.hpp"
#include "dem/models/modulus_fit.hpp"
#include "dem/models/specimen_params.hpp"
#include "dem/models/strain_gauges.hpp"
#include "dem/triaxial_loading.hpp"
#include "uq/core/model.hpp"
#include "uq/core/registry.hpp"

namespace rdea::dem {

/// `dem.triaxial`: confined compression of the dem.ucs prism. Four servo-controlled frictionless
/// side walls and the platens bring every face to the confining stress σ₃ (the hydrostatic stage:
/// the bulk modulus), then the platens load it axially while the walls hold σ₃: peak axial
/// stress σ₁, deviator, E, Poisson's ratio, volumetric strain and the onset of dilatancy, with the
/// same material, fields and conventions as dem.ucs (specimen_params.hpp). A study sweeping
/// /model/confining_stress with common seeds gives each realization its strength envelope
/// (/sweep/envelope). docs/theory.md ("Triaxial compression").
class TriaxialModel final : public LabTestModel {
 public:
  explicit TriaxialModel(const uq::BuildContext& context);
  static uq::ComponentInfo info();

 protected:
  void evaluate_impl(const uq::SampleInput& input, uq::Outputs& outputs) const override;

 private:
  // scene_: config_'s, with platens and side walls
  TriaxialLoadingSpec loading_;  ///< all but the confining time, which depends on the sample's E
  ModulusRule modulus_;
  double confining_rate_;
  RunControl run_;  ///< stop_fraction, max_strain, strain_step
  GaugeLayout gauges_;  ///< the lateral strain gauges' particles (gauge_zone, gauge_bands)

  /// The simulated time at the latest (docs/reliability.md "Step bound") for a servo ramp of
  /// `confining_time` [s] and an elastic wave transit of `transit` [s].
  [[nodiscard]] StepPrediction prediction(double confining_time, double transit) const;
  /// Refuses (InputError at /model/confining_stress) a σ₃ whose hydrostatic volumetric strain at
  /// the particles' bulk modulus `m` exceeds the packing's porosity (docs/reliability.md).
  void check_confinement(const Material& m) const;
};

}  // namespace rdea::dem
