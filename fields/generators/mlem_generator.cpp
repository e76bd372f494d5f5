#include "fields/generators/mlem_generator.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <unordered_map>

#include "fields/generators/dense_cholesky.hpp"
#include "uq/core/diagnostics.hpp"

namespace rdea::fields {

namespace {

struct Box {
  std::array<double, 3> lo{}, hi{};
};

Box bounding_box(std::span<const uq::Point3> points) {
  Box b{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
  for (const auto& p : points) {
    for (int k = 0; k < 3; ++k) {
      b.lo[k] = std::min(b.lo[k], p[k]);
      b.hi[k] = std::max(b.hi[k], p[k]);
    }
  }
  return b;
}

std::uint64_t cell_key(std::int64_t i, std::int64_t j, std::int64_t k) {
  return (static_cast<std::uint64_t>(i & 0x1fffff) << 42) | (static_cast<std::uint64_t>(j & 0x1fffff) << 21) |
         static_cast<std::uint64_t>(k & 0x1fffff);
}

/// Coarse-to-fine order: level l has cells of size s0/2^l over the bounding box; a point joins
/// the first level whose cell it finds empty. Each level thus fills the gaps of the coarser ones,
/// like a maximin ordering, in O(n · levels).
std::vector<std::uint32_t> coarse_to_fine(std::span<const uq::Point3> points, const Box& box) {
  const std::size_t n = points.size();
  double extent = 0.0;
  for (int k = 0; k < 3; ++k) extent = std::max(extent, box.hi[k] - box.lo[k]);
  std::vector<int> level(n, -1);
  std::size_t assigned = 0;
  double size = extent > 0 ? extent / 2.0 : 1.0;
  for (int l = 0; assigned < n; ++l, size *= 0.5) {
    std::unordered_map<std::uint64_t, bool> occupied;
    for (std::size_t p = 0; p < n; ++p) {  // cells already held by coarser points
      if (level[p] < 0) continue;
      occupied[cell_key(static_cast<std::int64_t>((points[p][0] - box.lo[0]) / size),
                        static_cast<std::int64_t>((points[p][1] - box.lo[1]) / size),
                        static_cast<std::int64_t>((points[p][2] - box.lo[2]) / size))] = true;
    }
    for (std::size_t p = 0; p < n; ++p) {
      if (level[p] >= 0) continue;
      const auto key = cell_key(static_cast<std::int64_t>((points[p][0] - box.lo[0]) / size),
                                static_cast<std::int64_t>((points[p][1] - box.lo[1]) / size),
                                static_cast<std::int64_t>((points[p][2] - box.lo[2]) / size));
      if (occupied.emplace(key, true).second || l > 60) {
        level[p] = l;
        ++assigned;
      }
    }
  }
  // Within a level, points in index order would each see their already-generated same-level
  // neighbours on one side only (a one-sided conditioning set, which biases the estimate); a fixed
  // pseudo-random order (a hash of the index: the same for every study) spreads them out.
  std::vector<std::uint32_t> order(n);
  for (std::size_t p = 0; p < n; ++p) order[p] = static_cast<std::uint32_t>(p);
  auto scramble = [](std::uint32_t x) {
    std::uint64_t z = x + 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return level[a] != level[b] ? level[a] < level[b] : scramble(a) < scramble(b);
  });
  return order;
}

/// Uniform cell grid into which points are inserted as they are generated, for k-nearest queries
/// among the points generated so far (expanding shells of cells until no closer point can exist).
class IncrementalGrid {
 public:
  IncrementalGrid(const Box& box, double cell) : box_(box), cell_(cell) {
    for (int k = 0; k < 3; ++k) {
      n_[k] = static_cast<std::int64_t>(std::floor((box.hi[k] - box.lo[k]) / cell)) + 1;
    }
  }
  void insert(std::uint32_t p, const uq::Point3& x) { cells_[key(cell_of(x))].push_back(p); }

