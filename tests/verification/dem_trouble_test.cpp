// Numerical trouble in dem.ucs realizations: each case has a defined outcome — a realization
// recorded as failed with its reason (and the study going on per its failure policy), or a
// result that is right — never NaN, a hang or a silently wrong number. docs/reliability.md.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "apps/components.hpp"
#include "dem/packing.hpp"
#include "dem/specimen.hpp"
#include "tests/dem_support.hpp"
#include "tests/support.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const uq::Registry& registry() {
  static const auto r = app::make_registry();
  return r;
}

json ucs_study(const fs::path& dir, json model = json::object()) {
  json m = {{"type", "dem.ucs"}, {"particles", 600}, {"porosity", 0.45}, {"store_alpha", false}, {"cache_dir", (dir / "cache").string()}};
  m.update(model);
  return {{"name", "trouble"},
          {"seed", 3},
          {"sampler", {{"type", "mc"}, {"samples", 1}}},
          {"model", m},
          {"output", {{"dir", (dir / "out").string()}, {"figures", false}}}};
}

uq::Evaluation evaluate(const json& document, const uq::FieldValues* fields = nullptr) {
  uq::Study study = uq::build_study(document, registry());
  uq::SampleInput input;
  input.study_seed = 3;
  input.fields = fields;
  return study.model->evaluate(input);
}

// The packing dem.ucs generates for ucs_study (600 spheres, porosity 0.45), written to a .geo file
// after `edit`.
template <class Edit>
fs::path edited_packing(const fs::path& dir, Edit edit) {
  dem::PackingSpec spec;
  spec.particles = 600;
  spec.porosity = 0.45;
  auto packing = dem::generate_packing(spec);
  edit(packing);
  const auto path = dir / "edited.geo";
  dem::write_geo(path.string(), packing);
  return path;
}

}  // namespace

TEST_CASE("trouble: a NaN, zero or negative value in a material field fails the realization, naming field and particle") {
  const auto dir = test::fresh_dir("trouble-nan");
  json doc = ucs_study(dir, {{"alpha_field", "alpha"}});
  doc["fields"] = {{"alpha", {{"kernel", {{"type", "exponential"}, {"theta", 0.01}}}, {"marginal", {{"type", "constant"}, {"value", 1.0}}}}}};
  uq::Study study = uq::build_study(doc, registry());
  const std::size_t n = study.model->field_points().size();
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), 0.0, -0.5, std::numeric_limits<double>::infinity()}) {
    CAPTURE(bad);
    uq::FieldValues fields{{"alpha"}, {std::vector<double>(n, 1.0)}};
    fields.values[0][17] = bad;
    uq::SampleInput input;
    input.fields = &fields;
    const uq::Evaluation e = study.model->evaluate(input);
    CHECK_FALSE(e.ok);
    CAPTURE(e.error);
    CHECK(e.error.find("particle 17") != std::string::npos);
  }
}

TEST_CASE("trouble: zero-strength bonds fail the realization with the reason, a near-zero strength gives a finite weak sample") {
  const auto dir = test::fresh_dir("trouble-zero");
  json doc = ucs_study(dir, {{"strength_field", "s"}});
  doc["fields"] = {{"s", {{"kernel", {{"type", "exponential"}, {"theta", 0.01}}}, {"marginal", {{"type", "constant"}, {"value", 1.0}}}}}};
  uq::Study study = uq::build_study(doc, registry());
  const std::size_t n = study.model->field_points().size();
  const auto names = study.model->scalar_names();
  const auto ucs = static_cast<std::size_t>(std::find(names.begin(), names.end(), "ucs") - names.begin());
  auto run = [&](double strength_factor) {
    uq::FieldValues fields{{"s"}, {std::vector<double>(n, strength_factor)}};
    uq::SampleInput input;
    input.fields = &fields;
    return study.model->evaluate(input);
  };
  const uq::Evaluation zero = run(0.0);
  CHECK_FALSE(zero.ok);
  CHECK(zero.error.find("bond strength coefficient") != std::string::npos);
  // 1e-4 of the strength: every bond breaks in the elastic range; the UCS is that of a cohesionless
  // frictional pack — positive, finite, far below the intact sample's ~10 MPa.
  const uq::Evaluation weak = run(1e-4);
  INFO(weak.error);
  if (weak.ok) {
    CHECK(std::isfinite(weak.scalars[ucs]));
    CHECK(weak.scalars[ucs] < 1e6);  // [Pa]
  } else {  // everything breaks at once: recorded as failed, with the reason
    CHECK((weak.error.find("too few points to fit E") != std::string::npos || weak.error.find("energy balance") != std::string::npos));
  }
}

