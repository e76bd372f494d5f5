#include "uq/core/driver.hpp"

#include <cstdio>


namespace rdea::uq {

void StudyDriver::resolve(nlohmann::json& resolved, const Registry&, const ResolveContext&, const StudyOverrides&,
                          Diagnostics&) const {
  const std::string key(section());
  if (!key.empty() && resolved.contains(key) && resolved[key].is_null()) resolved.erase(key);
}

void StudyDriver::check_built(const Study&, Diagnostics&) const {}

std::string StudyDriver::refuse(const CommandLine&) const { return ""; }

int StudyDriver::estimate(Study&) const {
  std::fprintf(stderr, "rdea run --estimate: a %s study has no estimate\n", std::string(kind()).c_str());
  return 2;
}

std::string refuse_command(const StudyDriver& driver, const CommandLine& command, const std::string& source,
                           const std::string& run_hint) {
  if (command.command == "calibrate" && driver.command() != "calibrate") {
    return source + " has no /calibration or /bayesian section (docs/calibration.md)";
  }
  if (command.command == "run" && driver.command() != "run") {
    return source + " is a " + std::string(driver.kind()) + " (it has /" + std::string(driver.section()) +
           "); run it with: " + run_hint;
  }
  return driver.refuse(command);
}

void refuse_sections(const nlohmann::json& resolved, std::initializer_list<const char*> sections, const std::string& why,
                     Diagnostics& diagnostics) {
  for (const char* section : sections) {
    if (resolved.contains(section) && !resolved[section].is_null()) {
      diagnostics.error(std::string("/") + section, why + "; remove /" + section);
    }
  }
}

void require_own_stream_germs(const nlohmann::json& resolved, const std::string& sampler_why, const std::string& germ_why,
                              Diagnostics& diagnostics) {
  if (resolved.contains("sampler") && resolved["sampler"].value("type", "") != "mc") {
    diagnostics.error("/sampler/type", sampler_why);
  }
  if (!resolved.contains("fields") || !resolved["fields"].is_object()) return;
  for (const auto& [name, field] : resolved["fields"].items()) {
    if (field.is_object() && field.value("germ", "random") == "lhs") {
      diagnostics.error(pointer_append(pointer_append("/fields", name), "germ"), germ_why);
    }
  }
}

}  // namespace rdea::uq
