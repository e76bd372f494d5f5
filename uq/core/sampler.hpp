#pragma once
/// Samplers place the study's samples in the unit hypercube of its uncertain inputs.

#include <cstddef>
#include <cstdint>
#include <span>

namespace rdea::uq {

class Sampler {
 public:
  virtual ~Sampler() = default;
  /// Number of samples in the study (the sampler's `samples`, or `rdea run --samples`).
  [[nodiscard]] virtual std::size_t size() const = 0;
  /// Called once, before any coordinates(), with the study seed and the number of uncertain
  /// inputs: the place to build a whole design (Latin hypercube permutations, a QMC sequence).
  /// Throws InputError if the sampler cannot serve `dim` dimensions.
  virtual void prepare(std::uint64_t seed, std::size_t dim) { (void)seed, (void)dim; }
  /// Fills u ∈ (0, 1)^dim for sample `index` < size(). Must depend only on (seed, index, size(),
  /// dim), never on the order or thread in which samples are asked for.
  virtual void coordinates(std::uint64_t seed, std::size_t index, std::span<double> u) const = 0;
  /// A sampler whose samples are the parameters themselves (a design file of values) fills x with
  /// sample `index`'s and returns true; then coordinates() is not called and no quantile applied.
  [[nodiscard]] virtual bool values(std::size_t index, std::span<double> x) const {
    (void)index, (void)x;
    return false;
  }
  /// True if sample i is the same whatever size() is, so a finished study can be extended with
  /// more samples and keep those it has (Monte Carlo: yes; Latin hypercube: no).
  [[nodiscard]] virtual bool extensible() const = 0;
};

}  // namespace rdea::uq
