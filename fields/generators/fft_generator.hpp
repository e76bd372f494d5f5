#pragma once

#include <array>
#include <memory>
#include <vector>

#include "fields/generators/grid_interpolation.hpp"
#include "uq/core/field.hpp"
#include "uq/core/registry.hpp"

namespace rdea::fields {

class FftPlan;  // FFTW plan behind a RAII wrapper (fft_generator.cpp); FFTW types stay there.

/// Circulant embedding (Dietrich & Newsam 1997) on a regular grid: the grid covariance is embedded
/// in a periodic one of size m_k ≥ 2(n_k − 1) per axis, whose eigenvalues are the FFT of its first
/// row. The embedding is enlarged until no eigenvalue is below −1e-10 λmax (tiny negatives are set to
/// 0 and reported); if that needs more than max_embedding_nodes, prepare() fails saying what to
/// use instead. One complex FFT per realization gives the field (its real part), then trilinear
/// interpolation to the points.
class FftGenerator final : public uq::FieldGenerator {
 public:
  FftGenerator(double points_per_theta, std::size_t max_embedding_nodes);
  ~FftGenerator() override;
  static uq::ComponentInfo info();

  void check(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel) const override;
  void prepare(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel,
               uq::FieldReport& report) override;
  void generate(uq::Stream& stream, std::span<double> out, uq::FieldReport& report) const override;
  [[nodiscard]] std::vector<double> implied_covariance() const override;

 private:
  double points_per_theta_;
  std::size_t max_embedding_nodes_;
  Grid grid_;
  std::array<std::size_t, 3> m_{1, 1, 1};  ///< embedding size per axis
  std::vector<double> sqrt_lambda_;        ///< √(λ/M) per embedding node
  std::unique_ptr<FftPlan> plan_;
  GridInterpolation interpolation_;
};

}  // namespace rdea::fields
