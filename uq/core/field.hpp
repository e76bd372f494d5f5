#pragma once
/// The field-generator hook: a study's random fields are generated at the points a model asks
/// for (particle centres), from each sample's own stream, before the model runs.

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "uq/core/distribution.hpp"
#include "uq/core/germ.hpp"
#include "uq/core/stream.hpp"

namespace rdea::uq {

using Point3 = std::array<double, 3>;  ///< a position [m]

/// Numbers a generator reports about one realization (jitter used, truncation error, ...).
using FieldReport = std::vector<std::pair<std::string, double>>;

/// A stationary correlation function ρ(d) of the lag vector d [m], with ρ(0) = 1. Scales of
/// fluctuation follow Vanmarcke: along axis k, ∫ρ dτ over the real line equals θ_k
/// (docs/theory.md). Called in set-up loops only (factorisations, embeddings), never per step.
class CorrelationKernel {
 public:
  virtual ~CorrelationKernel() = default;
  [[nodiscard]] virtual double correlation(double dx, double dy, double dz) const = 0;
  /// θx, θy, θz [m]; all zero means white noise.
  [[nodiscard]] virtual std::array<double, 3> theta() const = 0;
  /// True if ρ(d) = ρx(dx) ρy(dy) ρz(dz), which allows exact Kronecker sampling on grids.
  [[nodiscard]] virtual bool separable() const = 0;
  [[nodiscard]] virtual std::string name() const = 0;

  [[nodiscard]] bool white() const {
    const auto t = theta();
    return t[0] == 0.0 && t[1] == 0.0 && t[2] == 0.0;
  }
  [[nodiscard]] double correlation(const Point3& a, const Point3& b) const {
    return correlation(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  }
};

/// Generates a standard Gaussian field (mean 0, variance 1) at a fixed set of points.
class FieldGenerator {
 public:
  virtual ~FieldGenerator() = default;
  /// Called once per study with the model's points and the field's kernel: the place for
  /// factorisations and neighbour lists that every realization shares. Reports set-up numbers
  /// (sizes, jitter, errors) into `report`. Throws InputError if the generator cannot serve this
  /// kernel and point set, saying what to choose instead.
  virtual void prepare(std::span<const Point3> points, const CorrelationKernel& kernel, FieldReport& report) = 0;
  /// The input checks prepare() makes before its heavy work (sizes, kernel kinds), alone: the
  /// study is built with them, so `rdea validate` refuses what `rdea run` would (InputError).
  virtual void check(std::span<const Point3> /*points*/, const CorrelationKernel& /*kernel*/) const {}
  /// One realization at the prepared points, drawn only from `stream`.
  virtual void generate(Stream& stream, std::span<double> out, FieldReport& report) const = 0;
  /// The covariance (row-major n × n) that this generator's fields actually have at the prepared
  /// points, computed exactly (every generator here is a linear map of independent normals), or
  /// empty where not available. For accuracy reports and tests: O(n²) memory, use for n ≲ 5000.
  [[nodiscard]] virtual std::vector<double> implied_covariance() const { return {}; }
};

/// The study's fields evaluated at the model's points for one sample.
struct FieldValues {
  std::vector<std::string> names;
  std::vector<std::vector<double>> values;  ///< values[k][p]: field names[k] at point p

