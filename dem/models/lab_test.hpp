#pragma once
/// The lab-test base: what the DEM laboratory tests share. LabTestModel holds the packing, its
/// field points, the specimen config and the scene of every dem.* test; LabTestLoading the
/// loading parameters the platen tests declare (dem.ucs, dem.tension, dem.brazilian, the example
/// dem.point_load; dem.triaxial wraps the same loading in its servo), the ONE ramp law
/// (LoadingRamp::time_for), the platen protocol's spec and the step budget. The energy check they
/// all end with is checked_energy_residual (experiment.hpp). docs/theory.md ("The experiment seam").

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dem/models/specimen_params.hpp"
#include "dem/platen_loading.hpp"
#include "uq/core/model.hpp"

namespace rdea::dem {

/// The most steps a lab test's realization may be predicted to take: validate refuses a study
/// whose prediction (StepPrediction, at the uniform sample's time step) is larger
/// (docs/reliability.md "Step bound") [-].
inline constexpr double kMaxPredictedSteps = 1e8;
/// A realization runs at most this × the steps predicted for it (at its own time step), then
/// fails with the reason: the hard step bound (run_test; one counter compare per step) [-].
inline constexpr double kStepBoundFactor = 1.5;

/// The simulated time a lab test's realization takes at the latest, term by term, each with the
/// model key that drives it (strain_rate, confining_rate, …): steps = seconds() / dt.
struct StepPrediction {
  struct Term {
    std::string key;      ///< the model key of the input that drives this term
    double seconds = 0.0; ///< simulated time of this term [s]
  };
  std::vector<Term> terms;
  [[nodiscard]] double seconds() const;
  /// The hard step bound at step `dt` [s]: kStepBoundFactor × seconds() / dt.
  [[nodiscard]] std::uint64_t bound(double dt) const;
};

struct LabTestLoading {
  double strain_rate = 1.0;             ///< of the loading boundary [1/s]; negative: extension
  double ramp_strain = 0.0;             ///< the speed ramps up from 0 over this strain [-]
  double elastic_rate_factor = 1.0;     ///< × faster until the first bond breaks [-]
  double max_strain_per_transit = 1e-3; ///< the quasi-static limit (PlatenLoading) [-]

