#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <sstream>

#include <gsl/gsl_cdf.h>
#include <Eigen/Core>

#include "rdea_version.hpp"
#include "uq/bayes/emulator.hpp"
#include "uq/bayes/goodness_of_fit.hpp"
#include "uq/bayes/mcmc.hpp"
#include "uq/bayes/synthetic_likelihood.hpp"
#include "uq/bayes/bayesian.hpp"
#include "uq/bayes/bayesian_design.hpp"
#include "uq/store/journal.hpp"
#include "uq/store/results.hpp"
#include "uq/run/resume_check.hpp"
#include "uq/sweep/sweep.hpp"

namespace rdea::uq {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// What one design point's study gave for one data output: the mean and std of its realizations'
/// values (of their logarithms for a lognormal family).
struct Moments {
  std::size_t n = 0;
  double mean = kNaN, std = kNaN;
};

struct DesignPoint {
  std::vector<double> z;         ///< scaled parameters in [0, 1]
  std::vector<Moments> moments;  ///< per data output
  /// Paired data: per pair (a < b) of outputs, the Fisher z = atanh r of their correlation over
  /// the realizations that gave both, and how many did.
  std::vector<double> fisher_z;
  std::vector<std::size_t> pair_n;
  std::size_t done = 0, samples = 0;
  bool used = true;
  std::string why;  ///< why it was left out of the emulators
};

/// The two emulators of one data output: its mean and the logarithm of its std over realizations.
struct OutputEmulator {
  std::unique_ptr<bayes::Emulator> mean, log_std;
};

Moments moments_of(const std::vector<double>& values) {
  Moments m;
  m.n = values.size();
  if (m.n < 2) return m;
  double s = 0.0;
  for (double v : values) s += v;
  m.mean = s / static_cast<double>(m.n);
  double ss = 0.0;
  for (double v : values) ss += (v - m.mean) * (v - m.mean);
  m.std = std::sqrt(ss / static_cast<double>(m.n - 1));
  return m;
}

/// Pearson correlation of two equally long samples (0 where either has no spread).
double correlation_of(const std::vector<double>& a, const std::vector<double>& b) {
  const Moments ma = moments_of(a), mb = moments_of(b);
  if (!(ma.std > 0.0) || !(mb.std > 0.0)) return 0.0;
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - ma.mean) * (b[i] - mb.mean);
  return s / (static_cast<double>(a.size() - 1) * ma.std * mb.std);
}

/// The draws of `mcmc` thinned to at most `most` rows, evenly.
std::vector<Eigen::Index> thinned_rows(const bayes::McmcResult& mcmc, std::size_t most) {
  const auto rows = static_cast<std::size_t>(mcmc.draws.rows());
  const std::size_t step = std::max<std::size_t>(1, (rows + most - 1) / most);
  std::vector<Eigen::Index> out;
  for (std::size_t r = 0; r < rows; r += step) out.push_back(static_cast<Eigen::Index>(r));
  return out;
}

/// Sample quantile (type 7) of sorted values.
double quantile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return kNaN;
  const double h = (static_cast<double>(sorted.size()) - 1.0) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

/// The posterior predictive of one more specimen's output (of ln y for a lognormal family): the
/// mixture over posterior draws of the emulated normal N(m̂, e^{2ĝ} + v_m).
struct PredictiveMixture {
  std::vector<bayes::Emulated> m, g;  ///< per draw

  [[nodiscard]] double sd(std::size_t k) const {
    return std::sqrt(std::exp(2.0 * g[k].mean) + m[k].variance);
  }
  [[nodiscard]] double cdf(double y) const {
    double s = 0.0;
    for (std::size_t k = 0; k < m.size(); ++k) s += bayes::emulated_predictive_cdf(y, m[k], g[k]);
    return s / static_cast<double>(m.size());
  }
  /// By bisection (the CDF is monotone) between the components' ±10 sd.
  [[nodiscard]] double quantile(double p) const {
    double a = std::numeric_limits<double>::infinity(), b = -a;
    for (std::size_t k = 0; k < m.size(); ++k) {
      a = std::min(a, m[k].mean - 10.0 * sd(k));
      b = std::max(b, m[k].mean + 10.0 * sd(k));
    }
    for (int it = 0; it < 200 && b - a > 1e-12 * std::max(1.0, std::abs(a) + std::abs(b)); ++it) {
      const double c = 0.5 * (a + b);
      (cdf(c) < p ? a : b) = c;
    }
    return 0.5 * (a + b);
  }
  /// Mean and standard deviation of the mixture.
  [[nodiscard]] std::pair<double, double> moments() const {
    double mu = 0.0, second = 0.0;
    const double n = static_cast<double>(m.size());
    for (std::size_t k = 0; k < m.size(); ++k) {
      mu += m[k].mean / n;
      second += (sd(k) * sd(k) + m[k].mean * m[k].mean) / n;
    }
    return {mu, std::sqrt(std::max(second - mu * mu, 0.0))};
  }
};

