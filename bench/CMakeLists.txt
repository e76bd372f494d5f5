add_executable(rdea_bench runner_bench.cpp)
target_link_libraries(rdea_bench PRIVATE rdea::app benchmark::benchmark)
target_compile_definitions(rdea_bench PRIVATE RDEA_BENCH_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")

add_executable(rdea_fields_accuracy_cost fields_accuracy_cost.cpp)
target_link_libraries(rdea_fields_accuracy_cost PRIVATE rdea::app)

add_executable(rdea_dem_bench dem_bench.cpp)
target_link_libraries(rdea_dem_bench PRIVATE rdea::dem)

add_executable(rdea_dem_convergence dem_convergence.cpp)
target_link_libraries(rdea_dem_convergence PRIVATE rdea::dem)

add_executable(rdea_field_average_variance field_average_variance.cpp)
target_link_libraries(rdea_field_average_variance PRIVATE rdea::app)
