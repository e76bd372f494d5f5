// run_reliability: the batches as whole studies (germs.json, journal, resume), the three methods'
// summaries, and the files behind the figures (samples.csv, failure_field.csv).
#include <gsl/gsl_cdf.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "uq/store/journal.hpp"
#include "uq/reliability/form.hpp"
#include "uq/reliability/reliability.hpp"
#include "uq/reliability/subset_simulation.hpp"
#include "uq/run/resume_check.hpp"
#include "uq/run/runner.hpp"
#include "uq/store/safe_file.hpp"

namespace rdea::uq {

using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json germs_to_json(const std::vector<Germ>& germs) {
  json a = json::array();
  for (const Germ& g : germs) {
    json terms = json::array();
    for (const GermTerm& t : g.terms) terms.push_back({t.base, t.weight});
    a.push_back({{"terms", terms}, {"shift", g.shift}});
  }
  return a;
}

/// Runs batches of germs as whole studies in DIR/<name>, returning g = ±(output − threshold).
class BatchRunner {
 public:
  BatchRunner(const Study& study, const RunOptions& options) : study_(study), options_(options) {
    const json& r = study.resolved["reliability"];
    base_ = study.resolved;
    base_.erase("reliability");
    base_["output"]["figures"] = false;
    dir_ = study.resolved["output"]["dir"].get<std::string>();
    threshold_ = r["threshold"].get<double>();
    below_ = r["failure"].get<std::string>() == "below";
    const auto names = study.model->scalar_names();
    output_ = static_cast<std::size_t>(std::find(names.begin(), names.end(), r["output"].get<std::string>()) - names.begin());
  }

  /// g at each germ (NaN: that sample failed); nullopt when the run was stopped.
  std::optional<std::vector<double>> operator()(const std::vector<Germ>& germs, const std::string& name) {
    const fs::path dir = dir_ / name;
    json doc = base_;
    doc["output"]["dir"] = dir.string();
    doc["sampler"]["samples"] = germs.size();
    doc["name"] = base_["name"].get<std::string>() + "/" + name;
    Study batch = build_study(doc, *study_.registry);
    batch.germs = std::make_shared<const std::vector<Germ>>(germs);
    claim_germs(dir, germs);
    RunOptions o = options_;
    o.resume = fs::exists(dir / "journal.jsonl");
    const RunResult rr = run_study(batch, o);
    if (rr.aborted) {
      throw std::runtime_error("reliability batch " + name + " was stopped by failure_policy 'abort' after a failed sample (" +
                               dir.string() + "); fix the cause, then rdea run --resume");
    }
    if (rr.interrupted) return std::nullopt;
    ++batches_;
    std::vector<double> g(germs.size(), kNaN);
    for (const SampleRecord& rec : Journal::read(dir / "journal.jsonl").records) {
      if (rec.index >= g.size() || rec.status != SampleStatus::done) continue;
      model_s_ += rec.wall_s;
      const double v = rec.scalars.at(output_);
      g[rec.index] = below_ ? v - threshold_ : threshold_ - v;
    }
    return g;
  }

  [[nodiscard]] double value_of(double g) const { return below_ ? threshold_ + g : threshold_ - g; }
  [[nodiscard]] std::size_t batches() const { return batches_; }
  [[nodiscard]] double model_s() const { return model_s_; }
  [[nodiscard]] const fs::path& dir() const { return dir_; }

 private:
  /// A batch directory belongs to one set of germs: a resumed run whose settings changed would
  /// otherwise take another run's samples as its own.
  static void claim_germs(const fs::path& dir, const std::vector<Germ>& germs) {
    const fs::path file = dir / "germs.json";
    const json now = germs_to_json(germs);
    if (fs::exists(file)) {
      std::ifstream in(file);
      json before;
      try {
        before = json::parse(in);
      } catch (const json::exception&) {
        before = nullptr;
      }
      if (before != now) {
        throw OutputDirError("cannot resume: the germs of '" + dir.string() + "' differ from this run's (the study or "
                             "its /reliability settings changed); choose another --out");
      }
      return;
    }
    fs::create_directories(dir);
    write_file_atomically(file, now.dump() + "\n");
  }

