#include <doctest/doctest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "uq/core/display_units.hpp"
#include "uq/store/hdf5_file.hpp"
#include "tests/support.hpp"
#include "uq/store/journal.hpp"

using rdea::test::run_rdea;
using rdea::test::run_rdea_in;

TEST_CASE("cli: --version, --help and a missing subcommand") {
  const auto version = run_rdea("--version");
  CHECK(version.exit_code == 0);
  CHECK(version.output.find("rdea 0.") == 0);
  const auto help = run_rdea("run --help");
  CHECK(help.exit_code == 0);
  CHECK(help.output.find("--resume") != std::string::npos);
  CHECK(run_rdea("").exit_code == 2);
  CHECK(run_rdea("frobnicate").exit_code == 2);
}

TEST_CASE("cli: list shows every kind with one-line docs — describe shows parameters and outputs") {
  const auto list = run_rdea("list");
  CHECK(list.exit_code == 0);
  CHECK(list.output.find("analytic.linear") != std::string::npos);
  CHECK(list.output.find("mc") != std::string::npos);
  const auto model = run_rdea("describe analytic.linear");
  CHECK(model.exit_code == 0);
  CHECK(model.output.find("coefficients (object of numbers") != std::string::npos);
  CHECK(model.output.find("Outputs:") != std::string::npos);
  const auto typo = run_rdea("describe analytic.linaer");
  CHECK(typo.exit_code == 2);
  CHECK(typo.output.find("did you mean 'analytic.linear'?") != std::string::npos);
  const auto study = run_rdea("describe study");
  CHECK(study.output.find("checkpoint_s") != std::string::npos);
}

TEST_CASE("cli: validate of a sweep that sets the sample count per point prints each point's count") {
  // studies/paper.json sweeps /sampler/samples (500 and the uniform sample's 1): validate used to
  // print the base study's count for every point.
  const auto dir = rdea::test::fresh_dir("cli-validate-sweep");
  auto study = rdea::test::linear_study(7, dir / "out");
  study["sweep"] = {{"design", "zip"}, {"parameters", {{"/sampler/samples", {3, 1}}, {"/model/intercept", {0.0, 1.0}}}}};
  rdea::test::write_text(dir / "study.json", study.dump());
  const auto mixed = run_rdea("validate '" + (dir / "study.json").string() + "'");
  CAPTURE(mixed.output);
  CHECK(mixed.exit_code == 0);
  CHECK(mixed.output.find("samples per point 3, 1 (4 in all)") != std::string::npos);
  study["sweep"]["parameters"].erase("/sampler/samples");
  rdea::test::write_text(dir / "study.json", study.dump());
  const auto same = run_rdea("validate '" + (dir / "study.json").string() + "'");
  CHECK(same.output.find("each 7 samples") != std::string::npos);
}

TEST_CASE("cli: /execution/threads and --threads, the old names of samples_at_once, still read, and both names is an error") {
  const auto dir = rdea::test::fresh_dir("cli-old-threads");
  auto study = rdea::test::linear_study(10, dir / "out");
  study["execution"] = {{"threads", 3}};
  rdea::test::write_text(dir / "old.json", study.dump());
  const auto old = run_rdea("run '" + (dir / "old.json").string() + "' --progress none");
  CAPTURE(old.output);
  CHECK(old.exit_code == 0);
  CHECK(old.output.find("warning: /execution/threads: the old name of /execution/samples_at_once") != std::string::npos);
  const auto summary = nlohmann::json::parse(rdea::test::read_text(dir / "out/summary.json"));
  CHECK(summary["execution"]["samples_at_once"] == 3);

  // --samples-at-once replaces the file's value under either name.
  const auto flag_over_old = run_rdea("run '" + (dir / "old.json").string() + "' --out '" + (dir / "over").string() +
                                      "' --samples-at-once 2 --progress none");
  CHECK(flag_over_old.exit_code == 0);
  CHECK(nlohmann::json::parse(rdea::test::read_text(dir / "over/summary.json"))["execution"]["samples_at_once"] == 2);

  study["execution"] = {{"threads", 3}, {"samples_at_once", 2}};
  rdea::test::write_text(dir / "both.json", study.dump());
  const auto both = run_rdea("validate '" + (dir / "both.json").string() + "'");
  CHECK(both.exit_code == 2);
  CHECK(both.output.find("/execution/threads: is the old name of /execution/samples_at_once") != std::string::npos);

  study["execution"] = nlohmann::json::object();
  rdea::test::write_text(dir / "new.json", study.dump());
  const auto flag = run_rdea("run '" + (dir / "new.json").string() + "' --out '" + (dir / "flag").string() +
                             "' --samples-at-once 2 --progress none");
  CHECK(flag.exit_code == 0);
  CHECK(flag.output.find("warning") == std::string::npos);
  const auto flagged = nlohmann::json::parse(rdea::test::read_text(dir / "flag/summary.json"));
  CHECK(flagged["execution"]["samples_at_once"] == 2);
}

