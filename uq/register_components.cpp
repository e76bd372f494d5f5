#include "uq/core/gsl_errors.hpp"
#include "uq/core/registry.hpp"
#include "uq/distributions/lognormal_distribution.hpp"
#include "uq/distributions/normal_distribution.hpp"
#include "uq/distributions/uniform_distribution.hpp"
#include "uq/drivers/bayesian_driver.hpp"
#include "uq/drivers/calibration_driver.hpp"
#include "uq/drivers/multifidelity_driver.hpp"
#include "uq/drivers/plain_driver.hpp"
#include "uq/drivers/reliability_driver.hpp"
#include "uq/drivers/sweep_driver.hpp"
#include "uq/statistics/control_variate.hpp"
#include "uq/statistics/fit_statistic.hpp"
#include "uq/statistics/histogram_statistic.hpp"
#include "uq/statistics/metamodel_statistic.hpp"
#include "uq/statistics/moments_statistic.hpp"
#include "uq/statistics/morris_statistic.hpp"
#include "uq/statistics/percentiles_statistic.hpp"
#include "uq/statistics/rbd_fast.hpp"
#include "uq/statistics/relation_statistics.hpp"
#include "uq/statistics/sobol_indices_statistic.hpp"

namespace rdea::uq {

namespace {

/// The study kinds, each after the kinds it runs studies of (registry.hpp, add_driver).
void add_drivers(Registry& registry) {
  registry.add_driver(std::make_shared<PlainDriver>());
  registry.add_driver(std::make_shared<ConvergenceDriver>());
  registry.add_driver(std::make_shared<SweepDriver>());
  registry.add_driver(std::make_shared<MultifidelityDriver>());
  registry.add_driver(std::make_shared<CalibrationDriver>());
  registry.add_driver(std::make_shared<BayesianDriver>());
  registry.add_driver(std::make_shared<ReliabilityDriver>());
}

void add_distributions(Registry& registry) {
  registry.add_distribution(NormalDistribution::info(), [](const BuildContext& c) {
    return std::make_unique<NormalDistribution>(c.params.at("mean").get<double>(),
                                                c.params.at("std").get<double>());
  });
  registry.add_distribution(UniformDistribution::info(), [](const BuildContext& c) {
    return std::make_unique<UniformDistribution>(c.params.at("lower").get<double>(),
                                                 c.params.at("upper").get<double>());
  });
  registry.add_distribution(LognormalDistribution::info(), [](const BuildContext& c) {
    return std::make_unique<LognormalDistribution>(c.params.at("mean").get<double>(),
                                                   c.params.at("cov").get<double>());
  });
}

/// The statistics of one output's sample (moments, fits, relations, histograms, percentiles).
void add_descriptive_statistics(Registry& registry) {
  registry.add_statistic(MomentsStatistic::info(), [](const BuildContext& c) {
    return std::make_unique<MomentsStatistic>(MomentsStatistic::options_from(c.params));
  });
  registry.add_statistic(FitStatistic::info(), [](const BuildContext& c) {
    std::optional<std::pair<double, double>> bounds;
    if (!c.params.at("beta_bounds").is_null()) {
      bounds = std::make_pair(c.params.at("beta_bounds")[0].get<double>(), c.params.at("beta_bounds")[1].get<double>());
    }
    return std::make_unique<FitStatistic>(c.params.at("families").get<std::vector<std::string>>(), bounds,
                                          c.params.at("bootstrap").get<std::size_t>(), c.params.at("level").get<double>(),
                                          c.params.at("seed").get<std::uint64_t>(), c.params.at("rank_by").get<std::string>());
  });
  registry.add_statistic(CorrelationStatistic::info(), [](const BuildContext& c) {
    return std::make_unique<CorrelationStatistic>(c.params.at("variables").get<std::vector<std::string>>(),
                                                  c.params.at("level").get<double>());
  });
  registry.add_statistic(RegressionStatistic::info(), [](const BuildContext& c) {
    return std::make_unique<RegressionStatistic>(c.params.at("x").get<std::string>(), c.params.at("y").get<std::string>(),
                                                 c.params.at("level").get<double>());
  });
  registry.add_statistic(ControlVariateStatistic::info(), [](const BuildContext& c) {
    return std::make_unique<ControlVariateStatistic>(c.params.at("outputs").get<std::vector<std::string>>(),
                                                     c.params.at("control").get<std::string>(),
                                                     c.params.at("control_mean").get<double>(),
                                                     c.params.at("level").get<double>());
  });
  registry.add_statistic(HistogramStatistic::info(), [](const BuildContext& c) {
    return std::make_unique<HistogramStatistic>(c.params.at("bins").get<std::size_t>(), c.params.at("kde_points").get<std::size_t>());
  });
  registry.add_statistic(PercentilesStatistic::info(), [](const BuildContext& c) {
    return std::make_unique<PercentilesStatistic>(c.params.at("levels").get<std::vector<double>>(),
                                                  c.params.at("confidence").get<double>());
  });
}

/// The statistics of a design over the parameters: screening, Sobol' indices, metamodels.
void add_sensitivity_statistics(Registry& registry) {
  registry.add_statistic(MorrisStatistic::info(), [](const BuildContext& c) {
    const nlohmann::json& design = c.study.sampler;
    return std::make_unique<MorrisStatistic>(
        MorrisDesign(c.study.seed, design.at("trajectories").get<std::size_t>(), c.study.parameter_names.size(),
                     design.at("levels").get<int>(), design.at("edge").get<double>()),
        c.study.parameter_names, c.params.at("bootstrap").get<std::size_t>(), c.params.at("level").get<double>(),
        c.params.at("seed").get<std::uint64_t>());
  });
  registry.add_statistic(SobolIndicesStatistic::info(), [](const BuildContext& c) {
    const std::string how = c.params.at("first_order").get<std::string>();
    const FirstOrderEstimator estimator = how == "jansen"     ? FirstOrderEstimator::jansen
                                          : how == "martinez" ? FirstOrderEstimator::martinez
                                          : how == "janon"    ? FirstOrderEstimator::janon
                                                              : FirstOrderEstimator::saltelli;
    return std::make_unique<SobolIndicesStatistic>(c.study.sampler.at("base_samples").get<std::size_t>(), c.study.parameter_names,
                                                   c.params.at("bootstrap").get<std::size_t>(), c.params.at("level").get<double>(),
                                                   c.params.at("seed").get<std::uint64_t>(), estimator,
                                                   c.study.sampler.value("second_order", false));
  });
  registry.add_statistic(PceStatistic::info(), [](const BuildContext& c) {
    return std::make_unique<PceStatistic>(c.params.at("outputs").get<std::vector<std::string>>(),
                                          metamodel_inputs(c.study, c.registry, c.path),
                                          c.params.at("max_degree").get<int>(), c.params.at("q_norm").get<double>(),
                                          c.params.at("method").get<std::string>() == "lars");
  });
  registry.add_statistic(KrigingStatistic::info(), [](const BuildContext& c) {
    return std::make_unique<KrigingStatistic>(c.params.at("outputs").get<std::vector<std::string>>(),
                                              metamodel_inputs(c.study, c.registry, c.path),
                                              c.params.at("sobol_samples").get<std::size_t>(),
                                              c.params.at("restarts").get<std::size_t>(), c.study.seed);
  });
  registry.add_statistic(RbdFastStatistic::info(), [](const BuildContext& c) {
    return std::make_unique<RbdFastStatistic>(c.params.at("outputs").get<std::vector<std::string>>(),
                                              metamodel_inputs(c.study, c.registry, c.path),
                                              c.params.at("harmonics").get<int>(), c.params.at("resamples").get<std::size_t>(),
                                              c.params.at("level").get<double>(), c.study.seed);
  });
}

}  // namespace

void register_components(Registry& registry) {
  gsl_errors_return_codes();  // before any GSL call: errors come back as codes, never abort()
  add_drivers(registry);
  add_distributions(registry);
  add_descriptive_statistics(registry);
  add_sensitivity_statistics(registry);
}

}  // namespace rdea::uq
