#pragma once

#include <memory>

#include "uq/core/field.hpp"
#include "uq/core/registry.hpp"

namespace rdea::fields {

/// Picks a generator from the point count and the kernel (docs/theory.md) and records its choice
/// as `auto_choice` (1 cholesky, 2 kronecker, 3 mlem): exact Cholesky up to `cholesky_up_to`
/// points; beyond, Kronecker for separable kernels (exact on its grid, any θ) and MLEM otherwise.
class AutoGenerator final : public uq::FieldGenerator {
 public:
  /// The chosen generator is built from `registry` with its declared defaults; the registry must
  /// outlive this object.
  AutoGenerator(std::size_t cholesky_up_to, const uq::Registry& registry)
      : cholesky_up_to_(cholesky_up_to), registry_(registry) {}
  static uq::ComponentInfo info();

  void check(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel) const override;
  void prepare(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel,
               uq::FieldReport& report) override;
  void generate(uq::Stream& stream, std::span<double> out, uq::FieldReport& report) const override;
  [[nodiscard]] std::vector<double> implied_covariance() const override { return chosen_->implied_covariance(); }

 private:
  /// The generator for `points` and `kernel`, its check() passed: code 1 cholesky (up to
  /// cholesky_up_to points), 2 kronecker (separable kernels, where its grid fits), 3 mlem.
  struct Choice {
    int code = 0;
    std::unique_ptr<uq::FieldGenerator> generator;
  };
  [[nodiscard]] Choice choose(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel) const;
  [[nodiscard]] std::unique_ptr<uq::FieldGenerator> make_chosen(int code) const;
  std::size_t cholesky_up_to_;
  const uq::Registry& registry_;
  std::unique_ptr<uq::FieldGenerator> chosen_;
};

}  // namespace rdea::fields
