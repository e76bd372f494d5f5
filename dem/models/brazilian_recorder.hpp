#pragma once
/// dem.brazilian's recorder (dem/experiment.hpp): the nominal tensile stress 2F/(πDt) against the
/// diametral strain (the platens' closure / D), damage and the break log on a strain grid — the
/// UCS recorder's curves and stop rule, scaled — and at each grid point the hoop stress measured
/// across the central part of the loaded diameter (plane_traction.hpp), Hondros' check.

#include <string>
#include <vector>

#include "dem/models/ucs_recorder.hpp"
#include "dem/plane_traction.hpp"

namespace rdea::dem {

/// The disc as loaded: its centre in the x–z plane and its size from the particles' extent [m].
struct DiscShape {
  double x_centre = 0.0, z_centre = 0.0;
  double diameter = 0.0;   ///< the loaded diameter, the platens' initial separation
  double thickness = 0.0;  ///< the extent along the axis (y)
};

class BrazilianRecorder final : public Recorder {
 public:
  /// `band`: the central part of the loaded diameter measured, |z − z_centre| ≤ band × D/2 [-].
  BrazilianRecorder(const std::vector<double>& alpha, std::size_t bonds, const UcsRecording& spec, const DiscShape& disc,
                    double band);
  bool observe(const Simulation& sim) override;
  /// "diametral strain 0.41 %, 2F/(pi D t) 3.1 MPa (peak 3.2), 120 bonds broken".
  [[nodiscard]] std::string status(const Simulation& sim) const override;

  /// 2F/(πDt) per unit of the platen stress F/(extent_x · t) the UCS recorder keeps [-].
  [[nodiscard]] double nominal_per_platen_stress(const Simulation& sim) const;
  /// The nominal tensile stress on the grid and its peak [Pa].
  [[nodiscard]] std::vector<double> nominal(const Simulation& sim) const;
  /// The hoop stress across the central band on the same grid, tension positive [Pa].
  [[nodiscard]] const std::vector<double>& centre_stress() const { return centre_; }
  [[nodiscard]] const UcsRecorder& curves() const { return inner_; }
  [[nodiscard]] UcsRecorder& curves() { return inner_; }

 private:
  UcsRecorder inner_;
  DiscShape disc_;
  PlanePatch patch_;
  double patch_area_;
  std::vector<double> centre_;
};

}  // namespace rdea::dem
