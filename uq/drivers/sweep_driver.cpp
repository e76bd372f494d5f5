#include "uq/drivers/sweep_driver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "uq/drivers/estimate_report.hpp"
#include "uq/drivers/tables.hpp"
#include "uq/core/registry.hpp"

namespace rdea::uq {

namespace {

// Points need not have the same outputs (the uniform sample has no damage-zone Beta fit): every
// output any point has, in the order of first appearance.
std::vector<std::string> output_names(const nlohmann::json& points) {
  std::vector<std::string> names;
  for (const auto& point : points) {
    for (const auto& item : point["outputs"].items()) {
      if (std::find(names.begin(), names.end(), item.key()) == names.end()) names.push_back(item.key());
    }
  }
  return names;
}

// A point's entry for an output, or an empty object ("-" in the table). (A const json's
// operator[] on a missing key is undefined behaviour: it crashed this table.)
const nlohmann::json& output_of(const nlohmann::json& point, const std::string& name) {
  static const nlohmann::json kNone = nlohmann::json::object();
  const auto& outputs = point["outputs"];
  const auto it = outputs.find(name);
  return it == outputs.end() ? kNone : *it;
}

// One unit per output over all points (MPa, GPa, ...; summary.json keeps SI).
DisplayUnit unit_over_points(const nlohmann::json& points, const std::string& output) {
  double magnitude = 0.0;
  std::string unit;
  for (const auto& point : points) {
    const auto& e = output_of(point, output);
    if (e.contains("mean") && e["mean"].is_number()) magnitude = std::max(magnitude, std::abs(e["mean"].get<double>()));
    if (unit.empty()) unit = e.value("unit", std::string());
  }
  return display_unit(unit, magnitude);
}

void print_output_rows(const nlohmann::json& sweep, const std::string& output) {
  std::printf("%-6s", "point");
  for (const auto& p : sweep["parameters"]) std::printf(" %24s", p.get<std::string>().c_str());
  const DisplayUnit u = unit_over_points(sweep["points"], output);
  std::printf(" %6s %12s %12s %10s   (%s%s)\n", "done", "mean", "std", "cov", output.c_str(),
              u.unit.empty() ? "" : (", " + u.unit).c_str());
  for (const auto& point : sweep["points"]) {
    std::printf("%-6d", point["index"].get<int>());
    for (const auto& p : sweep["parameters"]) std::printf(" %24s", point["values"][p.get<std::string>()].dump().c_str());
    const auto& e = output_of(point, output);
    using P = nlohmann::json::json_pointer;
    std::printf(" %6d %12s %12s %10s\n", point["n_done"].get<int>(), cell(e, P("/mean"), u.scale).c_str(),
                cell(e, P("/std"), u.scale).c_str(), cell(e, P("/cov")).c_str());
  }
}

}  // namespace

void print_sweep(const SweepResult& swept) {
  const auto& sweep = swept.summary["sweep"];
  std::printf("\nsweep over %s: %zu design points\n", join(sweep["parameters"].get<std::vector<std::string>>()).c_str(),
              sweep["points"].size());
  if (sweep["points"].empty()) return;
  for (const std::string& output : output_names(sweep["points"])) print_output_rows(sweep, output);
  print_estimate_comparison(swept.summary);
}

std::vector<SectionDoc> SweepDriver::sections() const { return {{"/sweep", "", &sweep_decl()}}; }

bool SweepDriver::claims(const nlohmann::json& resolved) const {
  return resolved.contains("sweep") && !resolved["sweep"]["parameters"].empty();
}

void SweepDriver::resolve(nlohmann::json& resolved, const Registry&, const ResolveContext& context,
                          const StudyOverrides& overrides, Diagnostics& diagnostics) const {
  if (!resolved.contains("sweep") || resolved["sweep"].is_null()) {
    resolved.erase("sweep");
    return;
  }
  resolved["sweep"] = sweep_decl().resolve(resolved["sweep"], "/sweep", context, diagnostics, {});
  // A sweep that sets the count per point would silently win over --samples (the point's value
  // is applied after the override): say so instead of running another number of samples.
  const nlohmann::json& swept = resolved["sweep"];
  if (overrides.samples && swept.is_object() && swept.contains("parameters") && swept["parameters"].is_object() &&
      swept["parameters"].contains("/sampler/samples")) {
    diagnostics.error(pointer_append("/sweep/parameters", "/sampler/samples"),
                      "--samples given, but the sweep sets /sampler/samples per design point; edit that list "
                      "instead (or run without --samples)");
  }
  if (diagnostics.empty()) check_sweep(resolved, diagnostics);
}

std::string SweepDriver::refuse(const CommandLine& command) const {
  if (command.sample) {
    return "--sample picks a sample of one study; a sweep has one study per design point (run its point with /sweep "
           "removed and the point's values set)";
  }
  return "";
}

std::string SweepDriver::describe(const Study& study) const {
  const Sweep sweep = expand_sweep(study.resolved, *study.registry, study.overrides);
  // The points' own sample counts: a sweep may set /sampler/samples per point.
  std::vector<std::string> counts;
  std::size_t total = 0;
  for (const auto& point : sweep.points) {
    counts.push_back(std::to_string(point.samples));
    total += point.samples;
  }
  const bool same = std::all_of(sweep.points.begin(), sweep.points.end(),
                                [&](const SweepPoint& p) { return p.samples == sweep.points.front().samples; });
  const std::string per_point = same && !counts.empty()
                                    ? "each " + counts.front() + (counts.front() == "1" ? " sample" : " samples")
                                    : "samples per point " + join(counts) + " (" + std::to_string(total) + " in all)";
  return "sweep of " + std::to_string(sweep.points.size()) + " design points over " + join(sweep.pointers) +
         ", model '" + study.resolved["model"]["type"].get<std::string>() + "', " + per_point;
}

int SweepDriver::estimate(Study& study) const {
  const Sweep sweep = expand_sweep(study.resolved, *study.registry, study.overrides);
  std::vector<EstimatePart> parts;
  for (std::size_t k = 0; k < sweep.points.size(); ++k) {
    Study point = build_study(sweep.points[k].document, *study.registry);
    std::fprintf(stderr, "rdea: calibrating sweep point %zu/%zu ...\n", k + 1, sweep.points.size());
    parts.emplace_back(point.output.dir, estimate_study(point));
  }
  return report_estimates(parts, sweep.dir);
}

StudyOutcome SweepDriver::run(Study& study, const RunOptions& options) const {
  const Sweep sweep = expand_sweep(study.resolved, *study.registry, study.overrides);
  const SweepResult swept = run_sweep(sweep, *study.registry, options);
  print_sweep(swept);
  return StudyOutcome::of(sweep.dir, swept.summary, swept.interrupted);
}

}  // namespace rdea::uq
