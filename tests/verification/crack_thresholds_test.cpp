// Crack thresholds (dem/models/crack_thresholds.hpp) on synthetic curves with analytic answers, the
// strain gauges on the specimen (dem/models/strain_gauges.hpp) against the specimen's own bulk
// strain and against the triaxial walls, and the outputs of dem.ucs.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "dem/experiment.hpp"
#include "dem/models/crack_thresholds.hpp"
#include "dem/models/strain_gauges.hpp"
#include "dem/models/triaxial_recorder.hpp"
#include "dem/packing.hpp"
#include "dem/platen_loading.hpp"
#include "dem/platens.hpp"
#include "dem/side_walls.hpp"
#include "dem/specimen.hpp"
#include "dem/triaxial_loading.hpp"
#include "tests/dem_support.hpp"
#include "tests/study_support.hpp"
#include "tests/support.hpp"
#include "uq/store/hdf5_file.hpp"

using namespace rdea;
using dem::Vec3;
using nlohmann::json;

namespace {

// |a - b| <= tol |b| (doctest's Approx adds 1 to its scale: useless for strains and ratios).
bool within(double a, double b, double tol) { return std::abs(a - b) <= tol * std::abs(b); }

// A synthetic test (docs/theory.md "Crack thresholds"): σ = E ε_a up to the peak σ_p at ε_p,
// lateral strain −ν σ/E − A x³ with x = (σ − σ₀)/σ_p past σ₀ (a dilatant crack term), on the grid
// ε_k = k step; the axial strain stays elastic. Then ε_cv = −2 A x³, and ε_v = (1 − 2ν) σ/E − 2 A x³
// is largest where (1 − 2ν)/E = 6 A x² / σ_p.
// The onset lies on grid point 77 (0.545 sigma_p), so a departure that is linear from it is
// interpolated exactly.
struct ThresholdCurves {
  double E = 1.7e9, nu = 0.15, peak = 12e6, A = 8e-3, step = 5e-5, onset = E * 77.0 * step;
  std::vector<double> stress, lateral;
  double x(double s) const { return s > onset ? (s - onset) / peak : 0.0; }
  ThresholdCurves() {
    const double ep = peak / E;
    for (int k = 0; static_cast<double>(k) * step <= ep + 1e-15; ++k) {
      const double s = E * static_cast<double>(k) * step;
      stress.push_back(s);
      lateral.push_back(-nu * s / E - A * std::pow(x(s), 3));
    }
  }
  [[nodiscard]] double peak_strain() const { return static_cast<double>(stress.size() - 1) * step; }
  [[nodiscard]] double top() const { return stress.back(); }
};

}  // namespace

