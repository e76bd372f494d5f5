#include "uq/calibration/calibration_run.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>
#include <gsl/gsl_cdf.h>
#include <nlopt.hpp>

#include "rdea_version.hpp"
#include "uq/calibration/calibration_diagnosis.hpp"
#include "uq/calibration/calibration_envelope.hpp"
#include "uq/calibration/calibration_pool.hpp"
#include "uq/store/results.hpp"
#include "uq/store/safe_file.hpp"

namespace rdea::uq {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct Interrupted {};

/// ln(ratio) for ratio ≥ 0.1, continued below by its tangent there (continuous with its slope), so
/// a value far below its target or of the wrong sign still gives a finite, growing miss.
double log_miss(double ratio) {
  constexpr double floor = 0.1;
  return ratio >= floor ? std::log(ratio) : std::log(floor) + (ratio - floor) / floor;
}

std::string eval_dir_name(std::size_t k) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "eval_%03zu", k);
  return buffer;
}

json nan_to_null(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(std::isfinite(x) ? json(x) : json(nullptr));
  return a;
}

std::vector<double> null_to_nan(const json& a) {
  std::vector<double> v;
  for (const auto& x : a) v.push_back(x.is_number() ? x.get<double>() : std::nan(""));
  return v;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

/// The statistic `name` of one output's summary entry, NaN if absent.
double statistic_of(const json& entry, const std::string& name) {
  const json* v = nullptr;
  if (name == "p50") {
    if (entry.contains("percentiles") && entry["percentiles"].contains("50")) v = &entry["percentiles"]["50"];
  } else if (entry.contains(name)) {
    v = &entry[name];
  }
  return v != nullptr && v->is_number() ? v->get<double>() : std::nan("");
}

}  // namespace

json evaluation_to_json(const EvaluationRecord& r) {
  json j = {{"k", r.index}, {"phase", r.phase}, {"z", r.z}, {"x", r.x}, {"changes", r.changes}, {"y", nan_to_null(r.y)},
            {"objective", r.objective}, {"ok", r.ok}, {"error", r.error}, {"wall_s", r.wall_s}};
  if (!r.used.empty()) {
    j["used"] = r.used;
    j["evaluated"] = r.evaluated;
  }
  if (!r.se.empty()) {
    j["se"] = nan_to_null(r.se);
    j["dof"] = r.dof;
    j["prediction"] = r.prediction;
  }
  if (std::any_of(r.members.begin(), r.members.end(), [](const std::vector<double>& m) { return !m.empty(); })) {
    j["members"] = r.members;
  }
  return j;
}

EvaluationRecord evaluation_from_json(const json& j) {
  EvaluationRecord r;
  r.index = j.at("k").get<std::size_t>();
  r.phase = j.at("phase").get<std::string>();
  r.z = j.at("z").get<std::vector<double>>();
  r.x = j.at("x").get<std::vector<double>>();
  r.changes = j.at("changes");
  r.y = null_to_nan(j.at("y"));
  r.objective = j.at("objective").get<double>();
  r.ok = j.at("ok").get<bool>();
  r.error = j.at("error").get<std::string>();
  r.wall_s = j.at("wall_s").get<double>();
  if (j.contains("used")) {
    r.used = j.at("used").get<std::vector<std::size_t>>();
    r.evaluated = j.at("evaluated").get<std::vector<std::size_t>>();
  }
  if (j.contains("se")) {
    r.se = null_to_nan(j.at("se"));
    r.dof = j.at("dof").get<std::vector<double>>();
    if (j.contains("prediction")) r.prediction = j.at("prediction").get<std::vector<json>>();
  }
  if (j.contains("members")) r.members = j.at("members").get<std::vector<std::vector<double>>>();
  return r;
}

namespace {

/// The complete lines of calibration.jsonl (a last line without its newline was torn by a kill
/// and is cut off).
std::vector<std::string> complete_lines(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line) && !in.eof()) lines.push_back(line);
  return lines;
}

// The journal's header names the same calibration: the same resolved study but for /output, which
// only says where it is (a directory spelled ./out or absolutely, or moved, is the same run).
bool same_calibration(json before, json now) {
  for (json* h : {&before, &now}) {
    if (h->is_object() && h->contains("study") && (*h)["study"].is_object()) (*h)["study"].erase("output");
  }
  return before == now;
}

}  // namespace

std::size_t CalibrationJournal::read_previous(const fs::path& path, const json& header,
                                              std::vector<EvaluationRecord>& previous) {
  const std::vector<std::string> lines = complete_lines(path);
  std::vector<json> parsed;
  bool checksummed = false;  // files written before the checksums have none on any line
  for (const auto& line : lines) {
    try {
      parsed.push_back(json::parse(line));
    } catch (const json::exception&) {
      break;  // damaged: this and what follows are redone
    }
    checksummed = checksummed || (parsed.size() > 1 && parsed.back().is_object() && parsed.back().contains("crc"));
  }
  std::size_t valid = 0;
  for (std::size_t n = 0; n < parsed.size(); ++n) {
    const json& j = parsed[n];
    if (n == 0 && !same_calibration(j, header)) {
      throw OutputDirError("'" + path.parent_path().string() + "' holds a calibration of a different study or "
                           "calibration; choose another --out (or restore the file it was started with)");
    }
    if (n > 0) {
      const bool has_crc = j.is_object() && j.contains("crc");
      if ((has_crc && !checksum_matches(j)) || (checksummed && !has_crc)) {
        // Evaluations are replayed in order (the search depends on each), so this one and those
        // after it run again rather than trusting a changed value.
        std::fprintf(stderr, "rdea: line %zu of '%s' does not match its checksum (changed on disk): it and the %zu "
                             "evaluations after it are not used and run again\n", n + 1, path.c_str(),
                     parsed.size() - n - 1);
        break;
      }
      try {
        previous.push_back(evaluation_from_json(j));
      } catch (const json::exception&) {
        break;
      }
    }
    valid += lines[n].size() + 1;
  }
  return valid;
}