  /// Up to k nearest inserted points to x: (squared distance, index), nearest first.
  void nearest(const uq::Point3& x, std::span<const uq::Point3> points, std::size_t k,
               std::vector<std::pair<double, std::uint32_t>>& out) const {
    out.clear();
    std::priority_queue<std::pair<double, std::uint32_t>> best;  // max-heap of the k closest so far
    const auto c = cell_of(x);
    const std::int64_t max_ring = std::max({n_[0], n_[1], n_[2]});
    for (std::int64_t ring = 0; ring <= max_ring; ++ring) {
      // Any point in ring r is at least (r − 1)·cell away: stop once that exceeds the k-th best.
      if (best.size() == k && ring > 0) {
        const double reach = static_cast<double>(ring - 1) * cell_;
        if (reach * reach > best.top().first) break;
      }
      for (std::int64_t i = c[0] - ring; i <= c[0] + ring; ++i) {
        for (std::int64_t j = c[1] - ring; j <= c[1] + ring; ++j) {
          for (std::int64_t l = c[2] - ring; l <= c[2] + ring; ++l) {
            if (std::max({std::abs(i - c[0]), std::abs(j - c[1]), std::abs(l - c[2])}) != ring) continue;
            if (i < 0 || j < 0 || l < 0 || i >= n_[0] || j >= n_[1] || l >= n_[2]) continue;
            const auto it = cells_.find(key({i, j, l}));
            if (it == cells_.end()) continue;
            for (const std::uint32_t q : it->second) {
              double d2 = 0.0;
              for (int a = 0; a < 3; ++a) d2 += (points[q][a] - x[a]) * (points[q][a] - x[a]);
              if (best.size() < k) {
                best.emplace(d2, q);
              } else if (d2 < best.top().first) {
                best.pop();
                best.emplace(d2, q);
              }
            }
          }
        }
      }
    }
    while (!best.empty()) {
      out.push_back(best.top());
      best.pop();
    }
    std::reverse(out.begin(), out.end());
  }

 private:
  [[nodiscard]] std::array<std::int64_t, 3> cell_of(const uq::Point3& x) const {
    std::array<std::int64_t, 3> c{};
    for (int k = 0; k < 3; ++k) {
      c[k] = std::clamp(static_cast<std::int64_t>((x[k] - box_.lo[k]) / cell_), std::int64_t{0}, n_[k] - 1);
    }
    return c;
  }
  [[nodiscard]] std::uint64_t key(const std::array<std::int64_t, 3>& c) const { return cell_key(c[0], c[1], c[2]); }