TEST_CASE("cli: validate accepts a good study and run writes results, summary and exit 0") {
  const auto dir = rdea::test::fresh_dir("cli-run");
  rdea::test::write_text(dir / "study.json", rdea::test::linear_study(50, dir / "out").dump());
  const auto validate = run_rdea("validate '" + (dir / "study.json").string() + "'");
  CHECK(validate.exit_code == 0);
  CHECK(validate.output.find("ok") != std::string::npos);
  const auto result = run_rdea("run '" + (dir / "study.json").string() + "' --threads 2 --progress lines");
  CAPTURE(result.output);
  CHECK(result.exit_code == 0);
  CHECK(result.output.find("50 done, 0 failed") != std::string::npos);
  const auto summary = nlohmann::json::parse(rdea::test::read_text(dir / "out/summary.json"));
  CHECK(summary["n_samples"] == 50);
  CHECK(summary["outputs"]["y"].contains("percentiles"));
  CHECK(std::filesystem::exists(dir / "out/results.h5"));
}

TEST_CASE("cli: a study whose every sample fails exits 3 and says why") {
  const auto dir = rdea::test::fresh_dir("cli-all-fail");
  auto study = rdea::test::linear_study(10, dir / "out");
  study["model"]["fail_above"] = -1e9;
  rdea::test::write_text(dir / "study.json", study.dump());
  const auto result = run_rdea("run '" + (dir / "study.json").string() + "' --progress none");
  CHECK(result.exit_code == 3);
  CHECK(result.output.find("exceeds fail_above") != std::string::npos);
}

TEST_CASE("cli: --retry-failed reruns the failed samples with --resume and is refused without it") {
  const auto dir = rdea::test::fresh_dir("cli-retry-failed");
  auto study = rdea::test::linear_study(10, dir / "out");
  study["model"]["fail_above"] = -1e9;
  rdea::test::write_text(dir / "study.json", study.dump());
  const std::string cmd = "run '" + (dir / "study.json").string() + "' --progress none";
  CHECK(run_rdea(cmd).exit_code == 3);
  const auto alone = run_rdea(cmd + " --retry-failed");
  CHECK(alone.exit_code == 2);
  CHECK(alone.output.find("--retry-failed needs --resume") != std::string::npos);
  const auto retried = run_rdea(cmd + " --resume --retry-failed");
  CHECK(retried.exit_code == 3);  // they fail again, every one of them re-run
  const auto journal = rdea::uq::Journal::read(dir / "out" / "journal.jsonl");
  for (const auto& r : journal.records) CHECK(r.evaluations == 2U);
}

