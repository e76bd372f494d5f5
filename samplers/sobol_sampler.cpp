#include "samplers/sobol_sampler.hpp"

#include <gsl/gsl_qrng.h>

#include <limits>
#include <memory>

#include "uq/core/diagnostics.hpp"
#include "uq/core/gsl_errors.hpp"
#include "uq/core/stream.hpp"

namespace rdea::samplers {

namespace {

constexpr double kScale = 1073741824.0;  // 2^30: GSL's Sobol' points are multiples of 2^-30
constexpr int kBits = 30;

/// SplitMix64's finaliser: a bijective mix of 64 bits (Steele et al. 2014).
std::uint64_t mix64(std::uint64_t x) {
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Random linear matrix scramble of one input: row k (digit k, the k-th most significant) is a
/// mask over the 30 bits holding digit k itself and a random choice of the digits above it, so the
/// matrix is lower triangular with a unit diagonal (nonsingular: the net is kept). Digit k of the
/// result is the parity of the point's digits under row k.
struct LinearScramble {
  std::uint32_t rows[kBits];
  explicit LinearScramble(uq::Stream& stream) {
    for (int k = 0; k < kBits; ++k) {
      const std::uint32_t own = 1U << (kBits - 1 - k);
      const std::uint32_t above = ~((own << 1) - 1) & ((1U << kBits) - 1);  // the k more significant digits
      rows[k] = own | (static_cast<std::uint32_t>(stream.next_u64()) & above);
    }
  }
  [[nodiscard]] std::uint32_t operator()(std::uint32_t x) const {
    std::uint32_t out = 0;
    for (int k = 0; k < kBits; ++k) out |= static_cast<std::uint32_t>(__builtin_parity(x & rows[k])) << (kBits - 1 - k);
    return out;
  }
};

/// Owen's nested uniform scramble of one input: digit k is flipped by a random bit that depends on
/// the input's key, k and the point's k more significant digits (its node in the tree of dyadic
/// intervals), drawn by hashing instead of storing the tree.
std::uint32_t owen_scramble(std::uint32_t x, std::uint64_t key) {
  std::uint32_t out = x;
  for (int k = 0; k < kBits; ++k) {
    const std::uint64_t prefix = k == 0 ? 0 : x >> (kBits - k);
    const std::uint64_t node = mix64(key ^ mix64((static_cast<std::uint64_t>(k) << 32) | prefix));
    out ^= static_cast<std::uint32_t>(node >> 63) << (kBits - 1 - k);
  }
  return out;
}

}  // namespace

uq::ComponentInfo SobolSampler::info() {
  uq::ComponentInfo info(uq::Kind::sampler, "sobol",
                         "Sobol' quasi-Monte Carlo (up to 40 inputs), randomised by a digital shift, LMS or Owen scrambling; error close to 1/N for smooth models (near N^-1.5 with Owen's).");
  info.params.add("samples", uq::ParamType::integer)
      .at_least(1)
      .at_most(1e7)
      .with_doc("Number of samples; powers of 2 keep the net's balance.");
  info.params.add("randomize", uq::ParamType::string)
      .one_of({"digital_shift", "lms", "owen", "none"})
      .with_default("digital_shift")
      .with_doc("'digital_shift': XOR every coordinate with a random word from the seed (unbiased, error estimable over "
                "seeds); 'lms': a random linear matrix scramble and a shift (scipy's scramble); 'owen': nested uniform "
                "scrambling (Owen 1995; error ~N^-1.5 for smooth models); 'none': the raw sequence.");
  info.params.check([](const nlohmann::json&, const std::string& path, const uq::ResolveContext& study, uq::Diagnostics& d) {
    if (study.parameter_names.size() > kMaxDimension) {
      d.error(uq::pointer_append(path, "type"),
              "sampler 'sobol' supports at most 40 inputs (GSL's direction numbers); this study has " +
                  std::to_string(study.parameter_names.size()) + " parameters: use 'lhs' or 'mc'");
    }
  });
  return info;
}

void SobolSampler::prepare(std::uint64_t seed, std::size_t dim) {
  dim_ = dim;
  points_.assign(samples_ * dim, 0);
  if (dim == 0) return;
  if (dim > kMaxDimension) {
    throw uq::InputError("/sampler/type", "sampler 'sobol' supports at most 40 inputs; got " + std::to_string(dim));
  }
  uq::gsl_errors_return_codes();
  std::unique_ptr<gsl_qrng, decltype(&gsl_qrng_free)> q(gsl_qrng_alloc(gsl_qrng_sobol, static_cast<unsigned>(dim)),
                                                         gsl_qrng_free);
  if (!q) throw std::runtime_error("GSL could not allocate a Sobol' sequence of dimension " + std::to_string(dim));
  std::vector<std::uint32_t> shift(dim, 0);
  if (randomization_ == SobolRandomization::digital_shift || randomization_ == SobolRandomization::lms) {
    uq::Stream stream(seed, std::numeric_limits<std::uint64_t>::max() - 2, uq::StreamPurpose::sampler);
    for (auto& s : shift) s = static_cast<std::uint32_t>(stream.next_u64() >> 34);  // 30 random bits
  }
  // The scrambles draw from a stream of their own, so 'lms' has digital_shift's shift words.
  uq::Stream scramble_stream(seed, std::numeric_limits<std::uint64_t>::max() - 3, uq::StreamPurpose::sampler);
  std::vector<LinearScramble> matrices;
  std::vector<std::uint64_t> keys(dim, 0);
  if (randomization_ == SobolRandomization::lms) {
    for (std::size_t j = 0; j < dim; ++j) matrices.emplace_back(scramble_stream);
  }
  if (randomization_ == SobolRandomization::owen) {
    for (auto& k : keys) k = scramble_stream.next_u64();
  }
  // GSL's generator starts at the sequence's second point (1/2, ..., 1/2); the first is 0. Sample 0
  // is that zero point, so that the first 2^m samples form a complete (t, m, s)-net.
  std::vector<double> x(dim, 0.0);
  for (std::size_t i = 0; i < samples_; ++i) {
    if (i > 0 && gsl_qrng_get(q.get(), x.data()) != 0) throw std::runtime_error("GSL's Sobol' sequence ran out of points");
    for (std::size_t j = 0; j < dim; ++j) {
      std::uint32_t k = static_cast<std::uint32_t>(x[j] * kScale);
      if (randomization_ == SobolRandomization::lms) k = matrices[j](k);
      if (randomization_ == SobolRandomization::owen) k = owen_scramble(k, keys[j]);
      points_[i * dim + j] = k ^ shift[j];
    }
  }
}

void SobolSampler::coordinates(std::uint64_t, std::size_t index, std::span<double> u) const {
  for (std::size_t j = 0; j < u.size(); ++j) u[j] = (static_cast<double>(points_[index * dim_ + j]) + 0.5) / kScale;
}

}  // namespace rdea::samplers
