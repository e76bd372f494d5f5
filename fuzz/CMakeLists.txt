# libFuzzer targets (clang only; the `fuzz` preset instruments every library for coverage and
# ASan + UBSan). scripts/fuzz.sh builds and runs them on fuzz/corpus/.
foreach(target study geo results_h5)
  add_executable(rdea_fuzz_${target} ${target}_fuzz.cpp)
  target_link_options(rdea_fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(rdea_fuzz_study PRIVATE rdea::app)
target_link_libraries(rdea_fuzz_geo PRIVATE rdea::app)
target_link_libraries(rdea_fuzz_results_h5 PRIVATE rdea::app)