TEST_CASE("cli: the summary table's columns stay aligned for long output names") {
  const auto dir = rdea::test::fresh_dir("cli-table");
  const nlohmann::json study = {
      {"name", "table"},
      {"seed", 1},
      {"sampler", {{"type", "mc"}, {"samples", 5}}},
      {"fields", {{"a_field_with_a_long_name", {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.01}}},
                                                {"marginal", {{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}}}}}}},
      {"model", {{"type", "fields.probe"}, {"lower", {0, 0, 0}}, {"upper", {0.01, 0, 0}}, {"n", {3, 1, 1}}, {"series", false}}},
      {"output", {{"dir", (dir / "out").string()}, {"figures", false}}}};
  rdea::test::write_text(dir / "study.json", study.dump());
  const auto result = run_rdea("run '" + (dir / "study.json").string() + "' --progress none");
  REQUIRE(result.exit_code == 0);
  // Every row of the table has its unit column where the header has "unit".
  std::istringstream in(result.output);
  std::string line, header;
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    if (line.rfind("output ", 0) == 0) header = line;
    if (!header.empty() && line.rfind("a_field_with_a_long_name_", 0) == 0) {
      ++rows;
      const std::size_t unit = header.find(" unit") + 1;
      CAPTURE(line);
      CHECK(line[unit - 1] == ' ');
      CHECK(line[unit] != ' ');  // the unit starts in the header's unit column
      CHECK(line.size() == header.size());
    }
  }
  CHECK(rows == 5);  // mean, std, min, max, first
}

TEST_CASE("cli: a second run into the same directory is refused with exit 2") {
  const auto dir = rdea::test::fresh_dir("cli-twice");
  rdea::test::write_text(dir / "study.json", rdea::test::linear_study(5, dir / "out").dump());
  CHECK(run_rdea("run '" + (dir / "study.json").string() + "' --progress none").exit_code == 0);
  const auto again = run_rdea("run '" + (dir / "study.json").string() + "' --progress none");
  CHECK(again.exit_code == 2);
  CHECK(again.output.find("--resume") != std::string::npos);
}

TEST_CASE("cli: report rewrites the figures of a finished study — a directory without results exits 2") {
  const auto dir = rdea::test::fresh_dir("cli-report");
  auto study = rdea::test::linear_study(20, dir / "out");
  study["output"]["figures"] = false;
  rdea::test::write_text(dir / "study.json", study.dump());
  REQUIRE(run_rdea("run '" + (dir / "study.json").string() + "' --progress none").exit_code == 0);
  CHECK_FALSE(std::filesystem::exists(dir / "out/figures"));
  const auto report = run_rdea("report '" + (dir / "out").string() + "'");
  CAPTURE(report.output);
  CHECK(report.exit_code == 0);
  if (std::filesystem::exists("/usr/bin/python3")) CHECK(std::filesystem::exists(dir / "out/figures/y_histogram.png"));
  const auto missing = run_rdea("report '" + (dir / "nothing").string() + "'");
  CHECK(missing.exit_code == 2);
  CHECK(missing.output.find("results.h5 not found") != std::string::npos);
}

TEST_CASE("cli: every study shipped in studies/ validates") {
  // Validation builds each model (dem.ucs makes or reads its packing, cached in the working
  // directory: a few seconds on a clean build tree, then reused). Shipped studies name other
  // files relative to the repository root (a calibration's /calibration/write), so they are
  // validated from a directory that sees the root's studies/ (a link) but keeps the cache apart.
  const std::filesystem::path root = std::filesystem::path(RDEA_TEST_TMP) / "shipped-studies";
  std::filesystem::create_directories(root);
  if (!std::filesystem::exists(root / "studies")) {
    std::filesystem::create_directory_symlink(std::filesystem::path(RDEA_SOURCE_DIR) / "studies", root / "studies");
  }
  std::size_t checked = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(std::filesystem::path(RDEA_SOURCE_DIR) / "studies")) {
    if (entry.path().extension() != ".json") continue;
    const auto result = run_rdea_in(root, "validate '" + entry.path().string() + "'");
    CAPTURE(entry.path().string());
    CAPTURE(result.output);
    CHECK(result.exit_code == 0);
    ++checked;
  }
  CHECK(checked >= 10);
}