class BayesianRun {
 public:
  BayesianRun(const Study& study, const Registry& registry, const CalibrationOptions& options);
  BayesianResult execute();

 private:
  /// Every round: its design, its studies, the emulators and the posterior; the last posterior's
  /// draws (none when interrupted before the first) and its summary in `posterior`.
  std::optional<bayes::McmcResult> run_rounds(nlohmann::json& posterior);
  /// The measured values' n, mean, std and family per output.
  [[nodiscard]] nlohmann::json data_summary() const;
  void check_directory() const;
  /// Round r's design (scaled points): DIR/round_R/design.json when an earlier session wrote it.
  std::vector<std::vector<double>> round_design(std::size_t round, const bayes::McmcResult* previous);
  /// Round r's /sweep: the design's values, each point's own /seed and /bayesian/design/vary's sets.
  [[nodiscard]] nlohmann::json round_sweep(const std::vector<std::vector<double>>& design) const;
  /// What the study of one design point gave: each data output's moments over its realizations.
  DesignPoint design_point(const std::vector<double>& z, const RunResult& run, const nlohmann::json& document,
                           const std::string& label);
  /// Runs round r's studies (a sweep in DIR/round_R); false when interrupted.
  bool run_round(std::size_t round, const std::vector<std::vector<double>>& design);
  void fit_emulators();
  /// /bayesian/emulator and /bayesian/emulator_max_degree.
  [[nodiscard]] bayes::EmulatorOptions emulator_options() const;
  /// p's Fisher z per pair of outputs over the realizations that gave both.
  void add_correlations(DesignPoint& p, const std::vector<std::vector<double>>& per_sample) const;
  [[nodiscard]] double log_likelihood(const Eigen::VectorXd& z) const;
  bayes::McmcResult sample_posterior() const;
  [[nodiscard]] json posterior_summary(const bayes::McmcResult& mcmc) const;
  [[nodiscard]] json predictive(const bayes::McmcResult& mcmc) const;
  /// The study at the posterior median with a fresh seed, tested against the data (DIR/check).
  json check_run(const json& posterior);
  [[nodiscard]] json emulator_report() const;
  void write_samples(const bayes::McmcResult& mcmc) const;
  /// Warns where the chains have not mixed or an emulator predicts little (Q² < 0.5).
  void warn_diagnostics(const nlohmann::json& summary);
  [[nodiscard]] std::vector<double> values_at(const std::vector<double>& z) const;
  [[nodiscard]] json study_at(const std::vector<double>& x, const fs::path& dir,
                              const std::string& label) const;
  /// Says `what` on stderr now and keeps it for bayesian.json.
  void warn(std::string what) {
    std::fprintf(stderr, "rdea: warning: %s\n", what.c_str());
    warnings_.push_back(std::move(what));
  }

  const Study& study_;
  const Registry& registry_;
  CalibrationOptions options_;
  json spec_, base_;
  fs::path dir_;
  std::vector<FreeParameter> parameters_;
  std::vector<std::string> outputs_;              ///< the data's outputs
  std::vector<bool> lognormal_;                   ///< per data output
  std::vector<bayes::DataSummary> data_;          ///< per data output (of ln y where lognormal)
  std::vector<std::vector<double>> data_values_;  ///< as measured
  std::vector<DesignPoint> points_;               ///< every round's, in order
  std::vector<OutputEmulator> emulators_;
  bool paired_ = false;
  bayes::PairedData paired_data_;                       ///< with /bayesian/paired
  std::vector<std::unique_ptr<bayes::Emulator>> pair_emulators_;  ///< Fisher z per pair (a < b)
  std::vector<std::string> warnings_;
  json rounds_ = json::array();
  bool interrupted_ = false;
};