CalibrationJournal::CalibrationJournal(const fs::path& path, const json& header, bool resume,
                                       std::vector<EvaluationRecord>& previous) {
  const bool exists = fs::exists(fs::symlink_status(path));
  if (exists && !resume) {
    throw OutputDirError("'" + path.parent_path().string() + "' already holds a calibration (calibration.jsonl); pass "
                         "--resume to continue it, or choose another --out");
  }
  if (exists) ::close(open_no_follow(path, O_RDONLY, 0, "the calibration journal"));  // a symlink is refused unread
  const std::size_t valid = exists ? read_previous(path, header, previous) : 0;
  constexpr bool kSyncEachLine = true;  // an evaluation is a whole study: worth a sync each
  if (valid > 0) {
    journal_.emplace(Journal::reopen(path, valid, kSyncEachLine));
    return;
  }
  if (exists) fs::remove(path);  // not even its header was whole
  journal_.emplace(Journal::create(path, header, kSyncEachLine));
}

void CalibrationJournal::append(const EvaluationRecord& record) { journal_->append_checksummed(evaluation_to_json(record)); }

CalibrationRun::CalibrationRun(const Study& study, const Registry& registry, const CalibrationOptions& options)
    : study_(study), registry_(registry), options_(options) {
  spec_ = study.resolved.at("calibration");
  base_ = study.resolved;
  base_.erase("calibration");
  dir_ = study.output.dir;
  min_share_ = spec_["min_sample_share"].get<double>();
  pool_ = spec_["pool"];
  equivalence_ = spec_["stop"] == "equivalence";
  for (const auto& p : spec_["parameters"]) parameters_.push_back(FreeParameter::from_json(p));
  for (std::size_t j = 0; j < parameters_.size(); ++j) {
    start_.push_back(spec_["parameters"][j]["start"].get<double>());
    start_z_.push_back(std::clamp(parameters_[j].scaled(start_.back()), 0.0, 1.0));
  }
  for (const auto& t : spec_["targets"]) {
    const double value = t["value"].get<double>();
    const bool log_error = t["error"] == "log" || (t["error"] == "auto" && value > 0);
    Target target;
    target.output = t["output"].get<std::string>();
    target.statistic = t["statistic"].get<std::string>();
    target.value = value;
    target.tolerance = t["tolerance"].get<double>();
    target.weight = t["weight"].get<double>();
    target.log_error = log_error;
    target.with = t["with"];
    // An envelope target's group also holds its stresses and peak output (CalibrationRun::runs_).
    json group = {{"with", t["with"]}};
    if (is_envelope_target(t)) {
      group["confining_stresses"] = t["confining_stresses"];
      group["peak"] = t["peak"];
    }
    targets_.push_back(std::move(target));
    // One study run per distinct 'with' (an envelope's: one per confining stress), in the order
    // the targets name them.
    const auto known = std::find(runs_.begin(), runs_.end(), group);
    run_of_target_.push_back(static_cast<std::size_t>(known - runs_.begin()));
    if (known == runs_.end()) runs_.push_back(group);
  }
  flagged_.assign(targets_.size(), false);
}

double CalibrationRun::objective(const std::vector<double>& y) const {
  double f = 0;
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    const Target& t = targets_[i];
    const double e = (t.log_error ? log_miss(y[i] / t.value) : (y[i] - t.value) / std::abs(t.value)) / t.tolerance;
    f += t.weight * e * e;
  }
  return f;
}

double CalibrationRun::failed_objective() const {
  // Far enough above every point seen that the optimiser steps away, close enough that its
  // quadratic models stay usable: 10 x the worst objective so far (100 before any).
  double worst = 10.0;
  for (const auto& r : records_) {
    if (r.ok) worst = std::max(worst, r.objective);
  }
  return 10.0 * worst;
}

bool CalibrationRun::enough_samples(const EvaluationRecord& r, std::size_t i) const {
  if (i >= r.used.size() || i >= r.evaluated.size()) return true;  // journaled before the counts were kept
  return static_cast<double>(r.used[i]) >= min_share_ * static_cast<double>(r.evaluated[i]);
}

double CalibrationRun::margin(const EvaluationRecord& r, std::size_t i) const {
  if (i >= r.se.size() || i >= r.dof.size()) return std::nan("");  // journaled before the noise was kept
  return equivalence_margin(r.se[i], r.dof[i]);
}

bool CalibrationRun::target_met(const EvaluationRecord& r, std::size_t i) const {
  const Target& t = targets_[i];
  const double miss = std::abs(r.y[i] - t.value), room = t.tolerance * std::abs(t.value);
  if (!std::isfinite(miss)) return false;
  if (!equivalence_ || i >= r.se.size() || i >= r.dof.size()) return miss <= room;  // point rule; old journals
  return equivalent(miss, room, r.se[i], r.dof[i]);
}

void CalibrationRun::flag_noise(const EvaluationRecord& r) {
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    const double m = margin(r, i), room = targets_[i].tolerance * std::abs(targets_[i].value);
    if (flagged_[i] || !std::isfinite(m) || m <= room) continue;
    flagged_[i] = true;
    char text[512];
    std::snprintf(text, sizeof text,
                  "target '%s' (tolerance %.3g %%) is tighter than its noise: the 90 %% margin of its mean is "
                  "+-%.3g %% at evaluation %zu (standard error over %s, %.0f degrees of freedom), so %s; widen the "
                  "tolerance or add /calibration/pool members or realizations",
                  targets_[i].output.c_str(), 100.0 * targets_[i].tolerance, 100.0 * m / std::abs(targets_[i].value),
                  r.index, pool_.empty() ? "the samples" : "the pool members' means", r.dof[i],
                  equivalence_ ? "the equivalence test cannot confirm it"
                               : "meeting it by the point rule (stop 'point') is within the noise");
    std::fprintf(stderr, "rdea: warning: %s\n", text);
    noise_flags_.push_back(text);
  }
}

