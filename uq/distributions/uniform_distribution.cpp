#include "uq/distributions/uniform_distribution.hpp"

#include <algorithm>

namespace rdea::uq {

ComponentInfo UniformDistribution::info() {
  ComponentInfo info(Kind::distribution, "uniform", "Uniform distribution on [lower, upper].");
  info.params.add("lower", ParamType::number).with_unit("as the variable").with_doc("Lower bound.");
  info.params.add("upper", ParamType::number)
      .with_unit("as the variable")
      .with_doc("Upper bound; must exceed lower.");
  info.params.check([](const nlohmann::json& p, const std::string& path, const ResolveContext&,
                       Diagnostics& d) {
    const double lower = p.at("lower").get<double>();
    const double upper = p.at("upper").get<double>();
    if (!(upper > lower)) {
      d.error(pointer_append(path, "upper"), "must exceed lower (" + describe_value(lower) +
                                                 "); got " + describe_value(upper));
    }
  });
  return info;
}

double UniformDistribution::cdf(double x) const {
  return std::clamp((x - lower_) / (upper_ - lower_), 0.0, 1.0);
}

}  // namespace rdea::uq