BayesianRun::BayesianRun(const Study& study, const Registry& registry, const CalibrationOptions& options)
    : study_(study), registry_(registry), options_(options) {
  spec_ = study.resolved.at("bayesian");
  base_ = study.resolved;
  base_.erase("bayesian");
  dir_ = study.output.dir;
  for (const auto& p : spec_["parameters"]) parameters_.push_back(FreeParameter::from_json(p));
  std::vector<std::vector<double>>
      transformed;  // the data as the likelihood sees them (ln y where lognormal)
  for (const auto& d : spec_["data"]) {
    outputs_.push_back(d["output"].get<std::string>());
    lognormal_.push_back(d["family"] == "lognormal");
    std::vector<double> v = d["values"].get<std::vector<double>>();
    data_values_.push_back(v);
    if (lognormal_.back()) {
      for (double& y : v) y = std::log(y);
    }
    data_.push_back(bayes::DataSummary::of(v));
    transformed.push_back(std::move(v));
  }
  paired_ = spec_["paired"].get<bool>();
  if (paired_) paired_data_ = bayes::PairedData::of(transformed);
}

void BayesianRun::check_directory() const {
  const fs::path marker = dir_ / "bayesian_study.json";
  if (!fs::exists(marker)) return;
  if (!options_.resume) {
    throw OutputDirError("'" + dir_.string() +
                         "' already holds a Bayesian calibration (bayesian_study.json); pass --resume to "
                         "continue it, or choose another --out");
  }
  std::ifstream in(marker);
  const json previous = json::parse(in, nullptr, false);
  // As a study's journal: what it writes and how it runs may change, not what it computes.
  const auto identity = [](json j) {
    if (j.is_object()) {
      j.erase("output");
      j.erase("execution");
    }
    return j;
  };
  if (previous.is_discarded() || identity(previous) != identity(study_.resolved)) {
    throw OutputDirError("cannot resume: the study differs from the Bayesian calibration in '" +
                         dir_.string() + "' (bayesian_study.json); choose another --out");
  }
}

std::vector<double> BayesianRun::values_at(const std::vector<double>& z) const {
  std::vector<double> x;
  for (std::size_t j = 0; j < parameters_.size(); ++j) x.push_back(parameters_[j].value(z[j]));
  return x;
}

std::vector<std::vector<double>> BayesianRun::round_design(std::size_t round,
                                                           const bayes::McmcResult* previous) {
  const fs::path file = dir_ / ("round_" + std::to_string(round)) / "design.json";
  if (fs::exists(file)) {
    // Written before this round's studies ran: a resumed calibration reruns exactly these points.
    std::ifstream in(file);
    return json::parse(in).at("z").get<std::vector<std::vector<double>>>();
  }
  const std::size_t d = parameters_.size();
  std::vector<std::vector<double>> z;
  if (previous == nullptr) {
    z = maximin_lhs(spec_["design"]["points"].get<std::size_t>(), d, study_.seed);
  } else {
    std::vector<std::vector<double>> candidates, existing;
    for (const Eigen::Index r : thinned_rows(*previous, 2000)) {
      std::vector<double> c(d);
      for (std::size_t j = 0; j < d; ++j) c[j] = previous->draws(r, static_cast<Eigen::Index>(j));
      candidates.push_back(std::move(c));
    }
    for (const auto& p : points_) existing.push_back(p.z);
    z = maximin_subset(candidates, existing, spec_["design"]["refine_points"].get<std::size_t>());
  }
  fs::create_directories(file.parent_path());
  json values = json::object();
  for (std::size_t j = 0; j < d; ++j) {
    json column = json::array();
    for (const auto& p : z) column.push_back(parameters_[j].value(p[j]));
    values[parameters_[j].pointer] = column;
  }
  write_file_atomically(file, json({{"z", z}, {"values", values}}).dump(1) + '\n');
  return z;
}

json BayesianRun::study_at(const std::vector<double>& x, const fs::path& dir,
                           const std::string& label) const {
  json doc = base_;
  for (std::size_t j = 0; j < parameters_.size(); ++j) doc[json::json_pointer(parameters_[j].pointer)] = x[j];
  doc["output"]["dir"] = dir.string();
  doc["output"]["figures"] = false;
  doc["name"] = base_["name"].get<std::string>() + "/" + label;
  return doc;
}

