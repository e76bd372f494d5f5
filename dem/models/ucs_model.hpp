#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dem/bonds.hpp"
#include "dem/models/lab_test.hpp"
#include "dem/models/modulus_fit.hpp"
#include "dem/packing.hpp"
#include "dem/simulation.hpp"
#include "dem/models/specimen_params.hpp"
#include "dem/models/strain_gauges.hpp"
#include "uq/core/model.hpp"
#include "uq/core/registry.hpp"

namespace rdea::dem {

/// `dem.ucs`: uniaxial compression of a bonded sphere packing between rigid platens, with the
/// particles' Young's modulus, bond strength and friction scaled by random fields (the paper's
/// random discrete element analysis). One packing per study (built or read once, cached); each
/// realization evaluates the fields at the particle centres, builds bonds and runs the test
/// past the peak. docs/theory.md ("UCS test") defines every output.
class UcsModel final : public LabTestModel {
 public:
  explicit UcsModel(const uq::BuildContext& context);
  static uq::ComponentInfo info();

  /// The realization loaded kCostProbeSpeedup × faster, its stepping time scaled back.
  [[nodiscard]] uq::CostSample measure_cost(const uq::SampleInput& input) const override;
  /// 2.5: the faster loading carries the sample further past the peak before the stop, so the
  /// prediction errs long (paper.json's first realization: 5 × gave +28 % steps, 2.5 × +9.5 %).
  static constexpr double kCostProbeSpeedup = 2.5;
  /// The most strain per elastic wave transit a cost probe loads at (2.5 × the paper's 1 /s
  /// on its 31,400-particle sample: 2.5e-4), so that it stays close enough to quasi-static for
  /// the strain path to scale.
  static constexpr double kCostProbePerTransit = 2.5e-4;

 protected:
  void evaluate_impl(const uq::SampleInput& input, uq::Outputs& outputs) const override;

 private:
  struct RunCost {
    double setup_s = 0.0;       // bonds and scene built [s]
    std::uint64_t steps = 0;
    std::uint64_t elastic_steps = 0;  // steps before the first bond broke
    double elastic_rate = 1.0;        // the platen rate then / the full run's (elastic_rate_factor)
    double speedup = 1.0;             // the platen rate after it / the full run's
    double stop_strain = 0.0;
    double record_bytes = 0.0;  // outputs kept per realization [bytes]
    double largest_series_bytes = 0.0;
  };
  /// The test with the platens `rate_factor` × faster than strain_rate (1: the realization itself).
  void run(const uq::SampleInput& input, uq::Outputs& outputs, double rate_factor, RunCost* cost) const;
  void write_diagnostics(const Simulation& sim, std::uint64_t elastic_steps, uq::Outputs& out) const;

  double packing_porosity_ = 0.0;  // of the packing's box (a .geo file's bounding box)
  // scene_: config_'s, with the platens
  double stop_fraction_, max_strain_, strain_step_, modulus_strain_, onset_damage_;
  LabTestLoading loading_;  ///< rate, ramp, elastic fast start, quasi-static limit
  ModulusRule modulus_;  ///< which points of the curve E is fitted to
  std::optional<std::pair<double, double>> beta_bounds_;  // known α range for the damage-zone Beta fit
  bool store_alpha_;
  double section_y_;      // mid-plane of the section figures [m]
  double section_half_;   // half-thickness of the section slab [m]
  GaugeLayout gauges_;    // the lateral strain gauges' particles (gauge_zone, gauge_bands)
};

}  // namespace rdea::dem