TEST_CASE("trouble: an extreme strain rate is refused as dynamic loading, a fast but quasi-static one runs") {
  const auto dir = test::fresh_dir("trouble-rate");
  const uq::Evaluation fast = evaluate(ucs_study(dir, {{"strain_rate", 1e4}}));
  CHECK_FALSE(fast.ok);
  CHECK(fast.error.find("the loading is dynamic") != std::string::npos);
  const uq::Evaluation ok = evaluate(ucs_study(dir, {{"strain_rate", 10.0}}));
  INFO(ok.error);
  CHECK(ok.ok);
  // The limit is a parameter: a user who wants a dynamic test raises it explicitly.
  CHECK(uq::build_study(ucs_study(dir, {{"strain_rate", 1e4}, {"max_strain_per_transit", 1.0}}), registry()).model != nullptr);
}

TEST_CASE("trouble: an energy balance above max_energy_residual fails the realization — the study goes on per its policy") {
  const auto dir = test::fresh_dir("trouble-energy");
  // The balance is checked at the end of the run: stopping at 0.2 % strain (the elastic part)
  // keeps the three runs short.
  json doc = ucs_study(dir, {{"max_energy_residual", 1e-9}, {"max_strain", 0.002}, {"modulus_strain", 0.001}});
  const uq::Evaluation e = evaluate(doc);
  CHECK_FALSE(e.ok);
  CHECK(e.error.find("energy balance") != std::string::npos);
  // Under 'skip' every realization is recorded as failed with the reason and the run ends with
  // exit 3; under 'abort' it stops after the first with exit 4.
  doc["sampler"]["samples"] = 2;
  for (const char* policy : {"skip", "abort"}) {
    INFO("policy " << policy);
    doc["execution"] = {{"failure_policy", policy}, {"samples_at_once", 1}};
    doc["output"]["dir"] = (dir / policy).string();
    test::write_text(dir / "study.json", doc.dump());
    const auto r = test::run_rdea("run '" + (dir / "study.json").string() + "' --no-figures --progress none");
    CAPTURE(r.output);
    CHECK(r.exit_code == (std::string(policy) == "skip" ? 3 : 4));  // docs/cli.md exit codes
    CHECK(r.output.find("energy balance") != std::string::npos);
  }
}

namespace {

// A bonded pair along x in a 2 cm domain box checked every 10 steps.
dem::Simulation pair_in_small_domain() {
  auto pair = test::bonded_pair(dem::Vec3::UnitX());
  auto o = test::bonded_only(true);
  o.domain_lo = dem::Vec3::Constant(-0.01);
  o.domain_hi = dem::Vec3::Constant(0.01);
  o.check_interval = 10;
  return dem::Simulation(pair.particles, pair.bonds, o);
}

}  // namespace

TEST_CASE("trouble: a particle leaving the domain faster than the elastic wave stops the scene with the particle named") {
  dem::Simulation sim = pair_in_small_domain();
  // sqrt(E/rho) = sqrt(3.1e9 / 2650) = 1082 m/s: 5000 m/s is no fragment a break could throw.
  sim.particles().v[1] = dem::Vec3(0, 0, 5000.0);  // breaks its bond at once and flies off
  CHECK_THROWS_WITH_AS(sim.run(100000), doctest::Contains("particle 1 at"), dem::NumericalFailure);
  CHECK(sim.particles().x[1].z() > 0.01);
  CHECK(sim.steps() < 100000);
}

TEST_CASE("fragments: a particle shot out of the domain below the wave speed is stopped there, its energy booked") {
  dem::Simulation sim = pair_in_small_domain();
  sim.set_time_step(0.2 * sim.critical_time_step());
  sim.particles().v[1] = dem::Vec3(0, 0, 50.0);  // breaks its bond at once
  while (sim.particles().x[1].z() < 0.009) sim.run(10);  // the bond broke long ago; still inside
  REQUIRE(sim.bonds().n_broken == 1);
  REQUIRE(sim.ejected_particles() == 0);
  const dem::EnergyReport before = sim.energy();
  const double carried = 0.5 * sim.particles().mass[1] * sim.particles().v[1].squaredNorm() +
                         0.5 * sim.particles().inertia[1] * sim.particles().w[1].squaredNorm();
  sim.run(20000);  // 1 mm at ~50 m/s takes ~2e-5 s, far fewer steps
  CHECK(sim.ejected_particles() == 1);
  const dem::Vec3 stopped = sim.particles().x[1];
  CHECK(stopped.z() > 0.01);
  CHECK(stopped.z() < 0.01 + 10 * 50.0 * sim.time_step() * 1.01);  // at the first check past the boundary
  CHECK(sim.particles().v[1].norm() == 0.0);
  sim.run(1000);
  CHECK(sim.particles().x[1] == stopped);  // nothing acts on it out there
  // What it carried out is booked as ejected: the energy balance is the same as before.
  const dem::EnergyReport e = sim.energy();
  CHECK(e.ejected == doctest::Approx(carried).epsilon(1e-12));
  CHECK(e.residual == doctest::Approx(before.residual).epsilon(1e-9));
}

