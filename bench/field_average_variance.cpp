// The variance of a field's spatial average, per generator and setting, against theory.
// Run: build/release/bench/rdea_field_average_variance [--points N] [--realizations R] [--theta M ...]
//      [--generator JSON ...] [--cholesky-points N] [--seed S] [--geo PACKING.geo]   (prints a Markdown table; docs/accuracy-cost.md)
//
// The paper's sample volume (58 × 58 × 117 mm, points uniform at random, 31,400 by default), the
// paper's kernel (squared exponential) and marginal (Beta(1.86, 3.78) of mean 1 and COV 0.3). For
// each generator and θ: R realizations of the field, the average over the points of each, and the
// COV of those averages with its 95 % interval (χ² on R − 1 degrees of freedom: the averages are
// close to normal), beside the theory of fields/analysis/average_variance.hpp (all pairs, Mehler's
// series). The same for the Gaussian part alone, which isolates the generator from the transform.
// A dense Cholesky row at fewer points checks the comparison itself: an exact generator must agree.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_statistics_double.h>

#include "bench/bench_fields.hpp"
#include "dem/packing.hpp"
#include "fields/analysis/average_variance.hpp"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

using rdea::bench::registry;
using rdea::bench::resolve;

// The centres of a packing (.geo), e.g. the paper-size study's cached one.
std::vector<rdea::uq::Point3> packing_centres(const std::string& geo) {
  const rdea::dem::Packing packing = rdea::dem::read_geo(geo);
  std::vector<rdea::uq::Point3> p;
  for (const auto& c : packing.centre) p.push_back({c.x(), c.y(), c.z()});
  return p;
}

// The variance of R values with its 95 % interval, as the three COVs sqrt(var)/mean.
struct Spread {
  double cov = NAN, lo = NAN, hi = NAN;
};
Spread spread(const std::vector<double>& v, double mean_for_cov) {
  const double dof = static_cast<double>(v.size() - 1);
  const double var = gsl_stats_variance(v.data(), 1, v.size());
  const double ss = var * dof;
  return {std::sqrt(var) / mean_for_cov, std::sqrt(ss / gsl_cdf_chisq_Pinv(0.975, dof)) / mean_for_cov,
          std::sqrt(ss / gsl_cdf_chisq_Pinv(0.025, dof)) / mean_for_cov};
}

// The paper's kernel at θ and its marginal.
struct Field {
  std::unique_ptr<rdea::uq::CorrelationKernel> kernel;
  std::unique_ptr<rdea::uq::Distribution> marginal;
};
Field paper_field(double theta) {
  return {registry().make_kernel(resolve(rdea::uq::Kind::kernel, {{"type", "squared_exponential"}, {"theta", theta}}), "/k", {}),
          registry().make_distribution(
              resolve(rdea::uq::Kind::distribution, {{"type", "beta"}, {"a", 1.86}, {"b", 3.78}, {"mean", 1.0}, {"cov", 0.3}}),
              "/m", {})};
}

