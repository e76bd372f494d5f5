// Running a multi-fidelity study: the pilot, the allocation kept in allocation.json, the runs
// extended to their counts, and the estimates written (uq/multifidelity/multifidelity.hpp).

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "rdea_version.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/multifidelity/multifidelity.hpp"
#include "uq/store/results.hpp"
#include "uq/statistics/multifidelity_estimators.hpp"

namespace rdea::uq {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// What one run left in its journal.
struct RunData {
  std::vector<std::string> scalars;  ///< its model's scalar outputs, in record order
  std::vector<SampleRecord> records;
};

/// Output `name` of sample i, or NaN if it is missing, failed or not finite.
double value_at(const RunData& d, const std::string& name, std::size_t i) {
  if (i >= d.records.size() || d.records[i].status != SampleStatus::done) return NAN;
  const auto at = std::find(d.scalars.begin(), d.scalars.end(), name);
  const auto k = static_cast<std::size_t>(at - d.scalars.begin());
  if (at == d.scalars.end() || k >= d.records[i].scalars.size()) return NAN;
  const double v = d.records[i].scalars[k];
  return std::isfinite(v) ? v : NAN;
}

/// Mean wall time of the done samples below `n` [s] (0 if none).
double mean_wall(const RunData& d, std::size_t n) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < std::min(n, d.records.size()); ++i) {
    if (d.records[i].status == SampleStatus::done) {
      sum += d.records[i].wall_s;
      ++count;
    }
  }
  return count ? sum / static_cast<double>(count) : 0.0;
}

/// The model time a run spent: its samples × the level's cost_s where given (the unit the counts
/// were chosen in), else its measured wall times [s].
double model_seconds(const RunData& d, const std::optional<double>& cost) {
  double sum = 0.0;
  for (const auto& r : d.records) {
    if (r.status != SampleStatus::pending) sum += cost ? *cost : r.wall_s;
  }
  return sum;
}

/// MFMC's nested columns: runs[k] on its first n[k] germs (n non-decreasing); a germ missing in
/// any run that ran it is left out of all of them, so the columns stay nested.
std::vector<std::vector<double>> nested_columns(const std::vector<const RunData*>& runs, const std::vector<std::size_t>& n,
                                                const std::string& output, std::size_t& dropped) {
  std::vector<std::vector<double>> columns(runs.size());
  std::vector<double> row(runs.size());
  dropped = 0;
  for (std::size_t i = 0; i < n.back(); ++i) {
    bool ok = true;
    for (std::size_t k = 0; k < runs.size(); ++k) {
      row[k] = i < n[k] ? value_at(*runs[k], output, i) : 0.0;
      ok = ok && !std::isnan(row[k]);
    }
    if (!ok) {
      ++dropped;
      continue;
    }
    for (std::size_t k = 0; k < runs.size(); ++k) {
      if (i < n[k]) columns[k].push_back(row[k]);
    }
  }
  return columns;
}

/// MLMC's Y = fine − coarse (coarse null: Y = fine) on germs 0..n−1 where both are known.
std::vector<double> difference_column(const RunData& fine, const RunData* coarse, std::size_t n, const std::string& output,
                                      std::size_t& dropped) {
  std::vector<double> y;
  dropped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double f = value_at(fine, output, i);
    const double c = coarse ? value_at(*coarse, output, i) : 0.0;
    if (std::isnan(f) || std::isnan(c)) {
      ++dropped;
      continue;
    }
    y.push_back(f - c);
  }
  return y;
}

/// The correlation of the two models of an MLMC difference over its germs 0..n−1 (NaN below 3).
double pair_correlation(const RunData& fine, const RunData& coarse, std::size_t n, const std::string& output) {
  std::vector<double> f, c;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = value_at(fine, output, i), b = value_at(coarse, output, i);
    if (std::isnan(a) || std::isnan(b)) continue;
    f.push_back(a);
    c.push_back(b);
  }
  if (f.size() < 3) return NAN;
  const double r = gsl_stats_correlation(f.data(), 1, c.data(), 1, f.size());
  return std::isfinite(r) ? r : NAN;  // NaN where either model does not vary
}

json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

double normal_quantile(double level) { return gsl_cdf_ugaussian_Qinv((1.0 - level) / 2.0); }