  const Study& study_;
  RunOptions options_;
  json base_;
  fs::path dir_;
  double threshold_ = 0.0;
  bool below_ = true;
  std::size_t output_ = 0, batches_ = 0;
  double model_s_ = 0.0;
};

std::string batch_name(std::size_t level, std::size_t step) {
  char buf[48];
  if (step == 0) {
    std::snprintf(buf, sizeof buf, "level_%zu", level);
  } else {
    std::snprintf(buf, sizeof buf, "level_%zu/step_%02zu", level, step);
  }
  return buf;
}

/// The study without /reliability, one sample, its sampler and fields prepared.
Study prepared_plain(const Study& study) {
  json doc = study.resolved;
  doc.erase("reliability");
  doc["sampler"]["samples"] = 1;
  Study s = build_study(doc, *study.registry);
  prepare_study(s);
  return s;
}

/// The coordinates FORM and importance sampling move in: the parameters' standard-normal
/// coordinates, then each field's normals in the order its generator draws them.
class GermSpace {
 public:
  explicit GermSpace(const Study& study) : prepared_(prepared_plain(study)) {
    if (!prepared_.fields.empty()) sizes_ = prepared_.fields.germ_sizes();
    dim_ = prepared_.parameters.size();
    for (std::size_t n : sizes_) dim_ += n;
  }
  [[nodiscard]] std::size_t dim() const { return dim_; }
  [[nodiscard]] std::size_t parameters() const { return prepared_.parameters.size(); }
  /// The germ at u (plus the plain germs `terms`).
  [[nodiscard]] Germ at(const std::vector<double>& u, std::vector<GermTerm> terms = {}) const {
    Germ g;
    g.terms = std::move(terms);
    const std::size_t np = parameters();
    g.shift.assign(u.begin(), u.begin() + static_cast<std::ptrdiff_t>(np));
    std::size_t at = np;
    for (std::size_t n : sizes_) {
      g.field_shift.emplace_back(u.begin() + static_cast<std::ptrdiff_t>(at), u.begin() + static_cast<std::ptrdiff_t>(at + n));
      at += n;
    }
    return g;
  }
  /// ξ(base), the germ of plain sample `base`, in these coordinates.
  [[nodiscard]] std::vector<double> plain(std::uint64_t base) const {
    std::vector<double> u = germ_coordinates(prepared_, Germ::plain(base));
    if (!sizes_.empty()) {
      for (const auto& f : prepared_.fields.germ_normals(prepared_.seed, base, sizes_)) u.insert(u.end(), f.begin(), f.end());
    }
    return u;
  }
  /// Each field's share Σ α_i² of the importance factors over its coordinates.
  [[nodiscard]] json field_shares(const std::vector<double>& alpha) const {
    json shares = json::object();
    const auto names = prepared_.fields.names();
    std::size_t at = parameters();
    for (std::size_t k = 0; k < sizes_.size(); ++k) {
      double sum = 0;
      for (std::size_t i = 0; i < sizes_[k]; ++i) sum += alpha[at + i] * alpha[at + i];
      shares[names[k]] = sum;
      at += sizes_[k];
    }
    return shares;
  }

