#include "fields/generators/fft_generator.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <mutex>

#include "uq/core/diagnostics.hpp"

namespace rdea::fields {

namespace {

/// FFTW's planner is not thread-safe; executing a plan on new arrays is.
std::mutex& planner_mutex() {
  static std::mutex m;
  return m;
}

/// Smallest 2^a 3^b 5^c ≥ n: sizes FFTW transforms fastest.
std::size_t fft_size(std::size_t n) {
  for (std::size_t m = std::max<std::size_t>(n, 1);; ++m) {
    std::size_t r = m;
    for (const std::size_t f : {2, 3, 5}) {
      while (r % f == 0) r /= f;
    }
    if (r == 1) return m;
  }
}

struct FftwBuffer {
  explicit FftwBuffer(std::size_t n) : data(fftw_alloc_complex(n)) {
    if (data == nullptr) throw std::bad_alloc();
  }
  ~FftwBuffer() { fftw_free(data); }
  FftwBuffer(const FftwBuffer&) = delete;
  FftwBuffer& operator=(const FftwBuffer&) = delete;
  fftw_complex* data;
};

}  // namespace

class FftPlan {
 public:
  explicit FftPlan(const std::array<std::size_t, 3>& m) : size_(m[0] * m[1] * m[2]) {
    FftwBuffer in(size_), out(size_);
    std::lock_guard lock(planner_mutex());
    plan_ = fftw_plan_dft_3d(static_cast<int>(m[0]), static_cast<int>(m[1]), static_cast<int>(m[2]), in.data, out.data,
                             FFTW_FORWARD, FFTW_ESTIMATE);
    if (plan_ == nullptr) throw std::runtime_error("FFTW could not plan a transform of the embedding");
  }
  ~FftPlan() {
    std::lock_guard lock(planner_mutex());
    fftw_destroy_plan(plan_);
  }
  FftPlan(const FftPlan&) = delete;
  FftPlan& operator=(const FftPlan&) = delete;
  /// Thread-safe: FFTW's new-array execute on buffers from fftw_alloc (same alignment).
  void execute(fftw_complex* in, fftw_complex* out) const { fftw_execute_dft(plan_, in, out); }
  [[nodiscard]] std::size_t size() const { return size_; }