std::size_t clamp_count(double n, std::size_t lo, std::size_t hi) {
  if (std::isnan(n)) return lo;  // nothing to gain from more (e.g. no variance at all)
  if (!(n < static_cast<double>(hi))) return hi;
  return std::clamp(static_cast<std::size_t>(std::ceil(n)), lo, hi);
}

// The run indices of MLMC level l: fine model (level_l) and its coarse partner (level_l_coarse).
std::size_t mlmc_fine(std::size_t l) { return l == 0 ? 0 : 2 * l - 1; }
std::size_t mlmc_coarse(std::size_t l) { return 2 * l; }

double level_cost(const Multifidelity& mf, const std::vector<RunData>& data, std::size_t level, std::size_t n) {
  if (mf.costs[level]) return *mf.costs[level];
  double sum = 0.0;
  int count = 0;
  for (std::size_t r = 0; r < mf.runs.size(); ++r) {
    if (mf.runs[r].level != level) continue;
    sum += mean_wall(data[r], n);
    ++count;
  }
  const double w = count ? sum / count : 0.0;
  // A model faster than the clock's resolution still costs something: the framework's own time.
  return std::max(w, 1e-6);
}

std::runtime_error too_few(const Multifidelity& mf, std::size_t have, const std::string& where) {
  return std::runtime_error("multi-fidelity pilot: only " + std::to_string(have) + " of " + std::to_string(mf.pilot) +
                            " pilot samples gave '" + mf.target.output + "' in " + where +
                            "; at least 3 are needed (see the failures in " + mf.dir + "/level_*; raise pilot_samples)");
}

/// The finest level's variance target ε² for the pilot's σ² and mean.
double target_variance(const Multifidelity& mf, double sigma2, double mean) {
  if (mf.target.kind == MfTargetKind::equivalent_samples) return sigma2 / mf.target.value;
  const double half = mf.target.value * std::abs(mean) / normal_quantile(mf.level);
  return half * half;
}

json allocate_mfmc(const Multifidelity& mf, const std::vector<RunData>& data) {
  const std::size_t levels = mf.sets.size();
  std::vector<const RunData*> hf_first;
  for (std::size_t k = levels; k-- > 0;) hf_first.push_back(&data[k]);  // MFMC run k is level k
  std::size_t dropped = 0;
  const auto columns = nested_columns(hf_first, std::vector<std::size_t>(levels, mf.pilot), mf.target.output, dropped);
  if (columns[0].size() < 3) throw too_few(mf, columns[0].size(), "every level");
  const std::size_t n = columns[0].size();
  const double s00 = mf::covariance_of(columns[0], columns[0], n);
  std::vector<double> costs, rho;
  json figures = json::array();
  for (std::size_t j = 0; j < levels; ++j) {
    const std::size_t level = levels - 1 - j;
    const double skk = mf::covariance_of(columns[j], columns[j], n);
    const double r = skk > 0 && s00 > 0 ? mf::covariance_of(columns[0], columns[j], n) / std::sqrt(s00 * skk) : 0.0;
    costs.push_back(level_cost(mf, data, level, mf.pilot));
    rho.push_back(j == 0 ? 1.0 : r);
    figures.push_back({{"level", level}, {"cost_s", costs.back()}, {"cost_given", mf.costs[level].has_value()},
                       {"mean", mf::mean_of(columns[j], n)}, {"variance", skk}, {"correlation", rho.back()}});
  }
  if (!(s00 > 0)) throw std::runtime_error("multi-fidelity pilot: '" + mf.target.output + "' does not vary at the finest level");
  const mf::MfmcAllocation a = mf::mfmc_allocation(costs, rho);
  double n0 = 0.0;
  if (mf.target.kind == MfTargetKind::budget_s) {  // what the levels left out spent on their pilot is gone
    double left = mf.target.value;
    for (std::size_t j = 0; j < levels; ++j) {
      if (std::find(a.models.begin(), a.models.end(), j) == a.models.end()) left -= static_cast<double>(mf.pilot) * costs[j];
    }
    n0 = std::max(left, 0.0) / a.cost_per_sample();
  } else {
    n0 = s00 * a.variance_factor / target_variance(mf, s00, mf::mean_of(columns[0], n));
  }
  std::vector<std::size_t> samples(levels, mf.pilot);
  std::vector<std::size_t> chosen_levels;
  std::size_t previous = mf.pilot;
  for (std::size_t i = 0; i < a.models.size(); ++i) {
    const std::size_t level = levels - 1 - a.models[i];
    previous = std::max(previous, clamp_count(n0 * a.ratios[i], mf.pilot, mf.max_samples));
    samples[level] = previous;
    chosen_levels.push_back(level);
  }
  // The variance these counts give with the pilot's σ and ρ (rounding and the pilot floor included).
  double predicted = 1.0 / static_cast<double>(samples[chosen_levels[0]]);
  for (std::size_t i = 1; i < a.models.size(); ++i) {
    const double r2 = rho[a.models[i]] * rho[a.models[i]];
    predicted -= (1.0 / static_cast<double>(samples[chosen_levels[i - 1]]) -
                  1.0 / static_cast<double>(samples[chosen_levels[i]])) * r2;
  }
  predicted *= s00;
  double cost = 0.0;
  for (std::size_t k = 0; k < levels; ++k) cost += static_cast<double>(samples[k]) * costs[levels - 1 - k];
  return {{"estimator", "mfmc"}, {"output", mf.target.output}, {"pilot", figures}, {"pilot_used", n},
          {"pilot_dropped", dropped}, {"models", chosen_levels}, {"ratios", a.ratios},
          {"samples", samples}, {"predicted_variance", predicted},
          {"predicted_model_s", cost},
          {"plain_model_s", s00 / predicted * costs[0]},
          {"predicted_cost_ratio", a.work / costs[0]}};
}