TEST_CASE("cli: run --estimate predicts, keeps the estimate, and the next run compares") {
  const auto dir = rdea::test::fresh_dir("cli-estimate");
  rdea::test::write_text(dir / "study.json", rdea::test::linear_study(40, dir / "out").dump());
  const auto estimate = run_rdea("run '" + (dir / "study.json").string() + "' --estimate");
  CAPTURE(estimate.output);
  CHECK(estimate.exit_code == 0);
  CHECK(estimate.output.find("predicted:") != std::string::npos);
  CHECK(estimate.output.find("one full evaluation") != std::string::npos);
  CHECK(std::filesystem::exists(dir / "out/estimate.json"));
  CHECK(!std::filesystem::exists(dir / "out/results.h5"));  // nothing was run
  const auto run = run_rdea("run '" + (dir / "study.json").string() + "' --progress none");
  CAPTURE(run.output);
  CHECK(run.exit_code == 0);
  CHECK(run.output.find("estimate (rdea run --estimate): predicted") != std::string::npos);
  const auto summary = nlohmann::json::parse(rdea::test::read_text(dir / "out/summary.json"));
  CHECK(summary["estimate"]["samples_evaluated"] == 40);
  CHECK(summary["execution"]["parallelism"].get<std::string>().find("automatic") != std::string::npos);
}

TEST_CASE("tables print stresses in MPa, moduli in GPa and forces in kN (summary.json keeps SI)") {
  using rdea::uq::display_unit;
  CHECK(display_unit("Pa", 1.0183e7).unit == "MPa");
  CHECK(display_unit("Pa", 1.0183e7).scale == 1e6);
  CHECK(display_unit("Pa", 1.7318e9).unit == "GPa");
  CHECK(display_unit("Pa", 999.0).unit == "Pa");
  CHECK(display_unit("Pa", 2.5e3).unit == "kPa");
  CHECK(display_unit("N", 12575.0).unit == "kN");
  CHECK(display_unit("m", 0.0815).unit == "mm");
  CHECK(display_unit("s", 2e-7).unit == "ns");
  CHECK(display_unit("s", 2e-12).unit == "ns");  // below the smallest prefix: the smallest
  CHECK(display_unit("1", 0.0061).unit == "1");  // dimensionless (strains, ratios) as they are
  CHECK(display_unit("Pa", 0.0).unit == "Pa");
  CHECK(display_unit("Pa", std::numeric_limits<double>::infinity()).unit == "Pa");
}

TEST_CASE("rdea export --csv: samples.csv with units in the headers, and each curve in long form with its strain axis") {
  const auto dir = rdea::test::fresh_dir("export-csv");
  const nlohmann::json study{
      {"name", "export"},
      {"seed", 5},
      {"sampler", {{"type", "mc"}, {"samples", 2}}},
      {"model", {{"type", "dem.brazilian"}, {"particles", 600}, {"porosity", 0.45}, {"min_diameters_across", 6.0}, {"strain_rate", 2.0}, {"max_strain", 3e-4},
                 {"stop_fraction", 0.0}, {"strain_step", 1e-4}, {"cache_dir", (dir / "cache").string()}}},
      {"execution", {{"samples_at_once", 1}}},
      {"output", {{"dir", (dir / "out").string()}, {"figures", false}}}};
  rdea::test::write_text(dir / "study.json", study.dump());
  REQUIRE(rdea::test::run_rdea("run '" + (dir / "study.json").string() + "' --progress none").exit_code == 0);
  const auto result = rdea::test::run_rdea("export '" + (dir / "out").string() + "' --csv");
  CAPTURE(result.output);
  REQUIRE(result.exit_code == 0);
  const std::string samples = rdea::test::read_text(dir / "out" / "csv" / "samples.csv");
  CHECK(samples.rfind("index,status,seed,\"wall_time [s]\",", 0) == 0);
  CHECK(samples.find("\"tensile_strength [Pa]\"") != std::string::npos);
  CHECK(samples.find("\n0,done,") != std::string::npos);
  CHECK(samples.find("\n1,done,") != std::string::npos);
  // The stress curve: 4 grid points (0 to 3e-4 by 1e-4) per sample, the axis k x strain_step.
  const std::string stress = rdea::test::read_text(dir / "out" / "csv" / "series" / "stress.csv");
  CHECK(stress.rfind("index,k,\"diametral strain\",\"stress [Pa]\"\n0,0,0,0\n0,1,0.0001", 0) == 0);
  CHECK(std::count(stress.begin(), stress.end(), '\n') == 1 + 2 * 4);
  // An event list has no axis.
  CHECK(rdea::test::read_text(dir / "out" / "csv" / "series" / "break_x.csv").rfind("index,k,\"break_x [m]\"", 0) == 0);
  // Not a study directory: a clear error.
  const auto missing = rdea::test::run_rdea("export '" + dir.string() + "' --csv");
  CHECK(missing.exit_code == 2);
  CHECK(missing.output.find("results.h5 not found") != std::string::npos);
}

