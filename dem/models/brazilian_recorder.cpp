#include "dem/models/brazilian_recorder.hpp"

#include <numbers>
#include <sstream>

namespace rdea::dem {

BrazilianRecorder::BrazilianRecorder(const std::vector<double>& alpha, std::size_t bonds, const UcsRecording& spec,
                                     const DiscShape& disc, double band)
    : inner_(alpha, bonds, spec), disc_(disc) {
  const double half = band * 0.5 * disc.diameter;
  patch_ = PlanePatch{0, disc.x_centre, 2, disc.z_centre - half, disc.z_centre + half};
  patch_area_ = 2.0 * half * disc.thickness;
}

bool BrazilianRecorder::observe(const Simulation& sim) {
  const bool done = inner_.observe(sim);
  // The state of this step stands for every grid point it crossed (at most one at quasi-static rates).
  if (centre_.size() < inner_.stress().size()) {
    const double stress = force_across(sim, patch_).x() / patch_area_;
    centre_.resize(inner_.stress().size(), stress);
  }
  return done;
}

std::string BrazilianRecorder::status(const Simulation& sim) const {
  const double f = nominal_per_platen_stress(sim);
  std::ostringstream m;
  m.precision(3);
  m << "diametral strain " << 100.0 * sim.boundary<Platens>().state().strain() << " %, 2F/(pi D t) " << f * sim.boundary<Platens>().state().stress() / 1e6
    << " MPa (peak " << f * inner_.peak() / 1e6 << "), " << sim.bonds().n_broken << " bonds broken";
  return m.str();
}

double BrazilianRecorder::nominal_per_platen_stress(const Simulation& sim) const {
  // F = stress · area and area = extent_x · t, so 2F/(πDt) = stress · 2 area / (π D t).
  return 2.0 * sim.boundary<Platens>().state().area / (std::numbers::pi * disc_.diameter * disc_.thickness);
}

std::vector<double> BrazilianRecorder::nominal(const Simulation& sim) const {
  std::vector<double> s = inner_.stress();
  const double f = nominal_per_platen_stress(sim);
  for (double& v : s) v *= f;
  return s;
}

}  // namespace rdea::dem
