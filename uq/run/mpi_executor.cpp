#include "uq/run/mpi_executor.hpp"

#include <mpi.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "uq/store/journal.hpp"
#include "uq/core/sample_progress.hpp"

namespace rdea::uq {

namespace {

// kHalt (rank 0 → a worker): stop the sample in flight (a second signal, the deadline); kHalted
// (the worker's reply instead of kResult): it stopped, the sample stays pending for --resume.
enum Tag : int { kWork = 1, kStop = 2, kResult = 3, kError = 4, kHalt = 5, kHalted = 6 };

/// Sleeps between polls: from 0.1 ms, doubling to 5 ms (short samples wait little, long ones cost
/// nothing), so a blocked thread still sees a halt flag or a halt message within 5 ms.
class Backoff {
 public:
  void wait() {
    std::this_thread::sleep_for(std::chrono::microseconds(us_));
    us_ = std::min(us_ * 2, 5000);
  }

 private:
  int us_ = 100;
};

void check(int code, const char* what) {
  if (code != MPI_SUCCESS) {
    char message[MPI_MAX_ERROR_STRING];
    int length = 0;
    MPI_Error_string(code, message, &length);
    throw std::runtime_error(std::string("MPI: ") + what + ": " + std::string(message, static_cast<std::size_t>(length)));
  }
}

void send_text(const std::string& text, int to, int tag) {
  check(MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD), "send");
}

std::string receive_text(int from, int& tag) {
  MPI_Status status;
  check(MPI_Probe(from, MPI_ANY_TAG, MPI_COMM_WORLD, &status), "probe");
  int count = 0;
  MPI_Get_count(&status, MPI_CHAR, &count);
  std::string text(static_cast<std::size_t>(count), '\0');
  check(MPI_Recv(text.data(), count, MPI_CHAR, from, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "receive");
  tag = status.MPI_TAG;
  return text;
}

}  // namespace

bool launched_by_mpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMI_SIZE") != nullptr ||
         std::getenv("PMIX_RANK") != nullptr;
}

MpiSession::MpiSession() {
  int provided = 0;
  check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_MULTIPLE, &provided), "init");
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (provided < MPI_THREAD_MULTIPLE && size_ > 2) {
    // Rank 0 talks to each worker from its own thread; without MPI_THREAD_MULTIPLE that is unsafe.
    if (rank_ == 0) std::fprintf(stderr, "rdea: this MPI library does not provide MPI_THREAD_MULTIPLE; use at most 2 ranks\n");
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
}

MpiSession::~MpiSession() { MPI_Finalize(); }

bool MpiSession::all(bool ok) const {
  int local = ok ? 1 : 0, global = 0;
  MPI_Allreduce(&local, &global, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return global == 1;
}

void MpiSession::abort(int code) const {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

RunResult run_study_mpi(Study& study, RunOptions options, const MpiSession& mpi) {
  if (mpi.size() > 1) {
    options.remote_workers = static_cast<std::size_t>(mpi.size() - 1);
    options.remote = [](SampleRecord& record, std::size_t slot, const std::atomic<bool>& halt) {
      const int rank = static_cast<int>(slot) + 1;
      const unsigned long long index = record.index;
      check(MPI_Send(&index, 1, MPI_UNSIGNED_LONG_LONG, rank, kWork, MPI_COMM_WORLD), "send work");
      // Poll for the reply, so that a halt reaches the rank while its sample runs.
      bool halt_sent = false;
      for (Backoff backoff;; backoff.wait()) {
        int ready = 0;
        check(MPI_Iprobe(rank, MPI_ANY_TAG, MPI_COMM_WORLD, &ready, MPI_STATUS_IGNORE), "probe");
        if (ready != 0) break;
        if (!halt_sent && halt.load()) {
          const unsigned long long none = 0;
          check(MPI_Send(&none, 1, MPI_UNSIGNED_LONG_LONG, rank, kHalt, MPI_COMM_WORLD), "send halt");
          halt_sent = true;
        }
      }
      int tag = 0;
      const std::string reply = receive_text(rank, tag);
      if (tag == kHalted) {
        record.status = SampleStatus::pending;
        return;
      }
      if (tag == kError) throw std::runtime_error("rank " + std::to_string(rank) + ": " + reply);
      const std::uint32_t evaluations = record.evaluations;
      record = record_from_json(nlohmann::json::parse(reply));
      record.evaluations = evaluations;
    };
  }
  RunResult result;
  try {
    result = run_study(study, options);
  } catch (...) {
    for (int r = 1; r < mpi.size(); ++r) {
      const unsigned long long none = 0;
      MPI_Send(&none, 1, MPI_UNSIGNED_LONG_LONG, r, kStop, MPI_COMM_WORLD);
    }
    throw;
  }
  for (int r = 1; r < mpi.size(); ++r) {
    const unsigned long long none = 0;
    check(MPI_Send(&none, 1, MPI_UNSIGNED_LONG_LONG, r, kStop, MPI_COMM_WORLD), "send stop");
  }
  return result;
}

namespace {

/// Evaluates one sample on this worker rank while its main thread (the only one that calls MPI)
/// listens for rank 0's kHalt, which sets the sample's halt flag as a second signal does locally.
/// False if the sample was halted in flight (it stays pending); throws what is fatal.
bool evaluate_haltable(Study& study, SampleRecord& record, FieldValues& fields) {
  std::atomic<bool> halt{false};
  std::atomic<bool> done{false};
  std::exception_ptr fatal;
  SampleProgress board;
  board.set_halt_flag(&halt);
  board.start(record.index);
  std::thread evaluation([&] {
    try {
      evaluate_sample(study, record, fields, 1, &board);
    } catch (...) {  // evaluate_sample records sample failures; what escapes it is fatal
      fatal = std::current_exception();
    }
    done = true;
  });
  for (Backoff backoff; !done.load(); backoff.wait()) {
    int ready = 0;
    MPI_Status status;
    check(MPI_Iprobe(0, kHalt, MPI_COMM_WORLD, &ready, &status), "probe halt");
    if (ready != 0) {
      unsigned long long none = 0;
      check(MPI_Recv(&none, 1, MPI_UNSIGNED_LONG_LONG, 0, kHalt, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "receive halt");
      halt = true;
    }
  }
  evaluation.join();
  if (fatal) {
    try {
      std::rethrow_exception(fatal);
    } catch (const std::exception& e) {
      send_text(e.what(), 0, kError);
      throw;
    }
  }
  return !(halt.load() && record.status == SampleStatus::pending);
}

}  // namespace

void serve_samples(Study& study, const MpiSession& mpi) {
  (void)mpi;
  FieldValues fields;
  try {
    prepare_study(study);
  } catch (const std::exception& e) {
    // Report it on the first request, so rank 0 stops the study with this rank's reason.
    MPI_Status status;
    unsigned long long index = 0;
    MPI_Recv(&index, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
    if (status.MPI_TAG == kWork) send_text(std::string("set-up failed: ") + e.what(), 0, kError);
    throw;
  }
  while (true) {
    MPI_Status status;
    unsigned long long index = 0;
    check(MPI_Recv(&index, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &status), "receive work");
    if (status.MPI_TAG == kStop) return;
    if (status.MPI_TAG == kHalt) continue;  // sent as the last sample finished: nothing in flight
    SampleRecord record;
    record.index = static_cast<std::size_t>(index);
    if (!evaluate_haltable(study, record, fields)) {
      send_text("", 0, kHalted);
      continue;
    }
    send_text(record_to_json(record).dump(), 0, kResult);
  }
}

}  // namespace rdea::uq