TEST_CASE("rdea run --sample K --vtk: one realization again, bitwise, with its ParaView files, in DIR/sample_K") {
  const auto dir = rdea::test::fresh_dir("rerun-sample");
  const nlohmann::json study{
      {"name", "rerun"},
      {"seed", 11},
      {"sampler", {{"type", "mc"}, {"samples", 3}}},
      {"fields", {{"alpha", {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.01}}},
                             {"marginal", {{"type", "lognormal"}, {"mean", 1.0}, {"cov", 0.2}}}}}}},
      {"model", {{"type", "dem.brazilian"}, {"particles", 600}, {"porosity", 0.45}, {"min_diameters_across", 6.0}, {"strain_rate", 2.0}, {"max_strain", 3e-4},
                 {"stop_fraction", 0.0}, {"strain_step", 1e-4}, {"alpha_field", "alpha"},
                 {"cache_dir", (dir / "cache").string()}}},
      {"execution", {{"samples_at_once", 1}}},
      {"output", {{"dir", (dir / "out").string()}, {"figures", false}}}};
  rdea::test::write_text(dir / "study.json", study.dump());
  const std::string file = "'" + (dir / "study.json").string() + "'";
  REQUIRE(rdea::test::run_rdea("run " + file + " --progress none").exit_code == 0);
  const auto again = rdea::test::run_rdea("run " + file + " --sample 2 --vtk --progress none");
  CAPTURE(again.output);
  REQUIRE(again.exit_code == 0);
  CHECK(again.output.find("1 done, 0 failed, 2 pending") != std::string::npos);
  const auto value = [](const std::filesystem::path& d, std::size_t i) {
    return rdea::uq::Hdf5File(d / "results.h5", rdea::uq::Hdf5File::Mode::read_only).read_doubles("/outputs/tensile_strength")[i];
  };
  CHECK(value(dir / "out" / "sample_2", 2) == value(dir / "out", 2));  // the same realization, bitwise
  CHECK(std::isnan(value(dir / "out" / "sample_2", 0)));                // the others not run
  CHECK(std::filesystem::is_regular_file(dir / "out" / "sample_2" / "vtk" / "sample_2_particles.vtu"));
  CHECK(std::filesystem::is_regular_file(dir / "out" / "sample_2" / "vtk" / "sample_2_broken_bonds.vtu"));
  // Out of range, or with --resume: refused.
  CHECK(rdea::test::run_rdea("run " + file + " --sample 3 --progress none").exit_code == 2);
  CHECK(rdea::test::run_rdea("run " + file + " --sample 1 --resume --progress none").exit_code == 2);
}

