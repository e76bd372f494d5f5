#include "dem/platen_loading.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rdea::dem {

PlatenLoading::PlatenLoading(Simulation& sim, const PlatenLoadingSpec& spec, double density) {
  // Quasi-static loading: the platens may strain the sample only a little while an elastic wave
  // crosses it (E of the realization's particles; the bonded sample's wave speed is close to it).
  const Particles& P = sim.particles();
  double young_sum = 0.0;
  for (double e : P.young) young_sum += e;
  transit_ = sim.boundary<Platens>().state().height0 / std::sqrt(young_sum / static_cast<double>(P.size()) / density);
  const double erf = spec.elastic_rate_factor;
  const double per_transit = erf * std::abs(spec.strain_rate) * transit_;  // the realization's own fastest rate
  if (per_transit > spec.max_strain_per_transit) {
    std::ostringstream m;
    m.precision(3);
    m << "the loading is dynamic: strain_rate " << spec.strain_rate << " /s";
    if (erf > 1.0) m << " × elastic_rate_factor " << erf;
    m << " strains the sample by " << per_transit << " during one elastic wave transit (" << transit_
      << " s), above max_strain_per_transit " << spec.max_strain_per_transit
      << "; lower strain_rate (or raise the limit for a dynamic test)";
    throw std::runtime_error(m.str());
  }
  strain_per_transit_ = per_transit / erf;
  // A cost probe loads rate_factor × faster, but never faster than probe_per_transit
  // strain per wave transit: a study that is already at a fast rate is probed closer to it.
  speedup_ = spec.rate_factor > 1.0
                 ? std::clamp(spec.probe_per_transit / strain_per_transit_, 1.0, spec.rate_factor)
                 : 1.0;
  base_rate_ = spec.strain_rate * speedup_;
  sim.boundary<Platens>().set_rate(base_rate_, spec.ramp_time / speedup_);
  // A cost probe loads its elastic phase at the faster of its own rate and the
  // realization's elastic rate, so it is never more dynamic than either.
  elastic_factor_ = std::max(1.0, erf / speedup_);
  if (elastic_factor_ > 1.0) sim.boundary<Platens>().set_rate(elastic_factor_ * base_rate_);
}

void PlatenLoading::after_step(Simulation& sim) {
  if (elastic_steps_ == 0 && sim.bonds().n_broken > 0) elastic_steps_ = sim.steps();
  if (elastic_factor_ <= 1.0) return;
  // After the first break, down to the rate linearly over one wave transit (a sudden change
  // would launch a stress wave).
  if (slow_from_ < 0.0 && sim.bonds().n_broken > 0) slow_from_ = sim.time();
  if (slow_from_ >= 0.0) {
    const double left = std::max(0.0, 1.0 - (sim.time() - slow_from_) / transit_);
    sim.boundary<Platens>().set_rate(base_rate_ * (1.0 + (elastic_factor_ - 1.0) * left));
  }
}

}  // namespace rdea::dem
