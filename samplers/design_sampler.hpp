#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "uq/core/registry.hpp"
#include "uq/core/sampler.hpp"

namespace rdea::samplers {

/// A design read from a file: one sample per row of a CSV file (a header naming the columns) or
/// per entry of an HDF5 file's 1-D datasets (/inputs/NAME, as an rdea results.h5 has them, or
/// /NAME), a column for each of the study's parameters. With columns "values" the rows are the
/// parameters themselves, taken exactly (a design from SALib, OpenTURNS or a laboratory log);
/// with "probabilities" they are coordinates in (0, 1) that each parameter's quantile maps, as
/// any sampler's.
class DesignSampler final : public uq::Sampler {
 public:
  DesignSampler(std::vector<double> table, std::size_t dim, bool values)
      : table_(std::move(table)), dim_(dim), values_(values) {}
  static uq::ComponentInfo info();

  [[nodiscard]] std::size_t size() const override { return dim_ > 0 ? table_.size() / dim_ : 0; }
  void prepare(std::uint64_t seed, std::size_t dim) override;
  void coordinates(std::uint64_t seed, std::size_t index, std::span<double> u) const override;
  [[nodiscard]] bool values(std::size_t index, std::span<double> x) const override;
  [[nodiscard]] bool extensible() const override { return false; }

 private:
  std::vector<double> table_;  ///< rows × dim, the study's parameter order
  std::size_t dim_;
  bool values_;
};

/// The table of `file` for `parameters` (row-major, their order), or an InputError at
/// `path`/file naming the row and column of what is wrong. `format`: "auto" (by extension:
/// .h5/.hdf5 HDF5, else CSV), "csv" or "hdf5"; `probabilities`: every value in (0, 1).
std::vector<double> read_design(const std::filesystem::path& file, const std::string& format,
                                const std::vector<std::string>& parameters, bool probabilities,
                                const std::string& path);

}  // namespace rdea::samplers
