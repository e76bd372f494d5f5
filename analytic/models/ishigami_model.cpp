#include "analytic/models/ishigami_model.hpp"

#include <algorithm>
#include <cmath>

namespace rdea::analytic {

uq::ComponentInfo IshigamiModel::info() {
  uq::ComponentInfo info(uq::Kind::model, "analytic.ishigami",
                         "Ishigami function sin x1 + a sin^2 x2 + b x3^4 sin x1 (closed-form Sobol' indices for x_i ~ U(-pi, pi)).");
  info.params.add("a", uq::ParamType::number).with_unit("1").with_default(7.0).with_doc("Coefficient a.");
  info.params.add("b", uq::ParamType::number).with_unit("1").with_default(0.1).with_doc("Coefficient b.");
  info.params.add("inputs", uq::ParamType::string_list)
      .with_default(nlohmann::json::array({"x1", "x2", "x3"}))
      .with_doc("Names of the study parameters used as x1, x2, x3.");
  info.params.check([](const nlohmann::json& p, const std::string& path, const uq::ResolveContext& study, uq::Diagnostics& d) {
    const auto& inputs = p.at("inputs");
    if (inputs.size() != 3) {
      d.error(uq::pointer_append(path, "inputs"), "must name exactly 3 parameters; got " + std::to_string(inputs.size()));
      return;
    }
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string name = inputs[i].get<std::string>();
      if (std::find(study.parameter_names.begin(), study.parameter_names.end(), name) == study.parameter_names.end()) {
        d.error(uq::pointer_append(uq::pointer_append(path, "inputs"), i),
                "no parameter named '" + name + "' in /parameters; defined: " + uq::join(study.parameter_names));
      }
    }
  });
  info.outputs = {{"y", uq::OutputKind::scalar, "1", "sin x1 + a sin^2 x2 + b x3^4 sin x1"}};
  return info;
}

IshigamiModel::IshigamiModel(const uq::BuildContext& context)
    : uq::Model({{"y", uq::OutputKind::scalar, "1", "sin x1 + a sin^2 x2 + b x3^4 sin x1"}}),
      a_(context.params.at("a").get<double>()),
      b_(context.params.at("b").get<double>()) {
  const auto& names = context.study.parameter_names;
  for (std::size_t i = 0; i < 3; ++i) {
    const auto it = std::find(names.begin(), names.end(), context.params.at("inputs")[i].get<std::string>());
    index_[i] = static_cast<std::size_t>(it - names.begin());
  }
}

void IshigamiModel::evaluate_impl(const uq::SampleInput& input, uq::Outputs& outputs) const {
  const double x1 = input.parameters[index_[0]], x2 = input.parameters[index_[1]], x3 = input.parameters[index_[2]];
  const double s2 = std::sin(x2);
  outputs.set("y", std::sin(x1) + a_ * s2 * s2 + b_ * std::pow(x3, 4) * std::sin(x1));
}

}  // namespace rdea::analytic
