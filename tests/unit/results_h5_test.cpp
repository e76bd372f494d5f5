#include <doctest/doctest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>

#include "tests/support.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/store/results.hpp"

using namespace rdea::uq;

TEST_CASE("results.h5: layout of docs/results-format.md, read back through the adapter") {
  const auto dir = rdea::test::fresh_dir("results-h5");
  StudyResults r;
  r.study = {{"name", "demo"}, {"seed", 5}};
  r.seed = 5;
  r.parameter_names = {"x1"};
  r.outputs = {{"y", OutputKind::scalar, "Pa", "an output"}, {"curve", OutputKind::series, "Pa", "a curve"}};
  r.records.resize(3);
  for (std::size_t i = 0; i < 3; ++i) r.records[i].index = i;
  r.records[0].status = SampleStatus::done;
  r.records[0].inputs = {1.5};
  r.records[0].scalars = {10.0};
  r.records[0].series = {{1.0, 2.0}};
  r.records[0].evaluations = 1;
  r.records[1].status = SampleStatus::failed;
  r.records[1].inputs = {2.5};
  r.records[1].error = "boom";
  r.records[1].evaluations = 2;
  r.summary = summarize("demo", r.parameter_names, r.outputs, r.records, {});
  write_results_h5(dir / "results.h5", r);

  Hdf5File f(dir / "results.h5", Hdf5File::Mode::read_only);
  CHECK(nlohmann::json::parse(f.read_string_attribute("/", "study"))["name"] == "demo");
  CHECK(f.read_string_attribute("/", "format") == "rdea-results");
  const auto y = f.read_doubles("/outputs/y");
  REQUIRE(y.size() == 3);
  CHECK(y[0] == 10.0);
  CHECK(std::isnan(y[1]));  // failed
  CHECK(std::isnan(y[2]));  // pending
  CHECK(f.read_doubles("/inputs/x1")[1] == 2.5);
  CHECK(f.read_strings("/samples/error")[1] == "boom");
  CHECK(f.read_uint64("/samples/seed")[2] == sample_seed(5, 2));
  const auto curve = f.read_doubles("/series/curve/values");
  REQUIRE(curve.size() == 3 * 2);
  CHECK(curve[1] == 2.0);
  CHECK(f.read_uint64("/series/curve/length")[0] == 2);
  CHECK(f.read_uint64("/series/curve/length")[1] == 0);
  const auto summary = nlohmann::json::parse(f.read_string_attribute("/", "summary"));
  CHECK(summary["n_done"] == 1);
  CHECK(summary["n_failed"] == 1);
  CHECK(summary["n_pending"] == 1);
  CHECK(summary["outputs"]["y"]["mean"] == 10.0);
  CHECK(f.exists("/statistics/y"));
  CHECK_FALSE(f.exists("/outputs/z"));
}

TEST_CASE("results.h5: opening something that is not HDF5 gives HDF5's reason, not a crash") {
  const auto dir = rdea::test::fresh_dir("results-h5-bad");
  rdea::test::write_text(dir / "results.h5", "not an hdf5 file");
  CHECK_THROWS_WITH_AS(Hdf5File(dir / "results.h5", Hdf5File::Mode::read_only),
                       doctest::Contains("cannot open"), std::runtime_error);
}

TEST_CASE("results.h5: curve matrices are chunked per row and compressed, so NaN padding costs almost nothing") {
  // 500 samples of which one is done, curves of 20,000 points: 80 MB as a plain matrix.
  const auto dir = rdea::test::fresh_dir("h5-compress");
  const std::size_t rows = 500, cols = 20000;
  std::vector<double> m(rows * cols, std::nan(""));
  for (std::size_t j = 0; j < cols; ++j) m[j] = 0.001 * static_cast<double>(j);
  {
    rdea::uq::Hdf5File f(dir / "m.h5", rdea::uq::Hdf5File::Mode::create_truncate);
    f.write_matrix("/series/x/values", m, rows, cols);
  }
  CHECK(std::filesystem::file_size(dir / "m.h5") < 2'000'000);
  rdea::uq::Hdf5File f(dir / "m.h5", rdea::uq::Hdf5File::Mode::read_only);
  const auto back = f.read_doubles("/series/x/values");
  REQUIRE(back.size() == rows * cols);
  CHECK(back[12345] == m[12345]);
  CHECK(std::isnan(back[cols + 7]));
}

namespace {
/// Results of n done samples of a scalar and a curve, to fill a few tens of kB of results.h5.
StudyResults filled_results(std::size_t n, double offset) {
  StudyResults r;
  r.study = {{"name", "disk"}, {"seed", 3}};
  r.seed = 3;
  r.parameter_names = {"x1"};
  r.outputs = {{"y", OutputKind::scalar, "Pa", "an output"}, {"curve", OutputKind::series, "Pa", "a curve"}};
  r.records.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& s = r.records[i];
    s.index = i;
    s.status = SampleStatus::done;
    s.inputs = {0.5 * static_cast<double>(i)};
    s.scalars = {offset + std::sin(static_cast<double>(i))};
    s.series = {{offset, std::cos(static_cast<double>(i)), 1.0 / (1.0 + static_cast<double>(i))}};
    s.evaluations = 1;
  }
  r.summary = summarize("disk", r.parameter_names, r.outputs, r.records, {});
  return r;
}
}  // namespace

TEST_CASE("results.h5: a disk that fills at any byte of the write keeps the previous file — never a broken one") {
  // HDF5 writes metadata when the file is closed: a close that fails must be an error, not a
  // silent rename of a half-written temporary over the last good results.h5. Each limit runs in a
  // child (RLIMIT_FSIZE with SIGXFSZ ignored: writes past it fail with EFBIG, as on a full disk).
  const auto dir = rdea::test::fresh_dir("h5-full-disk");
  const auto path = dir / "results.h5";
  const StudyResults before = filled_results(200, 0.0), after = filled_results(200, 7.0);
  write_results_h5(path, before);
  const auto size = static_cast<std::size_t>(std::filesystem::file_size(path));
  std::size_t threw = 0, wrote = 0;
  for (std::size_t limit = 1024; limit < size + 8192; limit += 997) {
    write_results_h5(path, before);
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      ::signal(SIGXFSZ, SIG_IGN);
      const rlimit cap{limit, limit};
      ::setrlimit(RLIMIT_FSIZE, &cap);
      int code = 0;
      try {
        write_results_h5(path, after);
      } catch (const std::exception&) {
        code = 3;
      }
      ::_exit(code);  // no exit handlers: HDF5 leaks the file whose close failed
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    REQUIRE(WIFEXITED(status));
    const int code = WEXITSTATUS(status);
    CAPTURE(limit);
    CAPTURE(code);
    REQUIRE((code == 0 || code == 3));
    Hdf5File f(path, Hdf5File::Mode::read_only);  // readable whatever happened
    const auto y = f.read_doubles("/outputs/y");
    REQUIRE(y.size() == 200);
    CHECK(y[5] == (code == 0 ? after : before).records[5].scalars[0]);
    CHECK(f.read_doubles("/series/curve/values").size() == 200 * 3);
    (code == 0 ? wrote : threw) += 1;
  }
  CHECK(threw > 0);
  CHECK(wrote > 0);
}
