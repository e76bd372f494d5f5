// The flat joint in every lab test (issue 39 item 3): dem.tension, dem.brazilian, dem.triaxial and
// dem.point_load take bond_model flat_joint with the fj_ keys, run a small specimen to failure
// with a closed energy balance, and respond as the law says: direct tension follows the elements'
// tensile strength c/tanφ in proportion (elastic-brittle: every force scales with it), and
// confinement strengthens the specimen beyond its UCS.
#include <doctest/doctest.h>

#include <string>

#include "tests/study_support.hpp"
#include "tests/support.hpp"

using nlohmann::json;
using namespace rdea;

namespace {

/// 600 spheres at porosity 0.45 (the lab tests' small specimens), flat joints with the PFC
/// example's c/σ_t = 5 (c 50 MPa, tanφ 5: element σ_t 10 MPa).
json fj_model(const std::string& type, const std::filesystem::path& dir) {
  return {{"type", type},          {"particles", 600},    {"porosity", 0.45}, {"strain_rate", 4.0},
          {"bond_model", "flat_joint"}, {"bond_strength", 50e6}, {"tan_phi", 5.0},
          {"cache_dir", (dir / "cache").string()}};
}

double run_output(const json& model, const std::filesystem::path& out, const std::string& output) {
  REQUIRE(test::run_quietly(test::model_study("fj_lab", model, out)).n_done == 1);
  CHECK(test::result_value(out, "/outputs/energy_residual") < 0.05);
  return test::result_value(out, "/outputs/" + output);
}

}  // namespace

TEST_CASE("flat joint in dem.tension: the tensile strength follows the elements' σ_t = c/tanφ in proportion") {
  // Halving tanφ doubles every element's tensile strength and leaves the stiffness alone; the
  // elements break in tension (the direct pull), so the whole response up to the peak scales by 2
  // but for the dynamics of the break (a 1 % effect at this rate) and the shear breaks' share.
  const auto dir = test::fresh_dir("fj-tension");
  json weak = fj_model("dem.tension", dir), strong = weak;
  strong["tan_phi"] = 2.5;
  const double s1 = run_output(weak, dir / "weak", "tensile_strength");
  const double s2 = run_output(strong, dir / "strong", "tensile_strength");
  CAPTURE(s1);
  CAPTURE(s2);
  CHECK(s2 / s1 == doctest::Approx(2.0).epsilon(0.03));
  CHECK(s1 < 10e6);  // a specimen is weaker than its elements: not all are across the break
}

TEST_CASE("flat joint in dem.triaxial, dem.brazilian and dem.point_load: each runs to failure, and confinement strengthens") {
  const auto dir = test::fresh_dir("fj-lab");
  const double ucs = run_output(fj_model("dem.ucs", dir), dir / "ucs", "ucs");
  json triaxial = fj_model("dem.triaxial", dir);
  triaxial["confining_stress"] = 2e6;
  const double peak = run_output(triaxial, dir / "triaxial", "peak_stress");
  CAPTURE(ucs);
  CAPTURE(peak);
  // Mohr–Coulomb: σ₁ = UCS + σ₃ tan²(45° + φ/2) > UCS + σ₃ for any φ > 0 (a frictional material).
  CHECK(peak > ucs + 2e6);
  json brazilian = fj_model("dem.brazilian", dir);
  brazilian["min_diameters_across"] = 6.0;  // the 600-sphere disc (docs/theory.md "Brazilian test")
  CHECK(run_output(brazilian, dir / "brazilian", "tensile_strength") > 0.0);
  CHECK(run_output(fj_model("dem.point_load", dir), dir / "point_load", "peak_force") > 0.0);
}
