// Frictional contacts (paper eqs 5–7) and platens: normal spring, Coulomb sliding threshold,
// the stored shear force under rotation of the pair, particle–platen contact.

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "dem/contact_kernels.hpp"
#include "tests/dem_support.hpp"

using rdea::dem::Vec3;
using namespace rdea::test;

namespace {

rdea::dem::SceneOptions contacts_only(bool rotate_history = true) {
  rdea::dem::SceneOptions o;
  o.contacts.enabled = true;
  o.contacts.rotate_history = rotate_history;
  return o;
}

}  // namespace

TEST_CASE("contact: normal spring k_n = π E (r₁+r₂)/4 on the overlap, shear spring G/E of it") {
  const double r = 1e-3, overlap = 1e-6;
  auto p = spheres({Vec3::Zero(), Vec3(2 * r - overlap, 0, 0)}, {r, r});
  rdea::dem::Simulation sim(p, rdea::dem::make_bonds(p, {}, {}), contacts_only());
  sim.compute_forces();
  REQUIRE(sim.contacts().size() == 1);
  const double kn = kYoung * std::numbers::pi * r * r / (2 * r);  // E·πR²/L, R = (r₁+r₂)/2, L = r₁+r₂
  CHECK(sim.contacts()[0].kn == doctest::Approx(kn).epsilon(1e-14));
  CHECK(sim.contacts()[0].ks == doctest::Approx(kn / 2.5).epsilon(1e-14));
  CHECK((sim.particles().f[1] - Vec3(kn * overlap, 0, 0)).norm() <= 1e-12 * kn * overlap);
  CHECK((sim.particles().f[0] + sim.particles().f[1]).norm() == 0.0);
}

TEST_CASE("contact: shear force grows as k_s·Δu_s and slides at μ F_n (Coulomb)") {
  const double r = 1e-3, overlap = 2e-6;
  auto p = spheres({Vec3::Zero(), Vec3(2 * r - overlap, 0, 0)}, {r, r});
  rdea::dem::Simulation sim(p, rdea::dem::make_bonds(p, {}, {}), contacts_only());
  const double dt = 1e-7;
  sim.set_time_step(std::min(dt, sim.critical_time_step()));
  const double h = sim.time_step();
  // j slides tangentially at speed V; positions are held so the normal force stays constant.
  const double V = 1.0;
  sim.particles().v[1] = Vec3(0, V, 0);
  const double kn = kYoung * std::numbers::pi * r / 2;
  const double ks = kn / 2.5;
  const double limit = kFriction * kn * overlap;
  double dissipated_expected = 0;
  for (int k = 1; k <= 400; ++k) {
    sim.compute_forces();
    const double elastic = ks * V * h * k;
    const double want = std::min(elastic, limit);
    if (elastic > limit) dissipated_expected = limit * (V * h * k - limit / ks);
    CAPTURE(k);
    CHECK(-sim.particles().f[1].y() == doctest::Approx(want).epsilon(1e-9));
  }
  REQUIRE(ks * V * h * 400 > 1.5 * limit);  // the test did reach sliding
  CHECK(sim.energy().friction == doctest::Approx(dissipated_expected).epsilon(1e-9));
  // The shear force's moment about each centre: arm r − overlap/2 along ±x.
  const double arm = (2 * r - overlap) / 2;
  CHECK(sim.particles().t[1].z() == doctest::Approx(arm * limit).epsilon(1e-9));
  CHECK(sim.particles().t[0].z() == doctest::Approx(arm * limit).epsilon(1e-9));
}

TEST_CASE("contact: the stored shear force turns with a rigidly rotating pair") {
  const double r = 1e-3, overlap = 2e-6;
  for (bool rotate : {true, false}) {
    CAPTURE(rotate);
    auto p = spheres({Vec3::Zero(), Vec3(2 * r - overlap, 0, 0)}, {r, r});
    rdea::dem::Simulation sim(p, rdea::dem::make_bonds(p, {}, {}), contacts_only(rotate));
    // Load the shear spring: a few increments of sliding along +y, well under μF_n.
    auto& q = sim.particles();
    q.v[1] = Vec3(0, 1e-3, 0);
    for (int k = 0; k < 3; ++k) sim.compute_forces();
    const Vec3 ft0 = sim.contacts()[0].ft;
    REQUIRE(ft0.norm() > 0);
    // Now turn the pair rigidly by 90° about z in 1000 increments (positions, orientations),
    // with the matching rigid velocities so the contact sees no sliding.
    const double omega = 1.0;
    const int steps = 1000;
    const double dtheta = 0.5 * std::numbers::pi / steps;
    const Vec3 centre = 0.5 * (q.x[0] + q.x[1]);
    const Vec3 rel0 = q.x[0] - centre, rel1 = q.x[1] - centre;
    for (int k = 1; k <= steps; ++k) {
      const Eigen::AngleAxisd R(dtheta * k, Vec3::UnitZ());
      q.x[0] = centre + R * rel0;
      q.x[1] = centre + R * rel1;
      for (int i = 0; i < 2; ++i) {
        q.w[i] = Vec3(0, 0, omega);
        q.v[i] = Vec3(0, 0, omega).cross(q.x[i] - centre);
      }
      sim.compute_forces();
    }
    // The Verlet list keeps the pair; the contact frame turned by 90°.
    const Vec3 n = (q.x[1] - q.x[0]).normalized();
    const Vec3 ft = sim.contacts()[0].ft;
    if (rotate) {
      CHECK(ft.norm() == doctest::Approx(ft0.norm()).epsilon(1e-12));
      CHECK(std::abs(ft.dot(n)) <= 1e-12 * ft.norm());
      CHECK((ft - Eigen::AngleAxisd(0.5 * std::numbers::pi, Vec3::UnitZ()) * ft0).norm() <= 2e-3 * ft0.norm());
    } else {
      // ESyS' default keeps the stored force fixed in space: it ends up along the normal.
      CHECK(std::abs(ft.dot(n)) > 0.9 * ft.norm());
    }
  }
}

TEST_CASE("platen: a particle pressed by a platen feels π E r × overlap — stress is force over area") {
  const double r = 1e-3;
  auto p = spheres({Vec3(0, 0, 0)}, {r});
  rdea::dem::SceneOptions o;
  o.contacts.enabled = false;
  o.platens.enabled = true;
  o.platens.strain_rate = 1.0;
  rdea::dem::Simulation sim(p, rdea::dem::make_bonds(p, {}, {}), o);
  const auto& pl = sim.boundary<rdea::dem::Platens>().state();
  CHECK(pl.height0 == doctest::Approx(2 * r));
  CHECK(pl.area == doctest::Approx(4 * r * r));
  const double dt = 0.25 * sim.critical_time_step();
  sim.set_time_step(dt);
  sim.step();
  // Each platen moved ½ ε̇ H₀ dt inwards; the particle (heavy compared with one step) barely moved.
  const double travel = 0.5 * 1.0 * 2 * r * dt;
  const double k = kYoung * std::numbers::pi * r;
  const double zp = sim.particles().x[0].z();
  CHECK(pl.force_bottom == doctest::Approx(k * (pl.z_bottom - (zp - r))).epsilon(1e-12));
  CHECK(pl.force_bottom == doctest::Approx(k * travel).epsilon(1e-6));
  CHECK(pl.stress() == doctest::Approx(0.5 * (pl.force_bottom + pl.force_top) / (4 * r * r)));
  CHECK(pl.strain() == doctest::Approx(2 * travel / (2 * r)).epsilon(1e-12));
}