bool CalibrationRun::all_met(const EvaluationRecord& r) const {
  if (!r.ok) return false;
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    if (!target_met(r, i)) return false;
    // A statistic over the survivors of many failures is biased wherever failures depend on the
    // inputs: it cannot meet its target, however close it comes.
    if (!enough_samples(r, i)) return false;
  }
  return true;
}

void CalibrationRun::score_targets(EvaluationRecord& r, const std::vector<json>& outputs,
                                   const std::vector<std::string>& failures, const std::vector<std::size_t>& used,
                                   const std::vector<std::size_t>& evaluated) const {
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    const Target& t = targets_[i];
    const json& out = outputs[run_of_target_[i]];
    const double v = out.contains(t.output) ? statistic_of(out[t.output], t.statistic) : std::nan("");
    r.y.push_back(v);
    // The noise is that of a mean (the pool's or the samples'); other statistics have none here.
    const bool noisy = t.statistic == "mean" && out.contains(t.output) && out[t.output].contains("noise_se");
    r.se.push_back(noisy ? statistic_of(out[t.output], "noise_se") : std::nan(""));
    r.dof.push_back(noisy ? statistic_of(out[t.output], "noise_dof") : 0.0);
    r.prediction.push_back(noisy && out[t.output].contains("member_prediction_95") ? out[t.output]["member_prediction_95"]
                                                                                   : json(nullptr));
    r.members.push_back(noisy && out[t.output].contains("member_means")
                            ? out[t.output]["member_means"].get<std::vector<double>>()
                            : std::vector<double>{});
    r.used.push_back(used[run_of_target_[i]]);
    r.evaluated.push_back(evaluated[run_of_target_[i]]);
    if (!std::isfinite(v) && r.ok) {
      r.ok = false;
      r.error = "no " + t.statistic + " of '" + t.output + "' (" + failures[run_of_target_[i]] + ")";
    }
  }
  for (std::size_t i = 0; i < targets_.size() && r.ok; ++i) {
    if (enough_samples(r, i)) continue;
    // Scored as a failed evaluation: the optimiser steps away from where samples fail rather than
    // fitting the survivors' biased statistic.
    char what[192];
    std::snprintf(what, sizeof what, "'%s' computed on %zu of %zu samples, below min_sample_share %.3g",
                  targets_[i].output.c_str(), r.used[i], r.evaluated[i], min_share_);
    r.ok = false;
    r.error = std::string(what) + " (" + failures[run_of_target_[i]] + ")";
  }
}

json CalibrationRun::group_document(const EvaluationRecord& r, std::size_t g, const json& changes) const {
  const json& with = runs_[g]["with"];
  // A run with another model type starts from the model section as written, so that model
  // fills in its own defaults (dem.tension's stop_fraction is not dem.ucs's).
  json doc = base_;
  if (with.contains("/model/type")) {
    // Keys only the study's own model has (dem.ucs's damage_zone_bounds) are left out.
    const std::string type = with["/model/type"].get<std::string>();
    const ComponentInfo* info = registry_.find(Kind::model, type);
    if (info == nullptr) throw InputError("/calibration/targets", "no model type '" + type + "'");
    doc["model"] = json::object();
    const auto& specs = info->params.specs();
    for (auto it = study_.model_as_written.begin(); it != study_.model_as_written.end(); ++it) {
      const std::string& key = it.key();
      if (std::any_of(specs.begin(), specs.end(), [&key](const ParamSpec& p) { return p.key == key; })) {
        doc["model"][key] = it.value();
      }
    }
  }
  for (std::size_t j = 0; j < parameters_.size(); ++j) doc[json::json_pointer(parameters_[j].pointer)] = r.x[j];
  for (const auto& [pointer, value] : changes.items()) doc[json::json_pointer(pointer)] = value;
  for (const auto& [pointer, value] : with.items()) doc[json::json_pointer(pointer)] = value;
  return doc;
}

CalibrationRun::GroupRun CalibrationRun::run_one(json doc, const fs::path& dir, const std::string& label,
                                                 std::size_t g, std::size_t index) const {
  doc["output"]["dir"] = dir.string();
  doc["output"]["figures"] = false;
  doc["name"] = base_["name"].get<std::string>() + "/" + label;
  Study s;
  try {
    s = build_study(doc, registry_);
  } catch (const InputError& e) {
    std::string what;
    for (const auto& issue : e.issues()) what += (what.empty() ? "" : "; ") + issue.path + ": " + issue.message;
    const json& with = runs_[g]["with"];
    throw InputError(with.empty() ? "/calibration/parameters" : "/calibration/targets",
                     "evaluation " + std::to_string(index) + " sets values the study refuses" +
                         (with.empty() ? " (narrow the bounds): " : " (with " + with.dump() + "): ") + what);
  }
  // Killed mid-evaluation: its finished samples are kept.
  const RunOptions o = study_run_options(options_, fs::exists(dir / "journal.jsonl"));
  const RunResult run = run_study(s, o);
  if (run.interrupted) throw Interrupted{};
  GroupRun out;
  out.wall_s = run.wall_s;
  out.outputs = run.summary["outputs"];
  out.used = run.n_done;
  out.evaluated = run.n_done + run.n_failed;  // pending ones left by /convergence were not needed
  if (run.aborted) out.error = "its study was stopped by failure_policy 'abort' after a failed sample (" + dir.string() + ")";
  out.failures = std::to_string(run.n_failed) + " of " + std::to_string(run.n_samples) + " samples failed";
  if (run.summary.contains("failures") && !run.summary["failures"].empty()) {
    out.failures += ": " + run.summary["failures"][0]["error"].get<std::string>();
  }
  return out;
}

