// Replays every fuzz corpus input and every fuzz finding kept as a regression (fuzz/corpus/,
// fuzz/regressions/) through the fuzz targets' own handlers (fuzz/fuzz_inputs.hpp), so the normal
// suite — and its ASan + UBSan run — holds what fuzzing found. scripts/fuzz.sh does the fuzzing.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "fuzz/fuzz_inputs.hpp"

namespace fs = std::filesystem;

namespace {

template <class Handler>
std::size_t replay(const std::string& target, Handler handler) {
  std::size_t count = 0;
  for (const char* kind : {"corpus", "regressions"}) {
    const fs::path dir = fs::path(RDEA_SOURCE_DIR) / "fuzz" / kind / target;
    if (!fs::exists(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (!entry.is_regular_file() || entry.path().filename() == ".keep") continue;
      std::ifstream in(entry.path(), std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      CAPTURE(entry.path().string());
      CHECK_NOTHROW(handler(bytes));
      ++count;
    }
  }
  return count;
}

}  // namespace

TEST_CASE("fuzz replay: every kept study input is accepted or rejected as an InputError") {
  CHECK(replay("study", rdea::fuzz::study_input) >= 50);
}

TEST_CASE("fuzz replay: every kept .geo input reads or is a GeoFormatError") {
  CHECK(replay("geo", rdea::fuzz::geo_input) >= 2);
}

TEST_CASE("fuzz replay: every kept results.h5 input reads or is a runtime_error") {
  CHECK(replay("results_h5", rdea::fuzz::results_h5_input) >= 1);
}