 private:
  std::size_t size_;
  fftw_plan plan_ = nullptr;
};

FftGenerator::FftGenerator(double points_per_theta, std::size_t max_embedding_nodes)
    : points_per_theta_(points_per_theta), max_embedding_nodes_(max_embedding_nodes) {}

FftGenerator::~FftGenerator() = default;

uq::ComponentInfo FftGenerator::info() {
  uq::ComponentInfo info(uq::Kind::field_generator, "fft",
                         "Circulant embedding on a regular grid (FFTW), padded until non-negative, then trilinear interpolation.");
  info.params.add("points_per_theta", uq::ParamType::number)
      .with_unit("1")
      .at_least(1)
      .at_most(64)
      .with_default(6.0)
      .with_doc("Grid nodes per scale of fluctuation along each axis (at 6 the spatial average's COV is ~4 % high, "
                "at 12 within 1.5 %, for 8 x the grid: docs/accuracy-cost.md).");
  info.params.add("max_embedding_nodes", uq::ParamType::integer)
      .at_least(8)
      .at_most(1e9)
      .with_default(1 << 24)
      .with_doc("Refuse embeddings larger than this (16 bytes each, twice, per realization).");
  return info;
}

void FftGenerator::check(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel) const {
  // The grid, and the first embedding's size (a larger one, needed when this one is not
  // non-negative, is found only by preparing).
  const Grid grid = grid_for(points, kernel, points_per_theta_, max_embedding_nodes_, "generator 'fft'", "max_embedding_nodes");
  double total = 1.0;
  for (int k = 0; k < 3; ++k) total *= grid.n[k] == 1 ? 1.0 : static_cast<double>(fft_size(2 * (grid.n[k] - 1)));
  if (total > static_cast<double>(max_embedding_nodes_)) {
    throw uq::InputError("", "generator 'fft': the circulant embedding of the " + std::to_string(grid.size()) +
                                 "-node grid takes " + std::to_string(static_cast<long long>(total)) +
                                 " nodes, above max_embedding_nodes = " + std::to_string(max_embedding_nodes_) +
                                 ": use 'kronecker' (separable kernels) or 'mlem'");
  }
}

void FftGenerator::prepare(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel,
                           uq::FieldReport& report) {
  grid_ = grid_for(points, kernel, points_per_theta_, max_embedding_nodes_, "generator 'fft'", "max_embedding_nodes");
  for (int k = 0; k < 3; ++k) m_[k] = grid_.n[k] == 1 ? 1 : fft_size(2 * (grid_.n[k] - 1));
  for (int attempt = 0;; ++attempt) {
    const std::size_t total = m_[0] * m_[1] * m_[2];
    if (total > max_embedding_nodes_) {
      throw uq::InputError("", "generator 'fft': circulant embedding of kernel '" + kernel.name() +
                                   "' is still not non-negative at " + std::to_string(total) +
                                   " nodes (max_embedding_nodes); the scale of fluctuation is too large for the "
                                   "sample: use 'kronecker' (separable kernels) or 'mlem'");
    }
    // First row of the circulant: ρ at the periodic lag min(j, m − j)·h on each axis.
    FftwBuffer row(total), lambda(total);
    for (std::size_t i = 0; i < m_[0]; ++i) {
      const double dx = static_cast<double>(std::min(i, m_[0] - i)) * grid_.spacing[0];
      for (std::size_t j = 0; j < m_[1]; ++j) {
        const double dy = static_cast<double>(std::min(j, m_[1] - j)) * grid_.spacing[1];
        for (std::size_t l = 0; l < m_[2]; ++l) {
          const double dz = static_cast<double>(std::min(l, m_[2] - l)) * grid_.spacing[2];
          const std::size_t idx = (i * m_[1] + j) * m_[2] + l;
          row.data[idx][0] = kernel.correlation(dx, dy, dz);
          row.data[idx][1] = 0.0;
        }
      }
    }
    FftPlan plan(m_);
    plan.execute(row.data, lambda.data);
    double lmax = 0.0, lmin = INFINITY;
    for (std::size_t i = 0; i < total; ++i) {
      lmax = std::max(lmax, lambda.data[i][0]);
      lmin = std::min(lmin, lambda.data[i][0]);
    }
    if (lmin >= -1e-10 * lmax) {
      sqrt_lambda_.resize(total);
      double clipped = 0.0;
      for (std::size_t i = 0; i < total; ++i) {
        const double l = lambda.data[i][0];
        if (l < 0.0) clipped = std::max(clipped, -l / lmax);
        sqrt_lambda_[i] = std::sqrt(std::max(l, 0.0) / static_cast<double>(total));
      }
      plan_ = std::make_unique<FftPlan>(m_);
      interpolation_.prepare(grid_, points, kernel);
      report.emplace_back("grid_nodes", static_cast<double>(grid_.size()));
      report.emplace_back("embedding_nodes", static_cast<double>(total));
      report.emplace_back("embedding_enlargements", attempt);
      report.emplace_back("clipped_eigenvalue_max_relative", clipped);
      report.emplace_back("interpolation_min_variance", interpolation_.min_variance());
      return;
    }
    // Not non-negative: enlarge every axis that has more than one node by ~1.5.
    for (int k = 0; k < 3; ++k) {
      if (grid_.n[k] > 1) m_[k] = fft_size(m_[k] + m_[k] / 2);
    }
  }
}

void FftGenerator::generate(uq::Stream& stream, std::span<double> out, uq::FieldReport&) const {
  const std::size_t total = plan_->size();
  FftwBuffer in(total), res(total);
  for (std::size_t i = 0; i < total; ++i) {
    // ξ = a + i b with a, b independent N(0, 1): Re and Im of the transform are each a field with the
    // embedded covariance; the real part is used.
    in.data[i][0] = sqrt_lambda_[i] * stream.normal();
    in.data[i][1] = sqrt_lambda_[i] * stream.normal();
  }
  plan_->execute(in.data, res.data);
  std::vector<double> grid_values(grid_.size());
  for (std::size_t i = 0; i < grid_.n[0]; ++i) {
    for (std::size_t j = 0; j < grid_.n[1]; ++j) {
      for (std::size_t l = 0; l < grid_.n[2]; ++l) {
        grid_values[(i * grid_.n[1] + j) * grid_.n[2] + l] = res.data[(i * m_[1] + j) * m_[2] + l][0];
      }
    }
  }
  interpolation_.apply(grid_values, out);
}

std::vector<double> FftGenerator::implied_covariance() const {
  // The embedded (clipped) covariance at periodic lag j: c(j) = Σ_k (λ₊_k/M) e^(2πi jk/M) = Σ_k s_k² e^(...),
  // with s = sqrt_lambda_: a forward transform of s² (λ is even, so the sign of the exponent does not matter).
  const std::size_t total = plan_->size();
  FftwBuffer in(total), out(total);
  for (std::size_t i = 0; i < total; ++i) {
    in.data[i][0] = sqrt_lambda_[i] * sqrt_lambda_[i];
    in.data[i][1] = 0.0;
  }
  plan_->execute(in.data, out.data);
  std::vector<double> lag(total);
  for (std::size_t i = 0; i < total; ++i) lag[i] = out.data[i][0];
  const auto ny = grid_.n[1], nz = grid_.n[2];
  return interpolation_.implied_covariance([&](std::size_t a, std::size_t b) {
    const std::size_t ia = a / (ny * nz), ib = b / (ny * nz);
    const std::size_t ja = (a / nz) % ny, jb = (b / nz) % ny;
    const std::size_t la = a % nz, lb = b % nz;
    const std::size_t di = (ia + m_[0] - ib) % m_[0], dj = (ja + m_[1] - jb) % m_[1], dl = (la + m_[2] - lb) % m_[2];
    return lag[(di * m_[1] + dj) * m_[2] + dl];
  });
}

}  // namespace rdea::fields
