// The step's pass over the particles (dem/integration.hpp): its AVX2 and AVX-512 builds give the
// per-particle build's bits for every combination of body forces, pending kick and rotation, including the
// groups that fall back (a rotation outside the small-angle series, a drifted |q|) and a tail
// shorter than one group; and the per-particle build is the leapfrog step written out.

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "dem/integration.hpp"

using rdea::dem::BodyForces;
using rdea::dem::DampingType;
using rdea::dem::ParticlePass;
using rdea::dem::Quat;
using rdea::dem::Vec3;

namespace {

struct State {
  std::vector<Vec3> x, v, w, f, t;
  std::vector<Quat> q;
  std::vector<double> mass, inv_mass, inertia, inv_inertia, work;

  explicit State(std::size_t n, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.5, 2.0);
    auto vec = [&](double s) { return Vec3(s * g(rng), s * g(rng), s * g(rng)); };
    for (std::size_t i = 0; i < n; ++i) {
      x.push_back(vec(1e-2));
      v.push_back(vec(1e-3));
      w.push_back(vec(10.0));
      f.push_back(vec(1e-2));
      t.push_back(vec(1e-6));
      q.push_back(Quat(g(rng), g(rng), g(rng), g(rng)).normalized());
      mass.push_back(1e-5 * u(rng));
      inv_mass.push_back(1.0 / mass.back());
      inertia.push_back(4e-12 * u(rng));
      inv_inertia.push_back(1.0 / inertia.back());
      work.push_back(1e-9 * u(rng));
    }
    v[3].setZero();          // sign(0) = 0 in the local damping
    w[5] = Vec3(0, -0.0, 0);
    w[9] *= 1e5;             // |ω dt|/2 beyond the series: its group takes the per-particle path
    q[14].coeffs() *= 1.01;  // |q|² off 1: renormalised by q.normalized(), per particle
    // The same alone in a group of 8 (particles 8-15 hold both of the above).
    if (n > 27) q[27].coeffs() *= 0.99;
  }

  ParticlePass pass(DampingType damping, bool gravity, bool pending, bool rotation) {
    BodyForces b{f.data(), t.data(), v.data(), w.data(), mass.data(), inertia.data(), work.data(),
                 gravity ? Vec3(0.3, -1.1, -9.81) : Vec3::Zero(), damping == DampingType::local ? 0.3 : 20.0,
                 1e-6, damping, rotation, gravity};
    return {x.data(), v.data(), w.data(), q.data(), f.data(), t.data(), inv_mass.data(), inv_inertia.data(), b,
            0.5e-6, 1e-6, pending, pending && (gravity || damping != DampingType::none), rotation};
  }
};

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace

TEST_CASE("particle pass: the AVX2 and AVX-512 builds give the per-particle bits for every damping, gravity, pending kick and rotation") {
  using rdea::dem::PassIsa;
  // 23: 5 groups of 4 and a tail of 3 (AVX2), 2 groups of 8 and a tail of 7 (AVX-512); 40: 5 groups of 8.
  for (const PassIsa isa : {PassIsa::avx2, PassIsa::avx512}) {
    if (!rdea::dem::particle_pass_supported(isa)) {
      MESSAGE("this CPU lacks the ISA of build " << static_cast<int>(isa) << ": not compared");
      continue;
    }
    for (const std::size_t n : {std::size_t{23}, std::size_t{40}}) {
      for (DampingType damping : {DampingType::none, DampingType::viscous, DampingType::local}) {
        for (int mask = 0; mask < 8; ++mask) {
          const bool gravity = (mask & 1) != 0, pending = (mask & 2) != 0, rotation = (mask & 4) != 0;
          CAPTURE(static_cast<int>(isa));
          CAPTURE(n);
          CAPTURE(static_cast<int>(damping));
          CAPTURE(mask);
          State a(n, 7), b(n, 7);
          rdea::dem::run_particle_pass(a.pass(damping, gravity, pending, rotation), 0, n, PassIsa::scalar);
          rdea::dem::run_particle_pass(b.pass(damping, gravity, pending, rotation), 0, n, isa);
          CHECK(same_bits(a.x, b.x));
          CHECK(same_bits(a.v, b.v));
          CHECK(same_bits(a.w, b.w));
          CHECK(same_bits(a.q, b.q));
          CHECK(same_bits(a.f, b.f));
          CHECK(same_bits(a.t, b.t));
          CHECK(same_bits(a.work, b.work));
        }
      }
    }
  }
}

TEST_CASE("particle pass: per particle, the kicks, drift and rotation of the leapfrog step") {
  // Without body forces and pending kick: v' = v + (dt/2) f/m, x' = x + dt v', ω' = ω + (dt/2) τ/I,
  // q' = exp(ω' dt/2) q with |q'| = 1 — from the formulas, to round-off.
  const std::size_t n = 16;
  const State ref(n, 11);
  using rdea::dem::PassIsa;
  for (const PassIsa isa : {PassIsa::scalar, PassIsa::avx2, PassIsa::avx512}) {
    if (!rdea::dem::particle_pass_supported(isa)) continue;
    State s(n, 11);
    rdea::dem::run_particle_pass(s.pass(DampingType::none, false, false, true), 0, n, isa);
    for (std::size_t i = 0; i < n; ++i) {
      const double dt = 1e-6;
      const Vec3 v = ref.v[i] + 0.5 * dt * ref.f[i] / ref.mass[i];
      CHECK((s.v[i] - v).norm() <= 1e-15 * v.norm() + 1e-300);
      CHECK((s.x[i] - (ref.x[i] + dt * v)).norm() <= 1e-15 * ref.x[i].norm());
      const Vec3 w = ref.w[i] + 0.5 * dt * ref.t[i] / ref.inertia[i];
      CHECK((s.w[i] - w).norm() <= 1e-14 * w.norm());
      const Vec3 phi = dt * w;
      const double a = phi.norm();
      const Quat r(Eigen::AngleAxisd(a, a > 0 ? Vec3(phi / a) : Vec3::UnitX()));
      const Quat expect = (r * ref.q[i]).normalized();
      CHECK(std::abs(s.q[i].angularDistance(expect)) <= 1e-12);
      CHECK(std::abs(s.q[i].squaredNorm() - 1.0) <= 1e-15);
    }
  }
}
