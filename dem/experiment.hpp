#pragma once
/// The seam every DEM laboratory test is built on (docs/ARCHITECTURE.md "The experiment seam"):
/// - a scene: the specimen (particles with their material and fields, bonds; specimen.hpp) and
///   the scene options (platens, contacts, damping) in a Simulation;
/// - a loading protocol that drives the scene between steps (platen rates, servo walls);
/// - a recorder that observes every step, says when the test is over and writes the outputs.
/// run_test() is the one stepping loop; a new experiment writes its own protocol and recorder.

#include <cstdint>
#include <string>

#include "dem/simulation.hpp"
#include "uq/core/sample_progress.hpp"

namespace rdea::dem {

class LoadingProtocol {
 public:
  virtual ~LoadingProtocol() = default;
  /// After each step: sets the loading of the next one.
  virtual void after_step(Simulation& sim) = 0;
};

class Recorder {
 public:
  virtual ~Recorder() = default;
  /// Observes the state after a step; true when the test is over.
  virtual bool observe(const Simulation& sim) = 0;
  /// How far the test is, in a few words for the progress line (e.g. "strain 0.41 %, 8.1 MPa").
  [[nodiscard]] virtual std::string status(const Simulation& sim) const;
};

/// Steps `sim` until the recorder ends the test: step, protocol, record, in that order. More than
/// `max_steps` steps is a NumericalFailure naming `goal` (what the loading failed to reach). With
/// `progress`, the recorder's status and the steps per second are reported after the first step
/// and then every half second (a clock read every 64 steps).
void run_test(Simulation& sim, LoadingProtocol& protocol, Recorder& recorder, std::uint64_t max_steps,
              const std::string& goal, uq::SampleProgress* progress = nullptr);

/// The energy check every test ends with: |energy balance residual| / Σ |work of the boundaries|
/// (EnergyReport::boundary_work_magnitude); above `max_residual` a NumericalFailure (the time
/// step is probably too large).
double checked_energy_residual(const Simulation& sim, double max_residual);

}  // namespace rdea::dem
