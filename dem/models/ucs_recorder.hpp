#pragma once
/// dem.ucs's recorder (dem/experiment.hpp): the axial stress, damage and dispersed-particle curves
/// on a strain grid, the peak, the damage onset and the break log. It ends the test once past the
/// peak the stress has fallen below stop_fraction × UCS (at the next grid strain, so the curves
/// end where the final state is) or at max_strain, and then writes every output dem.ucs declares
/// (docs/theory.md "UCS test").

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dem/break_log.hpp"
#include "dem/experiment.hpp"
#include "dem/models/modulus_fit.hpp"
#include "dem/models/strain_gauges.hpp"
#include "uq/core/model.hpp"

namespace rdea::dem {

struct UcsRecording {
  double strain_step = 5e-5;     ///< spacing of the output grid [-]
  double modulus_strain = 3e-3;  ///< no stop before this strain (first-contact chatter) [-]
  double stop_fraction = 0.6;    ///< stop below this × UCS past the peak; 0: at max_strain [-]
  double max_strain = 0.02;      ///< stop here at the latest [-]
  double onset_damage = 2e-3;    ///< damage ratio that defines the onset [-]
  double sign = 1.0;             ///< −1 for a tension test: strain and stress recorded extension / tension positive
};

/// What the outputs need beyond the recording.
struct UcsOutputOptions {
  ModulusRule modulus;
  std::optional<std::pair<double, double>> beta_bounds;  ///< known α range of the damage-zone Beta fit
  bool store_alpha = true;
  double section_y = 0.0, section_half = 0.0;  ///< the mid-plane slab |y − section_y| < section_half [m]
};

/// How far outside damage_zone_bounds (× their width) a damage-zone α may lie and still be fitted:
/// bounds written with a few digits (the paper's Beta support [0.45773, 2.10203] as [0.458, 2.102])
/// leave the field's rarest values just outside, and one such particle failed a paper-size
/// realization after 67 s of loading.
inline constexpr double kBetaBoundsTolerance = 1e-3;

/// The bounds of the damage zone's Beta fit: `bounds`, each moved out to tol beyond the extreme
/// value when one lies on it or less than tol = kBetaBoundsTolerance × width outside it; farther
/// out, the bounds stay and the fit fails with its reason.
std::pair<double, double> beta_fit_bounds(const std::vector<double>& zone, std::pair<double, double> bounds);

/// The break log's series outputs (break_strain, break_x/y/z, break_mode) of a test whose load
/// measure is `load` (e.g. "axial strain"), and the log moved into them.
std::vector<uq::OutputSpec> break_log_outputs(const std::string& load);
void write_break_log(BreakLog& log, uq::Outputs& out);

/// The end state of a test that breaks its specimen apart: damage_ratio, fragments,
/// largest_fragment and alpha_mean (dem.tension, dem.brazilian), declared and written once.
std::vector<uq::OutputSpec> end_state_outputs();
void write_end_state(const Simulation& sim, uq::Outputs& out);
/// The run's diagnostics those tests share: time_step, steps, bonds, threads, ejected_particles.
void write_run_diagnostics(const Simulation& sim, uq::Outputs& out);

class UcsRecorder final : public Recorder {
 public:
  /// `alpha`: the scene's field coefficients (they must outlive the recorder).
  UcsRecorder(const std::vector<double>& alpha, std::size_t bonds, const UcsRecording& spec);
  bool observe(const Simulation& sim) override;
  /// "strain 0.412 %, 8.13 MPa (peak 9.02), 234 bonds broken" (tension: extension and tension).
  [[nodiscard]] std::string status(const Simulation& sim) const override;

  /// Writes dem.ucs's outputs for the finished test: `centres` are the particles' initial
  /// positions (the section slab), `residual` the energy residual.
  void write(const Simulation& sim, const std::vector<Vec3>& centres, double residual, const UcsOutputOptions& o,
             uq::Outputs& out);
  /// Reads `layout`'s gauges on the strain grid from now on (the particles' positions now are
  /// their reference); write() then adds gauge_outputs("", "axial stress") (dem.ucs). `layout`
  /// must outlive the recorder.
  void attach_gauges(const GaugeLayout& layout, const Simulation& sim) { gauges_.emplace(layout, sim); }
  [[nodiscard]] const BreakLog& breaks() const { return log_; }
  [[nodiscard]] BreakLog& breaks() { return log_; }
  [[nodiscard]] double peak() const { return peak_; }
  [[nodiscard]] double peak_strain() const { return peak_strain_; }
  [[nodiscard]] const std::vector<double>& stress() const { return stress_; }
  [[nodiscard]] const std::vector<double>& damage() const { return damage_; }
  /// Values the longest output series holds.
  [[nodiscard]] std::size_t longest_series(bool store_alpha) const;

 private:
  const std::vector<double>& alpha_;
  UcsRecording spec_;
  double n_bonds_;
  double pct_;  // 100 / particles
  BreakLog log_;
  std::vector<double> stress_{0.0}, damage_{0.0}, weak_pct_{0.0}, strong_pct_{0.0};
  double peak_ = 0.0, peak_strain_ = 0.0;
  double onset_strain_ = -1.0, onset_stress_ = 0.0, weak_share_onset_ = 0.0;
  double prev_strain_ = 0.0, prev_stress_ = 0.0;
  std::size_t recorded_ = 1;
  bool stopping_ = false;
  std::optional<GaugeTrack> gauges_;  // strain gauges, read on the grid only (attach_gauges)
};

}  // namespace rdea::dem
