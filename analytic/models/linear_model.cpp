#include "analytic/models/linear_model.hpp"
#include "uq/core/diagnostics.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace rdea::analytic {

using nlohmann::json;

uq::ComponentInfo LinearModel::info() {
  uq::ComponentInfo info(uq::Kind::model, "analytic.linear",
                         "y = intercept + sum_i coefficients[i] * x_i over the study's parameters (closed-form mean and variance).");
  info.params.add("intercept", uq::ParamType::number).with_unit("1").with_default(0.0).with_doc(
      "Constant term a.");
  info.params.add("coefficients", uq::ParamType::number_map)
      .with_unit("1")
      .with_min_items(1)
      .with_doc("Coefficient b_i of each parameter x_i, by parameter name (keys of /parameters).");
  info.params.add("cost_s", uq::ParamType::number)
      .with_unit("s")
      .at_least(0)
      .at_most(3600)
      .with_default(0.0)
      .with_doc("Emulated cost: each evaluation sleeps this long (to exercise progress, resume, executors).");
  info.params.add("fail_above", uq::ParamType::number)
      .with_unit("1")
      .optional()
      .with_doc("If set, a sample whose y exceeds it fails with an error (to exercise failure handling).");
  info.params.check([](const json& p, const std::string& path, const uq::ResolveContext& study,
                       uq::Diagnostics& d) {
    for (const auto& [name, value] : p.at("coefficients").items()) {
      if (std::find(study.parameter_names.begin(), study.parameter_names.end(), name) ==
          study.parameter_names.end()) {
        d.error(uq::pointer_append(uq::pointer_append(path, "coefficients"), name),
                "no parameter named '" + name + "' in /parameters" +
                    uq::did_you_mean(name, study.parameter_names) +
                    "; defined: " + uq::join(study.parameter_names));
      }
    }
  });
  info.outputs = output_specs();
  return info;
}

std::vector<uq::OutputSpec> LinearModel::output_specs() {
  return {{"y", uq::OutputKind::scalar, "1", "a + sum_i b_i x_i"},
          {"partial_sums", uq::OutputKind::series, "1",
           "a + sum_{k<=j} b_k x_k for j = 1..n, terms in alphabetical order of parameter name"}};
}

LinearModel::LinearModel(const uq::BuildContext& context)
    : uq::Model(output_specs()),
      intercept_(context.params.at("intercept").get<double>()),
      cost_s_(context.params.at("cost_s").get<double>()) {
  const auto& names = context.study.parameter_names;
  for (const auto& [name, value] : context.params.at("coefficients").items()) {
    const auto it = std::find(names.begin(), names.end(), name);
    parameter_.push_back(static_cast<std::size_t>(it - names.begin()));
    coefficient_.push_back(value.get<double>());
  }
  if (!context.params.at("fail_above").is_null()) fail_above_ = context.params.at("fail_above").get<double>();
}

void LinearModel::evaluate_impl(const uq::SampleInput& input, uq::Outputs& outputs) const {
  if (cost_s_ > 0) std::this_thread::sleep_for(std::chrono::duration<double>(cost_s_));
  std::vector<double> partial;
  partial.reserve(coefficient_.size());
  double y = intercept_;
  for (std::size_t k = 0; k < coefficient_.size(); ++k) {
    y += coefficient_[k] * input.parameters[parameter_[k]];
    partial.push_back(y);
  }
  if (fail_above_ && y > *fail_above_) {
    throw std::runtime_error("y = " + uq::format_g(y) + " exceeds fail_above = " + uq::format_g(*fail_above_));
  }
  outputs.set("y", y);
  outputs.set_series("partial_sums", std::move(partial));
}

}  // namespace rdea::analytic
