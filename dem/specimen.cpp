#include "dem/specimen.hpp"

#include <stdexcept>

namespace rdea::dem {

Simulation make_specimen(const Packing& packing, const Material& material, const MaterialFields& fields,
                         SceneOptions scene, unsigned threads, std::optional<double> time_step, double safety) {
  Particles particles = Particles::spheres(packing.centre, packing.radius, material.density, material.young,
                                           material.strength, material.friction);
  particles.set_material(fields.young, fields.strength, fields.friction, material.young, material.strength,
                         material.friction);
  BondSet bonds = make_bonds(particles, packing.bonds, material.bond);
  if (bonds.size() == 0) throw std::runtime_error("the packing has no bonds: nothing holds the sample together");
  scene.contacts.poisson = material.bond.poisson;
  scene.contacts.radius_multiplier = material.bond.radius_multiplier;
  if (scene.threads == 0) {  // automatic: the cores the runner leaves, used only while they are faster
    scene.threads = static_cast<int>(threads);
    scene.adapt_threads = true;
  }
  Simulation sim(std::move(particles), std::move(bonds), scene);
  sim.set_time_step(time_step ? *time_step : safety * sim.critical_time_step());
  return sim;
}

}  // namespace rdea::dem
