// The commands that run no study: list, describe, report, export.
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "apps/exit_codes.hpp"
#include "apps/cli_support.hpp"
#include "apps/components.hpp"
#include "apps/export_csv.hpp"
#include "uq/study/reference_docs.hpp"

namespace rdea::app {

namespace {

// The output directory of a study (it holds results.h5), or a message naming the command.
bool is_output_dir(const std::string& dir, const char* command) {
  if (std::filesystem::is_regular_file(std::filesystem::path(dir) / "results.h5")) return true;
  std::fprintf(stderr, "rdea %s: %s/results.h5 not found (give the output directory of a study)\n", command, dir.c_str());
  return false;
}

}  // namespace

int list_command(const CliArgs& args) {
  const uq::Registry registry = make_registry();
  for (const auto* info : registry.all()) {
    if (!args.kind_filter.empty() && uq::kind_name(info->kind) != args.kind_filter) continue;
    std::printf("%-16s %-22s %s\n", uq::kind_name(info->kind).c_str(), info->name.c_str(), info->summary.c_str());
  }
  return ok;
}

int describe_command(const CliArgs& args) {
  const uq::Registry registry = make_registry();
  if (args.markdown) {
    std::fputs(uq::study_reference_markdown(registry).c_str(), stdout);
    return ok;
  }
  if (args.name.empty()) {
    std::fprintf(stderr, "rdea describe: give a component name (see `rdea list`) or 'study'\n");
    return bad_input;
  }
  if (args.name == "study") {
    std::fputs(uq::describe_study_sections(registry).c_str(), stdout);
    return ok;
  }
  std::vector<std::string> all_names;
  bool found = false;
  for (const auto* info : registry.all()) {
    all_names.push_back(info->name);
    if (info->name == args.name) {
      std::fputs(uq::describe_component(*info).c_str(), stdout);
      found = true;
    }
  }
  if (!found) {
    std::fprintf(stderr, "rdea describe: unknown component '%s'%s; registered: %s\n", args.name.c_str(),
                 uq::did_you_mean(args.name, all_names).c_str(), uq::join(all_names).c_str());
    return bad_input;
  }
  return ok;
}

int report_command(const CliArgs& args) {
  if (!is_output_dir(args.dir, "report")) return bad_input;
  write_figures(args.dir);
  return ok;
}

int export_command(const CliArgs& args) {
  if (!is_output_dir(args.dir, "export")) return bad_input;
  try {
    for (const auto& written : export_csv(args.dir, args.export_to)) std::printf("csv: %s\n", written.c_str());
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "rdea export: %s\n", e.what());
    return bad_input;
  }
  return ok;
}

}  // namespace rdea::app
