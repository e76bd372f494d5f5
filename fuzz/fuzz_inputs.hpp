#pragma once
/// What each fuzz target does with one input, shared by the libFuzzer targets (fuzz/*_fuzz.cpp)
/// and the regression test that replays fuzz/corpus/ and fuzz/regressions/ in the normal suite
/// (tests/unit/fuzz_replay_test.cpp). An input may be rejected only the documented way; anything
/// else is a Finding (a crash or a sanitizer report is one too).

#include <unistd.h>

#include <cstdint>
#include <exception>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "apps/components.hpp"
#include "dem/packing.hpp"
#include "uq/core/diagnostics.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/study/study.hpp"

namespace rdea::fuzz {

/// An input was handled some other way than its documented rejection.
class Finding : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// A study document: parsed and validated against every registered component. Bad input must
/// end as uq::InputError.
inline void study_input(std::string_view text) {
  static const uq::Registry registry = app::make_registry();
  try {
    const nlohmann::json document = uq::parse_json_text(text, "fuzz.json");
    uq::Diagnostics diagnostics;
    (void)uq::resolve_study(document, registry, {}, diagnostics);
  } catch (const uq::InputError&) {
  } catch (const std::exception& e) {
    throw Finding(std::string("study: unexpected exception: ") + e.what());
  }
}

/// A .geo packing: malformed text must end as GeoFormatError; a file that reads is consistent.
inline void geo_input(std::string_view text) {
  std::istringstream in{std::string(text)};
  dem::Packing p;
  try {
    p = dem::read_geo(in, "fuzz.geo");
  } catch (const dem::GeoFormatError&) {
    return;
  } catch (const std::exception& e) {
    throw Finding(std::string("geo: unexpected exception: ") + e.what());
  }
  if (p.centre.size() != p.radius.size()) throw Finding("geo: centres and radii differ in count");
  for (const auto& b : p.bonds) {
    if (b[0] >= b[1] || b[1] >= p.centre.size()) throw Finding("geo: a bond outside the particles or not i < j");
  }
}

/// Bytes as a results.h5: opening or reading a damaged file must end as std::runtime_error.
inline void results_h5_input(std::string_view bytes) {
  static const std::string path = "/tmp/rdea-results-fuzz-" + std::to_string(::getpid()) + ".h5";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  try {
    uq::Hdf5File file(path, uq::Hdf5File::Mode::read_only);
    const auto quietly = [](auto&& read) {
      try {
        read();
      } catch (const std::runtime_error&) {
      }
    };
    for (const char* name : {"/outputs/y", "/samples/wall_time", "/inputs/x1", "/series/partial_sums/values"}) {
      quietly([&] { (void)file.read_doubles(name); });
    }
    quietly([&] { (void)file.read_uint64("/samples/index"); });
    quietly([&] { (void)file.read_strings("/samples/error"); });
    quietly([&] { (void)file.read_string_attribute("/", "rdea_version"); });
  } catch (const std::runtime_error&) {
  } catch (const std::exception& e) {
    throw Finding(std::string("results.h5: unexpected exception: ") + e.what());
  }
}

}  // namespace rdea::fuzz
