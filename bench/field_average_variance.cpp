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
#include <map>
#include <string>
#include <vector>

#include <gsl/gsl_cdf.h>

#include "apps/components.hpp"
#include "dem/packing.hpp"
#include "fields/analysis/average_variance.hpp"
#include "uq/diagnostics.hpp"
#include "uq/field.hpp"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

const rdea::uq::Registry& registry() {
  static const rdea::uq::Registry r = rdea::app::make_registry();
  return r;
}

json resolve(rdea::uq::Kind kind, const json& spec) {
  rdea::uq::Diagnostics d;
  json resolved = registry().resolve(kind, spec, "/bench", {}, d);
  d.throw_if_any();
  return resolved;
}

// The centres of a packing (.geo), e.g. the paper-size study's cached one, instead of uniform points.
std::string g_geo;

std::vector<rdea::uq::Point3> box_points(std::size_t n, bool geo) {
  if (geo && !g_geo.empty()) {
    const rdea::dem::Packing packing = rdea::dem::read_geo(g_geo);
    std::vector<rdea::uq::Point3> p;
    for (const auto& c : packing.centre) p.push_back({c.x(), c.y(), c.z()});
    return p;
  }
  rdea::uq::Stream s(77, 0, rdea::uq::StreamPurpose::model);
  std::vector<rdea::uq::Point3> p(n);
  for (auto& x : p) x = {0.058 * s.uniform(), 0.058 * s.uniform(), 0.117 * s.uniform()};
  return p;
}

// The variance of R values with its 95 % interval, as the three COVs sqrt(var)/mean.
struct Spread {
  double cov = NAN, lo = NAN, hi = NAN;
};
Spread spread(const std::vector<double>& v, double mean_for_cov) {
  double m = 0.0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - m) * (x - m);
  const double dof = static_cast<double>(v.size() - 1);
  const double var = ss / dof;
  return {std::sqrt(var) / mean_for_cov, std::sqrt(ss / gsl_cdf_chisq_Pinv(0.975, dof)) / mean_for_cov,
          std::sqrt(ss / gsl_cdf_chisq_Pinv(0.025, dof)) / mean_for_cov};
}

void row(const json& generator, double theta, std::size_t n, int realizations, std::uint64_t seed) {
  // The Cholesky check row stays on uniform points (a dense factor of 31,400 would need 7.9 GB).
  const auto points = box_points(n, generator.at("type") != "cholesky");
  n = points.size();
  const auto kernel = registry().make_kernel(
      resolve(rdea::uq::Kind::kernel, {{"type", "squared_exponential"}, {"theta", theta}}), "/k", {});
  const auto marginal = registry().make_distribution(
      resolve(rdea::uq::Kind::distribution, {{"type", "beta"}, {"a", 1.86}, {"b", 3.78}, {"mean", 1.0}, {"cov", 0.3}}),
      "/m", {});
  auto gen = registry().make_field_generator(resolve(rdea::uq::Kind::field_generator, generator), "/g", {});
  rdea::uq::FieldReport report;
  gen->prepare(points, *kernel, report);
  // T = F⁻¹∘Φ tabulated (GSL's Beta quantile takes microseconds; R × n calls would take minutes):
  // linear interpolation at spacing 1e-4 on [−8, 8] errs by ~h² T''/8 ≈ 1e-9.
  const double zlo = -8.0, h = 1e-4;
  std::vector<double> table(160001);
  for (std::size_t i = 0; i < table.size(); ++i) {
    const double z = zlo + h * static_cast<double>(i);
    table[i] = z <= 0.0 ? marginal->quantile(gsl_cdf_ugaussian_P(z)) : marginal->quantile_complement(gsl_cdf_ugaussian_Q(z));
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
  // The theory depends on the points and θ only: once per (n, θ).
  static std::map<std::pair<std::size_t, double>, rdea::fields::AverageVariance> known;
  const auto key = std::pair{n, theta};
  if (!known.contains(key)) known[key] = rdea::fields::average_variance(points, *kernel, *marginal);
  const auto& theory = known[key];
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
    else if (key == "--geo") g_geo = value;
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
  for (const double theta : thetas) {
    if (cholesky_n > 0) row(json{{"type", "cholesky"}}, theta, cholesky_n, realizations, seed);
    for (const auto& g : generators) row(g, theta, n, realizations, seed);
  }
}