TEST_CASE("crack thresholds: a linear-elastic branch and a cubic dilatant term give the analytic sigma_cd, sigma_ci and nu") {
  const ThresholdCurves c;
  const dem::ModulusRule rule;  // 10-50 % of the peak: all below the onset at 55 %
  const double top = c.top(), ep = c.peak_strain();
  const double E = dem::fit_modulus(c.stress, c.step, top, ep, rule);
  CHECK(within(E, c.E, 1e-12));
  const auto nu = dem::poisson_ratio_fit(c.stress, c.lateral, c.step, top, ep, rule);
  REQUIRE(nu);
  CHECK(within(*nu, c.nu, 1e-10));  // the fit points are exactly linear

  const auto vol = dem::volumetric_strain(c.lateral, c.step);
  const auto cv = dem::crack_volumetric_strain(vol, c.stress, E, *nu);
  for (std::size_t k = 0; k < cv.size(); ++k) {
    // rounding of strains ~1e-3: 1e-15 absolute stated
    CHECK(std::abs(cv[k] + 2 * c.A * std::pow(c.x(c.stress[k]), 3)) <= 1e-15);
  }
  // sigma_cd: d eps_v / d sigma = 0 at x = sqrt((1 - 2 nu) sigma_p / (6 A E)). On the grid the
  // largest eps_v is the grid point next to it: within one grid step of stress, E step.
  const std::size_t kp = dem::peak_index(c.stress.size(), c.step, ep);
  const dem::CrackDamage cd = dem::crack_damage(vol, c.stress, kp, top);
  const double cd_exact = c.onset + c.peak * std::sqrt((1 - 2 * c.nu) * c.peak / (6 * c.A * c.E));
  CHECK(cd.reversal);
  CHECK(std::abs(cd.stress - cd_exact) <= c.E * c.step);

  // CVS: the scatter of the fit points is rounding only, so delta is the floor 1e-12 and eps_cv
  // crosses it at x = (1e-12 / 2A)^(1/3) (4.8 kPa past the onset). The crossing is interpolated
  // linearly between grid points, which a cubic from zero bends: within one grid step E step.
  const auto ci_cvs = dem::crack_initiation_cvs(cv, c.stress, c.step, top, ep, rule, cd.index);
  REQUIRE(ci_cvs);
  const double cvs_exact = c.onset + c.peak * std::cbrt(dem::kStrainFloor / (2 * c.A));
  CHECK(std::abs(*ci_cvs - cvs_exact) <= c.E * c.step);
  CHECK(*ci_cvs >= c.onset);

  // LSR: reference line from the origin to the sigma_cd point; the difference is largest where the
  // lateral expansion's slope equals the line's: 3 A x^2 / sigma_p = A x_cd^3 / sigma_cd, i.e.
  // x = sqrt(x_cd^3 sigma_p / (3 sigma_cd)). The parabola's vertex through three grid points of a
  // smooth maximum is within a small fraction of a grid step of it (the cubic's third derivative):
  // 0.1 E step stated, one grid step would be the unrefined argmax.
  const auto ci_lsr = dem::crack_initiation_lsr(c.lateral, c.stress, cd.index);
  REQUIRE(ci_lsr);
  const double xcd = c.x(c.stress[cd.index]);
  const double lsr_exact = c.onset + c.peak * std::sqrt(xcd * xcd * xcd * c.peak / (3 * c.stress[cd.index]));
  CHECK(std::abs(*ci_lsr - lsr_exact) <= 0.1 * c.E * c.step);
  CHECK(*ci_cvs < cd.stress);
  CHECK(*ci_lsr < cd.stress);
}

TEST_CASE("crack thresholds: a kink is found where it is, a compactive departure counts, and no departure is none") {
  ThresholdCurves c;
  const dem::ModulusRule rule;
  // Lateral expansion with a kink at the onset: slope nu/E below, 3 nu/E above. The LSR difference
  // is largest exactly at the kink (the reference line's slope lies between the two), and the
  // parabola through the kink point and its neighbours keeps the vertex within one grid step.
  for (std::size_t k = 0; k < c.stress.size(); ++k) {
    const double s = c.stress[k];
    c.lateral[k] = -c.nu * s / c.E - 2 * c.nu * std::max(0.0, s - c.onset) / c.E;
  }
  const std::size_t kp = c.stress.size() - 1;
  const auto lsr = dem::crack_initiation_lsr(c.lateral, c.stress, kp);
  REQUIRE(lsr);
  CHECK(std::abs(*lsr - c.onset) <= c.E * c.step);

  // A compactive departure (axial compliance: eps_cv rises past the onset) counts as well.
  std::vector<double> cv(c.stress.size());
  for (std::size_t k = 0; k < cv.size(); ++k) cv[k] = 1e-4 * std::max(0.0, c.stress[k] - c.onset) / c.peak;
  const auto up = dem::crack_initiation_cvs(cv, c.stress, c.step, c.top(), c.peak_strain(), rule, kp);
  REQUIRE(up);
  // linear from the onset's grid point: crosses the floor 1e-12 at 1e-8 sigma_p past it, which the
  // linear interpolation finds to rounding (1e-12 relative stated)
  CHECK(within(*up, c.onset + 1e-8 * c.peak, 1e-12));

  // A linear curve has no threshold: eps_v rises to the peak, no departure, no lateral excess.
  std::vector<double> lin(c.stress.size());
  for (std::size_t k = 0; k < lin.size(); ++k) lin[k] = -c.nu * c.stress[k] / c.E;
  const auto vol = dem::volumetric_strain(lin, c.step);
  const dem::CrackDamage cd = dem::crack_damage(vol, c.stress, kp, c.top());
  CHECK_FALSE(cd.reversal);
  CHECK(cd.stress == c.top());
  const auto flat = dem::crack_volumetric_strain(vol, c.stress, c.E, c.nu);
  CHECK_FALSE(dem::crack_initiation_cvs(flat, c.stress, c.step, c.top(), c.peak_strain(), rule, kp));
  CHECK_FALSE(dem::crack_initiation_lsr(lin, c.stress, kp));
}