json allocate_mlmc(const Multifidelity& mf, const std::vector<RunData>& data) {
  const std::size_t levels = mf.sets.size();
  std::vector<double> variances, costs;
  json figures = json::array();
  double mean = 0.0;
  for (std::size_t l = 0; l < levels; ++l) {
    std::size_t dropped = 0;
    const RunData* coarse = l == 0 ? nullptr : &data[mlmc_coarse(l)];
    const auto y = difference_column(data[mlmc_fine(l)], coarse, mf.pilot, mf.target.output, dropped);
    if (y.size() < 3) throw too_few(mf, y.size(), mf.runs[mlmc_fine(l)].name);
    const double w = level_cost(mf, data, l, mf.pilot) + (l == 0 ? 0.0 : level_cost(mf, data, l - 1, mf.pilot));
    variances.push_back(mf::covariance_of(y, y, y.size()));
    costs.push_back(w);
    mean += mf::mean_of(y, y.size());
    figures.push_back({{"level", l}, {"cost_s", w}, {"mean", mf::mean_of(y, y.size())}, {"variance", variances.back()},
                       {"used", y.size()}, {"dropped", dropped}});
    if (l > 0) {  // how closely the difference's two models follow each other
      figures.back()["correlation"] =
          number_or_null(pair_correlation(data[mlmc_fine(l)], *coarse, mf.pilot, mf.target.output));
    }
  }
  std::size_t dropped = 0;
  const auto finest = difference_column(data[mlmc_fine(levels - 1)], nullptr, mf.pilot, mf.target.output, dropped);
  const double sigma2 = mf::covariance_of(finest, finest, finest.size());
  const double w_finest = level_cost(mf, data, levels - 1, mf.pilot);
  std::vector<double> n;
  if (mf.target.kind == MfTargetKind::budget_s) {
    double sum = 0.0;
    for (std::size_t l = 0; l < levels; ++l) sum += std::sqrt(variances[l] * costs[l]);
    for (std::size_t l = 0; l < levels; ++l) n.push_back(mf.target.value * std::sqrt(variances[l] / costs[l]) / sum);
  } else {
    const double eps2 = target_variance(mf, sigma2, mean);
    if (!(eps2 > 0)) throw std::runtime_error("multi-fidelity pilot: the target variance is 0 (the finest level's mean or spread is 0)");
    n = mf::mlmc_allocation(variances, costs, eps2);
  }
  std::vector<std::size_t> per_level, samples(mf.runs.size());
  double predicted = 0.0, cost = 0.0;
  for (std::size_t l = 0; l < levels; ++l) {
    per_level.push_back(clamp_count(n[l], mf.pilot, mf.max_samples));
    predicted += variances[l] / static_cast<double>(per_level[l]);
    cost += static_cast<double>(per_level[l]) * costs[l];
    samples[mlmc_fine(l)] = per_level[l];
    if (l > 0) samples[mlmc_coarse(l)] = per_level[l];
  }
  return {{"estimator", "mlmc"}, {"output", mf.target.output}, {"pilot", figures}, {"finest_variance", sigma2},
          {"samples_per_level", per_level}, {"samples", samples}, {"predicted_variance", predicted},
          {"predicted_model_s", cost}, {"plain_model_s", predicted > 0 ? sigma2 / predicted * w_finest : 0.0}};
}