CalibrationRun::GroupRun CalibrationRun::run_envelope(const json& doc, const fs::path& dir, const std::string& label,
                                                      std::size_t g, std::size_t index) const {
  const auto sigma3 = runs_[g]["confining_stresses"].get<std::vector<double>>();
  const std::string peak = runs_[g]["peak"].get<std::string>();
  GroupRun out;
  double worst = 2.0;  // the envelope rests on every point: its sample share is the worst point's
  std::vector<double> peaks;
  for (std::size_t k = 0; k < sigma3.size(); ++k) {
    json at = doc;
    at["model"]["confining_stress"] = sigma3[k];
    const std::string sub = "s3_" + std::to_string(k);
    GroupRun one = run_one(at, dir / sub, label + "/" + sub, g, index);
    out.wall_s += one.wall_s;
    const double share = one.evaluated == 0 ? 1.0 : static_cast<double>(one.used) / static_cast<double>(one.evaluated);
    if (share < worst) {
      worst = share;
      out.used = one.used;
      out.evaluated = one.evaluated;
    }
    if (out.error.empty()) out.error = one.error;
    if (one.used < one.evaluated || out.failures.empty()) out.failures = sub + ": " + one.failures;
    peaks.push_back(one.outputs.contains(peak) ? statistic_of(one.outputs[peak], "mean") : std::nan(""));
  }
  std::string why;
  out.outputs = envelope_outputs(sigma3, peaks, why);
  if (!why.empty()) out.failures += "; envelope: " + why;
  out.peaks = std::move(peaks);
  return out;
}

CalibrationRun::GroupRun CalibrationRun::run_group(const json& doc, const fs::path& dir, const std::string& label,
                                                   std::size_t g, std::size_t index) const {
  const bool envelope = runs_[g].contains("confining_stresses");
  const auto one = [&](const json& d, const fs::path& at, const std::string& name) {
    return envelope ? run_envelope(d, at, name, g, index) : run_one(d, at, name, g, index);
  };
  if (pool_.empty()) {
    GroupRun run = one(doc, dir, label);
    if (!envelope) run.outputs = with_sample_noise(std::move(run.outputs));
    return run;
  }
  GroupRun out;
  std::vector<json> members;
  std::vector<std::vector<double>> peaks;
  for (std::size_t k = 0; k < pool_.size(); ++k) {
    json d = doc;
    for (const auto& [pointer, value] : pool_[k].items()) d[json::json_pointer(pointer)] = value;
    const std::string sub = "pool_" + std::to_string(k);
    GroupRun m = one(d, dir / sub, label + "/" + sub);
    out.wall_s += m.wall_s;
    out.used += m.used;
    out.evaluated += m.evaluated;
    if (out.error.empty()) out.error = m.error;
    if (m.used < m.evaluated || out.failures.empty()) out.failures = sub + ": " + m.failures;
    members.push_back(std::move(m.outputs));
    peaks.push_back(std::move(m.peaks));
  }
  if (envelope) {
    std::string why;
    out.outputs = pool_envelope(runs_[g]["confining_stresses"].get<std::vector<double>>(), peaks, why);
    if (!why.empty()) out.failures += "; envelope: " + why;
  } else {
    out.outputs = pool_outputs(members);
  }
  return out;
}

EvaluationRecord CalibrationRun::run_study_at(const std::vector<double>& z, const std::string& phase, const json& changes) {
  EvaluationRecord r;
  r.index = records_.size();
  r.phase = phase;
  r.z = z;
  r.changes = changes;
  for (std::size_t j = 0; j < parameters_.size(); ++j) {
    // At the start exactly the start value (exp(log x) would move it in the last digits).
    r.x.push_back(z[j] == start_z_[j] ? start_[j] : parameters_[j].value(z[j]));
  }
  const fs::path eval_dir = dir_ / eval_dir_name(r.index);
  // One study run per distinct 'with' of the targets (a single one runs in eval_KKK itself).
  std::vector<json> outputs(runs_.size());
  std::vector<std::string> failures(runs_.size());
  std::vector<std::size_t> used(runs_.size()), evaluated(runs_.size());
  r.ok = true;
  r.wall_s = 0.0;
  for (std::size_t g = 0; g < runs_.size(); ++g) {
    const json doc = group_document(r, g, changes);
    const fs::path run_dir = runs_.size() == 1 ? eval_dir : eval_dir / ("run_" + std::to_string(g));
    const std::string label = eval_dir_name(r.index) + (runs_.size() == 1 ? "" : "/run_" + std::to_string(g));
    const GroupRun run = run_group(doc, run_dir, label, g, r.index);
    r.wall_s += run.wall_s;
    outputs[g] = run.outputs;
    used[g] = run.used;
    evaluated[g] = run.evaluated;
    failures[g] = run.failures;
    if (!run.error.empty() && r.ok) {
      r.ok = false;
      r.error = run.error;
    }
  }
  score_targets(r, outputs, failures, used, evaluated);
  r.objective = r.ok ? objective(r.y) : failed_objective();
  return r;
}

const EvaluationRecord& CalibrationRun::evaluate(const std::vector<double>& z, const std::string& phase, const json& changes) {
  const std::size_t k = records_.size();
  if (k < previous_.size()) {
    const EvaluationRecord& p = previous_[k];
    if (p.phase != phase || !same_bits(p.z, z) || p.changes != changes) {
      throw std::runtime_error("calibration.jsonl diverges from this run at evaluation " + std::to_string(k) +
                               " (another rdea version or a changed study file?); choose another --out");
    }
    records_.push_back(p);
    print(records_.back());
    flag_noise(records_.back());
    return records_.back();
  }
  if ((options_.stop != nullptr && options_.stop->load()) ||
      (options_.deadline && std::chrono::steady_clock::now() >= *options_.deadline)) {
    throw Interrupted{};
  }
  EvaluationRecord r = run_study_at(z, phase, changes);
  journal_->append(r);
  records_.push_back(std::move(r));
  print(records_.back());
  flag_noise(records_.back());
  return records_.back();
}

