#pragma once
/// The `rdea` command line; it returns one of apps/exit_codes.hpp's codes.

#include "apps/exit_codes.hpp"

namespace rdea::app {

int run_cli(int argc, char** argv);

}  // namespace rdea::app