json mean_json(const mf::MeanEstimate& e) {
  return {{"mean", number_or_null(e.mean)}, {"std_error", number_or_null(std::sqrt(e.variance))},
          {"half_width", number_or_null(e.half_width)},
          {"interval", {number_or_null(e.mean - e.half_width), number_or_null(e.mean + e.half_width)}},
          {"dof", number_or_null(e.dof)}, {"samples_used", e.used}};
}

/// The finest level's own samples alone: the plain Monte Carlo estimate they give.
json plain_json(const std::vector<double>& y, double level) {
  if (y.size() < 2) return nullptr;
  const double n = static_cast<double>(y.size());
  const double s2 = mf::covariance_of(y, y, y.size());
  const double half = gsl_cdf_tdist_Qinv((1.0 - level) / 2.0, n - 1) * std::sqrt(s2 / n);
  return {{"samples", y.size()}, {"mean", mf::mean_of(y, y.size())}, {"std", std::sqrt(s2)}, {"half_width", half}};
}

/// How many of run r's first n samples gave no `output` (failed): {"run", "level", "lost", "of"}.
json lost_in(const Multifidelity& mf, const std::vector<RunData>& data, std::size_t r, std::size_t n,
             const std::string& output) {
  std::size_t lost = 0;
  for (std::size_t i = 0; i < n; ++i) lost += std::isnan(value_at(data[r], output, i)) ? 1 : 0;
  return {{"run", mf.runs[r].name}, {"level", mf.runs[r].level}, {"lost", lost}, {"of", n}};
}

/// Why an estimate over runs that lost `lost` (lost_in's) is refused: a run lost more than
/// max_failed_share of its samples ("" when none did).
std::string too_many_lost(const Multifidelity& mf, const json& lost) {
  for (const auto& l : lost) {
    const double of = l["of"].get<double>(), n = l["lost"].get<double>();
    if (of > 0 && n > mf.max_failed_share * of) {
      char buffer[320];
      std::snprintf(buffer, sizeof buffer,
                    "refused: run %s (level %zu) lost %.0f of its %.0f samples (%.3g %%) to failures, above "
                    "max_failed_share %.3g; the samples left would bias the estimate wherever failures depend on the "
                    "inputs (see %s/%s's failures, or raise /multifidelity/max_failed_share)",
                    l["run"].get<std::string>().c_str(), l["level"].get<std::size_t>(), n, of, 100.0 * n / of,
                    mf.max_failed_share, mf.dir.c_str(), l["run"].get<std::string>().c_str());
      return buffer;
    }
  }
  return "";
}

