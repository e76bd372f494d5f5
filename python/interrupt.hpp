#pragma once
/// A run started from Python: the GIL released while it runs, Ctrl-C seen every ~100 ms (the
/// runner's on_tick; Python's SIGINT handler only sets a flag that PyErr_CheckSignals acts on) with
/// the CLI's two steps — the first stops taking samples, the second stops those in flight — and an
/// optional progress callable(finished, failed, total) called from the same place.

#include <atomic>
#include <optional>
#include <string>

#include <pybind11/pybind11.h>

#include "uq/run/runner.hpp"

namespace rdea::python {

namespace py = pybind11;

class RunControl {
 public:
  /// `progress`: "auto", "bar", "lines", "none", or a callable(finished, failed, total).
  RunControl(const py::object& progress, bool resume, double max_wall_s);
  RunControl(const RunControl&) = delete;
  RunControl& operator=(const RunControl&) = delete;

  [[nodiscard]] const uq::RunOptions& options() const { return options_; }
  /// After the run, with the GIL held: raises what a tick caught (KeyboardInterrupt, an exception of
  /// the progress callable) once the run has written its results.
  void rethrow();

 private:
  void tick(std::size_t finished, std::size_t failed, std::size_t total);

  std::atomic<bool> stop_{false}, stop_now_{false};
  py::object progress_;  ///< the callable, or None
  std::optional<py::error_already_set> caught_;
  uq::RunOptions options_;
};

}  // namespace rdea::python