TEST_CASE("crack counts by mode: cumulative on the grid, summing to the breaks logged at each point") {
  const std::vector<double> mode{3, 2, 3, 0, 1, 1, 2};
  const std::vector<std::size_t> marks{0, 0, 2, 3, 7};
  const auto n = dem::crack_counts(mode, marks);
  CHECK(n[0] == std::vector<double>{0, 0, 0, 0, 1});
  CHECK(n[1] == std::vector<double>{0, 0, 0, 0, 2});
  CHECK(n[2] == std::vector<double>{0, 0, 1, 1, 2});
  CHECK(n[3] == std::vector<double>{0, 0, 1, 2, 2});
  CHECK(within(dem::stress_at({0.0, 10.0, 30.0}, 0.5, 0.75), 20.0, 1e-15));
}

TEST_CASE("pre-peak cracks: those up to the peak's strain, tension and bending counted as tensile") {
  // Six breaks, the peak at strain 2e-3: the first four are pre-peak (2e-3 itself included), of
  // which modes 0 and 2 are tensile (2 of 4); the two after the peak do not count.
  const std::vector<double> mode{0, 1, 2, 3, 0, 0};
  const std::vector<double> at{1e-3, 1.5e-3, 2e-3, 2e-3, 2.5e-3, 3e-3};
  const auto pre = dem::prepeak_cracks(mode, at, 2e-3);
  CHECK(pre.count == 4.0);
  CHECK(pre.tensile_share == 0.5);
  const auto none = dem::prepeak_cracks(mode, at, 5e-4);
  CHECK(none.count == 0.0);
  CHECK(none.tensile_share == 0.0);
}

