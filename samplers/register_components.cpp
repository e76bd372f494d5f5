#include "samplers/register_components.hpp"

#include "samplers/design_sampler.hpp"
#include "samplers/latin_hypercube_sampler.hpp"
#include "samplers/monte_carlo_sampler.hpp"
#include "samplers/morris_sampler.hpp"
#include "samplers/saltelli_sampler.hpp"
#include "samplers/sobol_sampler.hpp"

namespace rdea::samplers {

void register_components(uq::Registry& registry) {
  registry.add_sampler(MonteCarloSampler::info(), [](const uq::BuildContext& c) {
    return std::make_unique<MonteCarloSampler>(c.params.at("samples").get<std::size_t>());
  });
  registry.add_sampler(LatinHypercubeSampler::info(), [](const uq::BuildContext& c) {
    return std::make_unique<LatinHypercubeSampler>(c.params.at("samples").get<std::size_t>(),
                                                   c.params.at("maximin_iterations").get<std::size_t>(),
                                                   c.params.at("discrepancy_iterations").get<std::size_t>());
  });
  registry.add_sampler(SaltelliSampler::info(), [](const uq::BuildContext& c) {
    const auto n = c.params.at("base_samples").get<std::size_t>();
    std::unique_ptr<uq::Sampler> base;
    if (c.params.at("base") == "sobol") {
      base = std::make_unique<SobolSampler>(n, SobolRandomization::digital_shift);
    } else {
      base = std::make_unique<MonteCarloSampler>(n);
    }
    return std::make_unique<SaltelliSampler>(n, c.study.parameter_names.size(), std::move(base),
                                             c.params.at("second_order").get<bool>());
  });
  registry.add_sampler(DesignSampler::info(), [](const uq::BuildContext& c) {
    const bool probabilities = c.params.at("columns") == "probabilities";
    return std::make_unique<DesignSampler>(read_design(c.params.at("file").get<std::string>(), c.params.at("format").get<std::string>(),
                                                       c.study.parameter_names, probabilities, uq::pointer_append(c.path, "file")),
                                           c.study.parameter_names.size(), !probabilities);
  });
  registry.add_sampler(MorrisSampler::info(), [](const uq::BuildContext& c) {
    return std::make_unique<MorrisSampler>(c.params.at("trajectories").get<std::size_t>(), c.study.parameter_names.size(),
                                           c.params.at("levels").get<int>(), c.params.at("edge").get<double>());
  });
  registry.add_sampler(SobolSampler::info(), [](const uq::BuildContext& c) {
    const std::string randomize = c.params.at("randomize").get<std::string>();
    const SobolRandomization how = randomize == "digital_shift" ? SobolRandomization::digital_shift
                                   : randomize == "lms"         ? SobolRandomization::lms
                                   : randomize == "owen"        ? SobolRandomization::owen
                                                                : SobolRandomization::none;
    return std::make_unique<SobolSampler>(c.params.at("samples").get<std::size_t>(), how);
  });
}

}  // namespace rdea::samplers
