#include "uq/driver.hpp"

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

}  // namespace rdea::uq
