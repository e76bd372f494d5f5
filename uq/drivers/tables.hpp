#pragma once
/// Pieces of the tables the study drivers print: numbers to five digits, a statistic's cell in the
/// unit of its row, the comparison of a run with its `rdea run --estimate`. summary.json keeps SI
/// units; only the printed tables scale (uq/core/display_units.hpp).

#include <string>

#include <nlohmann/json.hpp>

#include "uq/core/display_units.hpp"

namespace rdea::uq {

/// `v` to five significant digits (printf's %.5g).
std::string format_number(double v);
/// entry[pointer] / scale to five digits, or "-" where it is absent or not a number.
std::string cell(const nlohmann::json& entry, const nlohmann::json::json_pointer& pointer, double scale = 1.0);
/// The unit a row of statistics is printed in: by the largest magnitude among its mean and extremes.
DisplayUnit row_unit(const nlohmann::json& entry);
/// Width of the name column: the longest key of `outputs`, at least 16.
int name_width(const nlohmann::json& outputs);
/// "estimate: predicted X, took Y (ratio) ..." when the summary has an estimate comparison.
void print_estimate_comparison(const nlohmann::json& summary);

}  // namespace rdea::uq
