#pragma once
/// The loading protocol of a confined (triaxial) compression test (experiment.hpp): four side
/// walls and the two platens close on the specimen under servo control until every face carries
/// the confining stress σ₃ (the hydrostatic stage), then the platens load it axially at a strain
/// rate (PlatenLoading, with its elastic fast start and quasi-static check) while the walls keep
/// σ₃. docs/theory.md ("Triaxial compression").

#include <array>
#include <cstdint>
#include <optional>

#include "dem/platen_loading.hpp"
#include "dem/side_walls.hpp"

namespace rdea::dem {

struct TriaxialLoadingSpec {
  double confining_stress = 0.0;  ///< σ₃ [Pa], ≥ 0 (0: the walls only follow the specimen)
  /// The servo target rises linearly from 0 to σ₃ over this time [s].
  double confining_time = 0.0;
  /// The hydrostatic stage ends once every face's stress has stayed within this × σ₃ of σ₃ for
  /// `settle_transits` elastic wave transits [-].
  double settle_tolerance = 2e-3;
  double settle_transits = 2.0;
  /// ... and fails (NumericalFailure) if that takes more than this many transits after the ramp.
  double max_settle_transits = 200.0;
  /// α of the servo: each step a wall moves α × (its stress error × area) / (the stiffness of the
  /// particles touching it), the share of the error it would remove against a rigid specimen [-].
  double servo_gain = 0.9;
  /// The integral term: the wall speed also corrects the error's time integral over this many
  /// wave transits (0: proportional only, which lags behind a specimen that keeps expanding) [-].
  double servo_integral_transits = 0.2;
  PlatenLoadingSpec axial;  ///< the axial stage
};

/// The stress on side wall k: its force / (platen separation × the other axis' wall separation) [Pa].
[[nodiscard]] double wall_stress(const Simulation& sim, int k);
/// The axial stress: the mean platen force / the walls' cross-section [Pa].
[[nodiscard]] double axial_stress(const Simulation& sim);

class TriaxialLoading final : public LoadingProtocol {
 public:
  /// `density` [kg/m³] and the particles' mean E give the wave transit time (PlatenLoading).
  /// The scene needs platens and side walls.
  TriaxialLoading(Simulation& sim, const TriaxialLoadingSpec& spec, double density);
  void after_step(Simulation& sim) override;

  /// True once the axial stage has begun.
  [[nodiscard]] bool axial() const { return axial_.has_value(); }
  /// The axial stage's platen loading (after axial() is true).
  [[nodiscard]] const PlatenLoading& platen_loading() const { return *axial_; }
  /// The specimen at the end of the hydrostatic stage: platen separation and wall widths [m].
  [[nodiscard]] double height0() const { return h0_; }
  [[nodiscard]] double width_x0() const { return wx0_; }
  [[nodiscard]] double width_y0() const { return wy0_; }
  /// Volumetric strain of the hydrostatic stage, 1 − V/V_initial (compression +) [-].
  [[nodiscard]] double hydrostatic_strain() const { return hydrostatic_strain_; }
  /// The elastic wave transit time over the specimen's height [s].
  [[nodiscard]] double transit() const { return transit_; }
  /// Steps the hydrostatic stage took.
  [[nodiscard]] std::uint64_t confining_steps() const { return confining_steps_; }

 private:
  void servo_walls(Simulation& sim, double target);
  void servo_platens(Simulation& sim, double target);
  /// The servo speed [m/s] of a face with stress error `error` [Pa] (target − measured), area
  /// [m²], contact stiffness [N/m] and running integral `integral` [Pa s].
  [[nodiscard]] double servo_speed(double error, double integral, double area, double stiffness,
                                   double limit, double dt) const;
  void begin_axial(Simulation& sim);

  TriaxialLoadingSpec spec_;
  double density_ = 0.0;
  double transit_ = 0.0;       // elastic wave transit time over the height [s]
  double v_limit_ = 0.0;       // fastest servo speed of a face: max_strain_per_transit per transit [1/s]
  std::array<double, 5> integral_{};  // the walls' and the platens' error integrals [Pa s]
  double settled_since_ = -1.0;
  double ramp_end_ = 0.0;
  double volume0_ = 0.0;
  double h0_ = 0.0, wx0_ = 0.0, wy0_ = 0.0, hydrostatic_strain_ = 0.0;
  std::uint64_t confining_steps_ = 0;
  std::optional<PlatenLoading> axial_;
};

}  // namespace rdea::dem
