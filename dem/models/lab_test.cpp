#include "dem/models/lab_test.hpp"

#include <utility>

#include <cmath>

#include "dem/boundary.hpp"

namespace rdea::dem {

LabTestModel::LabTestModel(std::vector<uq::OutputSpec> outputs, Packing packing, const uq::BuildContext& context)
    : uq::Model(std::move(outputs)), packing_(std::move(packing)), config_(context) {
  for (const auto& c : packing_.centre) points_.push_back({c.x(), c.y(), c.z()});
  scene_ = config_.scene;
}

uq::ComponentInfo lab_test_info(const std::string& name, const std::string& summary, const std::string& particles_doc,
                                bool with_aspect) {
  uq::ComponentInfo info;
  info.kind = uq::Kind::model;
  info.name = name;
  info.summary = summary;
  declare_packing_params(info.params, particles_doc, with_aspect);
  return info;
}

RunControl RunControl::from(const nlohmann::json& params) {
  return {params.at("stop_fraction").get<double>(), params.at("max_strain").get<double>(),
          params.at("strain_step").get<double>()};
}

void declare_run_control(uq::ParamDecl& d, double stop, const std::string& stop_doc, double max,
                         const std::string& max_doc, double step, const std::string& load) {
  d.add("stop_fraction", uq::ParamType::number).with_unit("1").at_least(0).below(1).with_default(stop).with_doc(stop_doc);
  d.add("max_strain", uq::ParamType::number).with_unit("1").above(0).at_most(0.2).with_default(max).with_doc(max_doc);
  d.add("strain_step", uq::ParamType::number).with_unit("1").above(0).with_default(step)
      .with_doc("Spacing of the output grid of " + load + ".");
}

void declare_elastic_rate_param(uq::ParamDecl& d) {
  d.add("elastic_rate_factor", uq::ParamType::number).with_unit("1").at_least(1).at_most(100).with_default(1.0)
      .with_doc("Load this many times faster until the first bond breaks, then slow down to strain_rate over one "
                "elastic wave transit (as dem.ucs).");
}

LabTestLoading LabTestLoading::from(const nlohmann::json& params, double sign) {
  LabTestLoading l;
  l.strain_rate = sign * params.at("strain_rate").get<double>();
  l.ramp_strain = params.at("ramp_strain").get<double>();
  l.elastic_rate_factor = params.at("elastic_rate_factor").get<double>();
  l.max_strain_per_transit = params.at("max_strain_per_transit").get<double>();
  return l;
}

void LabTestLoading::configure_platens(SceneOptions& scene) const {
  scene.platens.enabled = true;
  scene.platens.strain_rate = strain_rate;
  scene.platens.ramp_time = ramp_time();
}

double LabTestLoading::ramp_time() const { return LoadingRamp::time_for(ramp_strain, std::abs(strain_rate)); }

PlatenLoadingSpec LabTestLoading::spec(double rate_factor, double calibration_per_transit) const {
  PlatenLoadingSpec s;
  s.strain_rate = strain_rate;
  s.ramp_time = ramp_time();
  s.elastic_rate_factor = elastic_rate_factor;
  s.max_strain_per_transit = max_strain_per_transit;
  s.rate_factor = rate_factor;
  s.calibration_per_transit = calibration_per_transit;
  return s;
}

std::uint64_t LabTestLoading::max_steps(double max_strain, double base_rate, double dt) const {
  return static_cast<std::uint64_t>(10.0 * (max_strain + 2.0 * ramp_strain) / std::abs(base_rate) / dt);
}

}  // namespace rdea::dem
