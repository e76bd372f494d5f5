#pragma once
/// series.bin: the samples' curves (series outputs) as raw float64 blocks appended in the order
/// samples finish, so neither memory nor the journal holds them. A journal line names each of
/// its sample's blocks (offset, length, in values, and the block's CRC-32); results.h5 is
/// assembled from here one row at a time. A block is appended before its journal line, so a killed run leaves at most a tail no
/// journal line names, and reopening cuts it off.

#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "uq/store/checksum.hpp"

namespace rdea::uq {

/// Where one series of one sample lies in series.bin [values, not bytes].
struct SeriesRef {
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  /// zlib's CRC-32 of the block's bytes; journals before it was kept have none.
  std::optional<std::uint32_t> crc;
  bool operator==(const SeriesRef&) const = default;
};


class SeriesStore {
 public:
  /// Opens (creating if absent) `path` for appending, cut to `keep_values` values (what the
  /// journal names; 0 for a new study).
  SeriesStore(const std::filesystem::path& path, std::uint64_t keep_values);
  ~SeriesStore();
  SeriesStore(const SeriesStore&) = delete;
  SeriesStore& operator=(const SeriesStore&) = delete;

  /// Thread-safe. Appends each series as one block and returns where they went.
  std::vector<SeriesRef> append(const std::vector<std::vector<double>>& series);
  /// Thread-safe. Reads one block into `out` (resized). Throws if the file is shorter or the
  /// block's bytes do not match its CRC-32.
  void read(const SeriesRef& ref, std::vector<double>& out) const;
  /// Whether the block is whole: in the file and matching its CRC-32 (a block without one: in
  /// the file).
  [[nodiscard]] bool intact(const SeriesRef& ref) const;
  /// Values in the file [values].
  [[nodiscard]] std::uint64_t size() const;
  [[nodiscard]] const std::string& path() const { return path_; }
  /// Forces what was written to disk (fdatasync).
  void sync();

 private:
  int fd_ = -1;
  std::string path_;
  std::uint64_t end_ = 0;  // values
  mutable std::mutex mutex_;
};

}  // namespace rdea::uq