/// One table row: R realizations of `generator` at `points`, against `theory` (the same points and field).
void row(const json& generator, double theta, const Field& field, const std::vector<rdea::uq::Point3>& points,
         const rdea::fields::AverageVariance& theory, int realizations, std::uint64_t seed) {
  const std::size_t n = points.size();
  const auto& kernel = field.kernel;
  const auto& marginal = field.marginal;
  auto gen = registry().make_field_generator(resolve(rdea::uq::Kind::field_generator, generator), "/g", {});
  rdea::uq::FieldReport report;
  gen->prepare(points, *kernel, report);
  // T = F⁻¹∘Φ tabulated (GSL's Beta quantile takes microseconds; R × n calls would take minutes):
  // linear interpolation at spacing 1e-4 on [−8, 8] errs by ~h² T''/8 ≈ 1e-9.
  const double zlo = -8.0, h = 1e-4;
  std::vector<double> table(160001);
  for (std::size_t i = 0; i < table.size(); ++i) {
    const double z = zlo + h * static_cast<double>(i);
    table[i] = rdea::uq::from_standard_normal(*marginal, z);
  }
  const auto T = [&](double z) {
    const double u = std::clamp((z - zlo) / h, 0.0, static_cast<double>(table.size() - 2));
    const auto i = static_cast<std::size_t>(u);
    return table[i] + (u - static_cast<double>(i)) * (table[i + 1] - table[i]);
  };
  std::vector<double> g(n), gauss(static_cast<std::size_t>(realizations)), translated(gauss.size());
  const auto t0 = Clock::now();
  for (int r = 0; r < realizations; ++r) {
    rdea::uq::Stream stream(seed, static_cast<std::uint64_t>(r), rdea::uq::StreamPurpose::fields);
    gen->generate(stream, g, report);
    double sg = 0.0, sx = 0.0;
    for (double z : g) {
      sg += z;
      sx += T(z);
    }
    gauss[static_cast<std::size_t>(r)] = sg / static_cast<double>(n);
    translated[static_cast<std::size_t>(r)] = sx / static_cast<double>(n);
  }
  const double per_ms = std::chrono::duration<double>(Clock::now() - t0).count() * 1e3 / realizations;
  const Spread x = spread(translated, theory.mean);
  const Spread z = spread(gauss, 1.0);  // "COV" of ḡ: its standard deviation
  const double x_th = std::sqrt(theory.translated) / theory.mean, z_th = std::sqrt(theory.gaussian);
  std::printf("| %s | %.0f | %zu | %d | %.4f (%.4f–%.4f) | %.4f | %+.1f %% (%+.1f, %+.1f) | %+.1f %% (%+.1f, %+.1f) | %.3g |\n",
              generator.dump().c_str(), theta * 1e3, n, realizations, x.cov, x.lo, x.hi, x_th,
              100 * (x.cov / x_th - 1), 100 * (x.lo / x_th - 1), 100 * (x.hi / x_th - 1), 100 * (z.cov / z_th - 1),
              100 * (z.lo / z_th - 1), 100 * (z.hi / z_th - 1), per_ms);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t n = 31400, cholesky_n = 4000;
  std::string geo;
  int realizations = 2000;
  std::uint64_t seed = 20261220;
  std::vector<double> thetas;
  std::vector<json> generators;
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string key = argv[a], value = argv[a + 1];
    if (key == "--points") n = std::stoul(value);
    else if (key == "--realizations") realizations = std::stoi(value);
    else if (key == "--theta") thetas.push_back(std::stod(value));
    else if (key == "--generator") generators.push_back(json::parse(value));
    else if (key == "--cholesky-points") cholesky_n = std::stoul(value);
    else if (key == "--seed") seed = std::stoull(value);
    else if (key == "--geo") geo = value;
    else {
      std::fprintf(stderr, "unknown option %s\n", key.c_str());
      return 2;
    }
  }
  if (thetas.empty()) thetas = {0.01, 0.02};
  if (generators.empty()) {
    generators = {json{{"type", "auto"}}, json{{"type", "mlem"}}, json{{"type", "kronecker"}}, json{{"type", "fft"}}};
  }
  std::printf("| generator | theta [mm] | points | realizations | COV of the average (95 %%) | theory | bias of the COV (95 %%) | bias of the Gaussian average's SD (95 %%) | per realization [ms] |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  const auto points = geo.empty() ? rdea::bench::paper_box_points(n) : packing_centres(geo);
  // The Cholesky check row stays on uniform points (a dense factor of 31,400 would need 7.9 GB).
  const auto check_points = rdea::bench::paper_box_points(cholesky_n);
  for (const double theta : thetas) {
    const Field field = paper_field(theta);
    if (cholesky_n > 0) {
      const auto theory = rdea::fields::average_variance(check_points, *field.kernel, *field.marginal);
      row(json{{"type", "cholesky"}}, theta, field, check_points, theory, realizations, seed);
    }
    const auto theory = rdea::fields::average_variance(points, *field.kernel, *field.marginal);  // once per θ
    for (const auto& g : generators) row(g, theta, field, points, theory, realizations, seed);
  }
}