TEST_CASE("trouble: a packing too loose to be a bonded solid is refused when the study is built, with that reason") {
  // Porosity 0.90: spheres scattered with a few bonds between them (once: UCS 1.2 kPa and a
  // negative E, exit 0; then every realization failed, exit 3, while validate said ok). No chain
  // of bonds joins the bottom and top layers, so the platens would load loose clusters. It depends
  // on the packing alone, so the study is refused at /model/porosity, by validate as by run.
  const auto dir = test::fresh_dir("trouble-loose");
  bool refused = false;
  try {
    (void)uq::build_study(ucs_study(dir, {{"porosity", 0.90}, {"particles", 400}}), registry());
  } catch (const uq::InputError& e) {
    refused = true;
    REQUIRE(e.issues().size() == 1);
    CHECK(e.issues()[0].path == "/model/porosity");
    CAPTURE(e.issues()[0].message);
    CHECK(e.issues()[0].message.find("not a bonded solid") != std::string::npos);
    CHECK(e.issues()[0].message.find("largest bonded cluster") != std::string::npos);
  }
  CHECK(refused);
  // A packing at the study's porosity 0.45 is one.
  dem::PackingSpec spec;
  spec.particles = 400;
  spec.porosity = 0.45;
  const dem::Packing solid = dem::generate_packing(spec);
  const dem::Material mat{test::kDensity, test::kYoung, test::kStrength, test::kFriction, {}};
  CHECK_NOTHROW(dem::make_specimen(solid, mat, {}, {}, 1, std::nullopt, 0.5));
}

TEST_CASE("trouble: degenerate packings — coincident or deeply overlapping spheres are refused, an unbonded sphere is simulated") {
  const auto dir = test::fresh_dir("trouble-packing");
  SUBCASE("two particles at one point") {
    const auto geo = edited_packing(dir, [](dem::Packing& p) { p.centre[1] = p.centre[0]; });
    const uq::Evaluation e = [&] {
      try {
        return evaluate(ucs_study(dir, {{"packing_file", geo.string()}}));
      } catch (const std::exception& ex) {
        uq::Evaluation failed;
        failed.error = ex.what();
        return failed;
      }
    }();
    CAPTURE(e.error);
    CHECK_FALSE(e.ok);
    CHECK(e.error.find("spheres 0 and 1 have the same centre") != std::string::npos);
  }
  SUBCASE("two spheres overlapping by more than half the smaller radius") {
    const auto geo = edited_packing(dir, [](dem::Packing& p) {
      p.centre[1] = p.centre[0] + dem::Vec3(0.3 * std::min(p.radius[0], p.radius[1]), 0, 0);
    });
    CHECK_THROWS_WITH(evaluate(ucs_study(dir, {{"packing_file", geo.string()}})), doctest::Contains("spheres 0 and 1 overlap by"));
  }
  SUBCASE("a particle without bonds") {
    const auto geo = edited_packing(dir, [](dem::Packing& p) {
      // The file's bonds are used as they are: drop every bond of the last sphere, which then
      // rattles in its cage, held by contacts only.
      const auto last = static_cast<std::uint32_t>(p.centre.size() - 1);
      std::erase_if(p.bonds, [&](const auto& b) { return b[0] == last || b[1] == last; });
    });
    const uq::Evaluation e = evaluate(ucs_study(dir, {{"packing_file", geo.string()}}));
    CAPTURE(e.error);
    CHECK(e.ok);
  }
}