/// estimate_output's estimate, without the check of what each run lost.
json estimate_output_unchecked(const Multifidelity& mf, const std::vector<RunData>& data, const json& allocation,
                               const std::string& output) {
  const auto samples = allocation["samples"].get<std::vector<std::size_t>>();
  const std::size_t levels = mf.sets.size();
  json out;
  if (mf.estimator == MfEstimator::mfmc) {
    const auto chosen = allocation["models"].get<std::vector<std::size_t>>();
    std::vector<const RunData*> runs;
    std::vector<std::size_t> n;
    for (std::size_t level : chosen) {
      runs.push_back(&data[level]);
      n.push_back(samples[level]);
    }
    std::size_t dropped = 0;
    const auto columns = nested_columns(runs, n, output, dropped);
    if (columns[0].size() < 2) return {{"error", "fewer than 2 samples of the finest level gave it"}};
    const mf::MfmcEstimate e = mf::mfmc_estimate(columns, mf.level);
    out = mean_json(e);
    out["dropped"] = dropped;
    json terms = json::array();
    for (std::size_t i = 0; i < chosen.size(); ++i) {
      terms.push_back({{"level", chosen[i]}, {"samples", columns[i].size()}, {"alpha", e.terms[i].alpha},
                       {"correlation", e.terms[i].correlation}, {"variance", e.terms[i].variance}});
    }
    out["models"] = terms;
    const double s00 = e.terms[0].variance;
    out["equivalent_plain_samples"] = number_or_null(e.variance > 0 ? s00 / e.variance : INFINITY);
    std::size_t d = 0;
    out["plain"] = plain_json(difference_column(data[levels - 1], nullptr, samples[levels - 1], output, d), mf.level);
  } else {
    std::vector<std::vector<double>> y;
    json parts = json::array();
    std::size_t dropped = 0;
    for (std::size_t l = 0; l < levels; ++l) {
      std::size_t d = 0;
      y.push_back(difference_column(data[mlmc_fine(l)], l == 0 ? nullptr : &data[mlmc_coarse(l)], samples[mlmc_fine(l)],
                                    output, d));
      dropped += d;
      if (y.back().size() < 2) return {{"error", "fewer than 2 samples of level " + std::to_string(l) + " gave it"}};
      parts.push_back({{"level", l}, {"samples", y.back().size()}, {"mean", mf::mean_of(y.back(), y.back().size())},
                       {"variance", mf::covariance_of(y.back(), y.back(), y.back().size())}});
      if (l > 0) {
        parts.back()["correlation"] =
            number_or_null(pair_correlation(data[mlmc_fine(l)], data[mlmc_coarse(l)], samples[mlmc_fine(l)], output));
      }
    }
    const mf::MeanEstimate e = mf::mlmc_estimate(y, mf.level);
    out = mean_json(e);
    out["dropped"] = dropped;
    out["levels"] = parts;
    std::size_t d = 0;
    const auto finest = difference_column(data[mlmc_fine(levels - 1)], nullptr, samples[mlmc_fine(levels - 1)], output, d);
    out["plain"] = plain_json(finest, mf.level);
    const double s2 = finest.size() >= 2 ? mf::covariance_of(finest, finest, finest.size()) : NAN;
    out["equivalent_plain_samples"] = number_or_null(e.variance > 0 ? s2 / e.variance : INFINITY);
  }
  out["level"] = mf.level;
  return out;
}

/// The estimate of `output`, or an error entry where a run lost more than max_failed_share of
/// its samples; either way with each run's losses ("lost").
json estimate_output(const Multifidelity& mf, const std::vector<RunData>& data, const json& allocation,
                     const std::string& output) {
  const auto asked = allocation["samples"].get<std::vector<std::size_t>>();
  json lost = json::array();
  if (mf.estimator == MfEstimator::mfmc) {
    for (std::size_t level : allocation["models"].get<std::vector<std::size_t>>()) {
      lost.push_back(lost_in(mf, data, level, asked[level], output));
    }
  } else {
    for (std::size_t r = 0; r < mf.runs.size(); ++r) lost.push_back(lost_in(mf, data, r, asked[r], output));
  }
  if (const std::string why = too_many_lost(mf, lost); !why.empty()) return {{"error", why}, {"lost", lost}};
  json out = estimate_output_unchecked(mf, data, allocation, output);
  out["lost"] = lost;
  return out;
}

