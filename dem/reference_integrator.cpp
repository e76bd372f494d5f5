#include "dem/reference_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace rdea::dem {

ReferenceIntegrator::ReferenceIntegrator(Simulation& sim, const ReferenceOptions& options) : sim_(sim) {
  const SceneOptions& o = sim.opt_;
  if (o.damping.type != DampingType::none && o.damping.coefficient != 0.0) {
    throw std::invalid_argument("reference integration: damping is not supported (its work is integrated per step)");
  }
  if (o.contacts.enabled && o.contacts.friction) {
    throw std::invalid_argument(
        "reference integration: frictional contacts are not supported (their shear force is built up step by step); "
        "disable friction or contacts");
  }
  if (o.side_walls) {
    throw std::invalid_argument(
        "reference integration: side walls are not supported (a servo sets their speed step by step)");
  }
  if (!(options.relative > 0.0)) throw std::invalid_argument("reference integration: relative tolerance must be > 0");
  sim.finish_kick();  // the state at the end of the last Verlet step
  Particles& p = sim.p_;
  const std::size_t n = p.size();
  per_ = o.rotation ? 13 : 6;
  work_index_ = n * per_;
  if (o.platens.enabled) {
    const double s = sim.platens_.travel(sim.time_);
    zb0_ = sim.platens_.state().z_bottom - s;
    zt0_ = sim.platens_.state().z_top + s;
    travel_at_build_ = s - sim.platens_.travel_since_list();
  }
  if (!sim.started_) {
    // As the production step: the initial state's forces and energy, before any time passes.
    sim.initial_pass_ = true;
    sim.compute_forces();
    sim.initial_pass_ = false;
    sim.initial_energy_ = sim.stored_and_kinetic();
    sim.started_ = true;
  }

  std::vector<double> y(work_index_ + 1), absolute(work_index_ + 1);
  const double r_min = *std::min_element(p.radius.begin(), p.radius.end());
  const double tau = std::isfinite(sim.critical_dt_) ? 0.5 * sim.critical_dt_ : 1.0;
  double k_max = 0.0;
  for (const BondConstants& b : sim.bonds_.constants) k_max = std::max(k_max, b.kn);
  if (o.platens.enabled) k_max = std::max(k_max, sim.platens_.max_stiffness());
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
  y[work_index_] = sim.platens_.work();
  absolute[work_index_] = rel * std::max(k_max * r_min * r_min, std::numeric_limits<double>::min());

  ode::ExplicitOptions eo;
  eo.table = options.table;
  eo.tolerances.relative = rel;
  eo.tolerances.absolute_each = std::move(absolute);
  eo.max_steps = options.max_steps;
  erk_ = std::make_unique<ode::ExplicitRungeKutta>(
      [this](double t, std::span<const double> s, std::span<double> ds) { derivative(t, s, ds); }, sim.time_, y, eo);
}

ReferenceIntegrator::~ReferenceIntegrator() = default;

void ReferenceIntegrator::load(std::span<const double> y, double t) {
  Particles& p = sim_.p_;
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
  if (sim_.opt_.platens.enabled) {
    // The production step's midpoint speed integrates the same travel exactly except over the
    // step that contains the end of the ramp.
    const double s = sim_.platens_.travel(t);
    sim_.platens_.place(zb0_, zt0_, s, std::abs(s - travel_at_build_));
  }
  sim_.time_ = t;
}

void ReferenceIntegrator::derivative(double t, std::span<const double> y, std::span<double> dy) {
  load(y, t);
  const std::uint64_t rebuilds = sim_.rebuilds_;
  sim_.smooth_only_ = true;
  try {
    sim_.compute_forces();
  } catch (...) {
    sim_.smooth_only_ = false;
    throw;
  }
  sim_.smooth_only_ = false;
  if (sim_.rebuilds_ != rebuilds) travel_at_build_ = sim_.opt_.platens.enabled ? sim_.platens_.travel(t) : 0.0;
  const Particles& p = sim_.p_;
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
  double power = 0.0;
  if (sim_.opt_.platens.enabled) {
    power = (sim_.platens_.state().force_bottom + sim_.platens_.state().force_top) * sim_.platens_.speed(t);
  }
  dy[work_index_] = power;
}

void ReferenceIntegrator::advance(double t) {
  if (t < sim_.time_) {
    std::ostringstream m;
    m << "reference integration: cannot go back from t = " << sim_.time_ << " s to " << t << " s";
    throw std::invalid_argument(m.str());
  }
  const auto y = erk_->advance(t);
  // The scene at the reference state: positions, forces, platens, energy bookkeeping.
  load(y, t);
  sim_.smooth_only_ = true;
  sim_.compute_forces();
  sim_.smooth_only_ = false;
  sim_.platens_.set_work(y[work_index_]);
  drift_ = 0.0;
  if (per_ == 13) {
    for (std::size_t i = 0; i < sim_.p_.size(); ++i) {
      const double* s = y.data() + i * per_;
      drift_ = std::max(drift_, std::abs(std::sqrt(s[6] * s[6] + s[7] * s[7] + s[8] * s[8] + s[9] * s[9]) - 1.0));
    }
  }
}

ode::SolverStats ReferenceIntegrator::stats() const { return erk_->stats(); }

}  // namespace rdea::dem
