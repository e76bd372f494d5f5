#include "uq/statistics/design_check.hpp"

namespace rdea::uq {

void require_design_sampler(const ResolveContext& study, const std::string& path, const std::string& statistic,
                            const std::string& sampler, const std::string& what, Diagnostics& d) {
  if (study.sampler.is_object() && study.sampler.value("type", "") == sampler) return;
  const std::string got = study.sampler.is_object() ? study.sampler.value("type", std::string("?")) : std::string("?");
  d.error(pointer_append(path, "type"),
          "statistic '" + statistic + "' needs the '" + sampler + "' sampler (" + what + "); got '" + got + "'");
}

}  // namespace rdea::uq