json BayesianRun::round_sweep(const std::vector<std::vector<double>>& design) const {
  json swept = json::object();
  for (std::size_t j = 0; j < parameters_.size(); ++j) {
    json column = json::array();
    for (const auto& z : design) column.push_back(parameters_[j].value(z[j]));
    swept[parameters_[j].pointer] = column;
  }
  // Every point draws its own realizations, so the design's noise is independent between points
  // as the emulators assume (with one seed for all, their common sampling error would be an
  // offset no emulator can see, and the posterior would converge to it as the data grow).
  const json& vary = spec_["design"]["vary"];
  json seeds = json::array();
  for (std::size_t k = 0; k < design.size(); ++k) seeds.push_back(study_.seed + 1 + points_.size() + k);
  swept["/seed"] = seeds;
  std::set<std::string> varied;
  for (const auto& set : vary) {
    for (const auto& item : set.items()) varied.insert(item.key());
  }
  for (const std::string& pointer : varied) {
    // Point k (over every round: the same on resume) takes change set k mod K; a pointer that set
    // does not name keeps the study's own value.
    json values = json::array();
    for (std::size_t k = 0; k < design.size(); ++k) {
      const json& set = vary[(points_.size() + k) % vary.size()];
      values.push_back(set.contains(pointer) ? set[pointer] : base_[json::json_pointer(pointer)]);
    }
    swept[pointer] = values;
  }
  return {{"design", "zip"}, {"parameters", swept}};
}

DesignPoint BayesianRun::design_point(const std::vector<double>& z, const RunResult& run,
                                      const json& document, const std::string& label) {
  DesignPoint p;
  p.z = z;
  p.done = run.n_done;
  p.samples = run.n_samples;
  const JournalContents journal = Journal::read(run.dir / "journal.jsonl");
  const Study point = build_study(document, registry_);
  const std::vector<std::string> names = point.model->scalar_names();
  // Per realization, each data output as the likelihood sees it (NaN where it has none).
  std::vector<std::vector<double>> per_sample(outputs_.size());
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const auto at =
        static_cast<std::size_t>(std::find(names.begin(), names.end(), outputs_[i]) - names.begin());
    for (const SampleRecord& rec : journal.records) {
      if (rec.status != SampleStatus::done) continue;
      const double v = at < rec.scalars.size() ? rec.scalars[at] : kNaN;
      const bool ok = std::isfinite(v) && (!lognormal_[i] || v > 0);
      per_sample[i].push_back(!ok ? kNaN : lognormal_[i] ? std::log(v) : v);
    }
  }
  if (paired_) add_correlations(p, per_sample);
  const double min_share = spec_["design"]["min_sample_share"].get<double>();
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    std::vector<double> values;
    for (double v : per_sample[i]) {
      if (std::isfinite(v)) values.push_back(v);
    }
    p.moments.push_back(moments_of(values));
    if (static_cast<double>(values.size()) < min_share * static_cast<double>(run.n_samples) ||
        values.size() < 3) {
      p.used = false;
      p.why = std::to_string(values.size()) + " of " + std::to_string(run.n_samples) +
              " realizations gave '" + outputs_[i] + "'" + (lognormal_[i] ? " > 0" : "");
    }
  }
  if (!p.used) warn(label + " left out of the emulators: " + p.why);
  return p;
}

bool BayesianRun::run_round(std::size_t round, const std::vector<std::vector<double>>& design) {
  const std::string label = "round_" + std::to_string(round);
  json doc = study_at(values_at(design.front()), dir_ / label, label);
  doc["sweep"] = round_sweep(design);
  Study s = build_study(doc, registry_);
  const Sweep sweep = expand_sweep(s.resolved, registry_, s.overrides);
  // Each study is new or a killed session's, whose finished samples are kept.
  const SweepResult result = run_sweep(sweep, registry_, study_run_options(options_, true));
  if (result.interrupted) return false;
  std::vector<DesignPoint> added;  // appended after the loop: round_sweep's indices count points_
  for (std::size_t k = 0; k < design.size(); ++k) {
    added.push_back(design_point(design[k], result.points[k], sweep.points[k].document,
                                 label + "/point " + std::to_string(k)));
  }
  for (auto& p : added) points_.push_back(std::move(p));
  return true;
}

void BayesianRun::add_correlations(DesignPoint& p, const std::vector<std::vector<double>>& per_sample) const {
  for (std::size_t a = 0; a < outputs_.size(); ++a) {
    for (std::size_t b = a + 1; b < outputs_.size(); ++b) {
      std::vector<double> x, y;
      for (std::size_t r = 0; r < per_sample[a].size(); ++r) {
        if (std::isfinite(per_sample[a][r]) && std::isfinite(per_sample[b][r])) {
          x.push_back(per_sample[a][r]);
          y.push_back(per_sample[b][r]);
        }
      }
      // |r| → 1 would send atanh to infinity: clipped at 0.999 (z = 3.8).
      p.fisher_z.push_back(std::atanh(std::clamp(correlation_of(x, y), -0.999, 0.999)));
      p.pair_n.push_back(x.size());
    }
  }
}

