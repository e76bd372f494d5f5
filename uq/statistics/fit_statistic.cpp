#include "uq/statistics/fit_statistic.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "uq/statistics/descriptive.hpp"
#include "uq/statistics/families.hpp"
#include "uq/core/stream.hpp"

namespace rdea::uq {

using nlohmann::json;

ComponentInfo FitStatistic::info() {
  ComponentInfo info(Kind::statistic, "fit",
                     "MLE fits (normal, lognormal, weibull, gamma, gumbel, beta, and the shifted weibull3, lognormal3, gamma3) with KS/AD bootstrap p-values, parameter intervals, AIC/AICc/BIC ranking.");
  info.params.add("families", ParamType::string_list)
      .with_min_items(1)
      .with_default(json::array({"normal", "lognormal", "weibull", "gamma", "gumbel"}))
      .with_doc("Families to fit: normal, lognormal, weibull, gamma, gumbel, beta (4 parameters unless beta_bounds), "
                "and the 3-parameter weibull3, lognormal3, gamma3 (the 2-parameter family of x - location, the "
                "location fitted below the data; refused where the likelihood has no interior maximum).");
  info.params.add("beta_bounds", ParamType::number_list)
      .with_unit("as the output")
      .optional()
      .with_doc("Known [lower, upper] of the Beta family (e.g. the material coefficient's bounds): fit only a and b.");
  info.params.add("bootstrap", ParamType::integer)
      .at_least(0)
      .at_most(100000)
      .with_default(200)
      .with_doc("Parametric bootstrap refits per family for p-values and parameter intervals (0: none).");
  info.params.add("level", ParamType::number).with_unit("1").above(0).below(1).with_default(0.95).with_doc(
      "Confidence level of the parameter intervals.");
  info.params.add("seed", ParamType::integer).at_least(0).with_default(1).with_doc(
      "Seed of the bootstrap draws (results are reproducible).");
  info.params.add("rank_by", ParamType::string).one_of({"aic", "aicc", "bic"}).with_default("aic")
      .with_doc("The criterion that picks 'best' (all three rankings are written): AIC 2k - 2 ln L; AICc, AIC + "
                "2k(k + 1)/(n - k - 1), for small samples (a 4-parameter family on 24 values pays 3.8 more); BIC "
                "k ln n - 2 ln L.");
  info.params.check([](const json& p, const std::string& path, const ResolveContext&, Diagnostics& d) {
    const auto& known = fit_families();
    for (std::size_t i = 0; i < p.at("families").size(); ++i) {
      const std::string f = p.at("families")[i].get<std::string>();
      if (std::find(known.begin(), known.end(), f) == known.end()) {
        d.error(pointer_append(pointer_append(path, "families"), i),
                "unknown family '" + f + "'" + did_you_mean(f, known) + "; known: " + join(known));
      }
    }
    const auto& b = p.at("beta_bounds");
    if (!b.is_null() && (b.size() != 2 || !(b[1].get<double>() > b[0].get<double>()))) {
      d.error(pointer_append(path, "beta_bounds"), "must be [lower, upper] with upper > lower");
    }
  });
  return info;
}

json FitStatistic::compute(std::span<const double> values) const {
  json families = json::object();
  std::map<std::string, std::vector<std::pair<double, std::string>>> ranking;
  const double n = static_cast<double>(values.size());
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t fi = 0; fi < families_.size(); ++fi) {
    const std::string& name = families_[fi];
    std::string why;
    const auto fitted = fit_family(name, values, beta_bounds_, why);
    if (!fitted) {
      families[name] = {{"error", why}};
      continue;
    }
    json entry;
    entry["parameters"] = fitted->parameters();
    const double loglik = fitted->log_likelihood(values);
    const double k = static_cast<double>(fitted->parameter_count());
    entry["log_likelihood"] = loglik;
    entry["aic"] = 2 * k - 2 * loglik;
    // AICc needs n > k + 1 (else null, and the family is not ranked by it).
    entry["aicc"] = n > k + 1 ? json(2 * k - 2 * loglik + 2 * k * (k + 1) / (n - k - 1)) : json(nullptr);
    entry["bic"] = k * std::log(n) - 2 * loglik;
    const double ks = ks_statistic(sorted, *fitted);
    const double ad = ad_statistic(sorted, *fitted);
    entry["ks"] = {{"statistic", ks}};
    entry["ad"] = {{"statistic", ad}};
    if (bootstrap_ > 0) bootstrap_into(entry, *fitted, fi, values, ks, ad);
    for (const char* criterion : {"aic", "aicc", "bic"}) {
      if (entry[criterion].is_number()) ranking[criterion].emplace_back(entry[criterion].get<double>(), name);
    }
    families[name] = entry;
  }
  json out = {{"families", families}, {"rank_by", rank_by_}};
  for (const char* criterion : {"aic", "aicc", "bic"}) {
    auto& r = ranking[criterion];
    std::sort(r.begin(), r.end());
    json order = json::array();
    for (const auto& entry : r) order.push_back(entry.second);
    out[std::string("ranking_") + criterion] = order;
  }
  const auto& chosen = ranking[rank_by_];
  out["best"] = chosen.empty() ? json(nullptr) : json(chosen.front().second);
  return {{"fit", out}};
}

void FitStatistic::bootstrap_into(json& entry, const FittedFamily& fitted, std::size_t fi,
                                  std::span<const double> values, double ks, double ad) const {
  const std::string& name = families_[fi];
  std::size_t ks_exceed = 0, ad_exceed = 0, failed = 0;
  std::map<std::string, std::vector<double>> draws;
  std::vector<double> sample(values.size());
  for (std::size_t b = 0; b < bootstrap_; ++b) {
    // Stream per (family, replicate): reproducible and independent of the other families.
    Stream stream(seed_, fi * 1000003 + b, StreamPurpose::model);
    for (double& v : sample) v = fitted.quantile(stream.uniform());
    std::string refit_why;
    const auto refit = fit_family(name, sample, beta_bounds_, refit_why);
    if (!refit) {
      ++failed;
      continue;
    }
    std::sort(sample.begin(), sample.end());
    if (ks_statistic(sample, *refit) >= ks) ++ks_exceed;
    if (ad_statistic(sample, *refit) >= ad) ++ad_exceed;
    const json parameters = refit->parameters();  // kept alive: items() refers into it
    for (const auto& [key, value] : parameters.items()) {
      if (value.is_number()) draws[key].push_back(value.get<double>());
    }
  }
  const double used = static_cast<double>(bootstrap_ - failed);
  entry["ks"]["p_value"] = used > 0 ? json((1.0 + static_cast<double>(ks_exceed)) / (used + 1.0)) : json(nullptr);
  entry["ad"]["p_value"] = used > 0 ? json((1.0 + static_cast<double>(ad_exceed)) / (used + 1.0)) : json(nullptr);
  entry["bootstrap"] = {{"replicates", bootstrap_}, {"failed_refits", failed}};
  json ci = {{"level", level_}};
  for (auto& [key, d] : draws) {
    std::sort(d.begin(), d.end());
    ci[key] = {quantile_sorted(d, (1 - level_) / 2), quantile_sorted(d, 1 - (1 - level_) / 2)};
  }
  entry["parameter_ci"] = ci;
}

}  // namespace rdea::uq
