#include "uq/run/resume_check.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>


namespace rdea::uq {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::string describe_differences(const json& before, const json& now) {
  std::string text;
  std::size_t shown = 0;
  for (const auto& op : json::diff(before, now)) {
    if (shown++ == 10) {
      text += "\n  ...";
      break;
    }
    const std::string path = op["path"].get<std::string>();
    text += "\n  " + path + ": " + (before.contains(json::json_pointer(path))
                                        ? describe_value(before[json::json_pointer(path)])
                                        : std::string("(absent)")) +
            " -> " + (now.contains(json::json_pointer(path)) ? describe_value(now[json::json_pointer(path)])
                                                              : std::string("(absent)"));
  }
  return text;
}

void warn_damaged(const JournalContents& previous, const fs::path& journal_path) {
  for (const auto& [line, index] : previous.damaged) {
    std::fprintf(stderr, "rdea: line %zu of '%s' does not match its checksum (changed on disk) and is not used; "
                         "sample %s runs again unless an earlier line recorded it\n",
                 line, journal_path.c_str(), index == SIZE_MAX ? "(unreadable)" : std::to_string(index).c_str());
  }
}

void check_same_study(const Study& study, const JournalContents& previous, const fs::path& dir) {
  json old_study = previous.header.at("study");
  if (study.registry != nullptr) {
    // Resolved again by this version: keys added since, at their defaults, are then the same.
    Diagnostics again;
    json resolved = resolve_study(old_study, *study.registry, {}, again);
    if (again.empty()) old_study = std::move(resolved);
  }
  const json before = study_identity(old_study);
  const json now = study_identity(study.resolved);
  if (before != now) {
    throw OutputDirError("cannot resume: the study differs from the one in '" + dir.string() + "':" +
                         describe_differences(before, now));
  }
}

void check_sample_count(const Study& study, const JournalContents& previous, const fs::path& dir) {
  const std::size_t n = study.sampler->size();
  const auto& old_sampler = previous.header["study"]["sampler"];
  const bool count_changed = old_sampler.contains("samples") && old_sampler["samples"].get<std::size_t>() != n;
  if (count_changed && !study.sampler->extensible()) {
    throw OutputDirError("cannot resume with " + std::to_string(n) + " samples: sampler '" +
                         old_sampler["type"].get<std::string>() + "' places samples by their count (" +
                         old_sampler["samples"].dump() + " before), so they would all change");
  }
  if (count_changed && study.fields.stratified()) {
    throw OutputDirError("cannot resume with " + std::to_string(n) + " samples: a field with \"germ\": \"lhs\" " +
                         "stratifies its normals by the sample count (" + old_sampler["samples"].dump() +
                         " before), so every realization would change");
  }
  // Fewer samples than the journal has finished would drop finished work from results.h5 without
  // a word (`--resume --samples 10` on 50 done, or a plain --resume after an extension).
  std::size_t beyond = 0, highest = 0;
  for (const auto& r : previous.records) {
    if (r.index >= n && r.status != SampleStatus::pending) {
      ++beyond;
      highest = std::max(highest, r.index + 1);
    }
  }
  if (beyond > 0) {
    throw OutputDirError("cannot resume with " + std::to_string(n) + " samples: the journal in '" + dir.string() +
                         "' holds " + std::to_string(beyond) + " finished samples beyond them (up to sample " +
                         std::to_string(highest) + "); resume with --samples " + std::to_string(highest) +
                         " or more to keep them, or choose another --out");
  }
}

}  // namespace

json study_identity(const json& resolved) {
  json identity = resolved;
  identity.erase("description");  // free text: editing it does not make another study
  identity.erase("execution");
  identity.erase("output");
  if (identity.contains("sampler") && identity["sampler"].is_object()) identity["sampler"].erase("samples");
  return identity;
}

std::optional<JournalContents> check_output_dir(const Study& study, const fs::path& dir, bool resume) {
  const fs::path journal_path = dir / "journal.jsonl";
  if (!fs::exists(journal_path)) {
    if (fs::exists(dir / "results.h5")) {
      throw OutputDirError("'" + dir.string() + "' already holds results.h5 but no journal; choose another --out");
    }
    return std::nullopt;
  }
  if (!resume) {
    throw OutputDirError("'" + dir.string() + "' already holds a study (journal.jsonl); pass --resume "
                         "to continue it, or choose another --out");
  }
  JournalContents previous = Journal::read(journal_path);
  warn_damaged(previous, journal_path);
  check_same_study(study, previous, dir);
  check_sample_count(study, previous, dir);
  return previous;
}

}  // namespace rdea::uq
