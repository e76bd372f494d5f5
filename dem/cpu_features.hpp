#pragma once
/// What this CPU runs of the SIMD builds (bond_loops.cpp, integration.cpp), asked once per call of
/// the GCC/clang builtins; false off x86-64.

namespace rdea::dem {

#if defined(__x86_64__) && defined(__GNUC__)
inline bool cpu_has_avx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") != 0;
}
inline bool cpu_has_avx2_fma() { return cpu_has_avx2() && __builtin_cpu_supports("fma") != 0; }
/// The AVX-512 subsets the AVX-512 builds use: F, DQ and VL.
inline bool cpu_has_avx512() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") != 0 && __builtin_cpu_supports("avx512dq") != 0 &&
         __builtin_cpu_supports("avx512vl") != 0;
}
#else
inline bool cpu_has_avx2() { return false; }
inline bool cpu_has_avx2_fma() { return false; }
inline bool cpu_has_avx512() { return false; }
#endif

}  // namespace rdea::dem
