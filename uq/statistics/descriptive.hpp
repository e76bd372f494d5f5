#pragma once
/// Descriptive statistics of one output over the successful samples; the base block of every
/// output in summary.json (DESIGN.md contract).

#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rdea::uq {

/// Sample quantile at probability p ∈ [0, 1] of sorted data: linear interpolation between order
/// statistics (Hyndman & Fan type 7, numpy's default), via GSL.
double quantile_sorted(std::span<const double> sorted, double p);

/// "5", "2.5", "99.9": the shortest text that reads back as `level`, used as a JSON key.
std::string level_key(double level);

/// The sample standard deviation (n − 1 divisor, two-pass about `mean`, n ≥ 2) of finite values,
/// finite whenever it is representable: values near ±1e308 overflow the squares, so then it is
/// computed on the values scaled by their largest magnitude.
double sample_std(std::span<const double> values, double mean);

/// {"n", "mean", "std", "cov", "min", "max", "percentiles": {level: value}} of `values`.
/// std uses the n − 1 divisor; cov = std/|mean| and is null when mean is 0; with n < 2 the std
/// and cov are null; an empty input gives n = 0 and nulls. Levels are in percent.
nlohmann::json describe(std::span<const double> values, const std::vector<double>& levels);

}  // namespace rdea::uq