TEST_CASE("rdea run --estimate warns when the predicted memory exceeds the machine's") {
  // 2e8 samples keep ~500 B of record each in memory: about 100 GB, beyond any test machine.
  const auto dir = rdea::test::fresh_dir("estimate-memory");
  const nlohmann::json study{{"name", "big"},
                             {"seed", 1},
                             {"sampler", {{"type", "mc"}, {"samples", 200000000}}},
                             {"parameters", {{"x", {{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}}}}},
                             {"model", {{"type", "analytic.linear"}, {"coefficients", {{"x", 1.0}}}}},
                             {"output", {{"dir", (dir / "out").string()}}}};
  rdea::test::write_text(dir / "study.json", study.dump());
  const auto result = rdea::test::run_rdea("run '" + (dir / "study.json").string() + "' --estimate");
  CAPTURE(result.output);
  CHECK(result.exit_code == 0);
  CHECK(result.output.find("warning: ") != std::string::npos);
  CHECK(result.output.find("MB of memory") != std::string::npos);
  // A small study is not warned about.
  rdea::test::write_text(dir / "small.json", rdea::test::linear_study(40, dir / "small").dump());
  CHECK(rdea::test::run_rdea("run '" + (dir / "small.json").string() + "' --estimate").output.find("warning: ") ==
        std::string::npos);
}

TEST_CASE("cli: each command takes only its own study kinds, and the driver refuses what its kind cannot do") {
  const auto dir = rdea::test::fresh_dir("cli-kinds");
  auto plain = rdea::test::linear_study(5, dir / "out");
  auto calibration = plain;
  calibration["calibration"] = {{"sample", "realizations"}, {"stop", "point"}, 
      {"parameters", {{{"pointer", "/model/intercept"}, {"lower", -5.0}, {"upper", 5.0}}}},
      {"targets", {{{"output", "y"}, {"value", 1.0}, {"tolerance", 0.01}}}},
      {"method", {{"type", "cobyla"}}}};
  auto sweep = plain;
  sweep["sweep"] = {{"design", "zip"}, {"parameters", {{"/model/intercept", {0.0, 1.0}}}}};
  rdea::test::write_text(dir / "plain.json", plain.dump());
  rdea::test::write_text(dir / "calibration.json", calibration.dump());
  rdea::test::write_text(dir / "sweep.json", sweep.dump());
  const auto run_cal = run_rdea("run '" + (dir / "calibration.json").string() + "'");
  CHECK(run_cal.exit_code == 2);
  CHECK(run_cal.output.find("is a calibration (it has /calibration); run it with: rdea calibrate") != std::string::npos);
  const auto cal_plain = run_rdea("calibrate '" + (dir / "plain.json").string() + "'");
  CHECK(cal_plain.exit_code == 2);
  CHECK(cal_plain.output.find("has no /calibration or /bayesian section") != std::string::npos);
  const auto sweep_sample = run_rdea("run '" + (dir / "sweep.json").string() + "' --sample 0");
  CHECK(sweep_sample.exit_code == 2);
  CHECK(sweep_sample.output.find("a sweep has one study per design point") != std::string::npos);
  // validate names the kind the registry's drivers chose
  CHECK(run_rdea("validate '" + (dir / "calibration.json").string() + "'").output.find("ok — calibration of 1 parameters") !=
        std::string::npos);
  CHECK(run_rdea("validate '" + (dir / "sweep.json").string() + "'").output.find("ok — sweep of 2 design points") !=
        std::string::npos);
  CHECK(run_rdea("validate '" + (dir / "plain.json").string() + "'").output.find("ok — study 'linear'") != std::string::npos);
}

TEST_CASE("cli: export --to on a sweep is refused (each point exports into its own directory)") {
  const auto dir = rdea::test::fresh_dir("cli-export-sweep");
  auto sweep = rdea::test::linear_study(4, dir / "out");
  sweep["sweep"] = {{"design", "zip"}, {"parameters", {{"/model/intercept", {0.0, 1.0}}}}};
  rdea::test::write_text(dir / "sweep.json", sweep.dump());
  REQUIRE(run_rdea("run '" + (dir / "sweep.json").string() + "' --progress none").exit_code == 0);
  const auto to = run_rdea("export '" + (dir / "out").string() + "' --to '" + (dir / "elsewhere").string() + "'");
  CAPTURE(to.output);
  CHECK(to.exit_code == 2);
  CHECK(to.output.find("a sweep writes each design point's") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "elsewhere"));
  CHECK(run_rdea("export '" + (dir / "out").string() + "'").exit_code == 0);
  CHECK(std::filesystem::exists(dir / "out/point_000/csv/samples.csv"));
}