  Box box_;
  double cell_;
  std::array<std::int64_t, 3> n_{};
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

}  // namespace

uq::ComponentInfo MlemGenerator::info() {
  uq::ComponentInfo info(uq::Kind::field_generator, "mlem",
                         "Modified linear estimation (the paper's): exact on a coarse set, then kriging from k neighbours plus a conditional residual.");
  info.params.add("neighbours", uq::ParamType::integer)
      .at_least(1)
      .at_most(200)
      .with_default(64)
      .with_doc("Neighbours k each point is estimated from (set-up cost grows as k^3). Over the paper's sample at "
                "theta = 10 mm the spatial average's COV is 11 % low at 32 (the default until stop 28), 2.8 % low at 48, "
                "2.4 % high at 64: docs/accuracy-cost.md.");
  info.params.add("coarse_points", uq::ParamType::integer)
      .at_least(1)
      .at_most(20000)
      .with_default(800)
      .with_doc("Points drawn exactly by Cholesky before the estimation starts.");
  info.params.add("nugget", uq::ParamType::number)
      .with_unit("1")
      .at_least(1e-14)
      .at_most(1e-2)
      .with_default(1e-6)
      .with_doc("Regularisation tau^2 added to the neighbour correlation matrices (bounds the kriging weights).");
  return info;
}

void MlemGenerator::prepare(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel,
                            uq::FieldReport& report) {
  const std::size_t n = points.size();
  if (n >= std::numeric_limits<std::uint32_t>::max()) throw uq::InputError("", "generator 'mlem': too many points");
  // Neighbours are the nearest in lags scaled by θ_k, i.e. the most correlated ones also for an
  // anisotropic kernel (an axis with θ_k = 0 keeps its metres: any lag along it is uncorrelated).
  const auto theta = kernel.theta();
  std::vector<uq::Point3> scaled(points.begin(), points.end());
  for (auto& x : scaled) {
    for (int k = 0; k < 3; ++k) {
      if (theta[k] > 0) x[k] /= theta[k];
    }
  }
  const Box box = bounding_box(scaled);
  order_ = coarse_to_fine(scaled, box);
  const std::size_t m = std::min(m_, n);

  std::vector<uq::Point3> coarse(m);
  for (std::size_t q = 0; q < m; ++q) coarse[q] = points[order_[q]];
  const JitteredCholesky f = factor_correlation(coarse, kernel, "generator 'mlem' (coarse set)");
  coarse_lower_ = f.lower;
  coarse_scale_ = 1.0 / std::sqrt(1.0 + f.jitter);

  double volume = 1.0;
  int dims = 0;
  for (int k = 0; k < 3; ++k) {
    if (box.hi[k] > box.lo[k]) {
      volume *= box.hi[k] - box.lo[k];
      ++dims;
    }
  }
  const double spacing = dims == 0 ? 1.0 : std::pow(volume / static_cast<double>(std::max<std::size_t>(n, 1)), 1.0 / dims);
  IncrementalGrid grid(box, std::max(spacing, 1e-12));
  for (std::size_t q = 0; q < m; ++q) grid.insert(order_[q], scaled[order_[q]]);

  const std::size_t rest = n - m;
  neighbour_.assign(rest * k_, 0);
  weight_.assign(rest * k_, 0.0);
  count_.assign(rest, 0);
  sigma_.assign(rest, 0.0);
  std::vector<std::pair<double, std::uint32_t>> near, candidates;
  std::size_t near_duplicates = 0;
  Eigen::MatrixXd c;
  Eigen::VectorXd r, w;
  double max_nugget = 0.0, min_sigma2 = 1.0;
  std::size_t clamped = 0;
  for (std::size_t q = m; q < n; ++q) {
    const std::uint32_t p = order_[q];
    // A few spare candidates, then drop near-duplicates of a closer neighbour (scaled distance
    // below 1e-6 θ): they add nothing to the estimate and make the system singular.
    grid.nearest(scaled[p], scaled, k_ + 8, candidates);
    near.clear();
    for (const auto& candidate : candidates) {
      if (near.size() == k_) break;
      bool duplicate = false;
      for (const auto& kept : near) {
        double d2 = 0.0;
        for (int a = 0; a < 3; ++a) {
          const double d = scaled[candidate.second][a] - scaled[kept.second][a];
          d2 += d * d;
        }
        if (d2 < 1e-12) {
          duplicate = true;
          ++near_duplicates;
          break;
        }
      }
      if (!duplicate) near.push_back(candidate);
    }
    const auto kk = static_cast<Eigen::Index>(near.size());
    c.resize(kk, kk);
    r.resize(kk);
    for (Eigen::Index a = 0; a < kk; ++a) {
      const auto& xa = points[near[static_cast<std::size_t>(a)].second];
      r[a] = kernel.correlation(points[p], xa);
      c(a, a) = 1.0;
      for (Eigen::Index b = 0; b < a; ++b) {
        c(a, b) = c(b, a) = kernel.correlation(xa, points[near[static_cast<std::size_t>(b)].second]);
      }
    }
    // Neighbour systems of a squared-exponential field reach condition numbers near 1e16: solve
    // with a small nugget (1e-10, ×100 until the factorisation succeeds). Weights from C + τ²I keep
    // the conditional variance 1 − rᵀw ≥ 0 in exact arithmetic (a Schur complement of a PSD matrix).
    double nugget = nugget_;
    Eigen::LLT<Eigen::MatrixXd> llt;
    for (;; nugget *= 100.0) {
      Eigen::MatrixXd shifted = c;
      shifted.diagonal().array() += nugget;
      llt.compute(shifted);
      if (llt.info() == Eigen::Success) break;
      if (nugget > 1e-2) throw uq::InputError("", "generator 'mlem': neighbour system of point " + std::to_string(p) + " cannot be factored");
    }
    max_nugget = std::max(max_nugget, nugget);
    w = llt.solve(r);
    double s2 = 1.0 - r.dot(w);
    min_sigma2 = std::min(min_sigma2, s2);
    if (s2 < 0.0) {  // round-off only (|s2| ~ 1e-15): the point is determined by its neighbours
      s2 = 0.0;
      ++clamped;
    }
    const std::size_t row = q - m;
    count_[row] = static_cast<std::uint8_t>(kk);
    for (Eigen::Index a = 0; a < kk; ++a) {
      neighbour_[row * k_ + static_cast<std::size_t>(a)] = near[static_cast<std::size_t>(a)].second;
      weight_[row * k_ + static_cast<std::size_t>(a)] = w[a];
    }
    sigma_[row] = std::sqrt(s2);
    grid.insert(p, scaled[p]);
  }
  report.emplace_back("points", static_cast<double>(n));
  report.emplace_back("coarse_points", static_cast<double>(m));
  report.emplace_back("coarse_jitter", f.jitter);
  report.emplace_back("neighbours", static_cast<double>(k_));
  report.emplace_back("max_nugget", max_nugget);
  report.emplace_back("min_conditional_variance", min_sigma2);
  report.emplace_back("clamped_conditional_variances", static_cast<double>(clamped));
  report.emplace_back("near_duplicate_neighbours_skipped", static_cast<double>(near_duplicates));
}

void MlemGenerator::generate(uq::Stream& stream, std::span<double> out, uq::FieldReport&) const {
  const auto m = coarse_lower_.rows();
  Eigen::VectorXd z(m);
  for (Eigen::Index i = 0; i < m; ++i) z[i] = stream.normal();
  const Eigen::VectorXd g = coarse_lower_.triangularView<Eigen::Lower>() * z;
  for (Eigen::Index q = 0; q < m; ++q) out[order_[static_cast<std::size_t>(q)]] = coarse_scale_ * g[q];
  const std::size_t rest = order_.size() - static_cast<std::size_t>(m);
  for (std::size_t row = 0; row < rest; ++row) {
    double v = 0.0;
    const std::size_t base = row * k_;
    for (std::size_t a = 0; a < count_[row]; ++a) v += weight_[base + a] * out[neighbour_[base + a]];
    out[order_[static_cast<std::size_t>(m) + row]] = v + sigma_[row] * stream.normal();
  }
}

std::vector<double> MlemGenerator::implied_covariance() const {
  const std::size_t n = order_.size();
  const auto m = static_cast<std::size_t>(coarse_lower_.rows());
  std::vector<double> k(n * n, 0.0);
  const Eigen::MatrixXd coarse = coarse_scale_ * coarse_scale_ * coarse_lower_ * coarse_lower_.transpose();
  for (std::size_t a = 0; a < m; ++a) {
    for (std::size_t b = 0; b < m; ++b) {
      k[order_[a] * n + order_[b]] = coarse(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
    }
  }
  for (std::size_t row = 0; row + m < n; ++row) {
    const std::size_t p = order_[m + row];
    const std::size_t base = row * k_;
    for (std::size_t earlier = 0; earlier < m + row; ++earlier) {
      const std::size_t q = order_[earlier];
      double v = 0.0;
      for (std::size_t a = 0; a < count_[row]; ++a) v += weight_[base + a] * k[neighbour_[base + a] * n + q];
      k[p * n + q] = v;
      k[q * n + p] = v;
    }
    double v = sigma_[row] * sigma_[row];
    for (std::size_t a = 0; a < count_[row]; ++a) {
      for (std::size_t b = 0; b < count_[row]; ++b) {
        v += weight_[base + a] * weight_[base + b] * k[neighbour_[base + a] * n + neighbour_[base + b]];
      }
    }
    k[p * n + p] = v;
  }
  return k;
}

}  // namespace rdea::fields
