// The `design` sampler (samplers/design_sampler.*): a design read from a CSV or HDF5 file. Values
// are used exactly (no quantile round trip), probabilities through each parameter's quantile, an
// rdea results.h5 replays another study's inputs bitwise, and a bad file is refused at
// /sampler/file naming the row and column.

#include <doctest/doctest.h>

#include <cmath>
#include <fstream>

#include "tests/study_support.hpp"
#include "tests/support.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

json linear_design_study(const std::filesystem::path& out, const json& sampler) {
  return {{"name", "design"},
          {"seed", 3},
          {"parameters", {{"a", {{"type", "uniform"}, {"lower", 0.0}, {"upper", 1.0}}},
                          {"b", {{"type", "normal"}, {"mean", 10.0}, {"std", 2.0}}}}},
          {"sampler", sampler},
          {"model", {{"type", "analytic.linear"}, {"intercept", 1.0}, {"coefficients", {{"a", 2.0}, {"b", -0.5}}}}},
          {"statistics", json::array({{{"type", "moments"}}})},
          {"output", {{"dir", out.string()}, {"figures", false}}}};
}

std::vector<double> column(const std::filesystem::path& dir, const std::string& dataset) {
  const uq::Hdf5File h5(dir / "results.h5", uq::Hdf5File::Mode::read_only);
  return h5.read_doubles(dataset);
}

void write(const std::filesystem::path& file, const std::string& text) { std::ofstream(file) << text; }

}  // namespace

TEST_CASE("design sampler: CSV values are the samples exactly, probabilities go through the quantiles") {
  const auto dir = test::fresh_dir("design-csv");
  // Columns in another order than /parameters, an extra column, a comment and a blank line; 1.7
  // lies outside a's uniform [0, 1]: a design of values is taken as written.
  write(dir / "values.csv", "# a hand-written design\nb, extra, a\n9.5, 0, 0.25\n\n12.0, 1, 1.7\n7.25, 2, 0.0\n");
  auto study = uq::build_study(linear_design_study(dir / "v", {{"type", "design"}, {"file", (dir / "values.csv").string()}}),
                               test::app_registry());
  REQUIRE(study.sampler->size() == 3);
  REQUIRE(uq::run_study(study, uq::RunOptions::quiet()).n_done == 3);
  const std::vector<double> a = {0.25, 1.7, 0.0}, b = {9.5, 12.0, 7.25};
  CHECK(column(dir / "v", "/inputs/a") == a);
  CHECK(column(dir / "v", "/inputs/b") == b);
  const auto y = column(dir / "v", "/outputs/y");
  for (std::size_t k = 0; k < 3; ++k) CHECK(y[k] == 1.0 + 2.0 * a[k] - 0.5 * b[k]);
  // Probabilities: a = u for the uniform [0, 1], b = 10 + 2 Phi^-1(u) (Phi^-1(0.975) = 1.959964).
  write(dir / "p.csv", "a,b\n0.5,0.5\n0.25,0.975\n");
  auto p = uq::build_study(linear_design_study(dir / "p", {{"type", "design"}, {"file", (dir / "p.csv").string()},
                                                           {"columns", "probabilities"}}),
                           test::app_registry());
  REQUIRE(uq::run_study(p, uq::RunOptions::quiet()).n_done == 2);
  const auto pb = column(dir / "p", "/inputs/b");
  CHECK(column(dir / "p", "/inputs/a") == std::vector<double>{0.5, 0.25});
  CHECK(pb[0] == doctest::Approx(10.0).epsilon(1e-14));
  CHECK(pb[1] == doctest::Approx(10.0 + 2.0 * 1.959963984540054).epsilon(1e-12));
}

TEST_CASE("design sampler: a results.h5 replays another study's inputs bitwise") {
  const auto dir = test::fresh_dir("design-h5");
  auto first = uq::build_study(linear_design_study(dir / "first", {{"type", "lhs"}, {"samples", 16}}), test::app_registry());
  REQUIRE(uq::run_study(first, uq::RunOptions::quiet()).n_done == 16);
  auto replay = uq::build_study(
      linear_design_study(dir / "replay", {{"type", "design"}, {"file", (dir / "first" / "results.h5").string()}}),
      test::app_registry());
  REQUIRE(replay.sampler->size() == 16);
  REQUIRE(uq::run_study(replay, uq::RunOptions::quiet()).n_done == 16);
  for (const char* d : {"/inputs/a", "/inputs/b", "/outputs/y"}) {
    CAPTURE(d);
    CHECK(column(dir / "replay", d) == column(dir / "first", d));
  }
}

TEST_CASE("design sampler: a missing column, a bad cell or a probability outside (0, 1) is refused at /sampler/file") {
  const auto dir = test::fresh_dir("design-bad");
  const auto refused = [&](const std::string& text, const std::string& columns, const std::string& words) {
    write(dir / "d.csv", text);
    CAPTURE(text);
    try {
      (void)uq::build_study(linear_design_study(dir / "o", {{"type", "design"}, {"file", (dir / "d.csv").string()},
                                                            {"columns", columns}}),
                            test::app_registry());
      FAIL("expected an InputError");
    } catch (const uq::InputError& e) {
      CHECK(e.issues()[0].path == "/sampler/file");
      CHECK(e.issues()[0].message.find(words) != std::string::npos);
    }
  };
  refused("a,c\n1,2\n", "values", "no column 'b'");
  refused("a,b\n1,2\n3,x\n", "values", "line 3, column 'b'");
  refused("a,b\n1,2\n3\n", "values", "line 3 of the design file has 1 cells");
  refused("a,b\n0.5,1.0\n", "probabilities", "probabilities lie in (0, 1)");
  refused("a,b\n", "values", "has no rows");
  CHECK_THROWS_WITH_AS(uq::build_study(linear_design_study(dir / "o", {{"type", "design"}, {"file", (dir / "none.csv").string()}}),
                                       test::app_registry()),
                       doctest::Contains("cannot read the design file"), uq::InputError);
}
