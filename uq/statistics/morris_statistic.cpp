#include "uq/statistics/morris_statistic.hpp"

#include <algorithm>
#include <cmath>

#include "uq/core/diagnostics.hpp"
#include "uq/statistics/descriptive.hpp"
#include "uq/statistics/design_check.hpp"
#include "uq/core/stream.hpp"

namespace rdea::uq {

using nlohmann::json;

ComponentInfo MorrisStatistic::info() {
  ComponentInfo info(Kind::statistic, "morris",
                     "Morris screening: elementary effects' mu, mu* and sigma per input, ranked by mu*; needs the morris sampler.");
  info.params.add("bootstrap", ParamType::integer).at_least(0).at_most(100000).with_default(1000)
      .with_doc("Resamples of each input's elementary effects for the interval of mu* (0: none).");
  info.params.add("level", ParamType::number).with_unit("1").above(0).below(1).with_default(0.95)
      .with_doc("Confidence level of the interval of mu*.");
  info.params.add("seed", ParamType::integer).at_least(0).with_default(1).with_doc("Seed of the bootstrap.");
  info.params.check([](const json&, const std::string& path, const ResolveContext& study, Diagnostics& d) {
    require_design_sampler(study, path, "morris", "morris", "its trajectories", d);
  });
  return info;
}

json MorrisStatistic::compute(std::span<const double>) const {
  return {{"morris", {{"error", "needs the samples in design order"}}}};
}

json MorrisStatistic::compute_samples(std::span<const double> y) const {
  const std::size_t d = design_.dim(), r = design_.trajectories();
  if (y.size() != design_.size()) return {{"morris", {{"error", "the study's samples are not a complete morris design"}}}};
  std::vector<std::vector<double>> effects(d);
  std::size_t dropped = 0;
  for (std::size_t t = 0; t < r; ++t) {
    for (std::size_t j = 0; j < d; ++j) {
      const double before = y[t * (d + 1) + j], after = y[t * (d + 1) + j + 1];
      if (std::isnan(before) || std::isnan(after)) {
        ++dropped;
        continue;
      }
      const MorrisDesign::Step s = design_.step(t, j);
      effects[s.input].push_back((after - before) / s.step);
    }
  }
  json inputs = json::object();
  std::vector<std::pair<double, std::string>> ranking;
  Stream stream(seed_, 0, StreamPurpose::model);
  for (std::size_t i = 0; i < d; ++i) {
    const std::vector<double>& e = effects[i];
    const double n = static_cast<double>(e.size());
    json entry = {{"n", e.size()}};
    if (e.empty()) {
      entry["error"] = "no elementary effect (every step of this input next to a failed sample)";
      inputs[parameters_[i]] = entry;
      continue;
    }
    double mu = 0.0, mu_star = 0.0;
    for (const double v : e) {
      mu += v / n;
      mu_star += std::abs(v) / n;
    }
    double ss = 0.0;
    for (const double v : e) ss += (v - mu) * (v - mu);
    entry["mu"] = mu;
    entry["mu_star"] = mu_star;
    entry["sigma"] = e.size() > 1 ? json(std::sqrt(ss / (n - 1))) : json(nullptr);
    if (bootstrap_ > 0 && e.size() > 1) {
      std::vector<double> reps(bootstrap_);
      for (double& rep : reps) {
        double s = 0.0;
        for (std::size_t k = 0; k < e.size(); ++k) s += std::abs(e[static_cast<std::size_t>(stream.uniform() * n)]);
        rep = s / n;
      }
      std::sort(reps.begin(), reps.end());
      entry["mu_star_ci"] = {quantile_sorted(reps, (1 - level_) / 2), quantile_sorted(reps, 1 - (1 - level_) / 2)};
    }
    inputs[parameters_[i]] = entry;
    ranking.emplace_back(-mu_star, parameters_[i]);
  }
  std::sort(ranking.begin(), ranking.end());
  json order = json::array();
  for (const auto& [neg, name] : ranking) order.push_back(name);
  return {{"morris",
           {{"trajectories", r}, {"delta", design_.delta()}, {"effects_dropped", dropped}, {"level", level_},
            {"inputs", inputs}, {"ranking", order}}}};
}

}  // namespace rdea::uq
