// Accuracy and cost of the random-field generators in the paper's sample volume.
// Run: build/release/bench/rdea_fields_accuracy_cost [--quick]   (prints a Markdown table)
//
// For each generator, point count n and scale of fluctuation θ (squared exponential, the paper's
// kernel), in a child process (so its peak memory can be read): set-up time, median time per
// realization over 5, peak resident memory, and accuracy:
//  - n ≤ 2000: the largest |implied covariance − kernel| over all pairs (exact, no sampling);
//  - larger n: the largest error of the empirical correlation, binned by lag (bins of θ/4 up to 2θ,
//    1500 random pairs per bin, R = 40 realizations), against the mean kernel value of the bin; its
//    sampling sd (from the spread of the bin mean over realizations) is printed beside it.
// Points are uniform random in a 58 × 58 × 117 mm box (the volume of the paper's 31,400-particle
// sample at porosity 0.48).

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bench/bench_fields.hpp"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

using rdea::bench::registry;

template <class Make>
auto build(rdea::uq::Kind kind, const json& spec, Make make) {
  return make(rdea::bench::resolve(kind, spec));
}

struct Result {
  double setup_s = NAN, realize_ms = NAN, error = NAN, error_sd = NAN;
  char note[160] = "";
};

Result measure(const std::string& generator, std::size_t n, double theta, int realizations) {
  Result r;
  const auto points = rdea::bench::paper_box_points(n);
  const auto kernel = build(rdea::uq::Kind::kernel, {{"type", "squared_exponential"}, {"theta", theta}},
                            [](const json& j) { return registry().make_kernel(j, "/k", {}); });
  auto gen = build(rdea::uq::Kind::field_generator, {{"type", generator}},
                   [](const json& j) { return registry().make_field_generator(j, "/g", {}); });
  rdea::uq::FieldReport report;
  auto t0 = Clock::now();
  try {
    gen->prepare(points, *kernel, report);
  } catch (const std::exception& e) {
    std::snprintf(r.note, sizeof r.note, "refused: %.140s", e.what());
    return r;
  }
  r.setup_s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::vector<double> g(n);
  std::vector<double> times;
  for (int k = 0; k < 5; ++k) {
    rdea::uq::Stream stream(1, static_cast<std::uint64_t>(k), rdea::uq::StreamPurpose::fields);
    t0 = Clock::now();
    gen->generate(stream, g, report);
    times.push_back(std::chrono::duration<double>(Clock::now() - t0).count() * 1e3);
  }
  std::sort(times.begin(), times.end());
  r.realize_ms = times[2];
  if (n <= 2000) {
    const auto c = gen->implied_covariance();
    double worst = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j <= i; ++j) worst = std::max(worst, std::abs(c[i * n + j] - kernel->correlation(points[i], points[j])));
    }
    r.error = worst;
    r.error_sd = 0.0;
    return r;
  }
  // Lag bins of θ/4 up to 2θ, 1500 pairs each (pairs drawn by rejection).
  const int bins = 8, per_bin = 1500;
  std::vector<std::vector<std::pair<std::size_t, std::size_t>>> pairs(bins);
  rdea::uq::Stream pick(5, 0, rdea::uq::StreamPurpose::model);
  for (long tries = 0; tries < 20000000; ++tries) {
    const auto i = static_cast<std::size_t>(pick.uniform() * static_cast<double>(n));
    const auto j = static_cast<std::size_t>(pick.uniform() * static_cast<double>(n));
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) d2 += (points[i][a] - points[j][a]) * (points[i][a] - points[j][a]);
    const int b = static_cast<int>(std::sqrt(d2) / (theta / 4));
    if (b < bins && pairs[static_cast<std::size_t>(b)].size() < per_bin) pairs[static_cast<std::size_t>(b)].emplace_back(i, j);
    bool full = true;
    for (const auto& p : pairs) full = full && p.size() == per_bin;
    if (full) break;
  }
  // Per realization the bin's mean of g_i g_j; their spread over realizations gives the sd.
  std::vector<double> sum(bins, 0.0), sum2(bins, 0.0);
  for (int rz = 0; rz < realizations; ++rz) {
    rdea::uq::Stream stream(2, static_cast<std::uint64_t>(rz), rdea::uq::StreamPurpose::fields);
    gen->generate(stream, g, report);
    for (std::size_t b = 0; b < static_cast<std::size_t>(bins); ++b) {
      if (pairs[b].empty()) continue;
      double m = 0.0;
      for (const auto& [i, j] : pairs[b]) m += g[i] * g[j];
      m /= static_cast<double>(pairs[b].size());
      sum[b] += m;
      sum2[b] += m * m;
    }
  }
  double worst = 0.0, worst_sd = 0.0;
  for (int b = 0; b < bins; ++b) {
    const auto& p = pairs[static_cast<std::size_t>(b)];
    if (p.empty()) continue;
    double rho = 0.0;
    for (const auto& [i, j] : p) rho += kernel->correlation(points[i], points[j]);
    rho /= static_cast<double>(p.size());
    const double mean = sum[static_cast<std::size_t>(b)] / realizations;
    const double err = std::abs(mean - rho);
    const double var = std::max(0.0, sum2[static_cast<std::size_t>(b)] / realizations - mean * mean);
    const double sd = std::sqrt(var / (realizations - 1));
    if (err > worst) {
      worst = err;
      worst_sd = sd;
    }
  }
  r.error = worst;
  r.error_sd = worst_sd;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const std::vector<std::size_t> counts = quick ? std::vector<std::size_t>{1000, 31400}
                                                : std::vector<std::size_t>{1000, 10000, 31400, 100000};
  const double width = 0.058;
  const std::vector<double> thetas = {0.1 * width, 0.01, width, 10 * width};
  std::printf("| generator | points | theta [mm] | set-up [s] | per realization [ms] | peak memory [MB] | max correlation error | (its sampling sd) | note |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const char* generator : {"cholesky", "kronecker", "fft", "mlem"}) {
    for (const std::size_t n : counts) {
      if (std::string(generator) == "cholesky" && n > 10000) continue;
      for (const double theta : thetas) {
        int fd[2];
        if (::pipe(fd) != 0) return 1;
        const pid_t pid = ::fork();
        if (pid == 0) {
          ::close(fd[0]);
          const Result r = measure(generator, n, theta, 40);
          if (::write(fd[1], &r, sizeof r) != static_cast<ssize_t>(sizeof r)) ::_exit(2);
          ::_exit(0);
        }
        ::close(fd[1]);
        Result r;
        const bool got = ::read(fd[0], &r, sizeof r) == static_cast<ssize_t>(sizeof r);
        ::close(fd[0]);
        int status = 0;
        struct rusage usage {};
        ::wait4(pid, &status, 0, &usage);
        if (!got) std::snprintf(r.note, sizeof r.note, "child failed (status %d)", status);
        std::printf("| %s | %zu | %.1f | %.3g | %.3g | %.0f | %.3g | %.2g | %s |\n", generator, n, theta * 1e3, r.setup_s,
                    r.realize_ms, static_cast<double>(usage.ru_maxrss) / 1024.0, r.error, r.error_sd, r.note);
        std::fflush(stdout);
      }
    }
  }
}
