#pragma once
/// Error-controlled reference integration of a DEM scene with ARKODE's explicit Runge–Kutta
/// (ode/solvers.hpp) instead of the production velocity-Verlet step: the same force code
/// (Simulation::compute_forces), only the stepping differs. For scenes whose forces are smooth
/// functions of the state: intact bonds, frictionless contacts, platens, gravity, external loads.
/// A bond that reaches its strength, frictional contacts or damping are refused with an error —
/// their forces depend on the step, not on the state alone. docs/theory.md ("Reference integration").

#include <cstddef>
#include <memory>
#include <span>

#include "dem/simulation.hpp"
#include "ode/solvers.hpp"

namespace rdea::dem {

struct ReferenceOptions {
  ode::ExplicitTable table = ode::ExplicitTable::verner_6_5;
  /// Relative tolerance of every state component; absolute tolerances are this × the scene's
  /// scales: the smallest radius for positions, that radius per ½ critical step for velocities,
  /// 1 for quaternion components, per ½ critical step for angular velocities.
  double relative = 1e-10;
  long max_steps = 10'000'000;
};

/// Takes a Simulation by reference and advances it in time with ARKODE; after advance(t) the
/// scene's particles, platens, time, platen work and energy() are those of the reference solution.
class ReferenceIntegrator {
 public:
  ReferenceIntegrator(Simulation& sim, const ReferenceOptions& options = {});
  ~ReferenceIntegrator();
  ReferenceIntegrator(const ReferenceIntegrator&) = delete;
  ReferenceIntegrator& operator=(const ReferenceIntegrator&) = delete;

  /// Integrates to time t [s] (≥ the current time) and writes the state into the scene.
  void advance(double t);
  [[nodiscard]] ode::SolverStats stats() const;
  /// Largest | |q| − 1 | of the integrated (unnormalised) quaternions at the last advance().
  [[nodiscard]] double quaternion_drift() const { return drift_; }

 private:
  void load(std::span<const double> y, double t);   // state vector → scene
  void derivative(double t, std::span<const double> y, std::span<double> dy);

  Simulation& sim_;
  std::size_t per_ = 0;         // state components per particle: 6, or 13 with rotation
  std::size_t work_index_ = 0;  // index of the first boundary's work W in the state (one per boundary)
  double drift_ = 0.0;
  std::unique_ptr<ode::ExplicitRungeKutta> erk_;
};

}  // namespace rdea::dem
