#include <doctest/doctest.h>

#include <filesystem>

#include "apps/components.hpp"
#include "tests/support.hpp"
#include "uq/study.hpp"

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

TEST_CASE("the shipped studies are valid") {
  const auto registry = rdea::app::make_registry();
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(RDEA_SOURCE_DIR) / "studies")) {
    if (entry.path().extension() != ".json") continue;
    CAPTURE(entry.path());
    CHECK_NOTHROW(rdea::uq::load_study(entry.path(), registry));
  }
}
