#include "samplers/saltelli_sampler.hpp"

#include "uq/core/diagnostics.hpp"

namespace rdea::samplers {

uq::ComponentInfo SaltelliSampler::info() {
  uq::ComponentInfo info(uq::Kind::sampler, "saltelli",
                         "Design for Sobol' indices: matrices A, B and A_B^(i), N (d + 2) samples (use with the sobol_indices statistic).");
  info.params.add("base_samples", uq::ParamType::integer)
      .at_least(2)
      .at_most(1e6)
      .with_doc("Rows N of each base matrix; the study runs N (d + 2) samples for d parameters.");
  info.params.add("base", uq::ParamType::string)
      .one_of({"sobol", "mc"})
      .with_default("sobol")
      .with_doc("Design of the 2d-dimensional base points (sobol: d <= 20).");
  info.params.add("second_order", uq::ParamType::boolean).with_default(false)
      .with_doc("Add the d blocks B_A^(i) for the second-order indices S_ij: N (2d + 2) samples instead of N (d + 2).");
  info.params.check([](const nlohmann::json& p, const std::string& path, const uq::ResolveContext& study, uq::Diagnostics& d) {
    const std::size_t dim = study.parameter_names.size();
    if (dim == 0) d.error(path, "sampler 'saltelli' needs at least one parameter in /parameters");
    if (p.at("base") == "sobol" && 2 * dim > 40) {
      d.error(uq::pointer_append(path, "base"), "a Sobol' base needs 2d <= 40 dimensions; this study has d = " +
                                                    std::to_string(dim) + ": use \"base\": \"mc\"");
    }
  });
  return info;
}

void SaltelliSampler::prepare(std::uint64_t seed, std::size_t dim) {
  if (dim != dim_) throw uq::InputError("/sampler", "saltelli design built for " + std::to_string(dim_) + " inputs, got " + std::to_string(dim));
  base_->prepare(seed, 2 * dim);
  points_.resize(n_ * 2 * dim);
  for (std::size_t r = 0; r < n_; ++r) base_->coordinates(seed, r, std::span<double>(points_.data() + r * 2 * dim, 2 * dim));
}

void SaltelliSampler::coordinates(std::uint64_t, std::size_t index, std::span<double> u) const {
  const std::size_t block = index / n_, row = index % n_;
  const double* a = points_.data() + row * 2 * dim_;  // A: the first d coordinates
  const double* b = a + dim_;                         // B: the last d
  for (std::size_t j = 0; j < dim_; ++j) {
    if (block == 0) {
      u[j] = a[j];
    } else if (block == 1) {
      u[j] = b[j];
    } else if (block < 2 + dim_) {
      u[j] = (j == block - 2) ? b[j] : a[j];  // A_B^(i)
    } else {
      u[j] = (j == block - 2 - dim_) ? a[j] : b[j];  // B_A^(i)
    }
  }
}

}  // namespace rdea::samplers