TEST_CASE("strain gauges: on an elastic bonded specimen they read the lateral strain of its own particles") {
  // 1,200 bonded spheres without contacts (a linear elastic network), pressed to 5e-4 between the
  // platens. The expected lateral strain is the specimen's own: the least-squares slope of every
  // particle's displacement u_x against x (and u_y against y) in the gauge zone, the volume average
  // of its strain. The gauges see only the outer particles of each face; they must agree within
  // 5 %.
  dem::PackingSpec spec;
  spec.particles = 1200;
  spec.porosity = 0.42;
  const dem::Packing packing = dem::generate_packing(spec);
  dem::SceneOptions scene;
  scene.contacts.enabled = false;
  scene.platens.enabled = true;
  const dem::Material mat{test::kDensity, test::kYoung, 1e12, test::kFriction, {}};
  dem::Simulation sim = dem::make_specimen(packing, mat, {}, scene, 1, std::nullopt, 0.5);
  const dem::GaugeSpec gspec;
  const dem::GaugeLayout layout(packing.centre, packing.radius, gspec);
  CHECK(layout.smallest_set() >= 5);
  const dem::StrainGauges gauges(layout, sim.particles().x);
  dem::PlatenLoadingSpec load;
  load.strain_rate = 2.0;
  dem::PlatenLoading loading(sim, load, mat.density);
  struct UntilStrain final : dem::Recorder {
    bool observe(const dem::Simulation& s) override { return s.boundary<dem::Platens>().state().strain() >= 5e-4; }
  } until;
  dem::run_test(sim, loading, until, 10'000'000, "strain 5e-4");
  CHECK(sim.bonds().n_broken == 0);
  const double axial = sim.boundary<dem::Platens>().state().strain();
  const double gauge = gauges.lateral(sim.particles().x);

  double zlo = 1e300, zhi = -1e300;
  for (std::size_t i = 0; i < packing.centre.size(); ++i) {
    zlo = std::min(zlo, packing.centre[i].z() - packing.radius[i]);
    zhi = std::max(zhi, packing.centre[i].z() + packing.radius[i]);
  }
  double bulk = 0.0;
  for (int a = 0; a < 2; ++a) {
    double sx = 0, su = 0, sxx = 0, sxu = 0, m = 0;
    for (std::size_t i = 0; i < packing.centre.size(); ++i) {
      const double z = (packing.centre[i].z() - zlo) / (zhi - zlo);
      if (z < gspec.zone_lower || z >= gspec.zone_upper) continue;
      const double x = packing.centre[i][a], u = sim.particles().x[i][a] - x;
      sx += x, su += u, sxx += x * x, sxu += x * u, m += 1;
    }
    bulk += -0.5 * (m * sxu - sx * su) / (m * sxx - sx * sx);
  }
  CAPTURE(axial);
  CAPTURE(gauge);
  CAPTURE(bulk);
  CHECK(bulk < 0.0);  // expansion
  CHECK(within(gauge, bulk, 0.05));

  // The same specimen between servo walls at sigma_3 = 0.3 MPa, pressed 5e-4 further: a linear
  // network superposes, so the gauges read the unconfined gauges' nu (5 %). Secant values from the
  // start of each stage: the network is linear, so secant = tangent. The walls read ~10 % less
  // (docs/theory.md "Strain gauges": a rigid particle's rim does not strain), and are not checked.
  dem::SceneOptions boxed = scene;
  boxed.side_walls = true;
  dem::Simulation tri = dem::make_specimen(packing, mat, {}, boxed, 1, std::nullopt, 0.5);
  dem::TriaxialLoadingSpec tspec;
  tspec.confining_stress = 3e5;
  tspec.confining_time = tspec.confining_stress / (test::kYoung * 2.0);
  tspec.axial = load;
  dem::TriaxialLoading tload(tri, tspec, mat.density);
  dem::TriaxialRecorder rec(tload, tri.particles().alpha, tri.bonds().size(), {3e5, 5e-5, 0.0, 0.0, 5e-4});
  rec.attach_gauges(layout);
  dem::run_test(tri, tload, rec, 10'000'000, "axial strain 5e-4");
  REQUIRE(rec.gauges() != nullptr);
  const double e_a = static_cast<double>(rec.lateral().size() - 1) * 5e-5;
  const double nu_ucs = -gauge / axial, nu_walls = -rec.lateral().back() / e_a, nu_gauges = -rec.gauges()->lateral().back() / e_a;
  CHECK(within(nu_gauges, nu_ucs, 0.05));
  MESSAGE("linear network: lateral strain at axial ", axial, ": gauges ", gauge, ", bulk fit ", bulk, "; nu unconfined ",
          nu_ucs, ", at 0.3 MPa walls ", nu_walls, " gauges ", nu_gauges);
}

namespace {

// dem.ucs or dem.triaxial on an elastic specimen: bonds that cannot break, loaded to 1e-3 on a
// grid of 2e-5 (E and nu are fitted to the 10-50 % of the last stress, about 20 points).
json elastic_model(const std::string& type, const std::filesystem::path& dir, std::optional<double> s3 = std::nullopt) {
  json m = {{"type", type}, {"particles", 1000}, {"bond_strength", 1e12}, {"max_strain", 1e-3}, {"strain_step", 2e-5},
            {"stop_fraction", 0}, {"strain_rate", 2.0}, {"cache_dir", (dir / "cache").string()}};
  if (type == "dem.ucs") m["modulus_strain"] = 5e-4;
  if (s3) m["confining_stress"] = *s3;
  return m;
}

std::vector<double> threshold_series(const std::filesystem::path& dir, const std::string& name) {
  const uq::Hdf5File h(dir / "results.h5", uq::Hdf5File::Mode::read_only);
  auto v = h.read_doubles("/series/" + name + "/values");
  v.resize(static_cast<std::size_t>(h.read_doubles("/series/" + name + "/length")[0]));
  return v;
}

}  // namespace

