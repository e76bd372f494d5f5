#include "fields/generators/auto_generator.hpp"

#include "uq/core/diagnostics.hpp"

namespace rdea::fields {

uq::ComponentInfo AutoGenerator::info() {
  uq::ComponentInfo info(uq::Kind::field_generator, "auto",
                         "Chooses cholesky (few points), kronecker (separable kernels) or mlem, and records the choice.");
  info.params.add("cholesky_up_to", uq::ParamType::integer)
      .at_least(1)
      .at_most(12000)
      .with_default(3000)
      .with_doc("Use exact Cholesky up to this many points.");
  return info;
}

AutoGenerator::Choice AutoGenerator::choose(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel) const {
  const int code = points.size() <= cholesky_up_to_ ? 1 : kernel.separable() ? 2 : 3;
  Choice c{code, make_chosen(code)};
  if (code != 2) {
    c.generator->check(points, kernel);  // what it would refuse, it refuses here
    return c;
  }
  // kronecker where its grid (at its default 12 nodes per θ) fits max_grid_nodes; at a θ far below
  // the sample's size the grid would not, and mlem costs O(n k) whatever θ is.
  try {
    c.generator->check(points, kernel);
  } catch (const uq::InputError&) {
    c = {3, make_chosen(3)};
    c.generator->check(points, kernel);
  }
  return c;
}

std::unique_ptr<uq::FieldGenerator> AutoGenerator::make_chosen(int code) const {
  static const char* const kNames[] = {"", "cholesky", "kronecker", "mlem"};
  // The chosen generator with its own declared defaults.
  uq::Diagnostics diagnostics;
  const nlohmann::json params = registry_.resolve(uq::Kind::field_generator, {{"type", kNames[code]}}, "/auto",
                                                  uq::ResolveContext{}, diagnostics);
  diagnostics.throw_if_any();
  return registry_.make_field_generator(params, "/auto", uq::ResolveContext{});
}

void AutoGenerator::check(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel) const {
  (void)choose(points, kernel);
}

void AutoGenerator::prepare(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel,
                            uq::FieldReport& report) {
  Choice c = choose(points, kernel);
  chosen_ = std::move(c.generator);
  report.emplace_back("auto_choice", static_cast<double>(c.code));
  chosen_->prepare(points, kernel, report);
}

void AutoGenerator::generate(uq::Stream& stream, std::span<double> out, uq::FieldReport& report) const {
  chosen_->generate(stream, out, report);
}

}  // namespace rdea::fields
