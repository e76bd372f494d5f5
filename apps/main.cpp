#include <csignal>

#include "apps/cli.hpp"

int main(int argc, char** argv) {
  // A file-size limit (RLIMIT_FSIZE) would otherwise kill the process with SIGXFSZ (exit 153)
  // mid-write; ignored, the write fails with EFBIG and rdea reports "cannot write ..." with exit 1,
  // keeping the last complete file (uq/store/safe_file.hpp).
  std::signal(SIGXFSZ, SIG_IGN);
  return rdea::app::run_cli(argc, argv);
}
