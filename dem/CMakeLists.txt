# The bonded DEM engine (docs/theory.md "DEM engine") and the dem.ucs model that joins it to uq.
# The lab tests (models/) are globbed: a new test adds its files there and one registration line
# in register_components.cpp, nothing here (dem/README.md "Adding a lab test").
file(GLOB RDEA_DEM_MODELS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/models/*.cpp)
rdea_add_library(dem
  SOURCES particles.cpp bonds.cpp flat_joint.cpp flat_joint_packs.cpp flat_joint_loops.cpp live_bonds.cpp pair_shares.cpp bond_loops.cpp integration.cpp integration_avx512.cpp cpu_idle.cpp platens.cpp boundary.cpp scene_boundaries.cpp simulation.cpp reference_integrator.cpp
          packing.cpp locality.cpp vtk.cpp specimen.cpp experiment.cpp platen_loading.cpp break_log.cpp
          side_walls.cpp triaxial_loading.cpp plane_traction.cpp ${RDEA_DEM_MODELS}
          register_components.cpp
  DEPS rdea::uq rdea::ode Eigen3::Eigen OpenMP::OpenMP_CXX)
# The force loops call std::sqrt; without errno (never read here) it is one instruction.
# Contraction into fused multiply-adds only happens where the ISA has them: the AVX2 + FMA build
# of the bond loops (bond_loops.hpp); the baseline code is unchanged by it.
target_compile_options(rdea_dem PRIVATE -fno-math-errno -ffp-contract=fast)
# The AVX-512 particle pass must not fuse (integration_avx512.cpp): the AVX2 and per-particle builds'
# bits. Without the precompiled header: with it GCC 12 compiled this file's functions with the
# header's -ffp-contract=fast and fused 34 multiply-adds (tests/verification/integration_test.cpp failed).
set_property(SOURCE integration_avx512.cpp APPEND PROPERTY COMPILE_OPTIONS -ffp-contract=off)
set_property(SOURCE integration_avx512.cpp PROPERTY SKIP_PRECOMPILE_HEADERS ON)
# The numeric kernels carry no fuzz coverage (cmake/Warnings.cmake, rdea_no_fuzz_coverage).
rdea_no_fuzz_coverage(particles.cpp bonds.cpp flat_joint_packs.cpp flat_joint_loops.cpp live_bonds.cpp pair_shares.cpp bond_loops.cpp integration.cpp integration_avx512.cpp platens.cpp boundary.cpp simulation.cpp
                      reference_integrator.cpp packing.cpp locality.cpp side_walls.cpp plane_traction.cpp
                      triaxial_loading.cpp platen_loading.cpp models/lab_test.cpp experiment.cpp break_log.cpp models/ucs_recorder.cpp
                      models/triaxial_recorder.cpp models/brazilian_recorder.cpp models/modulus_fit.cpp)
# The flat joint's and the parallel bond's loops share their helpers' names (block_base, kBaseBlock,
# ... in anonymous namespaces, one per ISA build): in a unity batch (the sanitizer presets) they
# would meet, so the flat joint's compiles alone.
set_property(SOURCE flat_joint_loops.cpp PROPERTY SKIP_UNITY_BUILD_INCLUSION ON)
# The damaged joints' batch kernel (flat_joint_batch.hpp) divides in every lane and selects; GCC
# vectorizes it without AVX-512's masks only when it may assume that a division does not trap.
# No value changes: no reassociation, signed zeros and NaNs kept. Without the precompiled header,
# whose options would otherwise stand for this file's (as integration_avx512.cpp's).
set_property(SOURCE flat_joint_loops.cpp APPEND PROPERTY COMPILE_OPTIONS -fno-trapping-math)
set_property(SOURCE flat_joint_loops.cpp PROPERTY SKIP_PRECOMPILE_HEADERS ON)