bayes::EmulatorOptions BayesianRun::emulator_options() const {
  bayes::EmulatorOptions o;
  o.kind = spec_["emulator"] == "pce" ? bayes::EmulatorKind::pce : bayes::EmulatorKind::kriging;
  o.pce_max_degree = spec_["emulator_max_degree"].get<int>();
  return o;
}

void BayesianRun::fit_emulators() {
  std::vector<const DesignPoint*> used;
  for (const auto& p : points_) {
    if (p.used) used.push_back(&p);
  }
  const std::size_t d = parameters_.size();
  if (used.size() < d + 3) {
    throw std::runtime_error("only " + std::to_string(used.size()) +
                             " design points gave every data output (" + std::to_string(d + 3) +
                             "needed for the emulators): see the warnings, widen /bayesian/design/points or "
                             "narrow the priors where the model fails");
  }
  Eigen::MatrixXd x(static_cast<Eigen::Index>(used.size()), static_cast<Eigen::Index>(d));
  for (std::size_t k = 0; k < used.size(); ++k) {
    for (std::size_t j = 0; j < d; ++j)
      x(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(j)) = used[k]->z[j];
  }
  emulators_.clear();
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const auto n = static_cast<Eigen::Index>(used.size());
    Eigen::VectorXd m(n), vm(n), g(n), vg(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      const Moments& mo = used[static_cast<std::size_t>(k)]->moments[i];
      const double realizations = static_cast<double>(mo.n);
      m(k) = mo.mean;
      vm(k) = mo.std * mo.std / realizations;  // the noise of a mean of n realizations
      // ln s of n normal values: variance 1 / (2 (n − 1)) (delta method); a zero std (every
      // realization alike) is floored at 1e-12 of the mean's scale so its logarithm stays finite.
      g(k) = std::log(std::max(mo.std, 1e-12 * std::max(1.0, std::abs(mo.mean))));
      vg(k) = 1.0 / (2.0 * (realizations - 1.0));
    }
    bayes::EmulatorOptions o = emulator_options();
    o.gp.seed = study_.seed + i;
    emulators_.push_back({bayes::fit_emulator(x, m, vm, o), bayes::fit_emulator(x, g, vg, o)});
  }
  pair_emulators_.clear();
  const std::size_t pairs = used.front()->fisher_z.size();
  for (std::size_t q = 0; q < pairs; ++q) {
    const auto n = static_cast<Eigen::Index>(used.size());
    Eigen::VectorXd z(n), vz(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      z(k) = used[static_cast<std::size_t>(k)]->fisher_z[q];
      // The Fisher z of n pairs has variance 1 / (n − 3).
      vz(k) = 1.0 / std::max(1.0, static_cast<double>(used[static_cast<std::size_t>(k)]->pair_n[q]) - 3.0);
    }
    bayes::EmulatorOptions o = emulator_options();
    o.gp.seed = study_.seed + outputs_.size() + q;
    pair_emulators_.push_back(bayes::fit_emulator(x, z, vz, o));
  }
}

double BayesianRun::log_likelihood(const Eigen::VectorXd& z) const {
  for (Eigen::Index j = 0; j < z.size(); ++j) {
    if (!(z(j) >= 0.0 && z(j) <= 1.0))
      return -std::numeric_limits<double>::infinity();  // the uniform priors' box
  }
  if (paired_) {
    std::vector<bayes::Emulated> ms, gs;
    for (const OutputEmulator& e : emulators_) {
      const auto m = e.mean->predict(z);
      const auto g = e.log_std->predict(z);
      ms.push_back({m.mean, m.variance});
      gs.push_back({g.mean, g.variance});
    }
    const auto k = static_cast<Eigen::Index>(outputs_.size());
    Eigen::MatrixXd r = Eigen::MatrixXd::Identity(k, k);
    std::size_t q = 0;
    for (Eigen::Index a = 0; a < k; ++a) {
      for (Eigen::Index b = a + 1; b < k; ++b)
        r(a, b) = r(b, a) = std::tanh(pair_emulators_[q++]->predict(z).mean);
    }
    return bayes::emulated_mvn_loglik(paired_data_, ms, gs, r);
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const auto m = emulators_[i].mean->predict(z);
    const auto g = emulators_[i].log_std->predict(z);
    sum += bayes::emulated_normal_loglik(data_[i], {m.mean, m.variance}, {g.mean, g.variance});
  }
  return sum;
}