  /// From a model's resolved parameters strain_rate, ramp_strain, elastic_rate_factor and
  /// max_strain_per_transit; `sign` −1 for a test that pulls (the declared rate is positive).
  static LabTestLoading from(const nlohmann::json& params, double sign = 1.0);
  /// Platens in `scene` at this rate and ramp (their starting rate; the protocol sets the rest).
  void configure_platens(SceneOptions& scene) const;
  /// The time the ramp takes at this rate (LoadingRamp::time_for: 2 ε_ramp / |ε̇|) [s].
  [[nodiscard]] double ramp_time() const;
  /// The platen loading protocol's spec; `rate_factor` > 1 for a cost probe.
  [[nodiscard]] PlatenLoadingSpec spec(double rate_factor = 1.0, double probe_per_transit = 2.5e-4) const;
  /// The time to `max_strain` at `base_rate` [1/s] at the latest: (max_strain + 2 ramp_strain) /
  /// |base_rate| (the ramp reaches its strain after 2 ε_ramp / |ε̇|; the elastic phase only goes
  /// faster), as the term of strain_rate.
  [[nodiscard]] StepPrediction prediction(double max_strain, double base_rate) const;
  /// The hard step bound of a test to `max_strain` at `base_rate` [1/s] (PlatenLoading::base_rate)
  /// and step `dt` [s]: prediction(max_strain, base_rate).bound(dt). A run past it is a
  /// NumericalFailure (run_test).
  [[nodiscard]] std::uint64_t max_steps(double max_strain, double base_rate, double dt) const;
};

/// The start of a lab test's declaration: a model `name` with `summary` and the packing
/// parameters (declare_packing_params with `particles_doc`; the aspect for a prism).
uq::ComponentInfo lab_test_info(const std::string& name, const std::string& summary,
                                const std::string& particles_doc = "Number of spheres of the generated packing (ignored "
                                                                   "with packing_file).",
                                bool with_aspect = true);

/// When a test stops and the grid its curves are on (stop_fraction, max_strain, strain_step).
struct RunControl {
  double stop_fraction = 0.0;  ///< past the peak, stop below this × the peak (0: at max_strain) [-]
  double max_strain = 0.0;     ///< stop here at the latest [-]
  double strain_step = 0.0;    ///< spacing of the output grid [-]
  static RunControl from(const nlohmann::json& params);
};
/// stop_fraction [0, 1) with `stop` and `stop_doc`, max_strain (0, 0.2] with `max` and `max_doc`,
/// strain_step > 0 with `step` and "Spacing of the output grid of <load>.": declared once for the
/// tests whose curves are on a strain grid (dem.ucs keeps its own wider max_strain).
void declare_run_control(uq::ParamDecl& d, double stop, const std::string& stop_doc, double max,
                         const std::string& max_doc, double step, const std::string& load);
/// elastic_rate_factor [1, 100] as the tests after dem.ucs declare it.
void declare_elastic_rate_param(uq::ParamDecl& d);
/// glue_ends ("both", "bottom", "top") of the tests with glued platens (dem.ucs, dem.triaxial),
/// and its check: another choice than "both" needs a glue_band above 0.
void declare_glue_ends_param(uq::ParamDecl& d);
void check_glue_ends(const nlohmann::json& params, const std::string& path, uq::Diagnostics& diag);

/// A lab test's model: one packing per study (built or read once), the field points at its
/// centres, the specimen's parameters (specimen_params.hpp) and the scene each realization gets.
class LabTestModel : public uq::Model {
 public:
  [[nodiscard]] std::span<const uq::Point3> field_points() const override { return points_; }
  [[nodiscard]] const Packing& packing() const { return packing_; }
  /// With `threads` 0 a realization uses the cores the runner leaves to it.
  [[nodiscard]] bool splits_samples() const override { return scene_.threads == 0; }
  /// `rdea run --estimate`: never a whole realization. Where the step prediction exceeds 4 ×
  /// kEstimateProbeSteps, the realization is timed over kEstimateProbeSteps and twice as many
  /// steps (the difference is the stepping, the rest the set-up) and the time scaled to the
  /// predicted steps — the prediction is the latest end (docs/reliability.md "Step bound"), so
  /// the estimate is an upper bound. dem.ucs has its own (a faster loading, scaled).
  [[nodiscard]] uq::CostSample measure_cost(const uq::SampleInput& input) const override;

 protected:
  /// `scene_` starts as the config's (rotation, contacts, damping, threads); the test adds its
  /// boundaries.
  LabTestModel(std::vector<uq::OutputSpec> outputs, Packing packing, const uq::BuildContext& context);
  /// What validate refuses (call after scene_ is complete): `prediction` (at the mean material)
  /// over the uniform sample's time step (time_step, or time_step_safety × its stability limit)
  /// above kMaxPredictedSteps, as an InputError at the model key that drives it (the largest
  /// term, or radius_multiplier / bending_factor / time_step where the default would be under
  /// the limit) with the predicted count. Skipped where the specimen cannot be made.
  void check_predicted_steps(const StepPrediction& prediction);
  /// What run would fail every realization on, refused when the study is built (validate as run):
  /// a packing that is not a bonded solid (NotBondedSolid), as an InputError at /model/porosity
  /// (/model/packing_file for a packing read from a file). check_predicted_steps calls it first.
  void check_bonded_solid() const;
  /// Glues the end layers to the platens: the particles whose surface lies within glue_band × the
  /// largest radius of a platen (0: none), at the ends glue_ends names (the model keys of dem.ucs
  /// and dem.triaxial).
  void glue_end_layers(const nlohmann::json& params);

  Packing packing_;
  std::vector<uq::Point3> points_;
  SpecimenConfig config_;  ///< material, fields, bond conventions, contacts, damping, time step
  SceneOptions scene_;
  std::string packing_key_;  ///< "porosity", or "packing_file" for a packing read from a file
  double predicted_steps_ = 0;  ///< of the uniform sample (check_predicted_steps; 0: unknown)
  double curve_bytes_ = 0;      ///< one output curve on the strain grid, max_strain / strain_step points [bytes]
};

/// Steps of --estimate's shorter timing run of a lab test (the longer one takes twice as many).
inline constexpr std::uint64_t kEstimateProbeSteps = 2000;

}  // namespace rdea::dem
