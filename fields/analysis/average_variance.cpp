#include "fields/analysis/average_variance.hpp"

#include <cmath>
#include <numbers>

namespace rdea::fields {

std::vector<double> hermite_variance_terms(const uq::Distribution& marginal, int terms) {
  // E[T(Z) He_k(Z)] for k = 1..K on a uniform grid; He_{k+1} = z He_k − k He_{k−1}.
  const int nodes = 4001;
  const double lo = -10.0, h = 20.0 / (nodes - 1);
  std::vector<double> moment(static_cast<std::size_t>(terms) + 1, 0.0);
  for (int i = 0; i < nodes; ++i) {
    const double z = lo + h * i;
    const double w = h * std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi) * (i == 0 || i == nodes - 1 ? 0.5 : 1.0);
    const double t = uq::from_standard_normal(marginal, z);
    double he_prev = 1.0, he = z;
    for (int k = 1; k <= terms; ++k) {
      moment[static_cast<std::size_t>(k)] += w * t * he;
      const double next = z * he - k * he_prev;
      he_prev = he;
      he = next;
    }
  }
  std::vector<double> b(static_cast<std::size_t>(terms));
  double factorial = 1.0;
  for (int k = 1; k <= terms; ++k) {
    factorial *= k;
    const double m = moment[static_cast<std::size_t>(k)];
    b[static_cast<std::size_t>(k - 1)] = m * m / factorial;
  }
  return b;
}

AverageVariance average_variance(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel,
                                 const uq::Distribution& marginal, int terms) {
  AverageVariance r;
  const auto K = static_cast<std::size_t>(terms);
  const std::size_t n = points.size();
  std::vector<double> sums(K, 0.0), row(K);
  for (std::size_t p = 0; p < n; ++p) {
    // Row sums first (each at most n), then into the total: the partial sums stay of one size.
    std::fill(row.begin(), row.end(), 0.0);
    for (std::size_t q = 0; q < p; ++q) {
      const double rho = kernel.correlation(points[p], points[q]);
      double power = rho;
      for (std::size_t k = 0; k < K; ++k) {
        row[k] += power;
        power *= rho;
      }
    }
    for (std::size_t k = 0; k < K; ++k) sums[k] += 2.0 * row[k] + 1.0;  // the pairs (p, q), (q, p) and (p, p)
  }
  const double n2 = static_cast<double>(n) * static_cast<double>(n);
  for (auto& s : sums) s /= n2;
  r.pair_sums = sums;
  r.hermite = hermite_variance_terms(marginal, terms);
  r.gaussian = sums[0];
  double captured = 0.0;
  for (std::size_t k = 0; k < K; ++k) {
    r.translated += r.hermite[k] * sums[k];
    captured += r.hermite[k];
  }
  r.truncation = std::max(0.0, marginal.variance() - captured);
  r.mean = marginal.mean();
  return r;
}

}  // namespace rdea::fields
