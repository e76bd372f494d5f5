#include "uq/statistics/strength_envelope.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include <gsl/gsl_cdf.h>

#include "uq/statistics/descriptive.hpp"
#include "uq/core/diagnostics.hpp"

namespace rdea::uq {

using nlohmann::json;

MohrCoulombFit fit_mohr_coulomb(std::span<const double> sigma3, std::span<const double> sigma1) {
  const auto n = static_cast<double>(sigma3.size());
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < sigma3.size(); ++k) {
    mx += sigma3[k] / n;
    my += sigma1[k] / n;
  }
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t k = 0; k < sigma3.size(); ++k) {
    sxx += (sigma3[k] - mx) * (sigma3[k] - mx);
    sxy += (sigma3[k] - mx) * (sigma1[k] - my);
    syy += (sigma1[k] - my) * (sigma1[k] - my);
  }
  if (sigma3.size() < 2 || !(sxx > 0)) {
    throw std::invalid_argument("a Mohr-Coulomb envelope needs peaks at two or more different confining stresses");
  }
  MohrCoulombFit f;
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  f.r2 = syy > 0 ? sxy * sxy / (sxx * syy) : 1.0;
  // Peaks that rise exactly as σ₃ (φ = 0) give a slope 1 up to rounding.
  if (f.slope < 1.0 && f.slope > 1.0 - 1e-9) f.slope = 1.0;
  if (!(f.slope >= 1.0)) {
    throw std::invalid_argument("the peaks rise by " + uq::format_g(f.slope) +
                                " per unit of confining stress, less than 1: no Mohr-Coulomb friction angle >= 0");
  }
  const double s = (f.slope - 1.0) / (f.slope + 1.0);
  f.friction_angle = std::asin(s) * 180.0 / std::numbers::pi;
  f.cohesion = f.intercept / (2.0 * std::sqrt(f.slope));
  return f;
}

HoekBrownFit fit_hoek_brown(std::span<const double> sigma3, std::span<const double> sigma1,
                            std::optional<double> sigma_ci) {
  HoekBrownFit f;
  if (sigma_ci) {
    if (!(*sigma_ci > 0)) throw std::invalid_argument("Hoek-Brown: the UCS must be positive");
    double num = 0, den = 0;
    for (std::size_t k = 0; k < sigma3.size(); ++k) {
      if (!(sigma3[k] > 0)) continue;
      const double y = (sigma1[k] - sigma3[k]) * (sigma1[k] - sigma3[k]);
      num += sigma3[k] * (y - *sigma_ci * *sigma_ci);
      den += sigma3[k] * sigma3[k];
    }
    if (!(den > 0)) throw std::invalid_argument("Hoek-Brown: m_i needs a peak at a confining stress > 0");
    f.sigma_ci = *sigma_ci;
    f.mi = num / (den * *sigma_ci);
    return f;
  }
  std::vector<double> y(sigma3.size());
  for (std::size_t k = 0; k < sigma3.size(); ++k) y[k] = (sigma1[k] - sigma3[k]) * (sigma1[k] - sigma3[k]);
  const MohrCoulombFit line = [&] {  // the same least squares, without the slope's bound
    const auto n = static_cast<double>(sigma3.size());
    double mx = 0, my = 0, sxx = 0, sxy = 0;
    for (std::size_t k = 0; k < sigma3.size(); ++k) {
      mx += sigma3[k] / n;
      my += y[k] / n;
    }
    for (std::size_t k = 0; k < sigma3.size(); ++k) {
      sxx += (sigma3[k] - mx) * (sigma3[k] - mx);
      sxy += (sigma3[k] - mx) * (y[k] - my);
    }
    if (sigma3.size() < 2 || !(sxx > 0)) {
      throw std::invalid_argument("a Hoek-Brown envelope needs peaks at two or more different confining stresses");
    }
    MohrCoulombFit l;
    l.slope = sxy / sxx;
    l.intercept = my - l.slope * mx;
    return l;
  }();
  if (!(line.intercept > 0)) throw std::invalid_argument("Hoek-Brown: the fitted sigma_ci^2 is not positive");
  f.sigma_ci = std::sqrt(line.intercept);
  f.mi = line.slope / f.sigma_ci;
  return f;
}

