#include "samplers/monte_carlo_sampler.hpp"

namespace rdea::samplers {

uq::ComponentInfo MonteCarloSampler::info() {
  uq::ComponentInfo info(uq::Kind::sampler, "mc",
                         "Monte Carlo: independent uniform coordinates from each sample's own stream.");
  info.params.add("samples", uq::ParamType::integer)
      .at_least(1)
      .at_most(1e9)
      .with_doc("Number of samples (realizations).");
  return info;
}

void MonteCarloSampler::coordinates(std::uint64_t seed, std::size_t index, std::span<double> u) const {
  uq::Stream stream(seed, index, uq::StreamPurpose::sampler);
  for (double& x : u) x = stream.uniform();
}

}  // namespace rdea::samplers