TEST_CASE("cli: calibrate --resume continues its own directory however --out is spelled") {
  const auto dir = rdea::test::fresh_dir("cli-calibrate-out");
  auto study = rdea::test::linear_study(20, dir / "unused");
  study["calibration"] = {{"sample", "realizations"}, {"stop", "point"}, 
      {"parameters", {{{"pointer", "/model/intercept"}, {"lower", -5.0}, {"upper", 5.0}}}},
      {"targets", {{{"output", "y"}, {"value", 1.0}, {"tolerance", 0.01}}}},
      {"method", {{"type", "cobyla"}}},
      {"max_evaluations", 6}};
  rdea::test::write_text(dir / "cal.json", study.dump());
  const auto first = rdea::test::run_rdea_in(dir, "calibrate cal.json --out out --no-figures");
  CAPTURE(first.output);
  REQUIRE(std::filesystem::exists(dir / "out/calibration.jsonl"));
  const auto again = rdea::test::run_rdea_in(dir, "calibrate cal.json --out ./out --resume --no-figures");
  CAPTURE(again.output);
  CHECK(again.exit_code == 0);
  const auto absolute = run_rdea("calibrate '" + (dir / "cal.json").string() + "' --out '" + (dir / "out").string() +
                                 "' --resume --no-figures");
  CAPTURE(absolute.output);
  CHECK(absolute.exit_code == 0);
  CHECK(absolute.output.find("different study") == std::string::npos);
}

TEST_CASE("cli: path text — a NUL in the study name or 0xFF in --out is refused before anything is created, and tiny "
          "numbers in messages are %g") {
  const auto dir = rdea::test::fresh_dir("cli-path-text");
  auto study = rdea::test::linear_study(5, dir / "unused");
  study.erase("output");
  study["name"] = std::string("a\0b", 3);
  rdea::test::write_text(dir / "nul.json", study.dump());
  const auto nul = rdea::test::run_rdea_in(dir, "run nul.json --no-figures --progress none");
  CAPTURE(nul.output);
  CHECK(nul.exit_code == 2);
  CHECK(nul.output.find("/name: 'a\\u0000b' holds a control character") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "out"));  // before: out/a with a lock and an empty journal

  study["name"] = "fine";
  rdea::test::write_text(dir / "ff.json", study.dump());
  // dash's printf makes the byte 0xFF (octal 377); the shell passes it to rdea as it is.
  const auto ff = rdea::test::run_rdea_in(dir, "run ff.json --no-figures --progress none --out \"$(printf 'x\\377')\"");
  CAPTURE(ff.output);
  CHECK(ff.exit_code == 2);
  CHECK(ff.output.find("/output/dir: 'x\\xFF' is not UTF-8") != std::string::npos);
  std::size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) entries += e.path().filename().string()[0] == 'x' ? 1 : 0;
  CHECK(entries == 0);

  // y always exceeds 1e-9 here: each sample fails with a message that once read "fail_above = 0.000000".
  auto tiny = rdea::test::linear_study(3, dir / "tiny");
  tiny["model"]["intercept"] = 100.0;
  tiny["model"]["fail_above"] = 1e-9;
  rdea::test::write_text(dir / "tiny.json", tiny.dump());
  const auto t = rdea::test::run_rdea("run '" + (dir / "tiny.json").string() + "' --no-figures --progress none");
  CAPTURE(t.output);
  CHECK(t.exit_code == 3);
  CHECK(t.output.find(" exceeds fail_above = 1e-09") != std::string::npos);
  CHECK(t.output.find("0.000000") == std::string::npos);
}

