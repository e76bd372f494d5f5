#pragma once
/// The loading protocol of a platen test (experiment.hpp): platens at a strain rate, optionally
/// elastic_rate_factor × faster until the first bond breaks and back to the rate linearly over
/// one elastic wave transit (docs/theory.md "Loading protocol"), refused when it is not
/// quasi-static. A cost probe (rdea run --estimate) loads rate_factor × faster still.

#include <cstdint>

#include "dem/experiment.hpp"

namespace rdea::dem {

struct PlatenLoadingSpec {
  double strain_rate = 1.0;              ///< axial strain rate of the test [1/s] (negative: extension)
  double ramp_time = 0.0;                ///< the platen speed ramps up over this time [s]
  double elastic_rate_factor = 1.0;      ///< rate × this until the first bond breaks [-]
  double max_strain_per_transit = 1e-3;  ///< the most strain per elastic wave transit [-]
  double rate_factor = 1.0;              ///< a cost probe: this × faster throughout [-]
  /// A cost probe loads at most this strain per transit (so its strain path still scales).
  double probe_per_transit = 2.5e-4;
};

class PlatenLoading final : public LoadingProtocol {
 public:
  /// Sets the scene's platen rate for the first step. `density` [kg/m³] and the particles' mean E
  /// give the wave transit time H₀ / √(Ē/ρ). Throws std::runtime_error when the fastest rate
  /// strains the sample by more than max_strain_per_transit per transit (the message says what
  /// to lower).
  PlatenLoading(Simulation& sim, const PlatenLoadingSpec& spec, double density);
  void after_step(Simulation& sim) override;

  /// Strain per wave transit at the test's rate (not the elastic phase's) [-].
  [[nodiscard]] double strain_per_transit() const { return strain_per_transit_; }
  /// The rate after the elastic phase [1/s] (× the cost probe's speed-up).
  [[nodiscard]] double base_rate() const { return base_rate_; }
  /// The cost probe's speed-up after the elastic phase (1: the test itself).
  [[nodiscard]] double speedup() const { return speedup_; }
  /// The elastic phase's rate / base_rate() [-].
  [[nodiscard]] double elastic_factor() const { return elastic_factor_; }
  /// Steps until the first bond broke (0 while none has).
  [[nodiscard]] std::uint64_t elastic_steps() const { return elastic_steps_; }

 private:
  double transit_ = 0.0;  // elastic wave transit time [s]
  double strain_per_transit_ = 0.0;
  double speedup_ = 1.0, base_rate_ = 0.0, elastic_factor_ = 1.0;
  double slow_from_ = -1.0;  // time of the first break [s]
  std::uint64_t elastic_steps_ = 0;
};

}  // namespace rdea::dem