void write_results(const fs::path& dir, const Multifidelity& mf, const json& summary) {
  const fs::path tmp = dir / ".results.h5.tmp";
  {
    Hdf5File file(tmp, Hdf5File::Mode::create_truncate);
    file.set_attribute("/", "format", std::string("rdea-multifidelity"));
    file.set_attribute("/", "rdea_version", std::string(RDEA_VERSION_STRING));
    file.set_attribute("/", "summary", summary.dump(2));
    file.create_group("/runs");
    std::vector<std::uint64_t> samples, level;
    std::vector<double> model_s, cost_s;
    std::vector<std::string> names;
    for (const auto& r : summary["runs"]) {
      names.push_back(r["name"].get<std::string>());
      samples.push_back(r["samples"].get<std::uint64_t>());
      level.push_back(r["level"].get<std::uint64_t>());
      model_s.push_back(r["model_s"].get<double>());
      cost_s.push_back(r["cost_s"].get<double>());
    }
    file.write("/runs/name", names);
    file.write("/runs/samples", samples);
    file.write("/runs/level", level);
    file.write("/runs/model_s", model_s);
    file.write("/runs/cost_s", cost_s);
    file.create_group("/outputs");
    for (const auto& name : mf.outputs) {
      const auto found = summary["outputs"].find(name);  // (a const json's [] on a missing key is undefined)
      if (found == summary["outputs"].end() || found->contains("error")) continue;
      const json& e = *found;
      const std::string g = "/outputs/" + name;
      file.create_group(g);
      for (const char* key : {"mean", "std_error", "half_width", "equivalent_plain_samples"}) {
        file.write(g + "/" + key, std::vector<double>{e.contains(key) && e[key].is_number() ? e[key].get<double>() : NAN});
      }
      if (e.contains("models")) {
        std::vector<double> alpha, rho;
        for (const auto& t : e["models"]) {
          alpha.push_back(t["alpha"].get<double>());
          rho.push_back(t["correlation"].get<double>());
        }
        file.write(g + "/alpha", alpha);
        file.write(g + "/correlation", rho);
      } else {
        std::vector<double> mean, variance, rho;
        for (const auto& t : e["levels"]) {
          mean.push_back(t["mean"].get<double>());
          variance.push_back(t["variance"].get<double>());
          rho.push_back(t.contains("correlation") && t["correlation"].is_number() ? t["correlation"].get<double>() : NAN);
        }
        file.write(g + "/level_mean", mean);
        file.write(g + "/level_variance", variance);
        file.write(g + "/level_correlation", rho);  // of each difference's two models (NaN for level 0)
      }
    }
    file.close();  // HDF5 writes its metadata here: a full disk is an error, not a broken file
  }
  commit_hdf5_file(tmp, dir / "results.h5");
}

/// summary.json of a finished study: the runs, the estimates per output, and the model time spent
/// against plain Monte Carlo's for the target output's variance.
json summarize(const Multifidelity& mf, const std::vector<RunData>& data, const json& allocation, double wall_s) {
  const auto samples = allocation["samples"].get<std::vector<std::size_t>>();
  json runs = json::array();
  double spent = 0.0;
  for (std::size_t r = 0; r < mf.runs.size(); ++r) {
    std::size_t done = 0, failed = 0;
    for (const auto& rec : data[r].records) {
      done += rec.status == SampleStatus::done ? 1 : 0;
      failed += rec.status == SampleStatus::failed ? 1 : 0;
    }
    const double s = model_seconds(data[r], mf.costs[mf.runs[r].level]);
    spent += s;
    runs.push_back({{"name", mf.runs[r].name}, {"level", mf.runs[r].level}, {"seed", mf.runs[r].document["seed"]},
                    {"set", mf.sets[mf.runs[r].level]}, {"samples", samples[r]}, {"done", done}, {"failed", failed},
                    {"model_s", s}, {"cost_s", level_cost(mf, data, mf.runs[r].level, samples[r])},
                    {"measured_s", mean_wall(data[r], samples[r])}});
  }
  json outputs = json::object();
  for (std::size_t k = 0; k < mf.outputs.size(); ++k) {
    outputs[mf.outputs[k]] = estimate_output(mf, data, allocation, mf.outputs[k]);
    outputs[mf.outputs[k]]["unit"] = mf.units[k];
  }
  // What plain Monte Carlo of the finest level would spend for the target output's variance.
  const json& target = outputs[mf.target.output];
  const double w_finest = level_cost(mf, data, mf.sets.size() - 1, mf.max_samples);
  const double plain_s = target.contains("equivalent_plain_samples") && target["equivalent_plain_samples"].is_number()
                             ? target["equivalent_plain_samples"].get<double>() * w_finest
                             : NAN;
  json target_json = {{"output", mf.target.output}, {"value", mf.target.value},
                      {"kind", mf.target.kind == MfTargetKind::equivalent_samples    ? "equivalent_samples"
                               : mf.target.kind == MfTargetKind::relative_half_width ? "relative_half_width"
                                                                                    : "budget_s"}};
  return {
      {"study", mf.name},
      {"rdea_version", RDEA_VERSION_STRING},
      {"complete", true},
      {"multifidelity", {{"estimator", mf.estimator == MfEstimator::mfmc ? "mfmc" : "mlmc"}, {"level", mf.level},
                         {"pilot_samples", mf.pilot}, {"target", target_json}}},
      {"allocation", allocation},
      {"runs", runs},
      {"outputs", outputs},
      {"cost", {{"model_s", spent}, {"plain_model_s", number_or_null(plain_s)},
                {"ratio", number_or_null(plain_s > 0 ? spent / plain_s : NAN)}, {"output", mf.target.output}}},
      {"wall_s", wall_s}};
}

}  // namespace

