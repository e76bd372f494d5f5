#include "uq/metamodels/sparse_chaos.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace rdea::uq {

namespace {

/// The Gram matrix of the signed active columns, kept as its Cholesky factor and grown one row at
/// a time (LAR never drops a column, and an active column's sign never changes).
class GrowingCholesky {
 public:
  /// Adds a column whose inner products with the active ones are `g` and with itself 1; false if
  /// it is (numerically) a combination of them.
  bool add(const Eigen::VectorXd& g) {
    const auto k = size_;
    Eigen::VectorXd l = g;
    for (Eigen::Index i = 0; i < k; ++i) {
      l(i) = (l(i) - factor_.row(i).head(i).dot(l.head(i))) / factor_(i, i);
    }
    const double d2 = 1.0 - l.squaredNorm();
    if (!(d2 > 1e-10)) return false;
    factor_.conservativeResize(k + 1, k + 1);
    factor_.row(k).head(k) = l.transpose();
    factor_.col(k).head(k).setZero();
    factor_(k, k) = std::sqrt(d2);
    ++size_;
    return true;
  }
  /// G⁻¹ 1 by the two triangular solves.
  [[nodiscard]] Eigen::VectorXd solve_ones() const {
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(size_);
    const auto l = factor_.topLeftCorner(size_, size_).triangularView<Eigen::Lower>();
    return l.transpose().solve(l.solve(ones));
  }

 private:
  Eigen::MatrixXd factor_;
  Eigen::Index size_ = 0;
};

struct Selection {
  std::vector<Eigen::Index> columns;  ///< of the design, the constant first
  double corrected_error = std::numeric_limits<double>::infinity();
};

/// Least squares on the leading 1, 2, … columns of `order` (column 0, the constant, first), by
/// Gram–Schmidt with one column at a time: the residual, the leverages h_ii and tr((AᵀA)⁻¹) =
/// ‖R⁻¹‖²_F follow each added column in O(n k), so every leading set is scored by its corrected
/// leave-one-out error ε·n/(n − k)·(1 + tr((AᵀA)⁻¹)) (Blatman & Sudret 2011, eq. 22).
Selection best_leading_set(const Eigen::MatrixXd& a, const Eigen::VectorXd& y, const std::vector<Eigen::Index>& order) {
  const auto n = a.rows();
  const auto kmax = static_cast<Eigen::Index>(order.size());
  Eigen::MatrixXd q(n, kmax), r_inv = Eigen::MatrixXd::Zero(kmax, kmax);
  Eigen::VectorXd residual = y, leverage = Eigen::VectorXd::Zero(n);
  const double sst = (y.array() - y.mean()).square().sum();
  double trace = 0.0;
  Selection best;
  Eigen::Index kept = 0;
  for (Eigen::Index t = 0; t < kmax; ++t) {
    const Eigen::VectorXd column = a.col(order[static_cast<std::size_t>(t)]);
    Eigen::VectorXd v = column, r_col = Eigen::VectorXd::Zero(kept);
    for (int pass = 0; pass < 2; ++pass) {  // Gram–Schmidt twice is enough (Giraud et al. 2005)
      for (Eigen::Index l = 0; l < kept; ++l) {
        const double p = q.col(l).dot(v);
        v -= p * q.col(l);
        r_col(l) += p;
      }
    }
    const double rtt = v.norm();
    if (!(rtt > 1e-9 * column.norm())) break;  // collinear with the set: no further column helps
    q.col(kept) = v / rtt;
    r_inv.col(kept).head(kept) = -(r_inv.topLeftCorner(kept, kept).triangularView<Eigen::Upper>() * r_col) / rtt;
    r_inv(kept, kept) = 1.0 / rtt;
    trace += r_inv.col(kept).head(kept + 1).squaredNorm();
    residual -= q.col(kept).dot(residual) * q.col(kept);
    leverage += q.col(kept).cwiseAbs2();
    ++kept;
    if (kept >= n - 1) break;
    if (leverage.maxCoeff() > 1.0 - 1e-10) continue;
    const double press = (residual.array() / (1.0 - leverage.array())).square().sum();
    const double error = sst > 0.0 ? press / sst : 0.0;
    const double corrected = error * static_cast<double>(n) / static_cast<double>(n - kept) * (1.0 + trace);
    if (corrected < best.corrected_error) {
      best.corrected_error = corrected;
      best.columns.assign(order.begin(), order.begin() + kept);
    }
  }
  return best;
}

}  // namespace