bayes::McmcResult BayesianRun::sample_posterior() const {
  // Chains start at the design points of highest emulated posterior, each point once.
  std::vector<std::pair<double, std::size_t>> ranked;
  for (std::size_t k = 0; k < points_.size(); ++k) {
    if (!points_[k].used) continue;
    const Eigen::VectorXd z = Eigen::Map<const Eigen::VectorXd>(
        points_[k].z.data(), static_cast<Eigen::Index>(points_[k].z.size()));
    const double l = log_likelihood(z);
    if (std::isfinite(l)) ranked.emplace_back(-l, k);
  }
  std::sort(ranked.begin(), ranked.end());
  const std::size_t chains = spec_["mcmc"]["chains"].get<std::size_t>();
  if (ranked.empty()) throw std::runtime_error("the emulated likelihood is not finite at any design point");
  std::vector<Eigen::VectorXd> starts;
  for (std::size_t c = 0; c < chains; ++c) {
    const auto& z = points_[ranked[c % ranked.size()].second].z;
    starts.push_back(Eigen::Map<const Eigen::VectorXd>(z.data(), static_cast<Eigen::Index>(z.size())));
  }
  bayes::McmcOptions o;
  o.chains = chains;
  o.steps = spec_["mcmc"]["steps"].get<std::size_t>();
  o.burn_in = static_cast<std::size_t>(spec_["mcmc"]["burn_in"].get<double>() * static_cast<double>(o.steps));
  o.seed = study_.seed;
  return bayes::adaptive_metropolis([this](const Eigen::VectorXd& z) { return log_likelihood(z); }, starts,
                                    o);
}

json BayesianRun::posterior_summary(const bayes::McmcResult& mcmc) const {
  const double level = spec_["credible_level"].get<double>();
  const auto d = static_cast<Eigen::Index>(parameters_.size());
  const auto rows = mcmc.draws.rows();
  Eigen::MatrixXd x(rows, d);
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index j = 0; j < d; ++j)
      x(r, j) = parameters_[static_cast<std::size_t>(j)].value(mcmc.draws(r, j));
  }
  json params = json::object();
  const Eigen::RowVectorXd mean = x.colwise().mean();
  const Eigen::MatrixXd centred = x.rowwise() - mean;
  const Eigen::MatrixXd cov =
      centred.transpose() * centred / static_cast<double>(std::max<Eigen::Index>(rows - 1, 1));
  for (Eigen::Index j = 0; j < d; ++j) {
    const FreeParameter& p = parameters_[static_cast<std::size_t>(j)];
    std::vector<double> v(x.col(j).data(), x.col(j).data() + rows);
    std::sort(v.begin(), v.end());
    const double lo = quantile(v, 0.5 * (1.0 - level)), hi = quantile(v, 0.5 * (1.0 + level));
    // How much of the prior's (scaled) range the credible interval still spans: near 1, the data
    // did not inform this parameter.
    const double share = std::abs(p.scaled(hi) - p.scaled(lo));
    params[p.pointer] = {
        {"mean", mean(j)},
        {"sd", std::sqrt(cov(j, j))},
        {"median", quantile(v, 0.5)},
        {"lower", lo},
        {"upper", hi},
        {"prior", {{"lower", p.lower}, {"upper", p.upper}, {"scale", p.log ? "log" : "linear"}}},
        {"interval_share_of_prior", share},
        {"rhat", mcmc.rhat[static_cast<std::size_t>(j)]},
        {"ess", mcmc.ess[static_cast<std::size_t>(j)]}};
  }
  json corr = json::array();
  for (Eigen::Index a = 0; a < d; ++a) {
    json row = json::array();
    for (Eigen::Index b = 0; b < d; ++b) row.push_back(cov(a, b) / std::sqrt(cov(a, a) * cov(b, b)));
    corr.push_back(row);
  }
  return {{"parameters", params},
          {"correlation", corr},
          {"credible_level", level},
          {"mcmc",
           {{"chains", spec_["mcmc"]["chains"]},
            {"steps", spec_["mcmc"]["steps"]},
            {"kept_draws", rows},
            {"acceptance", mcmc.acceptance}}}};
}

