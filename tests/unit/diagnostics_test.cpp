#include <doctest/doctest.h>

#include "uq/core/diagnostics.hpp"

using namespace rdea::uq;

TEST_CASE("JSON pointers escape '~' and '/' as RFC 6901 requires") {
  CHECK(pointer_append("", "model") == "/model");
  CHECK(pointer_append("/fields", "a/b") == "/fields/a~1b");
  CHECK(pointer_append("/fields", "m~n") == "/fields/m~0n");
  CHECK(pointer_append("/statistics", std::size_t{3}) == "/statistics/3");
}

TEST_CASE("did-you-mean finds plausible typos and nothing for unrelated words") {
  const std::vector<std::string> names = {"samples", "seed", "sampler", "statistics"};
  CHECK(closest_match("sampels", names) == "samples");
  CHECK(closest_match("seeed", names) == "seed");
  CHECK(closest_match("statistic", names) == "statistics");
  CHECK(closest_match("temperature", names).empty());
  CHECK(did_you_mean("xyz", names).empty());
}

TEST_CASE("InputError lists every issue, one per line, with its path") {
  const InputError e(std::vector<InputIssue>{{"/a", "bad"}, {"/b/c", "worse"}});
  CHECK(std::string(e.what()) == "/a: bad\n/b/c: worse");
  CHECK(e.issues().size() == 2);
}
