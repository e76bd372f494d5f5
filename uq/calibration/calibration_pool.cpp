#include "uq/calibration/calibration_pool.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <gsl/gsl_cdf.h>

#include "uq/calibration/calibration_envelope.hpp"

namespace rdea::uq {

using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double number_or(const json& entry, const char* key, double fallback) {
  return entry.contains(key) && entry[key].is_number() ? entry[key].get<double>() : fallback;
}

/// Sample standard deviation of `v` (n − 1), NaN below two values.
double sample_std(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

void set_noise(json& entry, double se, double dof) {
  entry["noise_se"] = std::isfinite(se) ? json(se) : json(nullptr);
  entry["noise_dof"] = dof;
}

}  // namespace

json pool_outputs(const std::vector<json>& members) {
  std::map<std::string, std::vector<const json*>> by_name;
  for (const json& m : members) {
    for (auto it = m.begin(); it != m.end(); ++it) {
      if (it.value().is_object() && number_or(it.value(), "n", 0) > 0 && it.value().contains("mean") &&
          it.value()["mean"].is_number()) {
        by_name[it.key()].push_back(&it.value());
      }
    }
  }
  json out = json::object();
  for (const auto& [name, entries] : by_name) {
    double n = 0.0, sum = 0.0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
    std::vector<double> means;
    for (const json* e : entries) {
      const double ni = number_or(*e, "n", 0), mi = (*e)["mean"].get<double>();
      n += ni;
      sum += ni * mi;
      lo = std::min(lo, number_or(*e, "min", mi));
      hi = std::max(hi, number_or(*e, "max", mi));
      means.push_back(mi);
    }
    const double mean = sum / n;
    // Total sum of squares = within members (n_i − 1) s_i² + between them n_i (m_i − mean)².
    double ss = 0.0;
    for (const json* e : entries) {
      const double ni = number_or(*e, "n", 0), mi = (*e)["mean"].get<double>(), si = number_or(*e, "std", 0.0);
      ss += (ni - 1.0) * si * si + ni * (mi - mean) * (mi - mean);
    }
    const double std = n >= 2 ? std::sqrt(ss / (n - 1.0)) : kNaN;
    json entry = {{"mean", mean}, {"n", n}, {"min", lo}, {"max", hi}, {"members", means.size()}};
    entry["std"] = std::isfinite(std) ? json(std) : json(nullptr);
    entry["cov"] = std::isfinite(std) && mean != 0.0 ? json(std / std::abs(mean)) : json(nullptr);
    const double k = static_cast<double>(means.size());
    const double s_m = sample_std(means);  // NaN below two members
    set_noise(entry, s_m / std::sqrt(k), means.size() >= 2 ? k - 1.0 : 0.0);
    if (means.size() >= 2) {
      // Where the mean of one more member (a fresh packing with its realizations) falls: the
      // member means' t prediction interval, m̄ ± t₀.₉₇₅(K − 1) s_m √(1 + 1/K).
      double m = 0.0;
      for (double x : means) m += x / k;
      const double half = gsl_cdf_tdist_Pinv(0.975, k - 1.0) * s_m * std::sqrt(1.0 + 1.0 / k);
      entry["member_prediction_95"] = {m - half, m + half};
      entry["member_means"] = means;
    }
    out[name] = entry;
  }
  return out;
}

json with_sample_noise(json outputs) {
  for (auto it = outputs.begin(); it != outputs.end(); ++it) {
    json& e = it.value();
    if (!e.is_object()) continue;
    const double n = number_or(e, "n", 0), s = number_or(e, "std", kNaN);
    set_noise(e, n >= 2 && std::isfinite(s) ? s / std::sqrt(n) : kNaN, n >= 2 ? n - 1.0 : 0.0);
  }
  return outputs;
}

json pool_envelope(const std::vector<double>& sigma3, const std::vector<std::vector<double>>& peaks, std::string& why) {
  std::vector<double> average(sigma3.size(), 0.0);
  for (const auto& member : peaks) {
    for (std::size_t s = 0; s < sigma3.size(); ++s) average[s] += member[s] / static_cast<double>(peaks.size());
  }
  json out = envelope_outputs(sigma3, average, why);
  std::map<std::string, std::vector<double>> fits;  // per quantity, the members' own envelopes
  for (const auto& member : peaks) {
    std::string member_why;
    const json one = envelope_outputs(sigma3, member, member_why);
    for (auto it = one.begin(); it != one.end(); ++it) fits[it.key()].push_back(it.value()["mean"].get<double>());
  }
  for (auto it = out.begin(); it != out.end(); ++it) {
    const std::vector<double>& v = fits[it.key()];
    const double k = static_cast<double>(v.size());
    set_noise(it.value(), sample_std(v) / std::sqrt(k), v.size() >= 2 ? k - 1.0 : 0.0);
  }
  return out;
}

double equivalence_margin(double se, double dof) {
  if (!(dof >= 1.0) || !std::isfinite(se)) return kNaN;
  return gsl_cdf_tdist_Pinv(0.95, dof) * se;
}

bool equivalent(double miss, double room, double se, double dof) {
  const double margin = equivalence_margin(se, dof);
  return std::isfinite(margin) ? miss + margin <= room : miss <= room;
}

}  // namespace rdea::uq