void CalibrationRun::print(const EvaluationRecord& r) const {
  std::ostringstream line;
  line.precision(5);
  line << "calibrate: evaluation " << r.index << " (" << r.phase << (r.index < previous_.size() ? ", journaled" : "") << "):";
  for (std::size_t j = 0; j < parameters_.size(); ++j) line << ' ' << parameters_[j].pointer << " = " << r.x[j];
  line << " ->";
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    line << ' ' << targets_[i].output << (targets_[i].statistic == "mean" ? "" : "." + targets_[i].statistic) << " = "
         << r.y[i];
    if (std::isfinite(r.y[i])) {
      line << " (" << 100.0 * (r.y[i] / targets_[i].value - 1.0);
      if (const double m = margin(r, i); std::isfinite(m)) line << " +- " << 100.0 * m / std::abs(targets_[i].value);
      line << " %)";
    }
    if (!enough_samples(r, i)) line << " [on " << r.used[i] << " of " << r.evaluated[i] << " samples]";
  }
  if (!r.ok) line << " FAILED: " << r.error;
  std::fprintf(stderr, "%s\n", line.str().c_str());
}

const EvaluationRecord* CalibrationRun::best() const {
  const EvaluationRecord* b = nullptr;
  for (const auto& r : records_) {
    if (r.phase == "search" && (b == nullptr || r.objective < b->objective)) b = &r;
  }
  return b;
}

std::string CalibrationRun::search() {
  const std::size_t n = parameters_.size();
  std::vector<double> z = start_z_;
  const json& m = spec_["method"];
  std::string type = m["type"].get<std::string>();
  if (type == "auto") type = n >= 2 ? "bobyqa" : "cobyla";
  const nlopt::algorithm algorithm = type == "bobyqa"       ? nlopt::LN_BOBYQA
                                     : type == "cobyla"     ? nlopt::LN_COBYLA
                                     : type == "neldermead" ? nlopt::LN_NELDERMEAD
                                                            : nlopt::LN_SBPLX;
  nlopt::srand(m["seed"].get<unsigned long>());
  nlopt::opt opt(algorithm, static_cast<unsigned>(n));
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_initial_step(std::vector<double>(n, m["initial_step"].get<double>()));
  opt.set_xtol_abs(m["xtol"].get<double>());
  opt.set_maxeval(spec_["max_evaluations"].get<int>());
  std::string reason;
  const std::optional<double> max_wall = spec_["max_wall_s"].is_null() ? std::nullopt
                                                                       : std::optional<double>(spec_["max_wall_s"].get<double>());
  struct Context {
    CalibrationRun* self;
    std::string* reason;
    std::optional<double> max_wall;
  } context{this, &reason, max_wall};
  const auto callback = [](const std::vector<double>& x, std::vector<double>& /*grad*/, void* data) -> double {
    auto& c = *static_cast<Context*>(data);
    double spent = 0;
    for (const auto& r : c.self->records_) spent += r.wall_s;
    if (c.max_wall && spent >= *c.max_wall) {
      *c.reason = "wall_time";
      throw nlopt::forced_stop();
    }
    try {
      const EvaluationRecord& r = c.self->evaluate(x, "search");
      if (c.self->all_met(r)) {
        *c.reason = "converged";
        throw nlopt::forced_stop();
      }
      return r.objective;
    } catch (const Interrupted&) {
      c.self->interrupted_ = true;
      *c.reason = "interrupted";
    } catch (const nlopt::forced_stop&) {
      throw;
    } catch (...) {
      c.self->failure_ = std::current_exception();
      *c.reason = "error";
    }
    throw nlopt::forced_stop();
  };
  opt.set_min_objective(callback, &context);
  double f = 0;
  try {
    const nlopt::result result = opt.optimize(z, f);
    reason = result == nlopt::MAXEVAL_REACHED ? "budget"
             : result == nlopt::XTOL_REACHED  ? "xtol"
             : result == nlopt::FTOL_REACHED  ? "ftol"
             : result == nlopt::SUCCESS       ? "local_minimum"
                                              : "stopped (NLopt result " + std::to_string(static_cast<int>(result)) + ")";
  } catch (const nlopt::forced_stop&) {
    // reason set by the callback
  } catch (const nlopt::roundoff_limited&) {
    reason = "roundoff";
  }
  if (failure_) std::rethrow_exception(failure_);
  const EvaluationRecord* b = best();
  if (b != nullptr && all_met(*b)) reason = "converged";
  return reason;
}

namespace {

json matrix_json(const Eigen::MatrixXd& a) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < a.cols(); ++j) row.push_back(a(i, j));
    rows.push_back(row);
  }
  return rows;
}

/// Each target's replicate mean, std and cov, back in the output's units (`mean`, `cov` are relative).
json replicate_outputs(const std::vector<Target>& targets, const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov) {
  json outputs = json::array();
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    outputs.push_back({{"output", targets[i].output}, {"statistic", targets[i].statistic},
                       {"replicate_mean", mean(ii) * std::abs(targets[i].value)},
                       {"replicate_std", std::sqrt(cov(ii, ii)) * std::abs(targets[i].value)},
                       {"replicate_cov", std::sqrt(cov(ii, ii)) / std::abs(mean(ii))}});
  }
  return outputs;
}

/// Value, std and 95 % interval of parameter `p` at `x`, from the std `sz` of its scaled value and Student's `t`;
/// none where `unidentified` says why the targets do not identify it.
json parameter_interval(const FreeParameter& p, double sz, double x, double t, const std::string& unidentified) {
  if (!unidentified.empty()) {
    // The pseudo-inverse gives such a parameter a zero row, i.e. a zero-width interval: "known
    // exactly" where the targets say nothing about it.
    return {{"value", x}, {"identified", false}, {"std", nullptr}, {"lower_95", nullptr}, {"upper_95", nullptr},
            {"warning", unidentified}};
  }
  json e = {{"value", x}, {"identified", true}};
  if (p.log) {
    const double su = sz * (std::log(p.upper) - std::log(p.lower));  // std of ln x
    e["std"] = x * su;
    e["lower_95"] = x * std::exp(-t * su);
    e["upper_95"] = x * std::exp(t * su);
  } else {
    const double sx = sz * (p.upper - p.lower);
    e["std"] = sx;
    e["lower_95"] = x - t * sx;
    e["upper_95"] = x + t * sx;
  }
  return e;
}

}  // namespace

