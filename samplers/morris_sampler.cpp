#include "samplers/morris_sampler.hpp"

#include "uq/core/diagnostics.hpp"

namespace rdea::samplers {

uq::ComponentInfo MorrisSampler::info() {
  uq::ComponentInfo info(uq::Kind::sampler, "morris",
                         "Morris' one-at-a-time trajectories for elementary effects: trajectories x (d + 1) samples (use with the morris statistic).");
  info.params.add("trajectories", uq::ParamType::integer).at_least(2).at_most(1e6)
      .with_doc("Trajectories r; the study runs r (d + 1) samples for d parameters (10-50 is usual for screening).");
  info.params.add("levels", uq::ParamType::integer).at_least(2).at_most(1000).with_default(4)
      .with_doc("Grid levels p per input, even: the step is Morris' Delta = p / (2 (p - 1)) of the input's range.");
  info.params.add("edge", uq::ParamType::number).with_unit("1").above(0).below(0.25).with_default(0.005)
      .with_doc("Probability of the first and last level: an input's range is its [edge, 1 - edge] quantiles "
                "(a normal input +-2.58 sigma at 0.005; the grid cannot reach 0 or 1, an unbounded input's infinite "
                "quantiles).");
  info.params.check([](const nlohmann::json& p, const std::string& path, const uq::ResolveContext& study, uq::Diagnostics& d) {
    if (study.parameter_names.empty()) d.error(path, "sampler 'morris' needs at least one parameter in /parameters");
    if (p.at("levels").get<int>() % 2 != 0) {
      d.error(uq::pointer_append(path, "levels"), "must be even (the step is half the levels)");
    }
  });
  return info;
}

void MorrisSampler::prepare(std::uint64_t seed, std::size_t dim) {
  if (dim != dim_) throw uq::InputError("/sampler", "morris design built for " + std::to_string(dim_) + " inputs, got " + std::to_string(dim));
  design_.emplace(seed, r_, dim_, levels_, edge_);
}

void MorrisSampler::coordinates(std::uint64_t, std::size_t index, std::span<double> u) const { design_->coordinates(index, u); }

}  // namespace rdea::samplers
