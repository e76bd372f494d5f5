#include <doctest/doctest.h>

#include <filesystem>

#include "apps/components.hpp"
#include "tests/support.hpp"
#include "uq/study/study.hpp"

namespace {

const std::filesystem::path kBadDir = std::filesystem::path(RDEA_SOURCE_DIR) / "tests/data/bad_studies";

nlohmann::json expectations() {
  return nlohmann::json::parse(rdea::test::read_text(kBadDir / "expected.json"));
}

}  // namespace

TEST_CASE("bad studies: each is rejected with its JSON path and the gist of the problem") {
  const auto registry = rdea::app::make_registry();
  const auto expected = expectations();
  REQUIRE(expected.size() >= 20);
  for (const auto& item : expected.items()) {
    const std::string file = item.key();
    const auto& want = item.value();
    CAPTURE(file);
    const std::string path = want["path"].get<std::string>();
    const std::string gist = want["contains"].get<std::string>();
    bool thrown = false;
    try {
      rdea::uq::load_study(kBadDir / file, registry);
    } catch (const rdea::uq::InputError& e) {
      thrown = true;
      CHECK(e.issues().size() == want["count"].get<std::size_t>());
      bool matched = false;
      for (const auto& issue : e.issues()) {
        const std::string issue_path = issue.path.empty() ? "/" : issue.path;
        if (issue_path == path && issue.message.find(gist) != std::string::npos) matched = true;
      }
      CAPTURE(e.what());
      CHECK(matched);
    }
    CHECK(thrown);
  }
}

TEST_CASE("bad studies: `rdea validate` exits 2 and prints the path of each problem") {
  const auto expected = expectations();
  for (const auto& item : expected.items()) {
    const std::string file = item.key();
    const auto& want = item.value();
    CAPTURE(file);
    const auto result = rdea::test::run_rdea("validate '" + (kBadDir / file).string() + "'");
    CAPTURE(result.output);
    CHECK(result.exit_code == 2);
    CHECK(result.output.find(want["path"].get<std::string>() + ": ") != std::string::npos);
    CHECK(result.output.find(want["contains"].get<std::string>()) != std::string::npos);
  }
}

TEST_CASE("malformed JSON: the message shows the offending line with a caret under the column") {
  const auto result = rdea::test::run_rdea("validate '" + (kBadDir / "01_malformed_missing_comma.json").string() + "'");
  CHECK(result.output.find("      \"seed\": 1\n           ^") != std::string::npos);
}

TEST_CASE("command-line overrides are validated like the file: --samples 0 is reported at /sampler/samples") {
  const auto dir = rdea::test::fresh_dir("override");
  rdea::test::write_text(dir / "study.json", rdea::test::linear_study(10, dir / "out").dump());
  const auto result = rdea::test::run_rdea("run '" + (dir / "study.json").string() + "' --samples 0");
  CHECK(result.exit_code == 2);
  CHECK(result.output.find("/sampler/samples: must be in [1, 1000000000]; got 0") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "out"));
}

TEST_CASE("--samples on a study whose sweep sets the count per point is an error, not silently ignored") {
  const auto dir = rdea::test::fresh_dir("override_sweep");
  auto study = rdea::test::linear_study(10, dir / "out");
  study["sweep"] = {{"design", "zip"}, {"parameters", {{"/sampler/samples", {4, 1}}, {"/model/intercept", {0.5, 1.0}}}}};
  rdea::test::write_text(dir / "study.json", study.dump());
  const auto result = rdea::test::run_rdea("run '" + (dir / "study.json").string() + "' --samples 2");
  CHECK(result.exit_code == 2);
  CHECK(result.output.find("/sweep/parameters/~1sampler~1samples: --samples given, but the sweep sets") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "out"));
  // Without --samples the same study is valid.
  CHECK(rdea::test::run_rdea("validate '" + (dir / "study.json").string() + "'").exit_code == 0);
}