std::vector<std::string> CalibrationRun::identification(const Eigen::MatrixXd& jac) const {
  const auto n = jac.cols();
  std::vector<std::string> why(static_cast<std::size_t>(n));
  // Parameter j is identified when the unit vector e_j lies in the Jacobian's row space, i.e. has
  // no component in its null space (singular values at or below 1e-9 of the largest count as
  // zero: the finite differences of common-random-number evaluations are exact to rounding).
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jac, Eigen::ComputeFullV);
  const Eigen::VectorXd& sv = svd.singularValues();
  const double largest = sv.size() > 0 ? sv(0) : 0.0;
  Eigen::Index rank = 0;
  while (rank < sv.size() && largest > 0 && sv(rank) > 1e-9 * largest) ++rank;
  const Eigen::MatrixXd& v = svd.matrixV();
  for (Eigen::Index j = 0; j < n; ++j) {
    double leak = 0;
    for (Eigen::Index k = rank; k < n; ++k) leak += v(j, k) * v(j, k);
    if (!(leak > 1e-6)) continue;
    if (!(jac.col(j).norm() > 1e-9 * std::max(largest, 1e-300))) {
      why[static_cast<std::size_t>(j)] = "no target depends on it (a step of jacobian_step moved no target)";
    } else {
      why[static_cast<std::size_t>(j)] = "the targets fix only a combination of it with other parameters (the "
                                         "Jacobian has rank " + std::to_string(rank) + " for " + std::to_string(n) +
                                         " parameters): add a target that depends on it, or fix it";
    }
  }
  return why;
}

json CalibrationRun::report_unidentified(const std::vector<std::string>& unidentified) const {
  json said = json::object();
  for (std::size_t j = 0; j < parameters_.size(); ++j) {
    if (unidentified[j].empty()) continue;
    said[parameters_[j].pointer] = unidentified[j];
    std::fprintf(stderr, "rdea: warning: %s is not identified by the targets: %s; its interval is unbounded\n",
                 parameters_[j].pointer.c_str(), unidentified[j].c_str());
  }
  return said;
}

json CalibrationRun::pooled_intervals(const EvaluationRecord& base, const Eigen::MatrixXd& pinv,
                                      const std::vector<std::string>& unidentified) const {
  const std::size_t m = targets_.size(), n = parameters_.size();
  if (base.members.size() != m) return nullptr;
  const std::size_t k = base.members.front().size();
  for (const auto& member : base.members) {
    if (member.size() != k || k < 2) return nullptr;  // a target without members (a std) or too few
  }
  // The members' means relative to |target| (the Jacobian's units), and their covariance over the
  // K members: the packing-to-packing and field scatter of a member's mean, K − 1 dof.
  Eigen::MatrixXd y(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(m));
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t a = 0; a < k; ++a) {
      y(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(i)) = base.members[i][a] / std::abs(targets_[i].value);
    }
  }
  const Eigen::RowVectorXd mean = y.colwise().mean();
  const Eigen::MatrixXd centred = y.rowwise() - mean;
  const Eigen::MatrixXd between = centred.transpose() * centred / static_cast<double>(k - 1);
  const double kk = static_cast<double>(k);
  // The pooled mean carries Σ / K; one fresh member (another packing with its realizations)
  // needs its own parameters, scattered by Σ (1 + 1/K) about the calibrated ones: the parameter
  // a single specimen set would be calibrated to.
  const Eigen::MatrixXd cov_mean = pinv * (between / kk) * pinv.transpose();
  const Eigen::MatrixXd cov_member = pinv * (between * (1.0 + 1.0 / kk)) * pinv.transpose();
  const double t = gsl_cdf_tdist_Pinv(0.975, kk - 1.0);
  json mean_params = json::object(), member_params = json::object();
  for (std::size_t j = 0; j < n; ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    mean_params[parameters_[j].pointer] =
        parameter_interval(parameters_[j], std::sqrt(std::max(cov_mean(jj, jj), 0.0)), base.x[j], t, unidentified[j]);
    member_params[parameters_[j].pointer] =
        parameter_interval(parameters_[j], std::sqrt(std::max(cov_member(jj, jj), 0.0)), base.x[j], t, unidentified[j]);
  }
  return {{"members", k},
          {"parameters", mean_params},
          {"member_parameters", member_params},
          {"note", "95 % Student-t intervals with " + std::to_string(k - 1) +
                       " degrees of freedom from the covariance of the /calibration/pool members' means (each "
                       "member's packing and field realizations) mapped through the pseudo-inverse of the Jacobian: "
                       "'parameters' of the pooled mean, 'member_parameters' of the values one fresh member (another "
                       "packing) would need"}};
}

Eigen::VectorXd CalibrationRun::relative_outputs(const EvaluationRecord& r) const {
  Eigen::VectorXd v(static_cast<Eigen::Index>(targets_.size()));
  for (std::size_t i = 0; i < targets_.size(); ++i) v(static_cast<Eigen::Index>(i)) = r.y[i] / std::abs(targets_[i].value);
  return v;
}

std::optional<Eigen::MatrixXd> CalibrationRun::jacobian_at(const EvaluationRecord& base, json& out) {
  const std::size_t n = parameters_.size();
  const Eigen::VectorXd y0 = relative_outputs(base);
  Eigen::MatrixXd jac(static_cast<Eigen::Index>(targets_.size()), static_cast<Eigen::Index>(n));
  const double step = spec_["uncertainty"]["jacobian_step"].get<double>();
  json steps = json::object();
  for (std::size_t j = 0; j < n; ++j) {
    std::vector<double> z = base.z;
    const double h = z[j] + step <= 1.0 ? step : -step;  // stay inside the bounds
    z[j] += h;
    // The step in the parameter's own terms: a fraction of a wide log range is a large factor
    // (issue 40: 0.03 of a 4-decade range is 23 %), and the Jacobian is then a secant over it.
    const double moved = base.x[j] != 0.0 ? parameters_[j].value(z[j]) / base.x[j] - 1.0 : std::nan("");
    steps[parameters_[j].pointer] = std::isfinite(moved) ? json(moved) : json(nullptr);
    if (std::abs(moved) > 0.1) {
      std::fprintf(stderr, "rdea: warning: the Jacobian step (jacobian_step %.3g of its scaled range) moves %s by %+.3g %%: "
                           "a secant over that step, not a slope; lower jacobian_step or narrow the bounds\n",
                   step, parameters_[j].pointer.c_str(), 100.0 * moved);
    }
    const EvaluationRecord& r = evaluate(z, "jacobian");
    if (!r.ok) {
      out["error"] = "the Jacobian evaluation " + std::to_string(r.index) + " failed: " + r.error;
      return std::nullopt;
    }
    jac.col(static_cast<Eigen::Index>(j)) = (relative_outputs(r) - y0) / h;
  }
  out["jacobian"] = matrix_json(jac);
  out["jacobian_relative_steps"] = steps;
  out["jacobian_note"] = "d(output / |target|) / d(scaled parameter), rows: targets, columns: parameters";
  return jac;
}

