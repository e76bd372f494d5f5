// libFuzzer target: rdea::fuzz::geo_input (fuzz_inputs.hpp) on every input; a Finding aborts,
// so libFuzzer keeps the input as a crash artifact.
#include <cstdio>
#include <cstdlib>

#include "fuzz/fuzz_inputs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    rdea::fuzz::geo_input(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const rdea::fuzz::Finding& f) {
    std::fprintf(stderr, "%s\n", f.what());
    std::abort();
  }
  return 0;
}