std::vector<Eigen::Index> lar_order(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, Eigen::Index max_steps) {
  const auto n = x.rows(), p = x.cols();
  Eigen::MatrixXd z = x.rowwise() - x.colwise().mean();
  std::vector<char> usable(static_cast<std::size_t>(p), 0), active(static_cast<std::size_t>(p), 0);
  for (Eigen::Index j = 0; j < p; ++j) {
    const double norm = z.col(j).norm();
    if (norm > 1e-12 * std::sqrt(static_cast<double>(n)) * (1.0 + x.col(j).cwiseAbs().maxCoeff())) {
      z.col(j) /= norm;
      usable[static_cast<std::size_t>(j)] = 1;
    }
  }
  Eigen::VectorXd c = z.transpose() * (y.array() - y.mean()).matrix();  // updated as the fit moves
  std::vector<Eigen::Index> order;
  std::vector<double> sign;
  GrowingCholesky gram;
  auto enter = [&](Eigen::Index j) {
    Eigen::VectorXd g(static_cast<Eigen::Index>(order.size()));
    const double s = c(j) >= 0.0 ? 1.0 : -1.0;
    for (std::size_t k = 0; k < order.size(); ++k) g(static_cast<Eigen::Index>(k)) = s * sign[k] * z.col(j).dot(z.col(order[k]));
    if (!gram.add(g)) return false;
    order.push_back(j);
    sign.push_back(s);
    active[static_cast<std::size_t>(j)] = 1;
    return true;
  };
  Eigen::Index first = -1;
  for (Eigen::Index j = 0; j < p; ++j) {
    if (usable[static_cast<std::size_t>(j)] && (first < 0 || std::abs(c(j)) > std::abs(c(first)))) first = j;
  }
  if (first < 0 || max_steps < 1 || !enter(first)) return order;
  const double c0 = std::abs(c(first));
  while (static_cast<Eigen::Index>(order.size()) < max_steps) {
    const double big_c = std::abs(c(order[0]));
    if (!(big_c > 1e-13 * c0)) break;
    const Eigen::VectorXd g = gram.solve_ones();
    const double a_a = 1.0 / std::sqrt(g.sum());
    Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
    for (std::size_t k = 0; k < order.size(); ++k) u += a_a * g(static_cast<Eigen::Index>(k)) * sign[k] * z.col(order[k]);
    const Eigen::VectorXd a = z.transpose() * u;
    // The step along the equiangular direction u until an inactive column's correlation equals
    // the active ones' (Efron et al. 2004, eq. 2.13).
    double gamma = big_c / a_a;
    Eigen::Index next = -1;
    for (Eigen::Index j = 0; j < p; ++j) {
      if (!usable[static_cast<std::size_t>(j)] || active[static_cast<std::size_t>(j)]) continue;
      for (const double cand : {(big_c - c(j)) / (a_a - a(j)), (big_c + c(j)) / (a_a + a(j))}) {
        if (cand > 1e-12 * gamma && cand < gamma) gamma = cand, next = j;
      }
    }
    c -= gamma * a;
    if (next < 0 || !enter(next)) break;
  }
  return order;
}

PceFit fit_pce_lars(const Eigen::MatrixXd& xi, const Eigen::VectorXd& y, const std::vector<PolyFamily>& families,
                    int max_degree, double q, std::size_t max_candidates) {
  const auto n = xi.rows();
  if (n < 3) throw std::invalid_argument("a sparse polynomial chaos needs at least 3 samples; got " + std::to_string(n));
  PceFit best;
  bool found = false;
  int worse = 0;
  for (int degree = 1; degree <= max_degree && worse < 2; ++degree) {
    auto indices = hyperbolic_indices(static_cast<std::size_t>(xi.cols()), degree, q);
    if (indices.size() > max_candidates) break;
    const Eigen::MatrixXd a = pce_design(xi, families, indices, degree);
    const auto p = a.cols();
    std::vector<Eigen::Index> order{0};
    for (Eigen::Index j : lar_order(a.rightCols(p - 1), y, std::min<Eigen::Index>(p - 1, n - 3))) order.push_back(j + 1);
    Selection s = best_leading_set(a, y, order);
    if (s.columns.empty()) {
      ++worse;
      continue;
    }
    std::sort(s.columns.begin(), s.columns.end());
    std::vector<std::vector<int>> chosen;
    Eigen::MatrixXd sub(n, static_cast<Eigen::Index>(s.columns.size()));
    for (std::size_t k = 0; k < s.columns.size(); ++k) {
      chosen.push_back(indices[static_cast<std::size_t>(s.columns[k])]);
      sub.col(static_cast<Eigen::Index>(k)) = a.col(s.columns[k]);
    }
    PceFit f;
    try {
      f = pce_least_squares(sub, y, std::move(chosen), degree, q);
    } catch (const std::invalid_argument&) {
      ++worse;
      continue;
    }
    f.candidates = static_cast<std::size_t>(p);
    f.corrected_loo_error = s.corrected_error;
    if (!found || f.corrected_loo_error < best.corrected_loo_error) {
      best = std::move(f);
      found = true;
      worse = 0;
    } else {
      ++worse;
    }
  }
  if (!found) throw std::invalid_argument("no sparse polynomial chaos could be fitted to " + std::to_string(n) + " samples");
  return best;
}

}  // namespace rdea::uq
