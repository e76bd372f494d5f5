#include "uq/store/series_store.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "uq/store/safe_file.hpp"

namespace rdea::uq {

namespace {
std::runtime_error io_error(const std::string& what, const std::string& path) {
  return std::runtime_error(what + " '" + path + "': " + std::strerror(errno));
}
}  // namespace

SeriesStore::SeriesStore(const std::filesystem::path& path, std::uint64_t keep_values) : path_(path.string()) {
  // Never through a symlink planted at the name: it could point outside the output directory.
  fd_ = open_no_follow(path, O_RDWR | O_CREAT, 0644, "the series store");
  struct stat st {};
  if (::fstat(fd_, &st) != 0) throw io_error("cannot stat the series store", path_);
  const std::uint64_t have = static_cast<std::uint64_t>(st.st_size) / sizeof(double);
  if (have < keep_values) {
    ::close(fd_);
    throw std::runtime_error("the series store '" + path_ + "' holds " + std::to_string(have) +
                             " values but the journal names " + std::to_string(keep_values));
  }
  if (::ftruncate(fd_, static_cast<off_t>(keep_values * sizeof(double))) != 0) throw io_error("cannot cut the series store", path_);
  end_ = keep_values;
}

SeriesStore::~SeriesStore() {
  if (fd_ >= 0) {
    ::fdatasync(fd_);
    ::close(fd_);
  }
}

std::vector<SeriesRef> SeriesStore::append(const std::vector<std::vector<double>>& series) {
  std::lock_guard guard(mutex_);
  std::vector<SeriesRef> refs;
  refs.reserve(series.size());
  std::uint64_t at = end_;
  for (const auto& s : series) {
    const char* data = reinterpret_cast<const char*>(s.data());
    const std::size_t bytes = s.size() * sizeof(double);
    std::size_t written = 0;
    while (written < bytes) {
      const ssize_t n = ::pwrite(fd_, data + written, bytes - written, static_cast<off_t>(at * sizeof(double) + written));
      if (n < 0) {
        if (errno == EINTR) continue;
        // Nothing names the partial block: the store stays consistent with the journal.
        throw io_error("cannot write the series store", path_);
      }
      written += static_cast<std::size_t>(n);
    }
    refs.push_back({at, s.size(), crc32_of(data, bytes)});
    at += s.size();
  }
  end_ = at;
  return refs;
}

void SeriesStore::read(const SeriesRef& ref, std::vector<double>& out) const {
  out.resize(ref.length);
  char* data = reinterpret_cast<char*>(out.data());
  const std::size_t bytes = ref.length * sizeof(double);
  std::size_t done = 0;
  while (done < bytes) {
    const ssize_t n = ::pread(fd_, data + done, bytes - done, static_cast<off_t>(ref.offset * sizeof(double) + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      throw std::runtime_error("the series store '" + path_ + "' is shorter than the journal says (block at " +
                               std::to_string(ref.offset) + ", " + std::to_string(ref.length) + " values)");
    }
    done += static_cast<std::size_t>(n);
  }
  if (ref.crc && crc32_of(data, bytes) != *ref.crc) {
    throw std::runtime_error("the series store '" + path_ + "' is damaged: the block at " + std::to_string(ref.offset) +
                             " (" + std::to_string(ref.length) + " values) does not match its checksum");
  }
}

bool SeriesStore::intact(const SeriesRef& ref) const {
  if (ref.offset + ref.length > size()) return false;
  if (!ref.crc) return true;
  std::vector<double> block;
  try {
    read(ref, block);
  } catch (const std::runtime_error&) {
    return false;
  }
  return true;
}

std::uint64_t SeriesStore::size() const {
  std::lock_guard guard(mutex_);
  return end_;
}

void SeriesStore::sync() { ::fdatasync(fd_); }

}  // namespace rdea::uq
