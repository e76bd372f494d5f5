#include "apps/export_csv.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ostream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "uq/store/hdf5_file.hpp"
#include "uq/store/journal.hpp"
#include "uq/store/safe_file.hpp"

namespace rdea::app {

namespace {

namespace fs = std::filesystem;

/// A number that reads back bitwise (NaN: an empty cell).
std::string number(double v) {
  if (std::isnan(v)) return "";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

/// RFC 4180: quoted, quotes doubled.
std::string quoted(const std::string& text) {
  std::string q = "\"";
  for (char c : text) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string with_unit(const uq::Hdf5File& h5, const std::string& object, const std::string& name) {
  const std::string unit = h5.has_attribute(object, "unit") ? h5.read_string_attribute(object, "unit") : "";
  return quoted(unit.empty() ? name : name + " [" + unit + "]");
}

void write_samples(const uq::Hdf5File& h5, std::ostream& f) {
  const std::vector<double> status = h5.read_doubles("/samples/status");
  const std::vector<std::uint64_t> seed = h5.read_uint64("/samples/seed");  // 64 bits: not through a double
  const std::vector<double> wall = h5.read_doubles("/samples/wall_time");
  const std::vector<std::string> error = h5.read_strings("/samples/error");
  std::vector<std::string> header{"index", "status", "seed", "\"wall_time [s]\""};
  std::vector<std::vector<double>> columns;
  for (const char* group : {"/inputs", "/outputs", "/diagnostics"}) {
    if (!h5.exists(group)) continue;
    for (const auto& name : h5.list(group)) {
      const std::string object = std::string(group) + "/" + name;
      header.push_back(with_unit(h5, object, name));
      columns.push_back(h5.read_doubles(object));
    }
  }
  for (std::size_t c = 0; c < header.size(); ++c) f << (c > 0 ? "," : "") << header[c];
  f << ",error\n";
  static const char* const kStatus[] = {"pending", "done", "failed"};
  for (std::size_t i = 0; i < status.size(); ++i) {
    const auto s = static_cast<int>(status[i]);
    f << i << "," << (s >= 0 && s <= 2 ? kStatus[s] : "?") << "," << seed[i] << ","
      << number(wall[i]);
    for (const auto& column : columns) f << "," << number(column[i]);
    f << "," << (i < error.size() && !error[i].empty() ? quoted(error[i]) : "") << "\n";
  }
}

void write_series(const uq::Hdf5File& h5, const std::string& name, std::ostream& f) {
  const std::string values_path = "/series/" + name + "/values";
  const std::vector<double> lengths = h5.read_doubles("/series/" + name + "/length");
  const std::vector<double> values = h5.read_doubles(values_path);
  const std::size_t width = lengths.empty() ? 0 : values.size() / lengths.size();
  const bool axis = h5.has_attribute(values_path, "axis") && h5.has_attribute(values_path, "axis_step");
  const double step = axis ? h5.read_double_attribute(values_path, "axis_step") : 0.0;
  f << "index,k";
  if (axis) f << "," << quoted(h5.read_string_attribute(values_path, "axis"));
  f << "," << with_unit(h5, values_path, name) << "\n";
  for (std::size_t i = 0; i < lengths.size(); ++i) {
    for (std::size_t k = 0; k < static_cast<std::size_t>(lengths[i]) && k < width; ++k) {
      f << i << "," << k;
      if (axis) f << "," << number(static_cast<double>(k) * step);
      f << "," << number(values[i * width + k]) << "\n";
    }
  }
}

/// A multi-fidelity study's estimates, one row per output.
void write_estimates(const nlohmann::json& summary, std::ostream& out) {
  out << "output,unit,estimate,std_error,half_width,lower,upper,dof,equivalent_plain_samples,finest_samples,"
         "finest_mean,finest_half_width\n";
  auto cell = [](const nlohmann::json& e, const nlohmann::json::json_pointer& at) {
    return e.contains(at) && e[at].is_number() ? number(e[at].get<double>()) : std::string();
  };
  using P = nlohmann::json::json_pointer;
  for (const auto& [name, e] : summary["outputs"].items()) {
    out << quoted(name) << ',' << quoted(e.value("unit", std::string())) << ',' << cell(e, P("/mean")) << ','
        << cell(e, P("/std_error")) << ',' << cell(e, P("/half_width")) << ',' << cell(e, P("/interval/0")) << ','
        << cell(e, P("/interval/1")) << ',' << cell(e, P("/dof")) << ',' << cell(e, P("/equivalent_plain_samples"))
        << ',' << cell(e, P("/plain/samples")) << ',' << cell(e, P("/plain/mean")) << ','
        << cell(e, P("/plain/half_width")) << '\n';
  }
}

/// The default DIR/csv (and its series/) must be rdea's own directories: a symlink planted there
/// would send the export outside the study's directory. An explicit --to is the user's choice.
void refuse_planted_link(const fs::path& dir, const fs::path& target) {
  if (target != dir / "csv") return;
  for (const fs::path& p : {target, target / "series"}) {
    std::error_code ec;
    if (fs::is_symlink(fs::symlink_status(p, ec))) {
      throw std::runtime_error("rdea export: '" + p.string() + "' is a symbolic link, and rdea does not write " +
                               "through one; remove it, or give the directory to write with --to");
    }
  }
}

/// Whether another process holds DIR/.lock (a running `rdea run`).
bool study_running(const fs::path& dir) {
  const int fd = ::open((dir / ".lock").c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return held;
}

/// results.h5 is rebuilt from the journal at checkpoints and at the end: a study that is running
/// or was killed has finished samples the file does not hold yet. Exporting it would write the
/// last checkpoint as if it were the study (199 done and 101 "pending" where the journal held 232).
void refuse_stale_results(const fs::path& dir, const uq::Hdf5File& h5) {
  const fs::path journal = dir / "journal.jsonl";
  if (!fs::is_regular_file(journal)) return;
  std::size_t in_journal = 0, in_h5 = 0;
  try {
    for (const auto& r : uq::Journal::read(journal).records) in_journal += r.status != uq::SampleStatus::pending ? 1 : 0;
  } catch (const std::exception&) {
    return;  // a damaged journal is --resume's to report; results.h5 is what there is
  }
  for (double s : h5.read_doubles("/samples/status")) in_h5 += s != 0.0 ? 1 : 0;
  if (in_journal <= in_h5) return;
  const bool running = study_running(dir);
  throw std::invalid_argument(
      "'" + (dir / "journal.jsonl").string() + "' holds " + std::to_string(in_journal) + " finished samples, '" +
      (dir / "results.h5").string() + "' (its last checkpoint) " + std::to_string(in_h5) + ": the study " +
      (running ? "is running; export it when it ends (or after its next checkpoint, /output/checkpoint_s)"
               : "was stopped before results.h5 caught up (killed?); bring it up to date with rdea run STUDY --resume "
                 "--out '" + dir.string() + "' (it runs the pending samples too), then export"));
}

}  // namespace

std::vector<fs::path> export_csv(const fs::path& dir, const fs::path& out) {
  const fs::path h5_path = dir / "results.h5";
  if (!fs::is_regular_file(h5_path)) {
    throw std::runtime_error("rdea export: " + h5_path.string() + " not found (give the output directory of a study)");
  }
  const uq::Hdf5File h5(h5_path, uq::Hdf5File::Mode::read_only);
  const std::string format = h5.has_attribute("/", "format") ? h5.read_string_attribute("/", "format") : "";
  const fs::path target = out.empty() ? dir / "csv" : out;
  refuse_planted_link(dir, target);
  if (format == "rdea-sweep" && !out.empty()) {
    throw std::invalid_argument("--to names one study's export; a sweep writes each design point's into its own "
                                "DIR/point_KKK/csv (export a point's directory with --to instead)");
  }
  if (format == "rdea-sweep" || format == "rdea-multifidelity") {
    // Each point of a sweep, or each level's run, is a study of its own, in its own directory.
    const auto summary = nlohmann::json::parse(h5.read_string_attribute("/", "summary"));
    const bool sweep = format == "rdea-sweep";
    std::vector<fs::path> written;
    for (const auto& sub : sweep ? summary["sweep"]["points"] : summary["runs"]) {
      const auto name = sub[sweep ? "dir" : "name"].get<std::string>();
      for (auto& p : export_csv(dir / name)) written.push_back(std::move(p));
    }
    if (!sweep) {  // and the estimates beside them
      fs::create_directories(target);
      uq::AtomicFile file(target / "estimates.csv");
      write_estimates(summary, file.stream());
      file.commit();
      written.push_back(target / "estimates.csv");
    }
    return written;
  }
  refuse_stale_results(dir, h5);
  // Every file goes to its temporary first and the previous export is replaced only when all are
  // complete: a full disk, a file-size limit or a kill part way leaves the last export whole.
  fs::create_directories(target / "series");
  uq::AtomicFileSet files;
  auto& samples = files.add(target / "samples.csv");
  write_samples(h5, samples.stream());
  samples.finish();  // a full disk is reported here, naming samples.csv, before the curves are formatted
  if (h5.exists("/series")) {
    for (const auto& name : h5.list("/series")) {
      auto& file = files.add(target / "series" / (name + ".csv"));
      write_series(h5, name, file.stream());
      file.finish();  // closes it: a study with many curves does not hold a descriptor per curve
    }
  }
  files.commit_all();
  return {target};
}

}  // namespace rdea::app
