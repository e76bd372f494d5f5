#include <doctest/doctest.h>

#include <filesystem>
#include <sstream>

#include "apps/components.hpp"
#include "tests/support.hpp"
#include "uq/study/reference_docs.hpp"

namespace fs = std::filesystem;

namespace {

/// Every test source, concatenated: a registered name must appear in one as a quoted string.
std::string all_test_sources() {
  std::string text;
  for (const auto& entry : fs::recursive_directory_iterator(fs::path(RDEA_SOURCE_DIR) / "tests")) {
    if (entry.path().extension() == ".cpp" || entry.path().extension() == ".json") {
      text += rdea::test::read_text(entry.path());
    }
  }
  return text;
}

}  // namespace

TEST_CASE("registry completeness: every component has docs, documented parameters and a test") {
  const auto registry = rdea::app::make_registry();
  const std::string tests = all_test_sources();
  const std::string reference = rdea::test::read_text(fs::path(RDEA_SOURCE_DIR) / "docs/study-reference.md");
  REQUIRE_FALSE(registry.all().empty());
  for (const auto* info : registry.all()) {
    CAPTURE(info->name);
    CHECK_FALSE(info->summary.empty());
    for (const auto& spec : info->params.specs()) {
      CAPTURE(spec.key);
      CHECK_FALSE(spec.doc.empty());
    }
    for (const auto& output : info->outputs) {
      CAPTURE(output.name);
      CHECK_FALSE(output.doc.empty());
      CHECK_FALSE(output.unit.empty());
    }
    CHECK(reference.find("### `" + info->name + "`") != std::string::npos);
    // A test names it as a JSON string, e.g. {"type": "mc"}.
    const bool tested = tests.find("\"" + info->name + "\"") != std::string::npos;
    CHECK_MESSAGE(tested, "no test under tests/ mentions \"" << info->name << "\"");
  }
}

TEST_CASE("docs/study-reference.md is the one the declarations generate (regenerate if stale)") {
  const auto registry = rdea::app::make_registry();
  const std::string committed = rdea::test::read_text(fs::path(RDEA_SOURCE_DIR) / "docs/study-reference.md");
  const bool fresh = committed == rdea::uq::study_reference_markdown(registry);
  CHECK_MESSAGE(fresh, "docs/study-reference.md is stale: run "
                       "`build/release/apps/rdea describe --markdown > docs/study-reference.md`");
}

TEST_CASE("one count unit: every integer parameter, of components and of study sections, is in unit 1") {
  // docs/study-reference.md renders every declaration (the test above keeps it fresh) as
  // | `key` | type | unit | default | allowed | doc |.
  const auto registry = rdea::app::make_registry();
  std::istringstream rows(rdea::uq::study_reference_markdown(registry));
  std::size_t integers = 0;
  for (std::string line; std::getline(rows, line);) {
    if (line.rfind("| `", 0) != 0 || line.find(" | integer | ") == std::string::npos) continue;
    ++integers;
    const std::size_t unit_at = line.find(" | integer | ") + 13;
    const std::string unit = line.substr(unit_at, line.find(" |", unit_at) - unit_at);
    CAPTURE(line);
    CHECK(unit == "1");
  }
  CHECK(integers > 60);
}

TEST_CASE("registering the same name twice is a programming error caught at start-up") {
  rdea::uq::Registry registry;
  rdea::uq::register_components(registry);
  CHECK_THROWS_AS(rdea::uq::register_components(registry), std::logic_error);
}