 private:
  Study prepared_;
  std::vector<std::size_t> sizes_;
  std::size_t dim_ = 0;
};

/// A germ of more coordinates than /reliability/max_dimension is refused before any run.
void check_dimension(const Study& study, const GermSpace& space, const char* what) {
  const std::size_t max = study.resolved["reliability"]["max_dimension"].get<std::size_t>();
  if (space.dim() > max) {
    throw InputError("/reliability/method", std::string(what) + " would move in " + std::to_string(space.dim()) +
                                                " germ coordinates (parameters and every normal the fields draw), above "
                                                "/reliability/max_dimension = " + std::to_string(max) +
                                                ": each gradient costs that many realizations plus one; use 'subset'");
  }
}

/// samples.csv: every population's samples (level, g, output value and the parameters' germ coordinates).
void write_samples(const Study& study, const BatchRunner& runner, const SubsetResult& r) {
  std::ostringstream out;
  out.precision(10);
  out << "level,g,value";
  for (const auto& name : study.parameter_names) out << ",z_" << name;
  out << "\n";
  for (std::size_t l = 0; l < r.levels.size(); ++l) {
    for (std::size_t i = 0; i < r.levels[l].g.size(); ++i) {
      out << l << "," << r.levels[l].g[i] << "," << runner.value_of(r.levels[l].g[i]);
      if (!study.parameters.empty()) {
        for (double z : germ_coordinates(study, r.levels[l].germs[i])) out << "," << z;
      }
      out << "\n";
    }
  }
  write_file_atomically(runner.dir() / "samples.csv", out.str());
}

/// failure_field.csv: each field at the failed sample with the lowest g, and at the mean of the
/// failed samples' germs (where the failures' weak zones lie), at the model's points.
void write_failure_field(const Study& study, const BatchRunner& runner, const SubsetResult& r) {
  if (study.fields.empty() || r.failure_germs.empty()) return;
  const Study s = prepared_plain(study);
  const std::size_t worst = static_cast<std::size_t>(std::min_element(r.failure_g.begin(), r.failure_g.end()) - r.failure_g.begin());
  Germ mean;  // Σ over failures of germ / n: the failures' mean germ
  const double w = 1.0 / static_cast<double>(r.failure_germs.size());
  for (const Germ& g : r.failure_germs) {
    for (const GermTerm& t : g.terms) mean.terms.push_back({t.base, w * t.weight});
  }
  FieldValues at_worst, at_mean;
  FieldReport report;
  s.fields.realize_germ(s.seed, r.failure_germs[worst], at_worst, report);
  s.fields.realize_germ(s.seed, mean, at_mean, report);
  const auto points = s.model->field_points();
  std::ostringstream out;
  out.precision(8);
  out << "x,y,z";
  for (const auto& n : at_worst.names) out << "," << n << "_lowest_g," << n << "_mean_failure";
  out << "\n";
  for (std::size_t p = 0; p < points.size() && p < at_worst.values.front().size(); ++p) {
    out << points[p][0] << "," << points[p][1] << "," << points[p][2];
    for (std::size_t k = 0; k < at_worst.names.size(); ++k) out << "," << at_worst.values[k][p] << "," << at_mean.values[k][p];
    out << "\n";
  }
  write_file_atomically(runner.dir() / "failure_field.csv", out.str());
}

json run_subset(const Study& study, BatchRunner& runner, bool& interrupted) {
  const json& c = study.resolved["reliability"];
  SubsetOptions o;
  o.samples_per_level = c["samples_per_level"].get<std::size_t>();
  o.p0 = c["p0"].get<double>();
  o.max_levels = c["max_levels"].get<std::size_t>();
  o.target_acceptance = c["target_acceptance"].get<double>();
  o.initial_spread = c["initial_spread"].get<double>();
  o.level = c["level"].get<double>();
  const SubsetResult r = subset_simulation(o, [&](const std::vector<Germ>& germs, std::size_t level, std::size_t step) {
    return runner(germs, batch_name(level, step));
  });
  interrupted = r.interrupted;
  if (interrupted) return json::object();
  json levels = json::array();
  for (const auto& l : r.levels) {
    levels.push_back({{"g_threshold", l.threshold}, {"threshold", runner.value_of(l.threshold)},
                      {"probability", l.probability}, {"samples", l.samples}, {"hits", l.hits}, {"failed", l.failed},
                      {"acceptance", number_or_null(l.acceptance)}, {"spread", number_or_null(l.spread)},
                      {"gamma", l.gamma}, {"cov", number_or_null(l.cov)}});
  }
  write_samples(study, runner, r);
  write_failure_field(study, runner, r);
  const double plain = r.probability > 0 ? (1.0 - r.probability) / (r.probability * r.cov * r.cov) : kNaN;
  return {{"probability", r.probability}, {"cov", number_or_null(r.cov)}, {"cov_correlated", number_or_null(r.cov_correlated)},
          {"interval", {r.lower, r.upper}}, {"reached", r.reached}, {"evaluations", r.evaluations},
          {"failed_evaluations", r.failed_evaluations}, {"levels", levels}, {"failures", r.failure_g.size()},
          {"plain_mc_equivalent", number_or_null(plain)},
          {"beta_equivalent", r.probability > 0 ? json(-gsl_cdf_ugaussian_Pinv(r.probability)) : json(nullptr)}};
}

FormOptions form_options(const json& c, bool sorm) {
  FormOptions o;
  o.gradient_step = c["gradient_step"].get<double>();
  o.hessian_step = c["hessian_step"].get<double>();
  o.max_iterations = c["max_iterations"].get<std::size_t>();
  o.tolerance = c["tolerance"].get<double>();
  o.sorm = sorm;
  return o;
}

/// FORM (and SORM) through the batch runner: each point a study sample with the germ's shifts.
FormResult run_form_search(const Study& study, const GermSpace& space, BatchRunner& runner, bool sorm) {
  check_dimension(study, space, sorm ? "SORM" : "FORM");
  const PointBatchEvaluator evaluate = [&](const std::vector<std::vector<double>>& points, const std::string& label) {
    std::vector<Germ> germs;
    germs.reserve(points.size());
    for (const auto& p : points) germs.push_back(space.at(p));
    return runner(germs, label);
  };
  return form(space.dim(), form_options(study.resolved["reliability"], sorm), evaluate);
}

json form_json(const Study& study, const GermSpace& space, const FormResult& f) {
  json values = json::object(), importance = json::object();
  for (std::size_t j = 0; j < space.parameters(); ++j) {
    values[study.parameter_names[j]] = from_standard_normal(*study.parameters[j], f.design_point[j]);
    importance[study.parameter_names[j]] = f.alpha[j] * f.alpha[j];
  }
  json j = {{"beta", f.beta}, {"probability", f.probability}, {"design_point", f.design_point},
            {"design_values", values}, {"alpha", f.alpha}, {"importance_factors", importance},
            {"field_importance", space.field_shares(f.alpha)},
            {"iterations", f.iterations}, {"evaluations", f.evaluations}, {"converged", f.converged}};
  if (!f.curvatures.empty() || !f.sorm_note.empty()) {
    j["sorm"] = {{"curvatures", f.curvatures}, {"breitung", number_or_null(f.breitung)},
                 {"hohenbichler_rackwitz", number_or_null(f.hohenbichler)}, {"note", f.sorm_note}};
  }
  return j;
}

json run_form(const Study& study, BatchRunner& runner, bool sorm, bool& interrupted) {
  const GermSpace space(study);
  const FormResult f = run_form_search(study, space, runner, sorm);
  interrupted = f.interrupted;
  if (interrupted) return json::object();
  if (!f.converged) {
    std::fprintf(stderr, "rdea: warning: FORM did not converge in %zu iterations; its design point is the last iterate\n",
                 f.iterations);
  }
  json j = form_json(study, space, f);
  if (sorm && j.contains("sorm")) j["probability_sorm"] = j["sorm"]["hohenbichler_rackwitz"];
  return j;
}

json run_importance(const Study& study, BatchRunner& runner, bool& interrupted) {
  const json& c = study.resolved["reliability"];
  const GermSpace space(study);
  std::vector<double> center;
  json found = nullptr;
  std::size_t evaluations = 0;
  if (c["design_point"].is_null()) {
    const FormResult f = run_form_search(study, space, runner, false);
    if ((interrupted = f.interrupted)) return json::object();
    center = f.design_point;
    found = form_json(study, space, f);
    evaluations += f.evaluations;
  } else {
    center = c["design_point"].get<std::vector<double>>();
    if (center.size() != space.dim()) {
      throw InputError("/reliability/design_point", "has " + std::to_string(center.size()) + " coordinates; the germ has " +
                                                        std::to_string(space.dim()) + " (parameters, then each field's normals)");
    }
  }
  const std::size_t n = c["samples"].get<std::size_t>();
  std::vector<Germ> germs;
  std::vector<std::vector<double>> xi;
  for (std::size_t b = 0; b < n; ++b) {
    germs.push_back(space.at(center, {{b, 1.0}}));
    xi.push_back(space.plain(b));
  }
  const auto g = runner(germs, "importance");
  if ((interrupted = !g)) return json::object();
  evaluations += n;
  const ImportanceResult r = importance_estimate(center, xi, *g, c["level"].get<double>());
  return {{"probability", r.probability}, {"cov", number_or_null(r.cov)}, {"interval", {r.lower, r.upper}},
          {"samples", r.samples}, {"hits", r.hits}, {"failed_evaluations", r.failed}, {"design_point", center},
          {"form", found}, {"evaluations", evaluations},
          {"plain_mc_equivalent", r.probability > 0 && std::isfinite(r.cov)
                                      ? json((1.0 - r.probability) / (r.probability * r.cov * r.cov)) : json(nullptr)}};
}

}  // namespace

