#include "samplers/latin_hypercube_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "uq/core/diagnostics.hpp"
#include "uq/core/stream.hpp"

namespace rdea::samplers {

uq::ComponentInfo LatinHypercubeSampler::info() {
  uq::ComponentInfo info(uq::Kind::sampler, "lhs",
                         "Latin hypercube: every input stratified into N equal-probability strata; optional maximin optimisation.");
  info.params.add("samples", uq::ParamType::integer)
      .at_least(1)
      .at_most(1e7)
      .with_doc("Number of samples N (also the number of strata per input).");
  info.params.add("maximin_iterations", uq::ParamType::integer)
      .at_least(0)
      .at_most(1e7)
      .with_default(0)
      .with_doc("Random column swaps tried to increase the smallest distance between samples (0: plain LHS).");
  info.params.add("discrepancy_iterations", uq::ParamType::integer)
      .at_least(0)
      .at_most(1e8)
      .with_default(0)
      .with_doc("Random column swaps tried to lower the centred L2 discrepancy (Hickernell 1998; scipy's random-cd), "
                "each O(N d); after maximin_iterations if both are given (0: none).");
  info.params.check([](const nlohmann::json& p, const std::string& path, const uq::ResolveContext&, uq::Diagnostics& d) {
    // Each try costs O(N² dim): keep the optimisation to designs where that stays seconds.
    if (p.at("maximin_iterations").get<std::size_t>() > 0 && p.at("samples").get<std::size_t>() > 5000) {
      d.error(uq::pointer_append(path, "maximin_iterations"),
              "maximin optimisation is limited to 5000 samples (each try costs O(N^2)); set it to 0 for larger designs");
    }
    if (p.at("discrepancy_iterations").get<std::size_t>() > 0 && p.at("samples").get<std::size_t>() > 5000) {
      d.error(uq::pointer_append(path, "discrepancy_iterations"),
              "discrepancy optimisation is limited to 5000 samples (its start costs O(N^2)); set it to 0 for larger designs");
    }
  });
  return info;
}

namespace {

double squared_distance(const std::vector<std::uint32_t>& s, std::size_t dim, std::size_t a, std::size_t b) {
  double d2 = 0.0;
  for (std::size_t j = 0; j < dim; ++j) {
    const double d = static_cast<double>(s[a * dim + j]) - static_cast<double>(s[b * dim + j]);
    d2 += d * d;
  }
  return d2;
}

/// Smallest squared distance between two samples of the design (in strata units).
double global_min(const std::vector<std::uint32_t>& s, std::size_t n, std::size_t dim) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = 0; b < a; ++b) best = std::min(best, squared_distance(s, dim, a, b));
  }
  return best;
}

/// The centred L2 discrepancy of points x (n × d in [0, 1]) and the pair terms it sums, updated in
/// O(n d) when two points swap one coordinate:
///   CD₂² = (13/12)^d − (2/n) Σᵢ Πₖ (1 + ½|zᵢₖ| − ½zᵢₖ²) + (1/n²) Σᵢⱼ Πₖ (1 + ½|zᵢₖ| + ½|zⱼₖ| − ½|xᵢₖ − xⱼₖ|),
/// z = x − ½ (Hickernell 1998, eq. 5.1b).
class Discrepancy {
 public:
  Discrepancy(std::vector<double> x, std::size_t n, std::size_t d) : x_(std::move(x)), n_(n), d_(d) {
    for (std::size_t i = 0; i < n_; ++i) {
      single_ += single(i);
      for (std::size_t j = 0; j < n_; ++j) pairs_ += pair(i, j);
    }
  }
  [[nodiscard]] double squared() const {
    const double n = static_cast<double>(n_);
    return std::pow(13.0 / 12.0, static_cast<double>(d_)) - 2.0 / n * single_ + pairs_ / (n * n);
  }
  /// Swaps coordinate k of points a and b if that lowers the discrepancy; true if it did.
  bool try_swap(std::size_t a, std::size_t b, std::size_t k) {
    const double before = squared();
    const double old_single = single_, old_pairs = pairs_;
    remove(a, b);
    std::swap(x_[a * d_ + k], x_[b * d_ + k]);
    add(a, b);
    if (squared() < before) return true;
    std::swap(x_[a * d_ + k], x_[b * d_ + k]);
    single_ = old_single;
    pairs_ = old_pairs;
    return false;
  }

