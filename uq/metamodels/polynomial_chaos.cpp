#include "uq/metamodels/polynomial_chaos.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace rdea::uq {

void orthonormal_values(PolyFamily family, int degree, double xi, std::span<double> out) {
  out[0] = 1.0;
  if (degree == 0) return;
  if (family == PolyFamily::legendre) {
    // (n + 1) P_{n+1} = (2n + 1) ξ P_n − n P_{n−1}; ψ_n = √(2n + 1) P_n under the density ½ on [−1, 1].
    double pm = 1.0, p = xi;
    out[1] = std::sqrt(3.0) * p;
    for (int n = 1; n < degree; ++n) {
      const double next = ((2.0 * n + 1.0) * xi * p - n * pm) / (n + 1.0);
      pm = p;
      p = next;
      out[static_cast<std::size_t>(n + 1)] = std::sqrt(2.0 * (n + 1) + 1.0) * p;
    }
    return;
  }
  // Probabilists' Hermite: He_{n+1} = ξ He_n − n He_{n−1}; ψ_n = He_n / √n!.
  double hm = 1.0, h = xi, norm = 1.0;
  out[1] = h;
  for (int n = 1; n < degree; ++n) {
    const double next = xi * h - n * hm;
    hm = h;
    h = next;
    norm *= n + 1.0;
    out[static_cast<std::size_t>(n + 1)] = h / std::sqrt(norm);
  }
}

namespace {

/// Appends every completion of a[0..k) whose Σ α_i^q stays within `budget` (depth-first: the
/// hyperbolic set is small even where the box [0, p]^d is not).
void extend_indices(std::vector<int>& a, std::size_t k, double used, double budget, int degree, double q,
                    std::vector<std::vector<int>>& out) {
  if (k == a.size()) {
    out.push_back(a);
    return;
  }
  for (int v = 0; v <= degree; ++v) {
    const double cost = v > 0 ? std::pow(static_cast<double>(v), q) : 0.0;
    if (used + cost > budget) break;
    a[k] = v;
    extend_indices(a, k + 1, used + cost, budget, degree, q, out);
  }
  a[k] = 0;
}

}  // namespace

std::vector<std::vector<int>> hyperbolic_indices(std::size_t dim, int degree, double q) {
  std::vector<std::vector<int>> all;
  std::vector<int> a(dim, 0);
  extend_indices(a, 0, 0.0, std::pow(static_cast<double>(degree), q) * (1.0 + 1e-12), degree, q, all);
  std::stable_sort(all.begin(), all.end(), [](const auto& x, const auto& y) {
    return std::accumulate(x.begin(), x.end(), 0) < std::accumulate(y.begin(), y.end(), 0);
  });
  return all;
}

/// The design matrix: row i holds every basis term at point i.
Eigen::MatrixXd pce_design(const Eigen::MatrixXd& xi, const std::vector<PolyFamily>& families,
                       const std::vector<std::vector<int>>& indices, int degree) {
  const auto n = xi.rows();
  const auto d = static_cast<std::size_t>(xi.cols());
  Eigen::MatrixXd a(n, static_cast<Eigen::Index>(indices.size()));
  std::vector<std::vector<double>> psi(d, std::vector<double>(static_cast<std::size_t>(degree) + 1));
  for (Eigen::Index i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < d; ++j) orthonormal_values(families[j], degree, xi(i, static_cast<Eigen::Index>(j)), psi[j]);
    for (std::size_t t = 0; t < indices.size(); ++t) {
      double v = 1.0;
      for (std::size_t j = 0; j < d; ++j) v *= psi[j][static_cast<std::size_t>(indices[t][j])];
      a(i, static_cast<Eigen::Index>(t)) = v;
    }
  }
  return a;
}

namespace {

void sobol_from_coefficients(PceFit& f, std::size_t d) {
  f.first.assign(d, 0.0);
  f.total.assign(d, 0.0);
  f.second.assign(d * (d - 1) / 2, 0.0);
  double var = 0.0;
  for (std::size_t t = 1; t < f.indices.size(); ++t) {
    const double c2 = f.coefficients(static_cast<Eigen::Index>(t)) * f.coefficients(static_cast<Eigen::Index>(t));
    var += c2;
    std::vector<std::size_t> active;
    for (std::size_t j = 0; j < d; ++j) {
      if (f.indices[t][j] > 0) active.push_back(j);
    }
    for (std::size_t j : active) f.total[j] += c2;
    if (active.size() == 1) f.first[active[0]] += c2;
    if (active.size() == 2) {
      const std::size_t i = active[0], j = active[1];
      f.second[i * d - i * (i + 1) / 2 + (j - i - 1)] += c2;
    }
  }
  f.variance = var;
  if (var > 0.0) {
    for (double& v : f.first) v /= var;
    for (double& v : f.total) v /= var;
    for (double& v : f.second) v /= var;
  }
}

}  // namespace