json BayesianRun::predictive(const bayes::McmcResult& mcmc) const {
  const double level = spec_["credible_level"].get<double>();
  const std::vector<Eigen::Index> rows = thinned_rows(mcmc, 1000);
  json out = json::object();
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    PredictiveMixture mix;
    for (const Eigen::Index r : rows) {
      const Eigen::VectorXd z = mcmc.draws.row(r).transpose();
      const auto m = emulators_[i].mean->predict(z);
      const auto g = emulators_[i].log_std->predict(z);
      mix.m.push_back({m.mean, m.variance});
      mix.g.push_back({g.mean, g.variance});
    }
    const auto back = [&](double v) { return lognormal_[i] ? std::exp(v) : v; };
    std::vector<double> u;
    for (double y : data_values_[i]) u.push_back(mix.cdf(lognormal_[i] ? std::log(y) : y));
    const bayes::GofResult ks = bayes::ks_test(u), ad = bayes::ad_test(u);
    json entry = {{"family", lognormal_[i] ? "lognormal" : "normal"},
                  {"median", back(mix.quantile(0.5))},
                  {"lower", back(mix.quantile(0.5 * (1.0 - level)))},
                  {"upper", back(mix.quantile(0.5 * (1.0 + level)))},
                  {"ks", {{"statistic", ks.statistic}, {"p_value", ks.p_value}}},
                  {"ad", {{"statistic", ad.statistic}, {"p_value", ad.p_value}}}};
    if (!lognormal_[i]) {
      const auto [mean, sd] = mix.moments();
      entry["mean"] = mean;
      entry["std"] = sd;
    }
    out[outputs_[i]] = entry;
  }
  return out;
}

json BayesianRun::check_run(const json& posterior) {
  std::vector<double> x;
  for (const auto& p : parameters_) x.push_back(posterior["parameters"][p.pointer]["median"].get<double>());
  json doc = study_at(x, dir_ / "check", "check");
  // A seed no design point used: the check's realizations are new specimens.
  doc["seed"] = study_.seed + 1 + points_.size();
  Study s = build_study(doc, registry_);
  // Each study is new or a killed session's, whose finished samples are kept.
  const RunOptions o = study_run_options(options_, true);
  const RunResult r = run_study(s, o);
  if (r.interrupted) {
    interrupted_ = true;
    return nullptr;
  }
  const JournalContents journal = Journal::read(r.dir / "journal.jsonl");
  const std::vector<std::string> names = s.model->scalar_names();
  json out = {{"dir", r.dir.string()},
              {"parameters", json::object()},
              {"seed", doc["seed"]},
              {"outputs", json::object()}};
  for (std::size_t j = 0; j < parameters_.size(); ++j) out["parameters"][parameters_[j].pointer] = x[j];
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const auto at =
        static_cast<std::size_t>(std::find(names.begin(), names.end(), outputs_[i]) - names.begin());
    std::vector<double> simulated;
    for (const SampleRecord& rec : journal.records) {
      if (rec.status == SampleStatus::done && at < rec.scalars.size() && std::isfinite(rec.scalars[at])) {
        simulated.push_back(rec.scalars[at]);
      }
    }
    const Moments sim = moments_of(simulated), measured = moments_of(data_values_[i]);
    json entry = {{"n", sim.n},
                  {"mean", sim.mean},
                  {"std", sim.std},
                  {"data_mean", measured.mean},
                  {"data_std", measured.std},
                  {"values", simulated}};
    if (simulated.size() >= 2) {
      const bayes::GofResult ks = bayes::ks_two_sample(simulated, data_values_[i]);
      entry["ks_two_sample"] = {{"statistic", ks.statistic}, {"p_value", ks.p_value}};
    }
    out["outputs"][outputs_[i]] = entry;
  }
  return out;
}

json BayesianRun::emulator_report() const {
  json out = json::object();
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const double qm = emulators_[i].mean->loo_q2(), qg = emulators_[i].log_std->loo_q2();
    out[outputs_[i]] = {{"mean", emulators_[i].mean->to_json()},
                        {"log_std", emulators_[i].log_std->to_json()},
                        {"loo_q2_mean", qm},
                        {"loo_q2_log_std", qg}};
  }
  std::size_t q = 0;
  for (std::size_t a = 0; a < outputs_.size(); ++a) {
    for (std::size_t b = a + 1; b < outputs_.size() && q < pair_emulators_.size(); ++b, ++q) {
      out["correlation " + outputs_[a] + " " + outputs_[b]] = {{"fisher_z", pair_emulators_[q]->to_json()},
                                                               {"loo_q2", pair_emulators_[q]->loo_q2()}};
    }
  }
  return out;
}