void CalibrationRun::replicate_intervals(const EvaluationRecord& base, const Eigen::MatrixXd& pinv,
                                         const std::vector<std::string>& unidentified, json& out) {
  const std::size_t n = parameters_.size(), m = targets_.size();
  std::vector<Eigen::VectorXd> ys{relative_outputs(base)};
  for (const auto& changes : spec_["uncertainty"]["replicates"]) {
    const EvaluationRecord& r = evaluate(base.z, "replicate", changes);
    if (!r.ok) {
      out["error"] = "replicate evaluation " + std::to_string(r.index) + " failed: " + r.error;
      return;
    }
    ys.push_back(relative_outputs(r));
  }
  const std::size_t dof = ys.size() - 1;
  out["replicates"] = dof;
  if (dof == 0) {
    // Without replicates the pool's intervals are the parameters' (the members re-draw the noise).
    if (out.contains("pool")) {
      out["parameters"] = out["pool"]["parameters"];
      out["interval_note"] = out["pool"]["note"];
    }
    return;
  }
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m));
  for (const auto& y : ys) mean += y;
  mean /= static_cast<double>(ys.size());
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(m));
  for (const auto& y : ys) cov += (y - mean) * (y - mean).transpose();
  cov /= static_cast<double>(dof);
  // z* - z_true ≈ J⁺ (y(z*) - E y(z*)): the parameters inherit the outputs' replicate scatter.
  const Eigen::MatrixXd cov_z = pinv * cov * pinv.transpose();
  const double t = gsl_cdf_tdist_Pinv(0.975, static_cast<double>(dof));
  out["outputs"] = replicate_outputs(targets_, mean, cov);
  json params = json::object();
  for (std::size_t j = 0; j < n; ++j) {
    const double sz = std::sqrt(std::max(cov_z(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(j)), 0.0));
    params[parameters_[j].pointer] = parameter_interval(parameters_[j], sz, base.x[j], t, unidentified[j]);
  }
  out["parameters"] = params;
  out["interval_note"] = "95 % Student-t interval with " + std::to_string(dof) +
                         " degrees of freedom from the replicates' output scatter mapped through the "
                         "pseudo-inverse of the Jacobian (linearised at the optimum)";
}

json CalibrationRun::uncertainty() {
  const EvaluationRecord base = *best();  // a copy: records_ grows below
  json out = {{"at_evaluation", base.index}};
  if (!base.ok) {
    out["error"] = "the best evaluation has no outputs: " + base.error;
    return out;
  }
  const std::optional<Eigen::MatrixXd> jac = jacobian_at(base, out);
  if (!jac) return out;
  const std::vector<std::string> unidentified = identification(*jac);
  if (const json said = report_unidentified(unidentified); !said.empty()) out["not_identified"] = said;
  const Eigen::MatrixXd pinv = jac->completeOrthogonalDecomposition().pseudoInverse();
  if (const json pooled = pooled_intervals(base, pinv, unidentified); !pooled.is_null()) out["pool"] = pooled;
  replicate_intervals(base, pinv, unidentified, out);
  return out;
}

json CalibrationRun::calibrated_document(json document) const {
  const EvaluationRecord* b = best();
  if (b == nullptr) return document;
  for (std::size_t j = 0; j < parameters_.size(); ++j) document[json::json_pointer(parameters_[j].pointer)] = b->x[j];
  return document;
}

json CalibrationRun::diagnosis(const EvaluationRecord& best) const {
  DiagnosisInput in;
  in.parameters = parameters_;
  for (const Target& t : targets_) {
    in.targets.push_back(t.statistic == "mean" ? t.output : t.output + "." + t.statistic);
    in.tolerances.push_back(t.tolerance);
  }
  for (const auto& r : records_) {
    if (r.phase != "search" || !r.ok) continue;
    if (&r == &best) in.best = in.z.size();
    std::vector<double> miss;
    for (std::size_t i = 0; i < targets_.size(); ++i) {
      const Target& t = targets_[i];
      miss.push_back((t.log_error ? log_miss(r.y[i] / t.value) : (r.y[i] - t.value) / std::abs(t.value)) / t.tolerance);
    }
    in.z.push_back(r.z);
    in.miss.push_back(std::move(miss));
  }
  return diagnose_unmet_targets(in);
}

