#include "uq/statistics/metamodel_statistic.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "uq/metamodels/gaussian_process.hpp"
#include "uq/metamodels/sparse_chaos.hpp"
#include "uq/core/stream.hpp"

namespace rdea::uq {

using json = nlohmann::json;

std::vector<MetamodelInput> metamodel_inputs(const ResolveContext& context, const Registry& registry,
                                             const std::string& path) {
  if (!context.parameters.is_object() || context.parameters.empty()) {
    throw InputError(path, "this statistic works over the study's /parameters (a metamodel's or an index's inputs), and it has none");
  }
  std::vector<MetamodelInput> inputs;
  for (const auto& [name, spec] : context.parameters.items()) {
    MetamodelInput in;
    in.name = name;
    in.distribution = registry.make_distribution(spec, pointer_append("/parameters", name), context);
    in.family = spec.value("type", "") == "uniform" ? PolyFamily::legendre : PolyFamily::hermite;
    inputs.push_back(std::move(in));
  }
  return inputs;
}

std::vector<std::string> MetamodelStatistic::variables() const {
  std::vector<std::string> v = outputs_;
  for (const auto& in : inputs_) v.push_back(in.name);
  return v;
}

json MetamodelStatistic::by_input(const std::vector<double>& v) const {
  json j = json::object();
  for (std::size_t k = 0; k < inputs_.size(); ++k) j[inputs_[k].name] = v[k];
  return j;
}

json MetamodelStatistic::by_pair(const std::vector<double>& v) const {
  json j = json::object();
  std::size_t k = 0;
  for (std::size_t a = 0; a < inputs_.size(); ++a) {
    for (std::size_t b = a + 1; b < inputs_.size(); ++b) j[inputs_[a].name + "," + inputs_[b].name] = v[k++];
  }
  return j;
}

json MetamodelStatistic::compute_variables(const std::vector<std::pair<std::string, std::vector<double>>>& columns) const {
  auto column = [&](const std::string& name) -> const std::vector<double>* {
    for (const auto& [n, v] : columns) {
      if (n == name) return &v;
    }
    return nullptr;
  };
  json out = json::object();
  const std::size_t d = inputs_.size();
  for (const auto& output : outputs_) {
    const auto* y = column(output);
    std::vector<const std::vector<double>*> x;
    for (const auto& in : inputs_) x.push_back(column(in.name));
    if (y == nullptr || std::find(x.begin(), x.end(), nullptr) != x.end()) {
      out[output] = {{"error", "variable not found"}};
      continue;
    }
    // The samples where every input and the output are known, inputs as u = F(x).
    std::vector<std::size_t> rows;
    for (std::size_t i = 0; i < y->size(); ++i) {
      bool ok = std::isfinite((*y)[i]);
      for (std::size_t j = 0; ok && j < d; ++j) ok = std::isfinite((*x[j])[i]);
      if (ok) rows.push_back(i);
    }
    Eigen::MatrixXd u(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(d));
    Eigen::VectorXd v(static_cast<Eigen::Index>(rows.size()));
    for (std::size_t r = 0; r < rows.size(); ++r) {
      v(static_cast<Eigen::Index>(r)) = (*y)[rows[r]];
      for (std::size_t j = 0; j < d; ++j) {
        const double p = inputs_[j].distribution->cdf((*x[j])[rows[r]]);
        u(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(j)) = std::clamp(p, 1e-15, 1.0 - 1e-15);
      }
    }
    try {
      json block = fit(u, v);
      block["samples"] = rows.size();
      out[output] = std::move(block);
    } catch (const std::exception& e) {
      out[output] = {{"error", e.what()}, {"samples", rows.size()}};
    }
  }
  return out;
}

ComponentInfo PceStatistic::info() {
  ComponentInfo info(Kind::statistic, "pce",
                     "Polynomial chaos expansion of outputs over the parameters by least squares (hyperbolic truncation, " "degree by leave-one-out): Q2 and the Sobol' indices from its coefficients.");
  info.params.add("outputs", ParamType::string_list).with_min_items(1).with_doc(
      "The scalar outputs to expand.");
  info.params.add("max_degree", ParamType::integer).at_least(1).at_most(40).with_default(12).with_doc(
      "The highest total degree tried; the degree with the best leave-one-out Q2 among those with fewer terms "
      "than samples is kept.");
  info.params.add("q_norm", ParamType::number).with_unit("1").above(0).at_most(1).with_default(0.75).with_doc(
      "Hyperbolic truncation: multi-indices with (sum alpha_i^q)^(1/q) <= degree (1: total degree; smaller keeps "
      "fewer interactions).");
  info.params.add("method", ParamType::string).one_of({"least_squares", "lars"}).with_default("least_squares")
      .with_doc("'least_squares': every term of the truncation (fewer terms than samples); 'lars': a sparse subset by "
                "hybrid least-angle regression, chosen by the corrected leave-one-out error — the truncation may have "
                "more terms than samples (Blatman & Sudret 2011).");
  return info;
}

json PceStatistic::fit(const Eigen::MatrixXd& u, const Eigen::VectorXd& y) const {
  std::vector<PolyFamily> families;
  for (const auto& in : inputs_) families.push_back(in.family);
  Eigen::MatrixXd xi(u.rows(), u.cols());
  for (Eigen::Index j = 0; j < u.cols(); ++j) {
    for (Eigen::Index i = 0; i < u.rows(); ++i) {
      xi(i, j) = families[static_cast<std::size_t>(j)] == PolyFamily::legendre ? 2.0 * u(i, j) - 1.0
                                                                                : gsl_cdf_ugaussian_Pinv(u(i, j));
    }
  }
  const PceFit f = sparse_ ? fit_pce_lars(xi, y, families, max_degree_, q_) : fit_pce_adaptive(xi, y, families, max_degree_, q_);
  json block = {{"degree", f.degree}, {"q_norm", f.q}, {"terms", f.indices.size()}, {"loo_q2", f.loo_q2}, {"r2", f.r2},
                {"mean", f.mean}, {"variance", f.variance}, {"first_order", by_input(f.first)},
                {"total_order", by_input(f.total)}, {"second_order", by_pair(f.second)}};
  if (sparse_) {
    block["method"] = "lars";
    block["candidates"] = f.candidates;
    block["corrected_loo_error"] = f.corrected_loo_error;
  }
  return block;
}

ComponentInfo KrigingStatistic::info() {
  ComponentInfo info(Kind::statistic, "kriging",
                     "Gaussian-process (universal kriging, Matern 5/2 ARD) metamodel of outputs over the parameters: " "leave-one-out Q2 and Sobol' indices by Monte Carlo on its mean.");
  info.params.add("outputs", ParamType::string_list).with_min_items(1).with_doc(
      "The scalar outputs to emulate.");
  info.params.add("sobol_samples", ParamType::integer).at_least(1000).at_most(10000000).with_default(20000)
      .with_doc("N of the pick-freeze estimators on the emulator's mean ((d + 2) N predictions, O(n d) each): their "
                "Monte Carlo error is about 1/sqrt(N).");
  info.params.add("restarts", ParamType::integer).at_least(1).at_most(100).with_default(8).with_doc(
      "Starts of the REML search of the hyperparameters.");
  return info;
}

json KrigingStatistic::fit(const Eigen::MatrixXd& u, const Eigen::VectorXd& y) const {
  bayes::GpOptions o;
  o.restarts = restarts_;
  o.seed = seed_;
  const bayes::GaussianProcess gp = bayes::GaussianProcess::fit(u, y, Eigen::VectorXd::Zero(y.size()), o);
  const auto d = u.cols();
  // Saltelli (2010) first-order and Jansen (1999) total estimators on the emulator's mean, over
  // independent uniform u (the inputs' own probabilities).
  const std::size_t n = sobol_samples_;
  Stream stream(seed_, 0, StreamPurpose::model);
  Eigen::MatrixXd a(static_cast<Eigen::Index>(n), d), b(static_cast<Eigen::Index>(n), d);
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < d; ++j) a(i, j) = stream.uniform();
    for (Eigen::Index j = 0; j < d; ++j) b(i, j) = stream.uniform();
  }
  Eigen::VectorXd fa(a.rows()), fb(a.rows());
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    fa(i) = gp.predict_mean(a.row(i).transpose());
    fb(i) = gp.predict_mean(b.row(i).transpose());
  }
  const double mean = 0.5 * (fa.mean() + fb.mean());
  const double var = 0.5 * ((fa.array() - mean).square().mean() + (fb.array() - mean).square().mean());
  std::vector<double> first(static_cast<std::size_t>(d)), total(static_cast<std::size_t>(d));
  for (Eigen::Index j = 0; j < d; ++j) {
    double s1 = 0.0, st = 0.0;
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      Eigen::VectorXd ab = a.row(i).transpose();
      ab(j) = b(i, j);
      const double fab = gp.predict_mean(ab);
      s1 += fb(i) * (fab - fa(i));
      st += (fa(i) - fab) * (fa(i) - fab);
    }
    first[static_cast<std::size_t>(j)] = var > 0 ? s1 / static_cast<double>(n) / var : 0.0;
    total[static_cast<std::size_t>(j)] = var > 0 ? 0.5 * st / static_cast<double>(n) / var : 0.0;
  }
  json block = {{"loo_q2", gp.loo_q2()}, {"mean", mean}, {"variance", var}, {"first_order", by_input(first)},
                {"total_order", by_input(total)}, {"sobol_samples", n}, {"gp", gp.to_json()}};
  return block;
}

}  // namespace rdea::uq