PceFit pce_least_squares(const Eigen::MatrixXd& a, const Eigen::VectorXd& y, std::vector<std::vector<int>> indices,
                         int degree, double q) {
  PceFit f;
  f.degree = degree;
  f.q = q;
  f.indices = std::move(indices);
  const auto n = a.rows();
  const auto terms = static_cast<Eigen::Index>(f.indices.size());
  if (terms >= n) {
    throw std::invalid_argument("degree " + std::to_string(degree) + " has " + std::to_string(terms) +
                                " terms for " + std::to_string(n) + " samples");
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < terms) throw std::invalid_argument("degree " + std::to_string(degree) + ": the basis is rank-deficient on the samples");
  f.coefficients = qr.solve(y);
  // Leverages h_ii: the squared row norms of the thin Q.
  const Eigen::MatrixXd q_thin = qr.householderQ() * Eigen::MatrixXd::Identity(n, terms);
  const Eigen::VectorXd residual = y - a * f.coefficients;
  const double mean_y = y.mean();
  const double sst = (y.array() - mean_y).square().sum();
  double press = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double h = q_thin.row(i).squaredNorm();
    if (h > 1.0 - 1e-10) throw std::invalid_argument("degree " + std::to_string(degree) + ": a sample has leverage 1");
    press += std::pow(residual(i) / (1.0 - h), 2);
  }
  f.loo_q2 = sst > 0.0 ? 1.0 - press / sst : 1.0;
  f.r2 = sst > 0.0 ? 1.0 - residual.squaredNorm() / sst : 1.0;
  f.mean = f.coefficients(0);
  f.candidates = f.indices.size();
  sobol_from_coefficients(f, f.indices.empty() ? 0 : f.indices[0].size());
  return f;
}

PceFit fit_pce(const Eigen::MatrixXd& xi, const Eigen::VectorXd& y, const std::vector<PolyFamily>& families, int degree,
               double q) {
  auto indices = hyperbolic_indices(static_cast<std::size_t>(xi.cols()), degree, q);
  const auto n = xi.rows();
  if (static_cast<Eigen::Index>(indices.size()) >= n) {
    throw std::invalid_argument("degree " + std::to_string(degree) + " has " + std::to_string(indices.size()) +
                                " terms for " + std::to_string(n) + " samples");
  }
  const Eigen::MatrixXd a = pce_design(xi, families, indices, degree);
  return pce_least_squares(a, y, std::move(indices), degree, q);
}

PceFit fit_pce_adaptive(const Eigen::MatrixXd& xi, const Eigen::VectorXd& y, const std::vector<PolyFamily>& families,
                        int max_degree, double q) {
  PceFit best;
  bool found = false;
  std::string why;
  for (int p = 1; p <= max_degree; ++p) {
    try {
      PceFit f = fit_pce(xi, y, families, p, q);
      if (!found || f.loo_q2 > best.loo_q2) {
        best = std::move(f);
        found = true;
      }
    } catch (const std::invalid_argument& e) {
      why = e.what();
      break;  // higher degrees have more terms still
    }
  }
  if (!found) throw std::invalid_argument("no polynomial chaos degree can be fitted: " + why);
  return best;
}

double evaluate_pce(const PceFit& fit, const std::vector<PolyFamily>& families, std::span<const double> xi) {
  const std::size_t d = families.size();
  std::vector<std::vector<double>> psi(d, std::vector<double>(static_cast<std::size_t>(fit.degree) + 1));
  for (std::size_t j = 0; j < d; ++j) orthonormal_values(families[j], fit.degree, xi[j], psi[j]);
  double v = 0.0;
  for (std::size_t t = 0; t < fit.indices.size(); ++t) {
    double term = fit.coefficients(static_cast<Eigen::Index>(t));
    for (std::size_t j = 0; j < d; ++j) term *= psi[j][static_cast<std::size_t>(fit.indices[t][j])];
    v += term;
  }
  return v;
}

}  // namespace rdea::uq
