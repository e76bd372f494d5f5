#include "uq/store/journal.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "uq/store/safe_file.hpp"

namespace rdea::uq {

using nlohmann::json;

namespace {

std::runtime_error system_error(const std::string& what, const std::filesystem::path& path) {
  return std::runtime_error(what + " '" + path.string() + "': " + std::strerror(errno));
}

/// Whether any line of the journal has a "crc" key. Written lines are sorted-key JSON whose
/// strings are escaped, so the text `"crc":` appears in a line exactly where an object has that
/// key. Journals written before the checksums have none, and are read as they are.
/// The header (first line) is skipped: its study may have a parameter named "crc".
bool has_checksums(std::istream& in) {
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    if (line.find("\"crc\":") != std::string::npos) return true;
  }
  return false;
}

}  // namespace

json with_checksum(json value) {
  const std::string text = value.dump();
  value["crc"] = crc32_of(text.data(), text.size());
  return value;
}

bool checksum_matches(const json& value) {
  if (!value.is_object() || !value.contains("crc")) return false;
  const json& crc = value["crc"];
  json body = value;
  body.erase("crc");
  const std::string text = body.dump();
  return crc.is_number_unsigned() && crc32_of(text.data(), text.size()) == crc.get<std::uint32_t>();
}

json record_to_json(const SampleRecord& r) {
  json line;
  line["i"] = r.index;
  line["ok"] = r.status == SampleStatus::done;
  if (r.status == SampleStatus::failed) line["error"] = r.error;
  line["in"] = r.inputs;
  line["out"] = r.scalars;
  if (!r.series_at.empty()) {
    // The values are in series.bin (series_store.hpp); the line says where.
    json at = json::array();
    for (const auto& ref : r.series_at) {
      at.push_back(ref.crc ? json{ref.offset, ref.length, *ref.crc} : json{ref.offset, ref.length});
    }
    line["series_at"] = std::move(at);
  } else {
    line["series"] = r.series;  // an MPI worker's message, or a model without series
  }
  json diag = json::array();
  for (const auto& [name, value] : r.diagnostics) diag.push_back({name, value});
  line["diag"] = diag;
  line["wall_s"] = r.wall_s;
  return line;
}

namespace {
/// JSON has no NaN: a null read back (a NaN input or diagnostic written as null) becomes NaN.
std::vector<double> doubles(const json& array) {
  std::vector<double> out;
  out.reserve(array.size());
  for (const auto& v : array) out.push_back(v.is_null() ? std::nan("") : v.get<double>());
  return out;
}
}  // namespace

SampleRecord record_from_json(const json& value) {
  SampleRecord r;
  r.index = value.at("i").get<std::size_t>();
  r.status = value["ok"].get<bool>() ? SampleStatus::done : SampleStatus::failed;
  r.error = value.value("error", std::string());
  r.inputs = doubles(value["in"]);
  r.scalars = doubles(value["out"]);
  if (value.contains("series")) {
    for (const auto& s : value["series"]) r.series.push_back(doubles(s));
  }
  if (value.contains("series_at")) {
    for (const auto& ref : value["series_at"]) {
      SeriesRef s{ref.at(0).get<std::uint64_t>(), ref.at(1).get<std::uint64_t>(), std::nullopt};
      if (ref.size() > 2) s.crc = ref.at(2).get<std::uint32_t>();
      r.series_at.push_back(s);
    }
  }
  for (const auto& d : value["diag"]) {
    r.diagnostics.emplace_back(d[0].get<std::string>(), d[1].is_null() ? std::nan("") : d[1].get<double>());
  }
  r.wall_s = value["wall_s"].get<double>();
  return r;
}