TEST_CASE("cli: export of a killed study, whose journal holds more than results.h5, is refused with the counts and a hint") {
  const auto dir = rdea::test::fresh_dir("cli-export-stale");
  auto study = rdea::test::linear_study(20, dir / "out");
  rdea::test::write_text(dir / "study.json", study.dump());
  REQUIRE(run_rdea("run '" + (dir / "study.json").string() + "' --no-figures --progress none").exit_code == 0);
  std::filesystem::copy_file(dir / "out/results.h5", dir / "checkpoint.h5");
  REQUIRE(run_rdea("run '" + (dir / "study.json").string() + "' --resume --samples 40 --no-figures --progress none")
              .exit_code == 0);
  // What a kill after the checkpoint leaves: results.h5 of 20 samples beside a journal of 40.
  std::filesystem::copy_file(dir / "checkpoint.h5", dir / "out/results.h5", std::filesystem::copy_options::overwrite_existing);
  const auto stale = run_rdea("export '" + (dir / "out").string() + "'");
  CAPTURE(stale.output);
  CHECK(stale.exit_code == 2);
  CHECK(stale.output.find("holds 40 finished samples") != std::string::npos);
  CHECK(stale.output.find("(its last checkpoint) 20") != std::string::npos);
  CHECK(stale.output.find("was stopped before results.h5 caught up") != std::string::npos);
  CHECK(stale.output.find("--resume --out") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "out/csv/samples.csv"));
  {  // A running study holds DIR/.lock: said so.
    const int fd = ::open((dir / "out/.lock").c_str(), O_RDWR | O_CREAT, 0644);
    REQUIRE(fd >= 0);
    REQUIRE(::flock(fd, LOCK_EX) == 0);
    const auto running = run_rdea("export '" + (dir / "out").string() + "'");
    CHECK(running.exit_code == 2);
    CHECK(running.output.find("the study is running") != std::string::npos);
    ::close(fd);
  }
  // Brought up to date (results.h5 rebuilt from the journal), it exports.
  REQUIRE(run_rdea("run '" + (dir / "study.json").string() + "' --resume --samples 40 --no-figures --progress none")
              .exit_code == 0);
  CHECK(run_rdea("export '" + (dir / "out").string() + "'").exit_code == 0);
}

TEST_CASE("cli: a reliability study — validate says what it estimates, run prints P and writes reliability.json, "
          "--samples and mpirun are refused, Ctrl-C-free resume of a finished run is the same table") {
  const auto dir = rdea::test::fresh_dir("cli_reliability");
  nlohmann::json study = rdea::test::linear_study(10, dir / "out");
  // y = 0.5 + 1.5 x1 − 2 x2, x1 ~ N(1, 2), x2 ~ U(0, 3): mean −1, std 3.5, so P(y < −9) is about 1e-2.
  study["reliability"] = {{"output", "y"}, {"threshold", -9.0}, {"samples_per_level", 200}};
  const auto path = dir / "study.json";
  rdea::test::write_text(path, study.dump());
  const auto v = run_rdea("validate " + path.string());
  CHECK(v.exit_code == 0);
  CHECK(v.output.find("reliability study (subset) of P(y <= -9)") != std::string::npos);
  const auto refused = run_rdea("run " + path.string() + " --samples 5");
  CHECK(refused.exit_code == 2);
  CHECK(refused.output.find("samples_per_level") != std::string::npos);
  const auto r = run_rdea("run " + path.string() + " --progress none");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("P = ") != std::string::npos);
  CHECK(std::filesystem::exists(dir / "out" / "reliability.json"));
  const auto again = run_rdea("run " + path.string() + " --progress none --resume");
  CHECK(again.exit_code == 0);
  const auto line = [](const std::string& text) { return text.substr(text.find("  P = "), text.find('\n', text.find("  P = ")) - text.find("  P = ")); };
  CHECK(line(again.output) == line(r.output));
  CHECK(run_rdea("run " + path.string() + " --progress none").exit_code == 2);  // not over a finished run without --resume
}