namespace {

struct Envelope {
  MohrCoulombFit mc;
  HoekBrownFit hb;
};

Envelope fit_both(const std::vector<double>& sigma3, const std::vector<double>& sigma1) {
  std::optional<double> ucs;
  for (std::size_t k = 0; k < sigma3.size(); ++k) {
    if (sigma3[k] == 0.0) ucs = sigma1[k];
  }
  return {fit_mohr_coulomb(sigma3, sigma1), fit_hoek_brown(sigma3, sigma1, ucs)};
}

std::vector<double> values(const std::vector<Envelope>& fits, double (*get)(const Envelope&)) {
  std::vector<double> v;
  v.reserve(fits.size());
  for (const Envelope& e : fits) v.push_back(get(e));
  return v;
}

constexpr std::pair<const char*, double (*)(const Envelope&)> kTerms[] = {
    {"cohesion", [](const Envelope& e) { return e.mc.cohesion; }},
    {"friction_angle", [](const Envelope& e) { return e.mc.friction_angle; }},
    {"mc_intercept", [](const Envelope& e) { return e.mc.intercept; }},
    {"mc_r2", [](const Envelope& e) { return e.mc.r2; }},
    {"hb_mi", [](const Envelope& e) { return e.hb.mi; }},
    {"hb_sigma_ci", [](const Envelope& e) { return e.hb.sigma_ci; }},
};

}  // namespace

json strength_envelope(const std::vector<double>& sigma3, const std::vector<std::vector<double>>& peaks, double level,
                       std::size_t resamples, std::uint64_t seed) {
  const std::size_t points = sigma3.size();
  std::size_t samples = points > 0 ? peaks[0].size() : 0;
  for (const auto& p : peaks) samples = std::min(samples, p.size());  // the samples every point has
  std::vector<std::size_t> complete;
  for (std::size_t i = 0; i < samples; ++i) {
    bool all = true;
    for (std::size_t k = 0; k < points && all; ++k) all = std::isfinite(peaks[k][i]);
    if (all) complete.push_back(i);
  }
  json out = {{"sigma3", sigma3}, {"realizations", complete.size()}, {"level", level}};
  const auto peaks_of = [&](std::size_t i) {
    std::vector<double> s1(points);
    for (std::size_t k = 0; k < points; ++k) s1[k] = peaks[k][i];
    return s1;
  };
  // Per realization (one whose fit is impossible, e.g. a slope below 1, is counted and left out).
  std::vector<Envelope> fits;
  json rejected = json::array();
  for (const std::size_t i : complete) {
    try {
      fits.push_back(fit_both(sigma3, peaks_of(i)));
    } catch (const std::invalid_argument& e) {
      rejected.push_back({{"sample", i}, {"reason", e.what()}});
    }
  }
  const double z = gsl_cdf_ugaussian_Pinv(0.5 + 0.5 * level);
  json per = json::object();
  for (const auto& [name, get] : kTerms) {
    const std::vector<double> v = values(fits, get);
    json d = describe(v, {5, 50, 95});
    if (v.size() >= 2 && d["std"].is_number()) {
      const double half = z * d["std"].get<double>() / std::sqrt(static_cast<double>(v.size()));
      d["mean_interval"] = {d["mean"].get<double>() - half, d["mean"].get<double>() + half};
    }
    d["values"] = v;
    per[name] = d;
  }
  out["per_realization"] = per;
  out["rejected"] = rejected;
  if (complete.empty()) return out;
  // The envelope of the mean peaks, with percentile-bootstrap intervals over the realizations.
  const auto mean_fit = [&](const std::vector<std::size_t>& draw) {
    std::vector<double> mean(points, 0.0);
    for (const std::size_t i : draw) {
      for (std::size_t k = 0; k < points; ++k) mean[k] += peaks[k][i] / static_cast<double>(draw.size());
    }
    return std::pair{mean, fit_both(sigma3, mean)};
  };
  json mean = json::object();
  try {
    const auto [mean_peaks, fit] = mean_fit(complete);
    mean["peaks"] = mean_peaks;
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<std::size_t> pick(0, complete.size() - 1);
    std::vector<Envelope> boot;
    std::vector<std::size_t> draw(complete.size());
    for (std::size_t b = 0; b < resamples && complete.size() >= 2; ++b) {
      for (auto& d : draw) d = complete[pick(rng)];
      try {
        boot.push_back(mean_fit(draw).second);
      } catch (const std::invalid_argument&) {  // a draw without a frictional envelope: not counted
      }
    }
    for (const auto& [name, get] : kTerms) {
      json t = {{"value", get(fit)}};
      std::vector<double> v = values(boot, get);
      std::sort(v.begin(), v.end());
      if (!v.empty()) {
        t["interval"] = {quantile_sorted(v, 0.5 - 0.5 * level), quantile_sorted(v, 0.5 + 0.5 * level)};
      }
      mean[name] = t;
    }
    mean["resamples"] = boot.size();
  } catch (const std::invalid_argument& e) {
    mean["error"] = e.what();
  }
  out["mean_envelope"] = mean;
  return out;
}

}  // namespace rdea::uq