TEST_CASE("strain gauges: an elastic specimen's gauge nu is the triaxial test's, in a free box and between walls at sigma_3") {
  const auto dir = test::fresh_dir("gauge-elastic");
  const auto run = [&](const std::string& name, const json& model) {
    REQUIRE(test::run_quietly(test::model_study(name, model, dir / name)).n_done == 1);
    return [&, name](const std::string& path) { return test::result_value(dir / name, path); };
  };
  const auto ucs = run("ucs", elastic_model("dem.ucs", dir));
  const auto free = run("free", elastic_model("dem.triaxial", dir, 0.0));
  const auto held = run("held", elastic_model("dem.triaxial", dir, 3e5));
  CHECK(ucs("/outputs/damage_ratio") == 0.0);
  CHECK(held("/outputs/damage_ratio") == 0.0);
  const double nu = ucs("/outputs/poisson_ratio");
  CHECK(nu > 0.05);
  CHECK(nu < 0.35);
  // At sigma_3 = 0 the walls only follow: the same specimen, packing, material and loading as
  // dem.ucs, so the same gauge reading (the walls' touches are the only difference; 1 % stated).
  CHECK(within(free("/outputs/gauge_poisson_ratio"), nu, 0.01));
  // At sigma_3 = 0.3 MPa (2.5 % of the UCS) the walls hold the faces and measure the specimen's
  // width: the gauges on the specimen agree with them within 5 %.
  CHECK(within(held("/outputs/gauge_poisson_ratio"), held("/outputs/poisson_ratio"), 0.05));
  MESSAGE("elastic nu: dem.ucs gauges ", nu, ", dem.triaxial sigma_3 = 0 gauges ", free("/outputs/gauge_poisson_ratio"),
          ", sigma_3 = 0.3 MPa gauges ", held("/outputs/gauge_poisson_ratio"), " walls ", held("/outputs/poisson_ratio"));
}

TEST_CASE("dem.ucs crack thresholds: finite, ordered sigma_ci <= sigma_cd <= UCS, cracks by mode sum to the damage") {
  const auto dir = test::fresh_dir("gauge-ucs");
  json s = test::model_study("thresholds",
                             {{"type", "dem.ucs"}, {"particles", 600}, {"porosity", 0.45}, {"strain_rate", 4.0},
                              {"alpha_field", "alpha"}, {"store_alpha", false}, {"cache_dir", (dir / "cache").string()}},
                             dir / "out");
  s["fields"] = {{"alpha", {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.005}}},
                            {"marginal", {{"type", "beta"}, {"a", 1.86}, {"b", 3.78}, {"mean", 1.0}, {"cov", 0.3}}}}}};
  REQUIRE(test::run_quietly(s).n_done == 1);
  const auto out = [&](const std::string& name) { return test::result_value(dir / "out", "/outputs/" + name); };
  const double ucs = out("ucs");
  for (const char* name : {"poisson_ratio", "sigma_ci_cvs", "sigma_ci_lsr", "sigma_cd", "first_break_stress",
                           "sigma_ci_cvs_ratio", "sigma_ci_lsr_ratio", "sigma_cd_ratio", "first_break_ratio"}) {
    CAPTURE(name);
    CHECK(std::isfinite(out(name)));
    CHECK(out(name) > 0.0);
  }
  // sigma_ci is searched below sigma_cd's grid point (the LSR vertex within its neighbours), sigma_cd
  // is a grid stress up to the peak: the order holds to the grid's interpolation, exactly here.
  CHECK(out("sigma_ci_cvs") <= out("sigma_cd"));
  CHECK(out("sigma_ci_lsr") <= out("sigma_cd"));
  CHECK(out("sigma_cd") <= ucs);
  CHECK(out("first_break_stress") <= ucs);
  CHECK(within(out("sigma_cd_ratio"), out("sigma_cd") / ucs, 1e-14));
  CHECK(out("poisson_ratio") > 0.0);
  CHECK(out("poisson_ratio") < 0.5);

  const auto stress = threshold_series(dir / "out", "stress");
  const auto lateral = threshold_series(dir / "out", "lateral_strain");
  const auto vol = threshold_series(dir / "out", "volumetric_strain");
  const auto damage = threshold_series(dir / "out", "damage");
  REQUIRE(lateral.size() == stress.size());
  REQUIRE(vol.size() == stress.size());
  const double step = 5e-5, bonds = test::result_value(dir / "out", "/diagnostics/bonds");
  std::array<std::vector<double>, 4> cracks;
  const char* modes[] = {"cracks_tension", "cracks_shear", "cracks_bending", "cracks_twisting"};
  for (int m = 0; m < 4; ++m) cracks[static_cast<std::size_t>(m)] = threshold_series(dir / "out", modes[m]);
  for (std::size_t k = 0; k < stress.size(); ++k) {
    CHECK(std::abs(vol[k] - (static_cast<double>(k) * step + 2 * lateral[k])) <= 1e-15);  // rounding of strains ~1e-3
    const double sum = cracks[0][k] + cracks[1][k] + cracks[2][k] + cracks[3][k];
    CHECK(sum == std::round(damage[k] * bonds));  // the same breaks, counted at the same step
  }
  CHECK(cracks[0].back() + cracks[1].back() + cracks[2].back() + cracks[3].back() ==
        static_cast<double>(threshold_series(dir / "out", "break_mode").size()));
  CHECK(lateral[stress.size() / 2] < 0.0);  // the specimen expands
  // The pre-peak counts, rebuilt from the break log's own series.
  const auto at = threshold_series(dir / "out", "break_strain"), mode = threshold_series(dir / "out", "break_mode");
  const double peak_strain = out("strain_at_ucs");
  double pre = 0.0, tensile = 0.0;
  for (std::size_t k = 0; k < at.size(); ++k) {
    if (at[k] > peak_strain) continue;
    pre += 1.0;
    tensile += (mode[k] == 0.0 || mode[k] == 2.0) ? 1.0 : 0.0;
  }
  REQUIRE(pre > 0.0);
  CHECK(out("prepeak_cracks") == pre);
  CHECK(within(out("prepeak_tensile_share"), tensile / pre, 1e-14));
}