TEST_CASE("trouble: a .geo in the wrong unit, without connections, with far connections or spheres outside its box is refused") {
  const auto dir = test::fresh_dir("trouble-geo");
  const auto refused = [&](const fs::path& geo, json extra, const std::string& path, const std::string& why) {
    json model = {{"packing_file", geo.string()}};
    model.update(extra);
    CAPTURE(why);
    try {
      (void)evaluate(ucs_study(dir, model));
      FAIL("accepted");
    } catch (const uq::InputError& e) {
      CHECK(e.issues().front().path == path);
      CHECK(std::string(e.what()).find(why) != std::string::npos);
    }
  };
  // In millimetres (GenGeo's usual unit): radii 0.75-1.5 "m" are refused and name the key; with
  // packing_scale 0.001 it is the same specimen as the file in metres.
  const auto mm = edited_packing(dir, [](dem::Packing& p) {
    for (auto& c : p.centre) c *= 1000.0;
    for (auto& r : p.radius) r *= 1000.0;
    p.box.lo *= 1000.0;
    p.box.hi *= 1000.0;
  });
  refused(mm, json::object(), "/model/packing_scale", "set packing_scale to the file's length unit");
  // Building the model reads, scales and checks the packing (no need to load it).
  const auto centres = [&](const json& model) {
    const uq::Study study = uq::build_study(ucs_study(dir, model), registry());
    const auto points = study.model->field_points();
    return std::vector<uq::Point3>(points.begin(), points.end());
  };
  const auto scaled = centres({{"packing_file", mm.string()}, {"packing_scale", 1e-3}});
  const auto metres = edited_packing(dir, [](dem::Packing&) {});
  const auto plain = centres({{"packing_file", metres.string()}});
  REQUIRE(scaled.size() == plain.size());
  double worst = 0.0;  // the same spheres up to the rounding of x 1000 x 0.001
  for (std::size_t i = 0; i < plain.size(); ++i) {
    for (int d = 0; d < 3; ++d) worst = std::max(worst, std::abs(scaled[i][d] - plain[i][d]));
  }
  CHECK(worst < 1e-15);

  const auto bare = edited_packing(dir, [](dem::Packing& p) { p.bonds.clear(); });
  refused(bare, json::object(), "/model/packing_file", "has no connections");
  CHECK(centres({{"packing_file", bare.string()}, {"packing_bonds", "gap"}}).size() == plain.size());

  const auto far = edited_packing(dir, [](dem::Packing& p) {
    std::uint32_t j = 1;  // a sphere far from sphere 0
    while ((p.centre[j] - p.centre[0]).norm() < 10 * p.radius[0]) ++j;
    p.bonds.push_back({0, j});
    std::sort(p.bonds.begin(), p.bonds.end());
    p.bonds.erase(std::unique(p.bonds.begin(), p.bonds.end()), p.bonds.end());
  });
  refused(far, json::object(), "/model/packing_file", "not a bond between neighbours");

  const auto outside = edited_packing(dir, [](dem::Packing& p) { p.centre[5].x() = p.box.hi.x() + 0.01; });
  refused(outside, json::object(), "/model/packing_file", "outside the file's BoundingBox");
  // A malformed file is bad input too (exit 2 at its key, like the cases above), not a runtime error.
  const auto malformed = dir / "malformed.geo";
  test::write_text(malformed, "LSMGeometry 1.2\nBoundingBox 0 0 0 1 1\n");
  refused(malformed, json::object(), "/model/packing_file", "expected 7 fields, found 6");
}

TEST_CASE("trouble: a cached packing that was changed on disk is generated again, not trusted on its particle count") {
  const auto dir = test::fresh_dir("trouble-cache");
  const json model = {{"cache_dir", (dir / "cache").string()}};
  const auto centres = [&] {  // building the model makes or reads the cached packing
    const uq::Study study = uq::build_study(ucs_study(dir, model), registry());
    const auto points = study.model->field_points();
    return std::vector<uq::Point3>(points.begin(), points.end());
  };
  const auto first = centres();
  fs::path geo;
  for (const auto& entry : fs::directory_iterator(dir / "cache")) {
    if (entry.path().extension() == ".geo") geo = entry.path();
  }
  REQUIRE(fs::exists(geo.string() + ".crc32"));
  dem::Packing edited = dem::read_geo(geo.string());  // the same count, one sphere moved
  edited.centre[3].z() += 0.5 * edited.radius[3];
  dem::write_geo(geo.string(), edited);
  CHECK(centres() == first);  // regenerated: the spec's own packing, bitwise
  CHECK(dem::read_geo(geo.string()).centre[3] != edited.centre[3]);
}