ReliabilityResult run_reliability(const Study& study, const RunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  ReliabilityResult result;
  result.dir = study.resolved["output"]["dir"].get<std::string>();
  if (!options.resume && fs::exists(result.dir) && !fs::is_empty(result.dir)) {
    throw OutputDirError("'" + result.dir.string() +
                         "' already holds a study; pass --resume to continue it, or choose another --out");
  }
  fs::create_directories(result.dir);
  const json& c = study.resolved["reliability"];
  const std::string method = c["method"].get<std::string>();
  BatchRunner runner(study, options);
  json body;
  if (method == "subset") {
    body = run_subset(study, runner, result.interrupted);
  } else if (method == "importance") {
    body = run_importance(study, runner, result.interrupted);
  } else {
    body = run_form(study, runner, method == "sorm", result.interrupted);
  }
  if (result.interrupted) return result;
  std::string unit;
  for (const auto& o : study.model->outputs()) {
    if (o.name == c["output"].get<std::string>()) unit = o.unit;
  }
  json s = {{"study", study.name}, {"kind", "reliability"}, {"method", method}, {"output", c["output"]}, {"unit", unit},
            {"failure", c["failure"]}, {"threshold", c["threshold"]}, {"level", c["level"]}};
  s.update(body);
  s["batches"] = runner.batches();
  s["model_s"] = runner.model_s();
  s["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_file_atomically(result.dir / "reliability.json", s.dump(2) + "\n");
  result.summary = std::move(s);
  return result;
}

}  // namespace rdea::uq
