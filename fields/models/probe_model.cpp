#include "fields/models/probe_model.hpp"

#include <algorithm>
#include <cmath>

namespace rdea::fields {

using nlohmann::json;

uq::ComponentInfo ProbeModel::info() {
  uq::ComponentInfo info(uq::Kind::model, "fields.probe",
                         "Evaluates the study's random fields on a grid and returns their values and spatial statistics.");
  info.params.add("lower", uq::ParamType::number_list).with_unit("m").with_min_items(3).with_doc("Grid corner [x, y, z].");
  info.params.add("upper", uq::ParamType::number_list).with_unit("m").with_min_items(3).with_doc("Opposite corner [x, y, z].");
  info.params.add("n", uq::ParamType::number_list)
      .at_least(1)
      .at_most(1e6)
      .with_min_items(3)
      .with_doc("Points per axis [nx, ny, nz] (1: the lower coordinate only).");
  info.params.add("series", uq::ParamType::boolean)
      .with_default(true)
      .with_doc("Store every value of every realization (off: only the scalar statistics).");
  info.params.check([](const json& p, const std::string& path, const uq::ResolveContext& study, uq::Diagnostics& d) {
    if (study.field_names.empty()) d.error("/fields", "model 'fields.probe' needs at least one field in /fields");
    double total = 1.0;
    for (const char* key : {"lower", "upper", "n"}) {
      if (p.at(key).size() != 3) {
        d.error(uq::pointer_append(path, key), "must have 3 entries [x, y, z]; got " + std::to_string(p.at(key).size()));
        return;
      }
    }
    for (std::size_t k = 0; k < 3; ++k) {
      const double n = p.at("n")[k].get<double>();
      if (std::floor(n) != n) d.error(uq::pointer_append(uq::pointer_append(path, "n"), k), "must be a whole number; got " + uq::describe_value(n));
      if (n > 1 && !(p.at("upper")[k].get<double>() > p.at("lower")[k].get<double>())) {
        d.error(uq::pointer_append(uq::pointer_append(path, "upper"), k), "must exceed lower where n > 1");
      }
      total *= n;
    }
    if (total > 2e6) d.error(uq::pointer_append(path, "n"), "gives " + std::to_string(static_cast<long long>(total)) + " points; at most 2000000");
  });
  info.outputs = {{"FIELD_mean", uq::OutputKind::scalar, "as the field", "mean of field FIELD over the grid points"},
                  {"FIELD_std", uq::OutputKind::scalar, "as the field", "standard deviation (n - 1) over the grid points (not an output of a one-point grid)"},
                  {"FIELD_min", uq::OutputKind::scalar, "as the field", "minimum over the grid points"},
                  {"FIELD_max", uq::OutputKind::scalar, "as the field", "maximum over the grid points"},
                  {"FIELD_first", uq::OutputKind::scalar, "as the field", "value at the first grid point"},
                  {"FIELD", uq::OutputKind::series, "as the field", "values at every grid point, x fastest (if series)"}};
  return info;
}

std::vector<uq::OutputSpec> ProbeModel::outputs_for(const std::vector<std::string>& fields, bool series, bool one_point) {
  std::vector<uq::OutputSpec> specs;
  for (const auto& f : fields) {
    for (const char* stat : {"mean", "std", "min", "max", "first"}) {
      if (one_point && std::string(stat) == "std") continue;  // no spread over a single point (it was a 0)
      specs.push_back({f + "_" + stat, uq::OutputKind::scalar, "1", std::string(stat) + " of field " + f + " over the grid"});
    }
    if (series) specs.push_back({f, uq::OutputKind::series, "1", "field " + f + " at every grid point, x fastest"});
  }
  return specs;
}

ProbeModel::ProbeModel(const uq::BuildContext& context)
    : uq::Model(outputs_for(context.study.field_names, context.params.at("series").get<bool>(),
                            context.params.at("n")[0].get<double>() * context.params.at("n")[1].get<double>() *
                                    context.params.at("n")[2].get<double>() == 1.0)),
      fields_(context.study.field_names),
      series_(context.params.at("series").get<bool>()) {
  const auto lower = context.params.at("lower").get<std::vector<double>>();
  const auto upper = context.params.at("upper").get<std::vector<double>>();
  std::array<std::size_t, 3> n{};
  for (std::size_t k = 0; k < 3; ++k) n[k] = static_cast<std::size_t>(context.params.at("n")[k].get<double>());
  auto coordinate = [&](std::size_t k, std::size_t i) {
    return n[k] == 1 ? lower[k] : lower[k] + (upper[k] - lower[k]) * static_cast<double>(i) / static_cast<double>(n[k] - 1);
  };
  points_.reserve(n[0] * n[1] * n[2]);
  for (std::size_t k = 0; k < n[2]; ++k) {
    for (std::size_t j = 0; j < n[1]; ++j) {
      for (std::size_t i = 0; i < n[0]; ++i) points_.push_back({coordinate(0, i), coordinate(1, j), coordinate(2, k)});
    }
  }
}

void ProbeModel::evaluate_impl(const uq::SampleInput& input, uq::Outputs& outputs) const {
  for (const auto& f : fields_) {
    const auto values = input.fields->at(f);
    const double n = static_cast<double>(values.size());
    double sum = 0.0;
    for (double v : values) sum += v;
    const double mean = sum / n;
    double ss = 0.0;
    for (double v : values) ss += (v - mean) * (v - mean);
    outputs.set(f + "_mean", mean);
    if (values.size() > 1) outputs.set(f + "_std", std::sqrt(ss / (n - 1.0)));
    outputs.set(f + "_min", *std::min_element(values.begin(), values.end()));
    outputs.set(f + "_max", *std::max_element(values.begin(), values.end()));
    outputs.set(f + "_first", values[0]);
    if (series_) outputs.set_series(f, std::vector<double>(values.begin(), values.end()));
  }
}

}  // namespace rdea::fields
