#include "uq/statistics/rbd_fast.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_fft_real.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <stdexcept>

#include "uq/core/stream.hpp"

namespace rdea::uq {

using json = nlohmann::json;

namespace {

/// The outputs in the order that makes them one period of a search curve along x: ranks 0, 2, 4,
/// … rising, then the odd ranks falling (SALib's permute_outputs).
std::vector<double> folded_outputs(std::span<const double> x, std::span<const double> y) {
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> out;
  out.reserve(order.size());
  for (std::size_t k = 0; k < order.size(); k += 2) out.push_back(y[order[k]]);
  const auto n = static_cast<long>(order.size());
  for (long k = n % 2 == 0 ? n - 1 : n - 2; k >= 1; k -= 2) out.push_back(y[order[static_cast<std::size_t>(k)]]);
  return out;
}

/// One-sided periodogram |Y_k|² for k = 1 … ⌊N/2⌋ (doubled below the Nyquist bin, as scipy's
/// periodogram), by GSL's mixed-radix real FFT (any N).
std::vector<double> periodogram(std::vector<double> s) {
  const std::size_t n = s.size();
  const double mean = std::accumulate(s.begin(), s.end(), 0.0) / static_cast<double>(n);
  for (double& v : s) v -= mean;
  std::unique_ptr<gsl_fft_real_wavetable, decltype(&gsl_fft_real_wavetable_free)> table(gsl_fft_real_wavetable_alloc(n),
                                                                                      gsl_fft_real_wavetable_free);
  std::unique_ptr<gsl_fft_real_workspace, decltype(&gsl_fft_real_workspace_free)> work(gsl_fft_real_workspace_alloc(n),
                                                                                     gsl_fft_real_workspace_free);
  if (!table || !work || gsl_fft_real_transform(s.data(), 1, n, table.get(), work.get()) != 0) {
    throw std::runtime_error("GSL's FFT of " + std::to_string(n) + " outputs failed");
  }
  // Half-complex layout: s[2k−1] = Re Y_k, s[2k] = Im Y_k, and s[n−1] = Re Y_{n/2} for even n.
  std::vector<double> p(n / 2, 0.0);
  for (std::size_t k = 1; k <= n / 2; ++k) {
    if (2 * k == n) {
      p[k - 1] = s[n - 1] * s[n - 1];
    } else {
      p[k - 1] = 2.0 * (s[2 * k - 1] * s[2 * k - 1] + s[2 * k] * s[2 * k]);
    }
  }
  return p;
}

double bias_corrected(double share, int harmonics, std::size_t n) {
  const double lambda = 2.0 * harmonics / static_cast<double>(n);
  return share - lambda / (1.0 - lambda) * (1.0 - share);
}

}  // namespace

double rbd_fast_spectral_share(std::span<const double> x, std::span<const double> y, int harmonics) {
  if (x.size() != y.size() || x.size() < 2 * static_cast<std::size_t>(harmonics) + 2) {
    throw std::invalid_argument("RBD-FAST needs at least 2M + 2 = " + std::to_string(2 * harmonics + 2) +
                                " samples; got " + std::to_string(x.size()));
  }
  const std::vector<double> p = periodogram(folded_outputs(x, y));
  const double total = std::accumulate(p.begin(), p.end(), 0.0);
  if (!(total > 0.0)) throw std::invalid_argument("the output is constant: no variance to share");
  const double low = std::accumulate(p.begin(), p.begin() + harmonics, 0.0);
  return low / total;
}

double rbd_fast_first_order(std::span<const double> x, std::span<const double> y, int harmonics) {
  return bias_corrected(rbd_fast_spectral_share(x, y, harmonics), harmonics, x.size());
}

ComponentInfo RbdFastStatistic::info() {
  ComponentInfo info(Kind::statistic, "rbd_fast",
                     "RBD-FAST first-order Sobol' indices from any design's samples (mc, lhs, sobol), as SALib's " "rbd_fast: the outputs' spectrum along each parameter, bias-corrected, with a half-sample interval.");
  info.params.add("outputs", ParamType::string_list).with_min_items(1).with_doc(
      "The scalar outputs to analyse.");
  info.params.add("harmonics", ParamType::integer).at_least(1).at_most(100).with_default(10).with_doc(
      "M, the harmonics that make up a parameter's main effect (SALib's default 10; a rougher effect needs more, "
      "and the bias correction 2M/N grows with it).");
  info.params.add("resamples", ParamType::integer).at_least(0).at_most(10000).with_default(100).with_doc(
      "Half-samples (drawn without replacement) whose spread gives each index's interval; 0: none.");
  info.params.add("level", ParamType::number).with_unit("1").above(0).below(1).with_default(0.95).with_doc(
      "Confidence level of the intervals (normal, from the half-samples' standard deviation).");
  return info;
}

json RbdFastStatistic::fit(const Eigen::MatrixXd& u, const Eigen::VectorXd& y) const {
  const auto n = static_cast<std::size_t>(u.rows()), d = static_cast<std::size_t>(u.cols());
  std::vector<double> first(d), lower(d), upper(d);
  const std::span<const double> ys(y.data(), n);
  const double z = gsl_cdf_ugaussian_Pinv(0.5 + level_ / 2.0);
  Stream stream(seed_, 0, StreamPurpose::model);
  const std::size_t half = n / 2;
  for (std::size_t j = 0; j < d; ++j) {
    const std::span<const double> xs(u.col(static_cast<Eigen::Index>(j)).data(), n);
    first[j] = rbd_fast_first_order(xs, ys, harmonics_);
    if (bootstrap_ == 0 || half < 2 * static_cast<std::size_t>(harmonics_) + 2) continue;
    // Half-samples without replacement: at m = N/2 the estimator's variance is about twice N's and
    // the finite-population factor 1 − m/N halves it, so their spread is about the full sample's
    // (SALib's rbd_fast bootstrap draws half-size samples too, with replacement).
    std::vector<std::size_t> rows(n);
    std::iota(rows.begin(), rows.end(), std::size_t{0});
    std::vector<double> hx(half), hy(half), est;
    for (std::size_t r = 0; r < bootstrap_; ++r) {
      for (std::size_t k = 0; k < half; ++k) {
        const std::size_t pick = k + static_cast<std::size_t>(stream.uniform() * static_cast<double>(n - k));
        std::swap(rows[k], rows[std::min(pick, n - 1)]);
        hx[k] = xs[rows[k]];
        hy[k] = ys[rows[k]];
      }
      est.push_back(rbd_fast_first_order(hx, hy, harmonics_));
    }
    const double mean = std::accumulate(est.begin(), est.end(), 0.0) / static_cast<double>(est.size());
    double ss = 0.0;
    for (double e : est) ss += (e - mean) * (e - mean);
    const double sd = std::sqrt(ss / static_cast<double>(est.size() - 1));
    lower[j] = first[j] - z * sd;
    upper[j] = first[j] + z * sd;
  }
  json block = {{"first_order", by_input(first)}, {"harmonics", harmonics_}};
  if (bootstrap_ > 0) {
    json interval = json::object();
    for (std::size_t j = 0; j < d; ++j) interval[inputs_[j].name] = {lower[j], upper[j]};
    block["first_order_interval"] = interval;
    block["level"] = level_;
  }
  return block;
}

}  // namespace rdea::uq
