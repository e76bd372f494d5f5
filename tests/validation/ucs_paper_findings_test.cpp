// The paper's findings on a small random discrete element analysis (1,500 particles, 16
// realizations plus the uniform sample), as the acceptance of the dem.ucs model: the uniform
// sample is stronger and stiffer than the mean realization, the COV of UCS and E is several times
// smaller than the field's, damage starts among weak particles, UCS rises with the strain at UCS,
// and no realization fails numerically. About a minute on 2 cores.

#include <doctest/doctest.h>

#include <fstream>

#include "tests/support.hpp"

using nlohmann::json;

TEST_CASE("dem.ucs: the paper's findings hold on a small random discrete element analysis") {
  json study = json::parse(std::ifstream(std::string(RDEA_SOURCE_DIR) + "/studies/quick.json"));
  const auto dir = rdea::test::fresh_dir("ucs-findings");
  study["model"]["particles"] = 1500;
  study["model"]["cache_dir"] = (dir / "cache").string();
  study["sampler"]["samples"] = 16;
  study["sweep"]["parameters"]["/sampler/samples"] = {16, 1};
  study["output"] = {{"dir", (dir / "out").string()}, {"figures", false}};
  rdea::test::write_text(dir / "study.json", study.dump());
  const auto run = rdea::test::run_rdea("run '" + (dir / "study.json").string() + "'");
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  // The sweep's table has every output of any point; the uniform sample (point 1) has no
  // damage-zone Beta fit, so its row shows "-" (reading that missing entry once crashed the table).
  const auto header = run.output.find("(damage_zone_beta_a, 1)");
  REQUIRE(header != std::string::npos);
  const auto row1 = run.output.find("\n1 ", run.output.find("\n0 ", header));
  REQUIRE(row1 != std::string::npos);
  const std::string line = run.output.substr(row1 + 1, run.output.find('\n', row1 + 1) - row1 - 1);
  INFO(line);
  CHECK(line.find("            -            -          -") != std::string::npos);
  const json random = json::parse(rdea::test::read_text(dir / "out/point_000/summary.json"));
  const json uniform = json::parse(rdea::test::read_text(dir / "out/point_001/summary.json"));
  const auto& r = random["outputs"];
  const auto& u = uniform["outputs"];

  CHECK(random["n_failed"] == 0);
  CHECK(uniform["n_failed"] == 0);
  CHECK(random["n_done"] == 16);
  // The uniform sample of traditional DEM overestimates strength and stiffness.
  CHECK(u["ucs"]["mean"].get<double>() > r["ucs"]["mean"].get<double>());
  CHECK(u["young_modulus"]["mean"].get<double>() > r["young_modulus"]["mean"].get<double>());
  // Averaging: bulk COVs are several times smaller than the field's 0.3.
  CHECK(r["ucs"]["cov"].get<double>() < 0.3 / 2);
  CHECK(r["young_modulus"]["cov"].get<double>() < 0.3 / 3);
  // Damage starts among weak particles: their share of the dispersed particles at onset exceeds
  // their share of all particles.
  CHECK(r["weak_share_onset"]["mean"].get<double>() > r["weak_share_all"]["mean"].get<double>());
  // The final damage zone lies in the weak region: its mean α is below the field's mean 1.
  CHECK(r["damage_zone_alpha_mean"]["mean"].get<double>() < 1.0);
  // UCS rises with the strain at UCS (the slope's 95 % interval excludes zero).
  const auto& fit = random["relations"]["regression_ucs_on_strain_at_ucs"];
  CHECK(fit["slope"]["ci"][0].get<double>() > 0.0);
  // Numerically sound: the energy balance closes to well under 1 % in every realization.
  CHECK(r["energy_residual"]["max"].get<double>() < 1e-2);
}