 private:
  [[nodiscard]] double single(std::size_t i) const {
    double p = 1.0;
    for (std::size_t k = 0; k < d_; ++k) {
      const double z = std::abs(x_[i * d_ + k] - 0.5);
      p *= 1.0 + 0.5 * z - 0.5 * z * z;
    }
    return p;
  }
  [[nodiscard]] double pair(std::size_t i, std::size_t j) const {
    double p = 1.0;
    for (std::size_t k = 0; k < d_; ++k) {
      const double xi = x_[i * d_ + k], xj = x_[j * d_ + k];
      p *= 1.0 + 0.5 * std::abs(xi - 0.5) + 0.5 * std::abs(xj - 0.5) - 0.5 * std::abs(xi - xj);
    }
    return p;
  }
  // Points a and b out of (and back into) the sums: single(a), single(b), pair(a, j), pair(b, j)
  // and their mirrors.
  void remove(std::size_t a, std::size_t b) { update(a, b, -1.0); }
  void add(std::size_t a, std::size_t b) { update(a, b, 1.0); }
  void update(std::size_t a, std::size_t b, double sign) {
    single_ += sign * (single(a) + single(b));
    for (std::size_t j = 0; j < n_; ++j) {
      if (j != a && j != b) pairs_ += sign * 2.0 * (pair(a, j) + pair(b, j));
    }
    pairs_ += sign * (pair(a, a) + pair(b, b) + 2.0 * pair(a, b));
  }
  std::vector<double> x_;
  std::size_t n_, d_;
  double single_ = 0.0, pairs_ = 0.0;
};

std::vector<double> centres(const std::vector<std::uint32_t>& strata, std::size_t n) {
  std::vector<double> x(strata.size());
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = (static_cast<double>(strata[k]) + 0.5) / static_cast<double>(n);
  return x;
}

}  // namespace

void LatinHypercubeSampler::prepare(std::uint64_t seed, std::size_t dim) {
  dim_ = dim;
  const std::size_t n = samples_;
  stratum_.assign(n * dim, 0);
  // The design's own stream: index n (no sample has it) keeps it apart from the samples' streams.
  uq::Stream stream(seed, std::numeric_limits<std::uint64_t>::max() - 1, uq::StreamPurpose::sampler);
  std::vector<std::uint32_t> perm(n);
  for (std::size_t j = 0; j < dim; ++j) {
    std::iota(perm.begin(), perm.end(), 0u);
    for (std::size_t i = n; i > 1; --i) {  // Fisher–Yates with the stream's own uniforms (portable)
      const auto k = static_cast<std::size_t>(stream.uniform() * static_cast<double>(i));
      std::swap(perm[i - 1], perm[std::min(k, i - 1)]);
    }
    for (std::size_t i = 0; i < n; ++i) stratum_[i * dim + j] = perm[i];
  }
  if (n < 3 || dim == 0) return;
  // Maximin by column swaps: swap the strata of two samples in one input, keep the swap if the
  // smallest distance between samples did not decrease. Each try costs O(N² dim).
  double current = iterations_ > 0 ? global_min(stratum_, n, dim) : 0.0;
  for (std::size_t it = 0; it < iterations_; ++it) {
    const auto a = static_cast<std::size_t>(stream.uniform() * static_cast<double>(n));
    const auto b = static_cast<std::size_t>(stream.uniform() * static_cast<double>(n));
    const auto j = static_cast<std::size_t>(stream.uniform() * static_cast<double>(dim));
    if (a == b) continue;
    std::swap(stratum_[a * dim + j], stratum_[b * dim + j]);
    const double trial = global_min(stratum_, n, dim);
    if (trial >= current) {
      current = trial;
    } else {
      std::swap(stratum_[a * dim + j], stratum_[b * dim + j]);  // undo
    }
  }
  if (cd_iterations_ == 0) return;
  // Centred discrepancy by column swaps, kept when it falls (on the strata centres, whose swaps
  // keep the stratification).
  Discrepancy cd(centres(stratum_, n), n, dim);
  for (std::size_t it = 0; it < cd_iterations_; ++it) {
    const auto a = std::min(static_cast<std::size_t>(stream.uniform() * static_cast<double>(n)), n - 1);
    const auto b = std::min(static_cast<std::size_t>(stream.uniform() * static_cast<double>(n)), n - 1);
    const auto j = std::min(static_cast<std::size_t>(stream.uniform() * static_cast<double>(dim)), dim - 1);
    if (a != b && cd.try_swap(a, b, j)) std::swap(stratum_[a * dim + j], stratum_[b * dim + j]);
  }
}

double LatinHypercubeSampler::centered_discrepancy() const {
  return std::sqrt(std::max(Discrepancy(centres(stratum_, samples_), samples_, dim_).squared(), 0.0));
}

double LatinHypercubeSampler::min_distance() const {
  return std::sqrt(global_min(stratum_, samples_, dim_)) / static_cast<double>(samples_);
}

void LatinHypercubeSampler::coordinates(std::uint64_t seed, std::size_t index, std::span<double> u) const {
  uq::Stream stream(seed, index, uq::StreamPurpose::sampler);
  for (std::size_t j = 0; j < u.size(); ++j) {
    u[j] = (static_cast<double>(stratum_[index * dim_ + j]) + stream.uniform()) / static_cast<double>(samples_);
  }
}

}  // namespace rdea::samplers