JournalContents Journal::read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw system_error("cannot read journal", path);
  const bool checksummed = has_checksums(in);
  in.clear();
  in.seekg(0);
  JournalContents contents;
  std::string line;
  std::size_t line_number = 0;
  std::uintmax_t offset = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const bool complete = !in.eof();  // getline stopped at a '\n'
    json value;
    try {
      value = json::parse(line);
    } catch (const json::parse_error&) {
      if (!complete) {
        contents.torn_tail = true;
        break;
      }
      throw std::runtime_error("journal '" + path.string() + "' is corrupt at line " +
                               std::to_string(line_number) + " (only the last line may be incomplete)");
    }
    if (!complete) {  // parses, but its newline never reached the disk
      contents.torn_tail = true;
      break;
    }
    offset += line.size() + 1;
    if (line_number == 1) {
      if (!value.is_object() || !value.contains("rdea_journal")) {
        throw std::runtime_error("'" + path.string() + "' is not an rdea journal");
      }
      contents.header = std::move(value);
      continue;
    }
    // A result line carries the CRC-32 of its text without it (written by finished()); one that
    // does not match was changed on disk and is not used (not even its sample index): the sample
    // it names runs again. In a journal whose lines have checksums, a result line without one
    // (its key removed) is just as untrustworthy; start lines ("s") never have one.
    const bool is_result = value.is_object() && !value.contains("s");
    const bool has_crc = value.is_object() && value.contains("crc");
    if ((has_crc && !checksum_matches(value)) || (checksummed && is_result && !has_crc)) {
      const json i = value.is_object() ? value.value("i", json()) : json();
      contents.damaged.push_back({line_number, i.is_number_unsigned() ? i.get<std::size_t>() : SIZE_MAX});
      continue;
    }
    const std::size_t index = value.contains("s") ? value["s"].get<std::size_t>() : value.at("i").get<std::size_t>();
    if (index >= contents.records.size()) {
      contents.records.resize(index + 1);
      for (std::size_t k = 0; k < contents.records.size(); ++k) contents.records[k].index = k;
    }
    SampleRecord& r = contents.records[index];
    if (value.contains("s")) {
      ++r.evaluations;
      continue;
    }

    const std::uint32_t evaluations = r.evaluations;
    r = record_from_json(value);
    r.evaluations = evaluations;
  }
  if (contents.header.is_null()) {
    throw std::runtime_error("journal '" + path.string() + "' has no header line");
  }
  contents.valid_bytes = offset;
  return contents;
}

Journal Journal::create(const std::filesystem::path& path, const json& header, bool fsync_always) {
  // The journal appears with its header or not at all (a kill between creating it and writing the
  // header left an empty journal that --resume could not read); commit_new refuses a taken name,
  // a symlink included, as O_EXCL did.
  {
    AtomicFile first(path);
    first.write(header.dump() + '\n');
    first.commit_new("the journal");
  }
  const int fd = open_no_follow(path, O_WRONLY | O_APPEND, 0, "the journal");
  return Journal(fd, path.string(), fsync_always);
}

Journal Journal::reopen(const std::filesystem::path& path, std::uintmax_t valid_bytes, bool fsync_always) {
  const int fd = open_no_follow(path, O_WRONLY | O_APPEND, 0, "the journal");
  if (::ftruncate(fd, static_cast<off_t>(valid_bytes)) != 0) {
    ::close(fd);
    throw system_error("cannot cut the torn last line of journal", path);
  }
  return Journal(fd, path.string(), fsync_always);
}

Journal::Journal(Journal&& other) noexcept
    : fd_(other.fd_), path_(std::move(other.path_)), fsync_always_(other.fsync_always_), last_sync_(other.last_sync_) {
  other.fd_ = -1;
}

Journal::~Journal() {
  if (fd_ >= 0) {
    ::fdatasync(fd_);
    ::close(fd_);
  }
}

void Journal::append(const std::string& line) {
  // One write() per line: a killed process leaves whole lines plus at most one torn tail.
  std::size_t written = 0;
  while (written < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + written, line.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      // The lines before this one are whole and stay; a torn tail is cut off by --resume.
      throw std::runtime_error("cannot write the journal '" + path_ + "': " + std::strerror(errno) +
                               "; what it recorded so far is kept, free space and run again with --resume");
    }
    written += static_cast<std::size_t>(n);
  }
  const auto now = std::chrono::steady_clock::now();
  if (fsync_always_ || now - last_sync_ > std::chrono::seconds(1)) {
    ::fdatasync(fd_);
    last_sync_ = now;
  }
}

void Journal::started(std::size_t index) {
  const std::string line = json{{"s", index}}.dump() + '\n';
  std::lock_guard lock(mutex_);
  append(line);
}

void Journal::finished(const SampleRecord& record) { append_checksummed(record_to_json(record)); }

void Journal::append_checksummed(const json& value) {
  const std::string line = with_checksum(value).dump() + '\n';
  std::lock_guard lock(mutex_);
  append(line);
}

void Journal::sync() {
  std::lock_guard lock(mutex_);
  if (::fdatasync(fd_) != 0) throw std::runtime_error(std::string("cannot sync the journal: ") + std::strerror(errno));
  last_sync_ = std::chrono::steady_clock::now();
}

}  // namespace rdea::uq
