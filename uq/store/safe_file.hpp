#pragma once
/// Safe writes: every file rdea writes whole (results.h5, summary.json, estimate.json,
/// evaluations.csv, calibration files, CSV exports, allocation.json) goes through AtomicFile —
/// a temporary in the same directory, created by rdea itself (O_CREAT | O_EXCL | O_NOFOLLOW, so a
/// symlink planted at its name is never followed), checked after every write, fsync'ed, closed
/// and only then renamed over the destination. rename() replaces a symlink at the destination
/// instead of writing through it. A reader therefore sees the previous complete file or the new
/// one, never a truncated one, and a full disk or a file-size limit is an exception naming the
/// file (the CLI turns it into exit 1, "cannot write ...").
///
/// Files that stay open for appending (the journals, series.bin) use open_no_follow().

#include <sys/types.h>

#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace rdea::uq {

/// ".NAME.tmp" beside `path`: one fixed name per destination, so a temporary left by a killed
/// process is replaced by the next write instead of piling up.
std::filesystem::path temporary_beside(const std::filesystem::path& path);

/// open(2) that refuses a symbolic link at `path` (O_NOFOLLOW) with a message naming the path
/// and `what` ("the journal"); other failures name errno's reason. Adds O_CLOEXEC.
int open_no_follow(const std::filesystem::path& path, int flags, mode_t mode, const std::string& what);

/// Renames the finished temporary `tmp` over `path` once its bytes are on disk (fsync of the file,
/// then of the directory, so the rename itself survives a crash). Removes `tmp` on failure.
void commit_file(const std::filesystem::path& tmp, const std::filesystem::path& path);

/// One file written through a temporary beside it. Write through stream() (or write()), then
/// finish() and commit(); a destructor without commit() removes the temporary, so an exception
/// leaves the old file as it was.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// A buffered stream into the temporary; a failed write(2) sets badbit and is reported by finish().
  std::ostream& stream();
  void write(std::string_view bytes) { stream() << bytes; }
  /// Flushes, fsyncs and closes the temporary; throws "cannot write 'PATH': REASON" on any failure.
  void finish();
  /// finish() if not done yet, then renames the temporary over the destination.
  void commit();
  /// finish() if not done yet, then gives the temporary the destination's name only if that name is
  /// free (link(2), no file or symlink replaced): the file appears whole or not at all. Throws
  /// "cannot open WHAT 'PATH': ..." as open_no_follow with O_EXCL would.
  void commit_new(const std::string& what);

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  struct Impl;
  std::filesystem::path path_;
  std::unique_ptr<Impl> impl_;
};

/// Writes `text` to `path` through an AtomicFile.
void write_file_atomically(const std::filesystem::path& path, std::string_view text);

/// Several files replaced together (a CSV export): each is written to its temporary and finished
/// as it is produced; commit_all() renames them only when every one is complete, so a failure or a
/// kill before it leaves every previous file as it was.
class AtomicFileSet {
 public:
  /// A new file of the set (its directory must exist).
  AtomicFile& add(const std::filesystem::path& path);
  void commit_all();

 private:
  std::vector<std::unique_ptr<AtomicFile>> files_;  ///< pointers: add()'s references stay valid
};

}  // namespace rdea::uq
