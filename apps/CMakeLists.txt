# rdea::app composes every folder's components and holds the CLI, so tests can drive it in-process.
rdea_add_library(app SOURCES components.cpp cli.cpp cli_support.cpp study_command.cpp mpi_command.cpp info_commands.cpp export_csv.cpp
                 DEPS rdea::uq rdea::samplers rdea::fields rdea::dem rdea::analytic rdea::bar CLI11::CLI11)
target_compile_definitions(rdea_app PRIVATE RDEA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(rdea main.cpp)
target_link_libraries(rdea PRIVATE rdea::app)
