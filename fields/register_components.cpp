#include "fields/register_components.hpp"

#include "fields/generators/auto_generator.hpp"
#include "fields/generators/cholesky_generator.hpp"
#include "fields/generators/fft_generator.hpp"
#include "fields/generators/kronecker_generator.hpp"
#include "fields/generators/mlem_generator.hpp"
#include "fields/kernels/exponential_kernel.hpp"
#include "fields/kernels/matern_kernel.hpp"
#include "fields/kernels/squared_exponential_kernel.hpp"
#include "fields/marginals/beta_distribution.hpp"
#include "fields/marginals/constant_distribution.hpp"
#include "fields/marginals/truncated_normal_distribution.hpp"
#include "fields/models/probe_model.hpp"

namespace rdea::fields {

namespace {
std::size_t count(const uq::BuildContext& c, const char* key) { return c.params.at(key).get<std::size_t>(); }
double number(const uq::BuildContext& c, const char* key) { return c.params.at(key).get<double>(); }
double bound(const uq::BuildContext& c, const char* key, double absent) {
  return c.params.at(key).is_null() ? absent : c.params.at(key).get<double>();
}
}  // namespace

void register_components(uq::Registry& registry) {
  registry.add_kernel(SquaredExponentialKernel::info(), [](const uq::BuildContext& c) {
    return std::make_unique<SquaredExponentialKernel>(scale_of_fluctuation(c.params));
  });
  registry.add_kernel(ExponentialKernel::info(), [](const uq::BuildContext& c) {
    return std::make_unique<ExponentialKernel>(scale_of_fluctuation(c.params));
  });
  registry.add_kernel(MaternKernel::info(), [](const uq::BuildContext& c) {
    return std::make_unique<MaternKernel>(scale_of_fluctuation(c.params), number(c, "nu"));
  });

  registry.add_field_generator(CholeskyGenerator::info(), [](const uq::BuildContext& c) {
    return std::make_unique<CholeskyGenerator>(count(c, "max_points"));
  });
  registry.add_field_generator(MlemGenerator::info(), [](const uq::BuildContext& c) {
    return std::make_unique<MlemGenerator>(count(c, "neighbours"), count(c, "coarse_points"), number(c, "nugget"));
  });
  registry.add_field_generator(FftGenerator::info(), [](const uq::BuildContext& c) {
    return std::make_unique<FftGenerator>(number(c, "points_per_theta"), count(c, "max_embedding_nodes"));
  });
  registry.add_field_generator(KroneckerGenerator::info(), [](const uq::BuildContext& c) {
    return std::make_unique<KroneckerGenerator>(number(c, "points_per_theta"), count(c, "max_grid_nodes"));
  });
  registry.add_field_generator(AutoGenerator::info(), [](const uq::BuildContext& c) {
    return std::make_unique<AutoGenerator>(count(c, "cholesky_up_to"), c.registry);
  });

  registry.add_distribution(BetaDistribution::info(), [](const uq::BuildContext& c) {
    return std::make_unique<BetaDistribution>(number(c, "a"), number(c, "b"), number(c, "mean"), number(c, "cov"));
  });
  registry.add_distribution(TruncatedNormalDistribution::info(), [](const uq::BuildContext& c) {
    return std::make_unique<TruncatedNormalDistribution>(number(c, "mean"), number(c, "std"), bound(c, "lower", -INFINITY),
                                                         bound(c, "upper", INFINITY));
  });
  registry.add_distribution(ConstantDistribution::info(), [](const uq::BuildContext& c) {
    return std::make_unique<ConstantDistribution>(number(c, "value"));
  });

  registry.add_model<ProbeModel>();
}

}  // namespace rdea::fields
