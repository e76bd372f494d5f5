#include "dem/experiment.hpp"
#include "uq/core/diagnostics.hpp"
#include "uq/core/sample_progress.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace rdea::dem {

std::string Recorder::status(const Simulation& sim) const {
  std::ostringstream m;
  m.precision(3);
  m << "t " << sim.time() * 1e3 << " ms";
  return m.str();
}

namespace {

/// Says the recorder's status and the step rate to `progress`, at most every half second.
class ProgressReporter {
 public:
  explicit ProgressReporter(uq::SampleProgress* progress) : progress_(progress) {}
  void after_step(const Simulation& sim, const Recorder& recorder) {
    if (progress_ == nullptr || (sim.steps() % 64 != 0 && reported_)) return;
    const auto now = std::chrono::steady_clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (reported_ && since < 0.5) return;
    std::ostringstream m;
    m << recorder.status(sim) << ", step " << sim.steps();
    if (reported_ && since > 0) m << " (" << static_cast<long>(static_cast<double>(sim.steps() - last_steps_) / since) << "/s)";
    progress_->report(m.str());
    reported_ = true;
    last_ = now;
    last_steps_ = sim.steps();
  }

 private:
  uq::SampleProgress* progress_;
  bool reported_ = false;
  std::chrono::steady_clock::time_point last_;
  std::uint64_t last_steps_ = 0;
};

}  // namespace

void run_test(Simulation& sim, LoadingProtocol& protocol, Recorder& recorder, std::uint64_t max_steps,
              const std::string& goal, uq::SampleProgress* progress) {
  ProgressReporter reporter(progress);
  // A second Ctrl-C or --max-wall: one relaxed load per step (the step itself takes ~0.1-2 ms).
  const std::atomic<bool>* halt = progress != nullptr ? progress->halt_flag() : nullptr;
  // One compare per step for both bounds: the realization's own (1.5 × its prediction) and a
  // step cap of --estimate's timing run.
  const std::uint64_t cap = progress != nullptr ? progress->step_cap() : std::numeric_limits<std::uint64_t>::max();
  const std::uint64_t limit = std::min(max_steps, cap);
  while (true) {
    if (halt != nullptr && halt->load(std::memory_order_relaxed)) throw uq::SampleHalted{};
    sim.step();
    protocol.after_step(sim);
    if (recorder.observe(sim)) return;
    reporter.after_step(sim, recorder);
    if (sim.steps() > limit) {
      if (sim.steps() > cap) throw uq::SampleHalted{};
      throw NumericalFailure("the platens did not reach " + goal + " within " + std::to_string(max_steps) + " steps");
    }
  }
}

double checked_energy_residual(const Simulation& sim, double max_residual) {
  const EnergyReport energy = sim.energy();
  // Σ |work| over the boundaries: a pulling platen's work is negative, a servo wall's either sign.
  const double residual = std::abs(energy.residual) / std::max(energy.boundary_work_magnitude, 1e-300);
  if (!(residual <= max_residual)) {
    throw NumericalFailure("the energy balance is off by " + uq::format_g(residual) +
                           " of the boundaries' work (max_energy_residual " + uq::format_g(max_residual) +
                           "): the time step is probably too large");
  }
  return residual;
}

}  // namespace rdea::dem