TEST_CASE("input limits: 10^5-deep JSON, /dev/zero, a 17 MiB file and a 1000 x 1000 factorial sweep exit 2 with the limit named") {
  const auto dir = rdea::test::fresh_dir("input-limits");
  const auto validate = [](const std::filesystem::path& file) {
    return rdea::test::run_rdea("validate '" + file.string() + "'");
  };
  // Nested 100,000 deep inside a value rdea copies and prints: this crashed with a stack overflow.
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  rdea::test::write_text(dir / "deep.json",
                         R"({"name": "deep", "seed": 1, "sampler": {"type": "mc", "samples": 1}, "model": {"type": )"
                         R"("analytic.linear", "coefficients": {}, "intercept": )" + deep + "}}");
  const auto d = validate(dir / "deep.json");
  CAPTURE(d.output);
  CHECK(d.exit_code == 2);
  CHECK(d.output.find("/model/intercept/0/0: JSON nested deeper than 64 levels") != std::string::npos);
  const auto r = rdea::test::run_rdea("run '" + (dir / "deep.json").string() + "' --progress none");
  CHECK(r.exit_code == 2);

  const auto zero = validate("/dev/zero");  // read forever before
  CHECK(zero.exit_code == 2);
  CHECK(zero.output.find("'/dev/zero' is not a regular file") != std::string::npos);

  rdea::test::write_text(dir / "big.json", "{\"name\": \"" + std::string(17u << 20, 'x') + "\"}");
  const auto big = validate(dir / "big.json");
  CHECK(big.exit_code == 2);
  CHECK(big.output.find("at most 16777216 (16 MiB) are read") != std::string::npos);

  // 10^6 design points: this took 3.5 GB and minutes before failing.
  nlohmann::json study = rdea::test::linear_study(2, dir / "out");
  std::vector<double> a(1000), b(1000);
  for (std::size_t i = 0; i < 1000; ++i) a[i] = b[i] = static_cast<double>(i);
  study["sweep"] = {{"parameters", {{"/model/intercept", a}, {"/model/coefficients/x1", b}}}};
  rdea::test::write_text(dir / "sweep.json", study.dump());
  const auto s = validate(dir / "sweep.json");
  CAPTURE(s.output);
  CHECK(s.exit_code == 2);
  CHECK(s.output.find("/sweep/parameters: a factorial design of 1000 × 1000 = 1e+06 design points is too large (at most 100000)") !=
        std::string::npos);
}

TEST_CASE("step bound: a DEM test predicted just under 1e8 steps validates, just over is refused at its key") {
  // dem.ucs on the 600-sphere packing of bad_studies/66 (time step 1.88e-7 s of the uniform
  // sample): (max_strain 0.02 + 0) / strain_rate / dt = 1.06e5 / strain_rate steps, so 1.2e-3 /s
  // predicts 8.9e7 and 1e-3 /s 1.06e8. No realization runs: the prediction is made when the
  // study is built (docs/reliability.md "Step bound").
  const auto registry = rdea::app::make_registry();
  const auto study = [](double rate) {
    return nlohmann::json{{"name", "step_bound"},
                          {"seed", 1},
                          {"sampler", {{"type", "mc"}, {"samples", 1}}},
                          {"model", {{"type", "dem.ucs"}, {"particles", 600}, {"porosity", 0.45}, {"strain_rate", rate}}}};
  };
  CHECK_NOTHROW(rdea::uq::build_study(study(1.2e-3), registry));
  bool refused = false;
  try {
    rdea::uq::build_study(study(1e-3), registry);
  } catch (const rdea::uq::InputError& e) {
    refused = true;
    REQUIRE(e.issues().size() == 1);
    CHECK(e.issues()[0].path == "/model/strain_rate");
    CAPTURE(e.issues()[0].message);
    CHECK(e.issues()[0].message.find("predicts 1.06e+08 steps per realization") != std::string::npos);
    CHECK(e.issues()[0].message.find("over the limit of 1e+08 steps") != std::string::npos);
  }
  CHECK(refused);
}

TEST_CASE("step bound: `rdea run --estimate` refuses the studies validate refuses, before any realization runs") {
  // Before: the estimate's calibration realization of bad_studies/66 ran for hours (dem.ucs at
  // 1e-4 /s: 1e9 steps); the others ran a full realization of as many steps.
  for (const char* file : {"63_triaxial_confining_rate_1e-9.json", "64_ucs_radius_multiplier_1e6.json",
                           "65_ucs_bending_factor_1e9.json", "66_ucs_strain_rate_1e-4.json"}) {
    CAPTURE(file);
    const auto result = rdea::test::run_rdea("run --estimate '" + (kBadDir / file).string() + "'");
    CAPTURE(result.output);
    CHECK(result.exit_code == 2);
    CHECK(result.output.find("steps per realization") != std::string::npos);
  }
}