TEST_CASE("strain gauges: a band without particles on a face, or a zone out of order, names its JSON path") {
  const auto dir = test::fresh_dir("gauge-bad");
  json m = {{"type", "dem.ucs"}, {"particles", 300}, {"porosity", 0.45}, {"gauge_bands", 20}, {"gauge_zone", {0.45, 0.55}},
            {"cache_dir", (dir / "cache").string()}};
  CHECK_THROWS_WITH_AS(uq::build_study(test::model_study("bad", m, dir / "bad"), test::app_registry()),
                       doctest::Contains("/model/gauge_bands"), std::exception);
  m["gauge_bands"] = 3;
  m["gauge_zone"] = {0.7, 0.3};
  CHECK_THROWS_WITH_AS(uq::build_study(test::model_study("bad", m, dir / "bad"), test::app_registry()),
                       doctest::Contains("/model/gauge_zone"), std::exception);
}

TEST_CASE("crack thresholds: the LSR maximum must exceed 3 x the lateral strain's scatter on the linear part") {
  ThresholdCurves c;
  const dem::ModulusRule rule;
  // A straight lateral curve with a ripple of +-a on alternate points: the least-squares line of an
  // alternating ripple on evenly spaced points is within O(1/m) of the mean line, so the rms residual
  // is a to within a few % over ~60 fit points; the LSR difference peaks at ~2a, below 3 x a.
  const double a = 1e-6;
  for (std::size_t k = 0; k < c.stress.size(); ++k) c.lateral[k] = -c.nu * c.stress[k] / c.E + (k % 2 == 0 ? a : -a);
  const double s = dem::linear_scatter(c.lateral, c.stress, c.step, c.top(), c.peak_strain(), rule);
  CHECK(within(s, a, 0.05));
  const std::size_t kp = c.stress.size() - 1;
  CHECK_FALSE(dem::crack_initiation_lsr(c.lateral, c.stress, kp, 3 * s));
  CHECK(dem::crack_initiation_lsr(c.lateral, c.stress, kp, 0.0));  // without the tolerance the ripple counts
}
