#include "dem/reference_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

namespace rdea::dem {

ReferenceIntegrator::ReferenceIntegrator(Simulation& sim, const ReferenceOptions& options) : sim_(sim) {
  const SceneOptions& o = sim.options();
  if (o.damping.type != DampingType::none && o.damping.coefficient != 0.0) {
    throw std::invalid_argument("reference integration: damping is not supported (its work is integrated per step)");
  }
  if (o.contacts.enabled && o.contacts.friction) {
    throw std::invalid_argument(
        "reference integration: frictional contacts are not supported (their shear force is built up step by step); "
        "disable friction or contacts");
  }
  for (std::size_t k = 0; k < sim.boundary_count(); ++k) {
    const std::string refusal = sim.boundary_at(k).reference_refusal();
    if (!refusal.empty()) throw std::invalid_argument("reference integration: " + refusal);
  }
  if (!(options.relative > 0.0)) throw std::invalid_argument("reference integration: relative tolerance must be > 0");
  Particles& p = sim.particles();  // the state at the end of the last Verlet step
  const std::size_t n = p.size();
  per_ = o.rotation ? 13 : 6;
  work_index_ = n * per_;
  for (std::size_t k = 0; k < sim.boundary_count(); ++k) sim.boundary_at(k).reference_begin(sim.time());
  sim.start();  // as the production step: the initial state's forces and energy

  // One work component per boundary (at least one, so that a scene without boundaries has the
  // same error norm as one with platens).
  const std::size_t works = std::max<std::size_t>(1, sim.boundary_count());
  std::vector<double> y(work_index_ + works, 0.0), absolute(work_index_ + works);
  const double r_min = *std::min_element(p.radius.begin(), p.radius.end());
  const double tau = std::isfinite(sim.critical_time_step()) ? 0.5 * sim.critical_time_step() : 1.0;
  double k_max = 0.0;
  for (const BondConstants& b : sim.bonds().constants) k_max = std::max(k_max, b.kn);
  for (std::size_t k = 0; k < sim.boundary_count(); ++k) k_max = std::max(k_max, sim.boundary_at(k).max_stiffness());
  const double rel = options.relative;
  for (std::size_t i = 0; i < n; ++i) {
    double* s = y.data() + i * per_;
    double* a = absolute.data() + i * per_;
    for (int c = 0; c < 3; ++c) {
      s[c] = p.x[i][c];
      s[3 + c] = p.v[i][c];
      a[c] = rel * r_min;
      a[3 + c] = rel * r_min / tau;
    }
    if (per_ == 13) {
      s[6] = p.q[i].w();
      s[7] = p.q[i].x();
      s[8] = p.q[i].y();
      s[9] = p.q[i].z();
      for (int c = 0; c < 4; ++c) a[6 + c] = rel;
      for (int c = 0; c < 3; ++c) {
        s[10 + c] = p.w[i][c];
        a[10 + c] = rel / tau;
      }
    }
  }
  for (std::size_t k = 0; k < sim.boundary_count(); ++k) y[work_index_ + k] = sim.boundary_at(k).work();
  for (std::size_t k = 0; k < works; ++k) {
    absolute[work_index_ + k] = rel * std::max(k_max * r_min * r_min, std::numeric_limits<double>::min());
  }

  ode::ExplicitOptions eo;
  eo.table = options.table;
  eo.tolerances.relative = rel;
  eo.tolerances.absolute_each = std::move(absolute);
  eo.max_steps = options.max_steps;
  erk_ = std::make_unique<ode::ExplicitRungeKutta>(
      [this](double t, std::span<const double> s, std::span<double> ds) { derivative(t, s, ds); }, sim.time(), y, eo);
}

ReferenceIntegrator::~ReferenceIntegrator() = default;

void ReferenceIntegrator::load(std::span<const double> y, double t) {
  Particles& p = sim_.particles();
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double* s = y.data() + i * per_;
    p.x[i] = Vec3(s[0], s[1], s[2]);
    p.v[i] = Vec3(s[3], s[4], s[5]);
    if (per_ == 13) {
      // The forces see the unit quaternion; the state keeps the integrated one (its exact flow
      // keeps |q| = 1, so |q| − 1 measures the integration error).
      p.q[i] = Quat(s[6], s[7], s[8], s[9]).normalized();
      p.w[i] = Vec3(s[10], s[11], s[12]);
    }
  }
  for (std::size_t k = 0; k < sim_.boundary_count(); ++k) sim_.boundary_at(k).place(t);
  sim_.set_time(t);
}

void ReferenceIntegrator::derivative(double t, std::span<const double> y, std::span<double> dy) {
  load(y, t);
  const std::uint64_t rebuilds = sim_.neighbour_rebuilds();
  sim_.compute_smooth_forces();
  if (sim_.neighbour_rebuilds() != rebuilds) {
    for (std::size_t k = 0; k < sim_.boundary_count(); ++k) sim_.boundary_at(k).relisted(t);
  }
  const Particles& p = std::as_const(sim_).particles();
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double* s = y.data() + i * per_;
    double* d = dy.data() + i * per_;
    const Vec3 a = p.inv_mass[i] * p.f[i];
    for (int c = 0; c < 3; ++c) {
      d[c] = s[3 + c];
      d[3 + c] = a[c];
    }
    if (per_ == 13) {
      // q̇ = ½ (0, ω) ⊗ q for the world-frame ω (spheres: ω̇ = M / I, no gyroscopic term).
      const double qw = s[6], qx = s[7], qy = s[8], qz = s[9];
      const double wx = s[10], wy = s[11], wz = s[12];
      d[6] = 0.5 * (-wx * qx - wy * qy - wz * qz);
      d[7] = 0.5 * (wx * qw + wy * qz - wz * qy);
      d[8] = 0.5 * (wy * qw + wz * qx - wx * qz);
      d[9] = 0.5 * (wz * qw + wx * qy - wy * qx);
      const Vec3 alpha = p.inv_inertia[i] * p.t[i];
      for (int c = 0; c < 3; ++c) d[10 + c] = alpha[c];
    }
  }
  dy[work_index_] = 0.0;  // a scene without boundaries keeps one work component
  for (std::size_t k = 0; k < sim_.boundary_count(); ++k) dy[work_index_ + k] = sim_.boundary_at(k).power(t);
}

void ReferenceIntegrator::advance(double t) {
  if (t < sim_.time()) {
    std::ostringstream m;
    m << "reference integration: cannot go back from t = " << sim_.time() << " s to " << t << " s";
    throw std::invalid_argument(m.str());
  }
  const auto y = erk_->advance(t);
  // The scene at the reference state: positions, forces, platens, energy bookkeeping.
  load(y, t);
  sim_.compute_smooth_forces();
  for (std::size_t k = 0; k < sim_.boundary_count(); ++k) sim_.boundary_at(k).set_work(y[work_index_ + k]);
  drift_ = 0.0;
  if (per_ == 13) {
    for (std::size_t i = 0; i < work_index_ / per_; ++i) {
      const double* s = y.data() + i * per_;
      drift_ = std::max(drift_, std::abs(std::sqrt(s[6] * s[6] + s[7] * s[7] + s[8] * s[8] + s[9] * s[9]) - 1.0));
    }
  }
}

ode::SolverStats ReferenceIntegrator::stats() const { return erk_->stats(); }

}  // namespace rdea::dem
