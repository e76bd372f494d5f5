#include "uq/store/safe_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <streambuf>

namespace rdea::uq {

namespace fs = std::filesystem;

namespace {

std::runtime_error cannot_write(const fs::path& path, int error) {
  return std::runtime_error("cannot write '" + path.string() + "': " + std::strerror(error));
}

/// Writes all of `size` bytes or returns the errno that stopped it (EFBIG, ENOSPC, EIO, ...):
/// write(2) may write less than asked on a nearly full disk, so a short count is retried.
int write_fully(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return 0;
}

/// 0 or the errno of syncing the directory `dir` (makes a rename in it durable).
int fsync_directory(const fs::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return errno;
  const int failed = ::fsync(fd) != 0 ? errno : 0;
  ::close(fd);
  return failed;
}

}  // namespace

fs::path temporary_beside(const fs::path& path) {
  // Built by appending: GCC 12 at -O3 warns falsely (-Wrestrict) on "." + std::string.
  std::string name = ".";
  name += path.filename().string();
  name += ".tmp";
  return path.parent_path() / name;
}

/// "cannot open WHAT 'PATH': ..." for an open (or a link) of `path` that failed with `error`.
[[noreturn]] void throw_open_error(const fs::path& path, int error, const std::string& what) {
  std::error_code ec;
  // ELOOP is O_NOFOLLOW's answer for a symlink (some systems say EMLINK or EFTYPE).
  if (fs::is_symlink(fs::symlink_status(path, ec))) {
    throw std::runtime_error("cannot open " + what + " '" + path.string() +
                             "': it is a symbolic link, and rdea does not write through one (it could point "
                             "outside the output directory); remove it and run again");
  }
  throw std::runtime_error("cannot open " + what + " '" + path.string() + "': " + std::strerror(error));
}

int open_no_follow(const fs::path& path, int flags, mode_t mode, const std::string& what) {
  const int fd = ::open(path.c_str(), flags | O_NOFOLLOW | O_CLOEXEC, mode);
  if (fd >= 0) return fd;
  throw_open_error(path, errno, what);
}

void commit_file(const fs::path& tmp, const fs::path& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot replace '" + path.string() + "': " + ec.message());
  }
  if (const int failed = fsync_directory(path.parent_path()); failed != 0 && failed != EINVAL) {
    throw cannot_write(path, failed);  // renamed, but the directory entry may not be on disk
  }
}

/// A streambuf over the temporary's descriptor that keeps the first errno of a failed write.
struct AtomicFile::Impl final : std::streambuf {
  int fd = -1;
  int error = 0;  ///< first failure, reported by finish()
  bool finished = false;
  bool committed = false;
  fs::path tmp;
  std::array<char, 1 << 16> buffer{};
  std::ostream out{this};

  Impl() { setp(buffer.data(), buffer.data() + buffer.size()); }

  bool drain() {
    const auto size = static_cast<std::size_t>(pptr() - pbase());
    setp(buffer.data(), buffer.data() + buffer.size());
    if (error == 0 && size > 0) error = write_fully(fd, buffer.data(), size);
    return error == 0;
  }
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }
};

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)), impl_(std::make_unique<Impl>()) {
  impl_->tmp = temporary_beside(path_);
  // O_EXCL: the temporary is a file this process created, never whatever sits at its name. A
  // stale one (a killed write) or a planted symlink is unlinked first: unlink removes the link,
  // not what it points to.
  for (int attempt = 0; attempt < 3 && impl_->fd < 0; ++attempt) {
    impl_->fd = ::open(impl_->tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (impl_->fd < 0 && errno == EEXIST) ::unlink(impl_->tmp.c_str());
    else if (impl_->fd < 0) throw cannot_write(path_, errno);
  }
  if (impl_->fd < 0) throw cannot_write(path_, EEXIST);
}

AtomicFile::~AtomicFile() {
  if (!impl_) return;
  if (impl_->fd >= 0) ::close(impl_->fd);
  if (!impl_->committed) ::unlink(impl_->tmp.c_str());
}

std::ostream& AtomicFile::stream() { return impl_->out; }

void AtomicFile::finish() {
  if (impl_->finished) return;
  impl_->finished = true;
  impl_->out.flush();
  int error = impl_->error;
  if (error == 0 && !impl_->out) error = EIO;  // a formatting failure without a write error
  // fsync: a disk that fills while the kernel writes the file back reports it here (ENOSPC, EIO).
  if (error == 0 && ::fsync(impl_->fd) != 0) error = errno;
  if (::close(impl_->fd) != 0 && error == 0) error = errno;
  impl_->fd = -1;
  if (error != 0) throw cannot_write(path_, error);
}

void AtomicFile::commit() {
  finish();
  impl_->committed = true;  // commit_file removes the temporary itself if the rename fails
  commit_file(impl_->tmp, path_);
}

void AtomicFile::commit_new(const std::string& what) {
  finish();
  impl_->committed = true;
  // link() fails on a taken name (a file or a symlink, never followed) as O_EXCL does.
  const int linked = ::link(impl_->tmp.c_str(), path_.c_str());
  const int error = errno;
  ::unlink(impl_->tmp.c_str());
  if (linked != 0) throw_open_error(path_, error, what);
  if (const int failed = fsync_directory(path_.parent_path()); failed != 0 && failed != EINVAL) {
    throw cannot_write(path_, failed);
  }
}

void write_file_atomically(const fs::path& path, std::string_view text) {
  AtomicFile file(path);
  file.write(text);
  file.commit();
}

AtomicFile& AtomicFileSet::add(const fs::path& path) {
  files_.push_back(std::make_unique<AtomicFile>(path));
  return *files_.back();
}

void AtomicFileSet::commit_all() {
  for (auto& f : files_) f->finish();  // every file complete before the first is replaced
  for (auto& f : files_) f->commit();
}

}  // namespace rdea::uq
