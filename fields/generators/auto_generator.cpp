#include "fields/generators/auto_generator.hpp"

#include "uq/diagnostics.hpp"

namespace rdea::fields {

uq::ComponentInfo AutoGenerator::info() {
  uq::ComponentInfo info;
  info.kind = uq::Kind::field_generator;
  info.name = "auto";
  info.summary = "Chooses cholesky (few points), kronecker (separable kernels) or mlem, and records the choice.";
  info.params.add("cholesky_up_to", uq::ParamType::integer)
      .with_unit("")
      .at_least(1)
      .at_most(12000)
      .with_default(3000)
      .with_doc("Use exact Cholesky up to this many points.");
  return info;
}

int AutoGenerator::choice(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel) const {
  if (points.size() <= cholesky_up_to_) return 1;
  if (!kernel.separable()) return 3;
  // kronecker where its grid (at its default 12 nodes per θ) fits max_grid_nodes; at a θ far below
  // the sample's size the grid would not, and mlem costs O(n k) whatever θ is.
  try {
    make_chosen(2)->check(points, kernel);
  } catch (const uq::InputError&) {
    return 3;
  }
  return 2;
}

std::unique_ptr<uq::FieldGenerator> AutoGenerator::make_chosen(int choice) const {
  static const char* const kNames[] = {"", "cholesky", "kronecker", "mlem"};
  // The chosen generator with its own declared defaults.
  uq::Diagnostics diagnostics;
  const nlohmann::json params = registry_.resolve(uq::Kind::field_generator, {{"type", kNames[choice]}}, "/auto",
                                                  uq::ResolveContext{}, diagnostics);
  diagnostics.throw_if_any();
  return registry_.make_field_generator(params, "/auto", uq::ResolveContext{});
}

void AutoGenerator::check(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel) const {
  make_chosen(choice(points, kernel))->check(points, kernel);
}

void AutoGenerator::prepare(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel,
                            uq::FieldReport& report) {
  const int chosen = choice(points, kernel);
  chosen_ = make_chosen(chosen);
  report.emplace_back("auto_choice", static_cast<double>(chosen));
  chosen_->prepare(points, kernel, report);
}

void AutoGenerator::generate(uq::Stream& stream, std::span<double> out, uq::FieldReport& report) const {
  chosen_->generate(stream, out, report);
}

}  // namespace rdea::fields
