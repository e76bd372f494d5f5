#pragma once
/// The journal: an append-only JSON-lines file in the output directory that is the durable
/// record of a running study (journal.jsonl) and, with the same writer and checksums, of a
/// calibration's evaluations (calibration.jsonl, uq/calibration/calibration_run.hpp). A sample's "start" line is written before it runs and its result
/// line right after, each with one write() call, so a killed process loses nothing finished; a
/// torn last line (the process died mid-write) is detected and dropped on resume.
/// results.h5 is rewritten from these records at checkpoints and at the end.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "uq/core/model.hpp"
#include "uq/store/series_store.hpp"

namespace rdea::uq {

enum class SampleStatus : std::int8_t { pending = 0, done = 1, failed = 2 };

/// Everything recorded about one sample.
struct SampleRecord {
  std::size_t index = 0;
  SampleStatus status = SampleStatus::pending;
  std::uint32_t evaluations = 0;  ///< times this sample was started, over all runs
  std::string error;              ///< why it failed
  std::vector<double> inputs;     ///< values of the study's parameters
  std::vector<double> scalars;    ///< declared scalar outputs, in order
  /// Declared series outputs, in order, while they travel from the model (or an MPI worker) to
  /// the runner; once in series.bin they are dropped here and `series_at` says where they are.
  std::vector<std::vector<double>> series;
  std::vector<SeriesRef> series_at;
  SampleDiagnostics diagnostics;
  double wall_s = 0.0;  ///< model evaluation time [s]
};

/// A result line of the journal (also the message an MPI worker sends back), and its inverse;
/// numbers keep round-trip precision.
nlohmann::json record_to_json(const SampleRecord& record);
SampleRecord record_from_json(const nlohmann::json& line);

/// A result line's checksum, in both journals: "crc", the CRC-32 of the line's JSON text without
/// that key. with_checksum adds it; checksum_matches checks a line read back.
nlohmann::json with_checksum(nlohmann::json value);
bool checksum_matches(const nlohmann::json& value);

struct JournalContents {
  nlohmann::json header;              ///< first line: format, version, resolved study
  std::vector<SampleRecord> records;  ///< by sample index, as many as the highest index seen + 1
  std::uintmax_t valid_bytes = 0;     ///< length of the file up to the last complete line
  bool torn_tail = false;             ///< the last line was incomplete (and is ignored)
  /// Result lines whose text does not match their CRC-32 (line number, the sample they name):
  /// not used, so those samples run again unless an earlier intact line records them.
  std::vector<std::pair<std::size_t, std::size_t>> damaged;
};

class Journal {
 public:
  /// Reads a journal written by an earlier run. Throws std::runtime_error if it is not a journal
  /// or a line other than the last is corrupt.
  static JournalContents read(const std::filesystem::path& path);

  /// Creates a new journal whose first line is `header`.
  static Journal create(const std::filesystem::path& path, const nlohmann::json& header, bool fsync_always);
  /// Reopens a journal for appending, first cutting off a torn last line at `valid_bytes`.
  static Journal reopen(const std::filesystem::path& path, std::uintmax_t valid_bytes, bool fsync_always);

  Journal(Journal&& other) noexcept;
  Journal& operator=(Journal&&) = delete;
  Journal(const Journal&) = delete;
  ~Journal();

  /// Thread-safe. Records that sample `index` is about to run.
  void started(std::size_t index);
  /// Thread-safe. Records the outcome of a sample.
  void finished(const SampleRecord& record);
  /// Thread-safe. Appends one line, `value` with_checksum (what finished() writes for a sample).
  void append_checksummed(const nlohmann::json& value);
  /// Forces what was written to disk (fdatasync).
  void sync();

 private:
  Journal(int fd, std::string path, bool fsync_always) : fd_(fd), path_(std::move(path)), fsync_always_(fsync_always) {}
  void append(const std::string& line);

  int fd_ = -1;
  std::string path_;  ///< for messages
  bool fsync_always_ = false;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point last_sync_{};
};

}  // namespace rdea::uq