  /// The values of field `name`; throws std::out_of_range naming the known fields if absent.
  [[nodiscard]] std::span<const double> at(const std::string& name) const;
};

/// One field of a study: a Gaussian generator with its kernel, followed by the marginal
/// transform x = F⁻¹(Φ(g)) of its `marginal` distribution.
struct FieldDefinition {
  std::string name;
  std::unique_ptr<CorrelationKernel> kernel;
  std::unique_ptr<FieldGenerator> generator;
  std::unique_ptr<Distribution> marginal;
  bool stratified = false;  ///< Latin-hypercube germ across the study's samples ("germ": "lhs")
};

/// Fields whose Gaussian parts are cross-correlated: g = L ξ point by point, with L the
/// Cholesky factor of the correlation matrix and ξ independent fields of one kernel (the linear
/// model of coregionalization).
struct FieldCorrelation {
  std::vector<std::size_t> fields;    ///< indices into the FieldSet, in matrix order
  std::vector<double> cholesky;       ///< lower triangle of L, row-major m × m
};

class FieldSet {
 public:
  void add(FieldDefinition field) { fields_.push_back(std::move(field)); }
  void add(FieldCorrelation correlation) { correlations_.push_back(std::move(correlation)); }
  [[nodiscard]] bool empty() const { return fields_.empty(); }
  [[nodiscard]] std::vector<std::string> names() const;
  /// The study's sample count, which stratified ("germ": "lhs") fields divide into strata.
  void set_sample_count(std::size_t n) { n_samples_ = n; }
  /// True if some field's germ is stratified, so its samples depend on the sample count.
  [[nodiscard]] bool stratified() const;

  /// Prepares every generator at `points`; returns their set-up reports, prefixed by field name.
  /// A white-noise kernel (θ = 0) needs no generator: its values are drawn independently; a
  /// constant marginal (variance 0) needs nothing drawn at all.
  FieldReport prepare(std::span<const Point3> points);
  /// As prepare(), at `points`, but realize() gives only the rows `own` of each field, in that
  /// order: models with different points (the levels of a multi-fidelity study) prepared at
  /// the union of their points, each with its own rows, see one realization of the same field.
  FieldReport prepare_shared(std::span<const Point3> points, std::vector<std::uint32_t> own);
  /// Every generator's check() at `points` (FieldGenerator::check), its complaints located at
  /// /fields/NAME/generator: what prepare() would refuse, without preparing.
  void check(std::span<const Point3> points) const;
  /// Fills `out` with every field for sample `index`; field k draws from its own substream, so
  /// adding a field leaves the others unchanged.
  void realize(std::uint64_t study_seed, std::size_t index, FieldValues& out,
               FieldReport& report) const;
  /// Every field at an explicit germ (uq/core/germ.hpp): the Gaussian parts of the terms' samples
  /// combined, plus those of the field shifts' normals, then the marginals. A plain germ is
  /// realize() of its sample, bitwise. The generator reports are those of the first term. Not for
  /// stratified germs.
  void realize_germ(std::uint64_t study_seed, const Germ& germ, FieldValues& out, FieldReport& report) const;
  /// How many normals each field draws per realization at the prepared points (0 for a constant
  /// marginal): the dimension of its germ.
  [[nodiscard]] std::vector<std::size_t> germ_sizes() const;
  /// The normals sample `index` draws for each field (`sizes`: germ_sizes()): its germ ξ(index),
  /// coordinate by coordinate.
  [[nodiscard]] std::vector<std::vector<double>> germ_normals(std::uint64_t study_seed, std::size_t index,
                                                              const std::vector<std::size_t>& sizes) const;
  /// The standard Gaussian parts only (before cross-correlation and marginals), for tests.
  void realize_gaussian(std::uint64_t study_seed, std::size_t index, FieldValues& out,
                        FieldReport& report) const;

 private:
  void apply_marginals(FieldValues& out) const;
  /// realize_gaussian(), or with `replay` each field's normals taken from replay[k] instead.
  void gaussian_parts(std::uint64_t study_seed, std::size_t index, const std::vector<std::vector<double>>* replay,
                      FieldValues& out, FieldReport& report) const;
  [[nodiscard]] Stream field_stream(std::uint64_t study_seed, std::size_t index, std::size_t k) const;

  std::vector<FieldDefinition> fields_;
  std::vector<FieldCorrelation> correlations_;
  std::size_t n_points_ = 0;  ///< where the generators draw
  std::vector<std::uint32_t> own_;  ///< the rows realize() keeps; empty: all of them
  std::size_t n_samples_ = 0;
};

}  // namespace rdea::uq