MultifidelityResult run_multifidelity(const Multifidelity& mf, const Registry& registry, const RunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  MultifidelityResult result;
  result.dir = mf.dir;
  const fs::path allocation_path = result.dir / "allocation.json";
  if (!options.resume && fs::exists(result.dir) && !fs::is_empty(result.dir)) {
    throw OutputDirError("'" + mf.dir + "' already holds a study; pass --resume to continue it, or choose another --out");
  }
  fs::create_directories(result.dir);

  std::vector<RunData> data(mf.runs.size());
  // Runs run `run` to `samples` samples (resuming what its directory holds) and reads its journal.
  auto advance = [&](std::size_t r, std::size_t samples, const char* phase) {
    const MfRun& run = mf.runs[r];
    Study study = build_run_study(mf, run, samples, registry);
    RunOptions o = options;
    o.resume = fs::exists(result.dir / run.name / "journal.jsonl");
    if (options.progress != ProgressMode::none) {
      std::fprintf(stderr, "rdea: multi-fidelity %s, %s (level %zu of %zu): %zu samples\n", phase, run.name.c_str(),
                   run.level, mf.sets.size() - 1, samples);
    }
    const RunResult rr = run_study(study, o);
    if (rr.aborted) {
      throw std::runtime_error("multi-fidelity run " + run.name + " was stopped by failure_policy 'abort' after a failed "
                               "sample (" + (result.dir / run.name).string() + "); fix the cause, then rdea run --resume");
    }
    data[r].scalars.clear();
    for (const auto& spec : study.model->outputs()) {
      if (spec.kind == OutputKind::scalar) data[r].scalars.push_back(spec.name);
    }
    data[r].records = Journal::read(result.dir / run.name / "journal.jsonl").records;
    return !rr.interrupted;
  };

  json allocation;
  if (options.resume && fs::exists(allocation_path)) {
    std::ifstream in(allocation_path);
    allocation = json::parse(in);
  } else {
    for (std::size_t r = 0; r < mf.runs.size(); ++r) {
      if (!advance(r, mf.pilot, "pilot")) {
        result.interrupted = true;
        return result;
      }
    }
    allocation = mf.estimator == MfEstimator::mfmc ? allocate_mfmc(mf, data) : allocate_mlmc(mf, data);
    // The counts are chosen from the pilot's survivors: said, as the estimates will be refused.
    json lost = json::array();
    for (std::size_t r = 0; r < mf.runs.size(); ++r) lost.push_back(lost_in(mf, data, r, mf.pilot, mf.target.output));
    allocation["pilot_lost"] = lost;
    if (const std::string why = too_many_lost(mf, lost); !why.empty()) {
      allocation["pilot_warning"] = "the pilot " + why.substr(why.find(':') + 2);
      std::fprintf(stderr, "rdea: warning: the sample counts come from a pilot whose %s\n",
                   why.substr(why.find("run ")).c_str());
    }
    write_file_atomically(allocation_path, allocation.dump(2) + "\n");
  }
  const auto samples = allocation["samples"].get<std::vector<std::size_t>>();
  if (samples.size() != mf.runs.size()) {
    throw std::runtime_error(allocation_path.string() + " has " + std::to_string(samples.size()) + " runs, the study " +
                             std::to_string(mf.runs.size()) + ": it belongs to another study");
  }
  for (std::size_t r = 0; r < mf.runs.size(); ++r) {
    if (!advance(r, samples[r], "run")) {
      result.interrupted = true;
      return result;
    }
  }

  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.summary = summarize(mf, data, allocation, wall);
  write_summary_json(result.dir / "summary.json", result.summary);
  write_results(result.dir, mf, result.summary);
  return result;
}

}  // namespace rdea::uq