json CalibrationRun::summary(const std::string& status, const json& uncertainty) const {
  json s = {{"rdea_version", RDEA_VERSION_STRING}, {"status", status}};
  std::size_t search = 0, jacobian = 0, replicate = 0;
  double wall = 0;
  for (const auto& r : records_) {
    (r.phase == "search" ? search : r.phase == "jacobian" ? jacobian : replicate) += 1;
    wall += r.wall_s;
  }
  s["evaluations"] = {{"search", search}, {"jacobian", jacobian}, {"replicate", replicate}, {"total", records_.size()}};
  s["evaluation_wall_s"] = wall;
  s["sample"] = spec_["sample"];
  s["stop_rule"] = spec_["stop"];
  s["pool_members"] = pool_.size();
  s["noise_flags"] = noise_flags_;
  const EvaluationRecord* b = best();
  s["converged"] = b != nullptr && all_met(*b);
  if (b != nullptr) {
    json params = json::object();
    for (std::size_t j = 0; j < parameters_.size(); ++j) params[parameters_[j].pointer] = b->x[j];
    json targets = json::array();
    for (std::size_t i = 0; i < targets_.size(); ++i) {
      const Target& t = targets_[i];
      const double y = b->y[i];
      const bool enough = enough_samples(*b, i);
      json row = {{"output", t.output}, {"statistic", t.statistic}, {"target", t.value},
                  {"achieved", std::isfinite(y) ? json(y) : json(nullptr)},
                  {"relative_error", std::isfinite(y) ? json(y / t.value - 1.0) : json(nullptr)},
                  {"tolerance", t.tolerance},
                  {"met", enough && target_met(*b, i)},
                  {"within_tolerance", std::isfinite(y) && std::abs(y - t.value) <= t.tolerance * std::abs(t.value)}};
      const double se = i < b->se.size() ? b->se[i] : std::nan("");
      row["noise_se"] = std::isfinite(se) ? json(se) : json(nullptr);
      row["noise_dof"] = i < b->dof.size() ? b->dof[i] : 0.0;
      const double m = margin(*b, i);
      row["margin_90"] = std::isfinite(m) ? json(m) : json(nullptr);
      if (i < b->prediction.size() && !b->prediction[i].is_null()) row["member_prediction_95"] = b->prediction[i];
      if (i < b->used.size()) {
        row["samples_used"] = b->used[i];
        row["samples_evaluated"] = b->evaluated[i];
      }
      if (!enough) {
        char share[160];
        std::snprintf(share, sizeof share, "computed on %zu of %zu samples (%.3g %%), below min_sample_share %.3g",
                      b->used[i], b->evaluated[i], 100.0 * static_cast<double>(b->used[i]) / static_cast<double>(b->evaluated[i]),
                      min_share_);
        row["not_met_because"] = std::string(share) + ": the failed samples' outputs are missing, so the statistic "
                                 "of the survivors is biased wherever failures depend on the inputs";
      }
      targets.push_back(row);
    }
    s["best"] = {{"evaluation", b->index}, {"parameters", params}, {"targets", targets}, {"objective", b->objective}};
    if (!s["converged"].get<bool>() && status != "interrupted") s["diagnosis"] = diagnosis(*b);
  }
  if (!uncertainty.is_null()) s["uncertainty"] = uncertainty;
  s["calibrated_study"] = (dir_ / "calibrated_study.json").string();
  return s;
}

void CalibrationRun::write_outputs(const json& summary) const {
  write_summary_json(dir_ / "calibration.json", summary);
  std::ostringstream csv;
  csv.precision(17);
  csv << "evaluation,phase";
  for (const auto& p : parameters_) csv << ',' << p.pointer;
  for (const auto& t : targets_) csv << ',' << t.output << '.' << t.statistic;
  for (const auto& t : targets_) csv << ',' << t.output << '.' << t.statistic << ".noise_se";
  csv << ",objective,ok,wall_s\n";
  for (const auto& r : records_) {
    csv << r.index << ',' << r.phase;
    for (double x : r.x) csv << ',' << x;
    for (double y : r.y) {
      csv << ',';
      if (std::isfinite(y)) csv << y;
    }
    for (std::size_t i = 0; i < targets_.size(); ++i) {
      csv << ',';
      if (i < r.se.size() && std::isfinite(r.se[i])) csv << r.se[i];
    }
    csv << ',' << r.objective << ',' << (r.ok ? 1 : 0) << ',' << r.wall_s << '\n';
  }
  write_file_atomically(dir_ / "evaluations.csv", csv.str());
  json calibrated = calibrated_document(base_);
  calibrated["output"]["dir"] = (dir_ / "calibrated_run").string();
  calibrated["description"] = "Calibrated by rdea calibrate (" + dir_.string() + "/calibration.json). " +
                              calibrated.value("description", std::string());
  write_summary_json(dir_ / "calibrated_study.json", calibrated);
  const EvaluationRecord* b = best();
  for (const auto& file : spec_["write"]) {
    // Read in file order (ordered_json) so the written study reads like the user's.
    const fs::path source = file.get<std::string>();
    std::ifstream in(source, std::ios::binary);
    nlohmann::ordered_json doc = nlohmann::ordered_json::parse(in);
    for (std::size_t j = 0; b != nullptr && j < parameters_.size(); ++j) {
      doc[nlohmann::ordered_json::json_pointer(parameters_[j].pointer)] = b->x[j];
    }
    fs::create_directories(dir_ / "calibrated");
    write_file_atomically(dir_ / "calibrated" / source.filename(), doc.dump(2) + '\n');
  }
}

CalibrationResult CalibrationRun::execute() {
  fs::create_directories(dir_);
  const json header = {{"rdea_calibration", 1}, {"study", study_.resolved}};
  journal_.emplace(dir_ / "calibration.jsonl", header, options_.resume, previous_);
  if (spec_["sample"] == "uniform" && pool_.empty()) {
    const std::string note = "the uniform sample of one packing: the targets see no packing-to-packing scatter, and "
                             "'met' is one draw's; add /calibration/pool members with other packing_seed values "
                             "(docs/calibration.md 'Noise')";
    std::fprintf(stderr, "rdea: note: %s\n", note.c_str());
    noise_flags_.push_back(note);
  }
  const std::string status = search();
  json unc;
  if (!interrupted_ && !spec_["uncertainty"].is_null() && best() != nullptr) {
    try {
      unc = uncertainty();
    } catch (const Interrupted&) {
      interrupted_ = true;
    }
  }
  CalibrationResult result;
  result.dir = dir_;
  result.interrupted = interrupted_;
  result.summary = summary(interrupted_ ? "interrupted" : status, unc);
  result.converged = result.summary["converged"].get<bool>();
  write_outputs(result.summary);
  return result;
}

CalibrationResult run_calibration(const Study& study, const Registry& registry, const CalibrationOptions& options) {
  CalibrationRun run(study, registry, options);
  return run.execute();
}

}  // namespace rdea::uq
