#pragma once
/// The parameters every dem.* laboratory test shares — the packing, the material and its random
/// fields, the bond conventions, contacts and damping, the time step and the threads — declared
/// once (docs, bounds, defaults, checks) and parsed into a SpecimenConfig, so that an experiment
/// declares only its own geometry, loading and outputs.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dem/packing.hpp"
#include "dem/specimen.hpp"
#include "uq/core/model.hpp"
#include "uq/core/registry.hpp"

namespace rdea::dem {

/// The declared defaults of the bond radius multiplier and the bending factor [-] (the step
/// prediction names them when resetting one would bring a study under its limit).
inline constexpr double kDefaultRadiusMultiplier = 1.0;
inline constexpr double kDefaultBendingFactor = 0.5;

/// particles … cache_dir. `particles_doc` says what the count means for this test.
void declare_packing_params(uq::ParamDecl& d, const std::string& particles_doc, bool with_aspect);
/// density … damping_coefficient: the material, its fields, the bond conventions, contacts, damping.
void declare_material_params(uq::ParamDecl& d);
/// time_step, time_step_safety.
void declare_time_step_params(uq::ParamDecl& d);
/// max_energy_residual.
void declare_energy_param(uq::ParamDecl& d);
/// vtk_dir, threads.
void declare_output_and_thread_params(uq::ParamDecl& d);
/// The cross-field checks of those parameters (radii, fields named and used, from_parameters,
/// damping, packing_file).
void check_specimen_params(const nlohmann::json& p, const std::string& path, const uq::ResolveContext& study,
                           uq::Diagnostics& diag);

/// A test's curve keys: modulus_stress_range [lower, upper] within [0, 1], and no more than 1e6
/// points of strain_step up to max_strain.
void check_curve_params(const nlohmann::json& p, const std::string& path, uq::Diagnostics& diag);
/// Only the points: no more than 1e6 of strain_step up to max_strain.
void check_curve_grid(const nlohmann::json& p, const std::string& path, uq::Diagnostics& diag);

/// The packing the parameters name: a .geo file (packing_file) or a generated box (cached), in
/// locality order; `aspect` is the generated box's height / width.
Packing make_packing(const nlohmann::json& p, double aspect);

class SpecimenConfig {
 public:
  explicit SpecimenConfig(const uq::BuildContext& context);

  /// The micro-parameters of one sample: the configured ones, with those of from_parameters taken
  /// from the sample's /parameters values (a value outside a key's range fails the sample).
  [[nodiscard]] Material material(const uq::SampleInput& input) const;
  /// The sample's field values at the particles (empty where no field scales the property).
  [[nodiscard]] MaterialFields fields(const uq::SampleInput& input) const;
  /// The specimen of `packing` for one sample, with `scene` (this config's contacts, damping,
  /// rotation and threads, plus what the experiment sets, e.g. platens).
  [[nodiscard]] Simulation specimen(const Packing& packing, const uq::SampleInput& input, const SceneOptions& scene) const;

  /// What run would refuse: a fixed time_step above the stability limit of the uniform sample
  /// (mean material, no field) with `scene`, as an InputError at /model/time_step, so that
  /// validate refuses it too. Skipped where from_parameters sets a stiffness or a mass per sample.
  void check_time_step(const Packing& packing, const SceneOptions& scene) const;

  /// The configured micro-parameters (the mean material; from_parameters not applied).
  [[nodiscard]] const Material& nominal_material() const { return material_; }

  SceneOptions scene;  ///< rotation, contacts, damping, threads; platens off
  std::optional<double> time_step;
  double time_step_safety = 0.5;
  double max_energy_residual = 0.05;
  std::optional<std::string> vtk_dir;

 private:
  Material material_{};
  std::optional<std::string> young_field_, strength_field_, friction_field_;
  std::vector<std::pair<std::string, std::size_t>> bindings_;  ///< from_parameters: model key, parameter index
};

}  // namespace rdea::dem
