#include "dem/experiment.hpp"

#include <algorithm>
#include <cmath>

namespace rdea::dem {

void run_test(Simulation& sim, LoadingProtocol& protocol, Recorder& recorder, std::uint64_t max_steps,
              const std::string& goal) {
  while (true) {
    sim.step();
    protocol.after_step(sim);
    if (recorder.observe(sim)) return;
    if (sim.steps() > max_steps) {
      throw NumericalFailure("the platens did not reach " + goal + " within " + std::to_string(max_steps) + " steps");
    }
  }
}

double checked_energy_residual(const Simulation& sim, double max_residual) {
  const EnergyReport energy = sim.energy();
  const double residual = std::abs(energy.residual) / std::max(energy.platen_work, 1e-300);
  if (!(residual <= max_residual)) {
    throw NumericalFailure("the energy balance is off by " + std::to_string(residual) +
                           " of the platen work (max_energy_residual " + std::to_string(max_residual) +
                           "): the time step is probably too large");
  }
  return residual;
}

}  // namespace rdea::dem
