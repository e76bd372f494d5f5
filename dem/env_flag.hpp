#pragma once
/// Switches for A/B runs and tests, read from the environment (RDEA_DEM_NO_FMA, RDEA_DEM_NO_AVX512, RDEA_DEM_NO_AVX2,
/// RDEA_DEM_NO_IDLE_CHECK, RDEA_DEM_FJ_ELEMENT_LOOP: docs/accuracy-cost.md, docs/theory.md).

#include <cstdlib>
#include <cstring>

namespace rdea::dem {

/// True when the variable is set to anything but "" or "0".
inline bool env_flag(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr && std::strcmp(v, "") != 0 && std::strcmp(v, "0") != 0;
}

}  // namespace rdea::dem
