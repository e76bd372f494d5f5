#include "python/interrupt.hpp"

#include <chrono>
#include <stdexcept>

namespace rdea::python {

RunControl::RunControl(const py::object& progress, bool resume, double max_wall_s) : progress_(py::none()) {
  options_.resume = resume;
  options_.stop = &stop_;
  options_.stop_now = &stop_now_;
  if (py::isinstance<py::str>(progress)) {
    const std::string p = progress.cast<std::string>();
    const auto mode = uq::progress_mode_named(p);
    if (!mode) throw py::value_error("progress: '" + p + "' is not one of auto, bar, lines, none (or a callable)");
    options_.progress = *mode;
  } else if (progress.is_none()) {
    options_.progress = uq::ProgressMode::none;
  } else if (PyCallable_Check(progress.ptr()) != 0) {
    progress_ = progress;
    options_.progress = uq::ProgressMode::none;
  } else {
    throw py::type_error("progress: give 'auto', 'bar', 'lines', 'none', None or a callable(finished, failed, total)");
  }
  if (max_wall_s > 0) {
    options_.deadline = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                                std::chrono::duration<double>(max_wall_s));
  }
  options_.on_tick = [this](std::size_t finished, std::size_t failed, std::size_t total) { tick(finished, failed, total); };
}

void RunControl::tick(std::size_t finished, std::size_t failed, std::size_t total) {
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) {  // Ctrl-C: KeyboardInterrupt is set
    py::error_already_set e;
    if (!caught_) caught_.emplace(std::move(e));
    if (stop_.exchange(true)) stop_now_ = true;  // the second stops the samples in flight too
    return;
  }
  if (progress_.is_none()) return;
  try {
    progress_(finished, failed, total);
  } catch (py::error_already_set& e) {  // the callable failed: stop as after a first Ctrl-C, raise it after
    if (!caught_) caught_.emplace(std::move(e));
    stop_ = true;
    progress_ = py::none();
  }
}

void RunControl::rethrow() {
  if (caught_) {
    py::error_already_set e = std::move(*caught_);
    caught_.reset();
    throw e;
  }
}

}  // namespace rdea::python