void BayesianRun::write_samples(const bayes::McmcResult& mcmc) const {
  std::ostringstream csv;
  csv.precision(17);
  for (const auto& p : parameters_) csv << p.pointer << ',';
  csv << "log_likelihood\n";
  for (const Eigen::Index r : thinned_rows(mcmc, 4000)) {
    for (std::size_t j = 0; j < parameters_.size(); ++j) {
      csv << parameters_[j].value(mcmc.draws(r, static_cast<Eigen::Index>(j))) << ',';
    }
    csv << mcmc.log_density(r) << '\n';
  }
  write_file_atomically(dir_ / "posterior.csv", csv.str());
}

void BayesianRun::warn_diagnostics(const json& summary) {
  for (const auto& [pointer, p] : summary["posterior"]["parameters"].items()) {
    const double rhat = p["rhat"].get<double>(), ess = p["ess"].get<double>();
    if (!(rhat <= 1.05) || !(ess >= 400.0)) {
      warn(pointer + ": the chains have not mixed (split-R-hat " + p["rhat"].dump() + ", ESS " +
           p["ess"].dump() + "): raise /bayesian/mcmc/steps");
    }
  }
  for (const auto& [output, e] : summary["emulators"].items()) {
    for (const char* which : {"loo_q2_mean", "loo_q2_log_std", "loo_q2"}) {
      if (e.contains(which) && !(e[which].get<double>() >= 0.5)) {
        warn(output + ": the emulator's leave-one-out Q2 (" + std::string(which) + ") is " + e[which].dump() +
             ": it predicts little beyond the design's noise; more design points or more realizations per "
             "point sharpen it");
      }
    }
  }
}

std::optional<bayes::McmcResult> BayesianRun::run_rounds(json& posterior) {
  std::optional<bayes::McmcResult> mcmc;
  const std::size_t rounds = spec_["design"]["rounds"].get<std::size_t>();
  for (std::size_t round = 0; round < rounds; ++round) {
    const auto design = round_design(round, mcmc ? &*mcmc : nullptr);
    std::fprintf(stderr, "rdea: Bayesian calibration round %zu: %zu design points\n", round, design.size());
    if (!run_round(round, design)) {
      interrupted_ = true;
      break;
    }
    fit_emulators();
    mcmc = sample_posterior();
    posterior = posterior_summary(*mcmc);
    rounds_.push_back(
        {{"round", round}, {"design_points", design.size()}, {"parameters", posterior["parameters"]}});
  }
  return mcmc;
}

json BayesianRun::data_summary() const {
  json data = json::object();
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const Moments m = moments_of(data_values_[i]);
    data[outputs_[i]] = {
        {"n", m.n}, {"mean", m.mean}, {"std", m.std}, {"family", lognormal_[i] ? "lognormal" : "normal"}};
  }
  return data;
}

BayesianResult BayesianRun::execute() {
  check_directory();
  fs::create_directories(dir_);
  write_file_atomically(dir_ / "bayesian_study.json", study_.resolved.dump(1) + '\n');
  json posterior;
  const std::optional<bayes::McmcResult> mcmc = run_rounds(posterior);
  json summary = {{"method",
                   "synthetic likelihood (normal over realizations) with Gaussian-process emulators of each "
                   "output's mean and log std, sampled by adaptive Metropolis"},
                  {"rdea_version", RDEA_VERSION_STRING},
                  {"design_points", points_.size()},
                  {"rounds", rounds_},
                  {"data", data_summary()}};
  if (mcmc && !interrupted_) {
    summary["posterior"] = posterior;
    summary["emulators"] = emulator_report();
    summary["predictive"] = predictive(*mcmc);
    write_samples(*mcmc);
    warn_diagnostics(summary);
    if (spec_["check"].get<bool>()) summary["check"] = check_run(posterior);
  }
  summary["status"] = interrupted_ ? "interrupted" : "finished";
  summary["warnings"] = warnings_;
  write_summary_json(dir_ / "bayesian.json", summary);
  BayesianResult result;
  result.dir = dir_;
  result.summary = summary;
  result.interrupted = interrupted_;
  return result;
}

}  // namespace

BayesianResult run_bayesian(const Study& study, const Registry& registry, const CalibrationOptions& options) {
  BayesianRun run(study, registry, options);
  return run.execute();
}

}  // namespace rdea::uq
