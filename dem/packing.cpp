/// Packing generator — radius expansion with Jacobi overlap relaxation.
///
/// 1. Radii r_i ~ U[r_min, r_max] are drawn from std::mt19937_64(seed), then the centres; the
///    uniforms are the engine's top 53 bits × 2⁻⁵³, so the stream does not depend on the standard
///    library's distribution classes. The box is x = y = w, z = aspect · w with volume
///    V = Σ(4/3 π r_i³)/(1 − porosity) — the *drawn* solid volume, so the porosity is the target to
///    rounding. (N · E[4/3 π r³], E[r³] = (r_max⁴ − r_min⁴)/(4 (r_max − r_min)), gives the same box
///    up to the sampling error of Σ r³, ≈ 0.54/√N relative for r_max = 2 r_min, i.e. ±0.007 in
///    porosity at N = 2000; using the drawn sum removes it.)
/// 2. Centres are uniform in the box shrunk by each radius, then renumbered in cell order (a
///    spatial sort, for cache locality). Radii start scaled by s₀ = (φ₀/φ)^(1/3), φ = 1 − porosity,
///    φ₀ = kStartFraction.
/// 3. Sweeps: every overlapping pair (δ = s(r_i + r_j) − d > 0) is pushed apart along its centre
///    line by δ, shared in inverse proportion to the sphere volumes (the larger sphere moves less).
///    Jacobi: the pushes are summed per sphere and applied after the pass, averaged over the sphere's
///    n_i overlapping contacts and over-relaxed by ω = kRelaxation (position-based-dynamics style,
///    stable for any n_i), plus heavy-ball momentum β = kMomentum on the previous step, dropped for a
///    sweep whenever the pushes oppose the motion (the FIRE restart). Plain Jacobi relaxes like
///    diffusion, O(L²) sweeps for a box L spheres wide; the momentum cuts that by ~10×. Spheres are
///    clamped inside the box by their scaled radius (flat frictionless walls).
/// 4. Growth: whenever the largest overlap is ≤ kGrowTolerance · r_min, s grows by the factor
///    (1 + kGrowthStep), capped at 1; at s = 1 the sweeps go on until the largest overlap is
///    ≤ kFinalTolerance · r_min = 1e-3 r_min. PackingError after kMaxSweeps sweeps, or earlier when
///    Σ δ² stops falling at full size (jammed): never a hang.
/// 5. Candidate pairs come from a Verlet list built with a CellList (cutoff s(r_i + r_j) + skin). It
///    is rebuilt when 2 · (largest displacement since the build) + 2 r_max (s − s_build) exceeds the
///    skin, which guarantees no overlapping pair is ever missing from it.
/// 6. Bonds = find_neighbour_pairs(bond_gap).
///
/// The result: a frictionless random packing between walls at the requested density, overlaps
/// ≤ 1e-3 r_min, touching pairs left at (almost) zero gap, which the bond_gap rule counts. Measured
/// reach (r ∈ [0.75, 1.5] mm, aspect 2): porosity 0.38 with 31,400 spheres, ≈ 0.40 with 2,000–4,000
/// (wall layers are looser, and matter more in small boxes); below that it jams and throws.
/// It cannot do periodic boxes or other radius distributions.

#include "dem/packing.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cinttypes>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <unordered_set>

#include <unistd.h>

#include "uq/store/checksum.hpp"

namespace rdea::dem {

namespace {

/// Bumped whenever the generator's output changes for the same spec; part of packing_key().
constexpr std::uint64_t kGeneratorVersion = 2;  // 1: pre-release snapshots (other constants)

constexpr double kStartFraction = 0.30;    ///< solid fraction at the initial radius scale s₀ [-]
constexpr double kGrowthStep = 0.01;       ///< radius growth per step (× (1 + this)) [-]
constexpr double kGrowTolerance = 0.2;     ///< grow when the largest overlap ≤ this · r_min [-]
constexpr double kFinalTolerance = 1e-3;   ///< finish when the largest overlap ≤ this · r_min at s = 1 [-]
constexpr double kRelaxation = 1.5;        ///< over-relaxation ω of the averaged Jacobi step [-]
constexpr double kMomentum = 0.95;         ///< heavy-ball factor β on the previous step [-]
constexpr double kSkin = 0.5;              ///< Verlet skin, in units of r_min [-]
constexpr std::size_t kMaxSweeps = 30000;  ///< sweep budget before PackingError (≈ 1 min for 31,400)
constexpr std::size_t kStallWindow = 2000;  ///< sweeps between jamming checks at full size
constexpr double kStallDrop = 1e-3;  ///< jammed if Σ δ² fell by less than this fraction in a window [-]

double uniform01(std::mt19937_64& rng) {
  // The top 53 bits of one engine output, scaled by 2⁻⁵³: uniform on [0, 1) in steps of 2⁻⁵³.
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

double sphere_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// One entry of the Verlet list: the pair, its unscaled contact distance and the share of a push
/// that moves sphere i (the rest moves j).
struct CandidatePair {
  std::uint32_t i;
  std::uint32_t j;
  double r_sum;     ///< r_i + r_j at full size [m]
  double weight_i;  ///< V_j/(V_i + V_j) [-]
};

}  // namespace

void validate(const PackingSpec& spec) {
  const auto fail = [](const std::string& field, const std::string& value, const std::string& allowed) {
    throw std::invalid_argument("PackingSpec." + field + " = " + value + " is out of range: allowed " +
                                allowed);
  };
  if (spec.particles < 2 || spec.particles >= std::size_t{0xffffffffu}) {
    fail("particles", std::to_string(spec.particles), "2 <= particles < 4294967295");
  }
  if (!(spec.r_min >= kMinRadius && spec.r_min <= kMaxRadius))
    fail("r_min", fmt(spec.r_min), fmt(kMinRadius) + " <= r_min <= r_max [m]");
  if (!(spec.r_max >= spec.r_min && spec.r_max <= kMaxRadius)) {
    fail("r_max", fmt(spec.r_max), "r_min (" + fmt(spec.r_min) + ") <= r_max <= " + fmt(kMaxRadius) + " [m]");
  }
  if (!(spec.aspect > 0) || !std::isfinite(spec.aspect)) fail("aspect", fmt(spec.aspect), "0 < aspect < inf");
  if (!(spec.porosity >= kMinPorosity && spec.porosity < kMaxPorosity)) {
    fail("porosity", fmt(spec.porosity), fmt(kMinPorosity) + " <= porosity < " + fmt(kMaxPorosity));
  }
  if (!(spec.bond_gap >= 0) || !std::isfinite(spec.bond_gap))
    fail("bond_gap", fmt(spec.bond_gap), "0 <= bond_gap < inf");
}

double Packing::porosity() const {
  double solid = 0.0;
  for (const double r : radius) solid += sphere_volume(r);
  const double volume = box.volume();
  return volume > 0 ? 1.0 - solid / volume : std::numeric_limits<double>::quiet_NaN();
}

double Packing::mean_coordination() const {
  return centre.empty() ? 0.0 : 2.0 * static_cast<double>(bonds.size()) / static_cast<double>(centre.size());
}

namespace {

void check_arrays(const Packing& p, const char* what) {
  if (p.centre.size() != p.radius.size()) {
    throw std::invalid_argument(std::string(what) + ": packing has " + std::to_string(p.centre.size()) +
                                " centres but " + std::to_string(p.radius.size()) + " radii");
  }
  if (p.centre.size() >= std::size_t{0xffffffffu}) {
    throw std::invalid_argument(std::string(what) + ": at most 2^32 - 1 particles are supported");
  }
}

/// Calls f(i, j, d) for every pair with d ≤ r_i + r_j + gap · min(r_i, r_j), through a CellList.
template <class F>
void for_each_close_pair(const Packing& p, double gap, F&& f) {
  if (p.centre.size() < 2) return;
  const double r_max = *std::max_element(p.radius.begin(), p.radius.end());
  if (!(r_max > 0) || !std::isfinite(r_max)) return;
  CellList cells;
  cells.build(p.centre, p.box, r_max * (2.0 + gap));  // the largest cutoff any pair can have
  const Eigen::Vector3d* x = p.centre.data();
  const double* r = p.radius.data();
  cells.for_each_candidate_pair([&](std::uint32_t i, std::uint32_t j) {
    const double reach = r[i] + r[j] + gap * std::min(r[i], r[j]);
    const Eigen::Vector3d dx = x[j] - x[i];
    const double d2 = dx.squaredNorm();
    if (d2 <= reach * reach) f(i, j, std::sqrt(d2));
  });
}

}  // namespace

double Packing::max_overlap() const {
  check_arrays(*this, "Packing::max_overlap");
  double worst = 0.0;
  for_each_close_pair(*this, 0.0, [&](std::uint32_t i, std::uint32_t j, double d) {
    worst = std::max(worst, (radius[i] + radius[j] - d) / std::min(radius[i], radius[j]));
  });
  return worst;
}

void check_overlaps(const Packing& packing, double max_overlap, const std::string& source) {
  check_arrays(packing, "check_overlaps");
  std::uint32_t wi = 0, wj = 0;
  double worst = -1.0, worst_d = 0.0;
  for_each_close_pair(packing, 0.0, [&](std::uint32_t i, std::uint32_t j, double d) {
    const double o = d > 0.0 ? (packing.radius[i] + packing.radius[j] - d) / std::min(packing.radius[i], packing.radius[j])
                             : std::numeric_limits<double>::infinity();
    if (o > worst) {
      worst = o;
      wi = i;
      wj = j;
      worst_d = d;
    }
  });
  if (worst > max_overlap) {
    throw std::invalid_argument(source + ": a degenerate packing: spheres " + std::to_string(wi) + " and " + std::to_string(wj) +
                                (worst_d > 0.0 ? " overlap by " + fmt(worst) + " of the smaller radius (at most " + fmt(max_overlap) + ")"
                                               : " have the same centre") +
                                " (0-based, in file order)");
  }
}

std::vector<std::array<std::uint32_t, 2>> find_neighbour_pairs(const Packing& packing, double bond_gap) {
  if (!(bond_gap >= 0) || !std::isfinite(bond_gap)) {
    throw std::invalid_argument("find_neighbour_pairs: bond_gap = " + fmt(bond_gap) +
                                " is out of range: allowed 0 <= bond_gap < inf");
  }
  check_arrays(packing, "find_neighbour_pairs");
  std::vector<std::array<std::uint32_t, 2>> pairs;
  for_each_close_pair(packing, bond_gap, [&](std::uint32_t i, std::uint32_t j, double) {
    pairs.push_back({i, j});
  });
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

Packing generate_packing(const PackingSpec& spec) {
  PackingStats stats;
  return generate_packing(spec, stats);
}

Packing generate_packing(const PackingSpec& spec, PackingStats& stats) {
  validate(spec);
  stats = PackingStats{};
  const std::size_t n = spec.particles;
  std::mt19937_64 rng(spec.seed);

  // 1. Radii and the box that gives the target porosity for them.
  std::vector<double> r(n);
  std::vector<double> vol(n);
  double solid = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    r[i] = spec.r_min + (spec.r_max - spec.r_min) * uniform01(rng);
    vol[i] = sphere_volume(r[i]);
    solid += vol[i];
  }
  const double r_big = *std::max_element(r.begin(), r.end());
  const double width = std::cbrt(solid / (1.0 - spec.porosity) / spec.aspect);
  Packing out;
  out.box.lo = Eigen::Vector3d::Zero();
  out.box.hi = Eigen::Vector3d(width, width, spec.aspect * width);
  const Eigen::Vector3d extent = out.box.size();
  if (extent.minCoeff() < 2.0 * r_big) {
    throw std::invalid_argument("PackingSpec: the box for " + std::to_string(n) + " particles at porosity " +
                                fmt(spec.porosity) + " and aspect " + fmt(spec.aspect) + " is " +
                                fmt(extent.x()) + " x " + fmt(extent.y()) + " x " + fmt(extent.z()) +
                                " m, narrower than the largest sphere (diameter " + fmt(2.0 * r_big) +
                                " m); use more particles or an aspect closer to 1");
  }

  // 2. Random centres, each inside the box by its full radius.
  std::vector<Eigen::Vector3d> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) x[i][d] = out.box.lo[d] + r[i] + (extent[d] - 2.0 * r[i]) * uniform01(rng);
  }

  // Spatial order (by cell of a grid with edge 2 r_max, x fastest): neighbours sit close in
  // memory, which halves the cost of the pair loops below. Deterministic: a pure function of the
  // drawn centres; radii stay independent draws whatever the order.
  {
    CellList order;
    order.build(x, out.box, 2.0 * r_big);
    const std::vector<std::uint32_t>& perm = order.cell_particles();
    std::vector<Eigen::Vector3d> x_sorted(n);
    std::vector<double> r_sorted(n);
    std::vector<double> vol_sorted(n);
    for (std::size_t k = 0; k < n; ++k) {
      x_sorted[k] = x[perm[k]];
      r_sorted[k] = r[perm[k]];
      vol_sorted[k] = vol[perm[k]];
    }
    x.swap(x_sorted);
    r.swap(r_sorted);
    vol.swap(vol_sorted);
  }

  const double phi = 1.0 - spec.porosity;
  double s = std::min(1.0, std::cbrt(kStartFraction / phi));
  stats.initial_scale = s;
  const double skin = kSkin * spec.r_min;
  const double grow_tol = kGrowTolerance * spec.r_min;
  const double final_tol = kFinalTolerance * spec.r_min;

  std::vector<CandidatePair> pairs;
  std::vector<Eigen::Vector3d> x_build(n);
  std::vector<Eigen::Vector3d> push(n);
  std::vector<Eigen::Vector3d> step(n, Eigen::Vector3d::Zero());  // last displacement, for momentum [m]
  std::vector<std::uint32_t> touching(n, 0);
  CellList cells;
  double s_build = s;
  const auto rebuild = [&] {
    ++stats.list_rebuilds;
    pairs.clear();
    cells.build(x, out.box, 2.0 * s * r_big + skin);
    cells.for_each_candidate_pair([&](std::uint32_t i, std::uint32_t j) {
      const double r_sum = r[i] + r[j];
      const double reach = s * r_sum + skin;
      if ((x[j] - x[i]).squaredNorm() < reach * reach)
        pairs.push_back({i, j, r_sum, vol[j] / (vol[i] + vol[j])});
    });
    x_build = x;
    s_build = s;
  };
  rebuild();

  double max_overlap = 0.0;
  double energy_window_start = std::numeric_limits<double>::infinity();
  std::size_t full_size_sweeps = 0;
  for (;;) {
    // 3. One Jacobi sweep. Cost: one pass over the Verlet list (≈ 10 pairs per sphere, in spatial
    // order, so x[i] and x[j] are mostly in cache) and one over the spheres. Pushes are summed per
    // sphere in list order and applied afterwards: no Gauss-Seidel order dependence.
    std::fill(push.begin(), push.end(), Eigen::Vector3d::Zero());
    std::fill(touching.begin(), touching.end(), 0u);
    max_overlap = 0.0;
    double energy = 0.0;  // Σ δ² [m²], the quantity the sweeps minimise
    for (const CandidatePair& p : pairs) {
      const Eigen::Vector3d dx = x[p.j] - x[p.i];
      const double contact = s * p.r_sum;
      const double d2 = dx.squaredNorm();
      if (d2 >= contact * contact) continue;
      const double d = std::sqrt(d2);
      const double overlap = contact - d;
      max_overlap = std::max(max_overlap, overlap);
      energy += overlap * overlap;
      Eigen::Vector3d normal;
      if (d > 1e-12 * contact) {
        normal = dx / d;
      } else {  // coincident centres: a fixed direction that depends only on the pair
        normal = Eigen::Vector3d(1.0, 0.5 + 0.25 * (p.i % 3), 0.25 + 0.25 * (p.j % 3)).normalized();
      }
      push[p.i] -= (p.weight_i * overlap) * normal;
      push[p.j] += ((1.0 - p.weight_i) * overlap) * normal;
      ++touching[p.i];
      ++touching[p.j];
    }
    if (s == 1.0 && max_overlap <= final_tol) break;

    const auto give_up = [&](const std::string& why) {
      throw PackingError(
          "generate_packing: no overlap-free packing of " + std::to_string(n) + " particles at porosity " +
          fmt(spec.porosity) + ": " + why + " after " + std::to_string(stats.sweeps) +
          " relaxation sweeps (radius scale " + fmt(s) + ", largest overlap " +
          fmt(max_overlap / spec.r_min) + " r_min, allowed " + fmt(kFinalTolerance) +
          " r_min); the target is too dense for this method and " +
          "particle count (walls loosen small packings), use a higher porosity or more particles");
    };
    if (stats.sweeps >= kMaxSweeps) give_up("sweep budget exhausted");
    // Jammed: at full size, Σ δ² fell by less than kStallDrop over a whole window.
    if (s == 1.0 && full_size_sweeps++ % kStallWindow == 0) {
      if (energy > (1.0 - kStallDrop) * energy_window_start)
        give_up("the overlaps stopped shrinking (jammed)");
      energy_window_start = energy;
    }
    ++stats.sweeps;

    // Averaged Jacobi step ω/n_i Σ pushes (stable for any contact count n_i) plus heavy-ball
    // momentum β·(last step), dropped for one sweep whenever the pushes oppose the motion (FIRE's
    // restart), which turns the diffusive relaxation of plain Jacobi into a much faster one.
    double power = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      push[i] *= kRelaxation / std::max(1u, touching[i]);
      power += push[i].dot(step[i]);
    }
    const double beta = power < 0.0 ? 0.0 : kMomentum;
    double max_moved2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      Eigen::Vector3d& xi = x[i];
      Eigen::Vector3d& vi = step[i];
      vi = beta * vi + push[i];
      xi += vi;
      const double ri = s * r[i];
      for (int d = 0; d < 3; ++d) {  // frictionless walls: clamp and stop the motion into the wall
        const double inside = std::clamp(xi[d], out.box.lo[d] + ri, out.box.hi[d] - ri);
        if (inside != xi[d]) {
          xi[d] = inside;
          vi[d] = 0.0;
        }
      }
      max_moved2 = std::max(max_moved2, (xi - x_build[i]).squaredNorm());
    }

    // 4. Growth once the overlaps have relaxed enough at this size.
    if (s < 1.0 && max_overlap <= grow_tol) {
      s = std::min(1.0, s * (1.0 + kGrowthStep));
      ++stats.growth_steps;
    }
    // 5. Verlet-list validity: a pair outside the list was ≥ s_build(r_i + r_j) + skin apart.
    if (2.0 * std::sqrt(max_moved2) + 2.0 * r_big * (s - s_build) > skin) rebuild();
  }
  stats.final_max_overlap = max_overlap / spec.r_min;

  out.centre = std::move(x);
  out.radius = std::move(r);
  out.bonds = find_neighbour_pairs(out, spec.bond_gap);
  return out;
}

Packing carve(const Packing& packing, const Box& keep) {
  check_arrays(packing, "carve");
  Packing out;
  out.box = keep;
  constexpr std::uint32_t kDropped = 0xffffffffu;
  std::vector<std::uint32_t> index(packing.centre.size(), kDropped);
  for (std::size_t i = 0; i < packing.centre.size(); ++i) {
    const Eigen::Vector3d& c = packing.centre[i];
    if ((c.array() < keep.lo.array()).any() || (c.array() > keep.hi.array()).any()) continue;
    index[i] = static_cast<std::uint32_t>(out.centre.size());
    out.centre.push_back(c);
    out.radius.push_back(packing.radius[i]);
  }
  // Kept spheres keep their order, so the bonds stay sorted i < j.
  for (const auto& [i, j] : packing.bonds) {
    if (index[i] != kDropped && index[j] != kDropped) out.bonds.push_back({index[i], index[j]});
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// .geo reading and writing

namespace {

/// Splits a line into whitespace-separated tokens (views into `line`).
std::vector<std::string_view> tokens_of(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t k = 0;
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
  while (k < line.size()) {
    while (k < line.size() && space(line[k])) ++k;
    const std::size_t start = k;
    while (k < line.size() && !space(line[k])) ++k;
    if (k > start) out.push_back(line.substr(start, k - start));
  }
  return out;
}

std::string quoted(std::string_view token) {
  std::string s;
  for (const char c : token.substr(0, 40)) s += (c >= 32 && c < 127) ? c : '?';
  if (token.size() > 40) s += "...";
  return "'" + s + "'";
}

/// Line-by-line reader that skips blank lines and turns every problem into a GeoFormatError.
class GeoReader {
 public:
  GeoReader(std::istream& in, std::string path) : in_(in), path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& message) const { throw GeoFormatError(path_, line_no_, message); }

  /// Next non-blank line's tokens; empty at the end of the file.
  bool next(std::vector<std::string_view>& tokens) {
    while (std::getline(in_, line_)) {
      ++line_no_;
      tokens = tokens_of(line_);
      if (!tokens.empty()) return true;
    }
    ++line_no_;  // a premature end is reported one past the last line
    tokens.clear();
    return false;
  }

  std::vector<std::string_view> expect_line(const std::string& what) {
    std::vector<std::string_view> t;
    if (!next(t)) fail("unexpected end of file, expected " + what);
    return t;
  }

  void expect_count(const std::vector<std::string_view>& t, std::size_t count,
                    const std::string& what) const {
    if (t.size() != count) {
      fail(what + ": expected " + std::to_string(count) + " fields, found " + std::to_string(t.size()));
    }
  }

  double real(std::string_view token, const std::string& what) const {
    double v = 0.0;
    const char* end = token.data() + token.size();
    const auto [ptr, ec] = std::from_chars(token.data(), end, v);
    if (ec == std::errc::result_out_of_range)
      fail(what + " " + quoted(token) + " is out of the range of a double");
    if (ec != std::errc() || ptr != end) fail(what + " " + quoted(token) + " is not a number");
    if (!std::isfinite(v)) fail(what + " " + quoted(token) + " is not a finite number");
    return v;
  }

  std::int64_t integer(std::string_view token, const std::string& what) const {
    std::int64_t v = 0;
    const char* end = token.data() + token.size();
    const char* begin = token.data();
    if (begin != end && *begin == '+') ++begin;  // from_chars rejects a leading '+'
    const auto [ptr, ec] = std::from_chars(begin, end, v);
    if (ec == std::errc::result_out_of_range) fail(what + " " + quoted(token) + " is out of range");
    if (ec != std::errc() || ptr != end) fail(what + " " + quoted(token) + " is not an integer");
    return v;
  }

  std::size_t count(std::string_view token, const std::string& what) const {
    const std::int64_t v = integer(token, what);
    if (v < 0 || v >= std::int64_t{0xffffffff})
      fail(what + " " + quoted(token) + " must be in [0, 4294967295)");
    return static_cast<std::size_t>(v);
  }

 private:
  std::istream& in_;
  std::string path_;
  std::string line_;
  std::size_t line_no_ = 0;
};

}  // namespace

Packing read_geo(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open for reading: " + std::strerror(errno));
  return read_geo(in, path);
}

Packing read_geo(std::istream& in, const std::string& path) {
  GeoReader geo(in, path);
  Packing out;

  std::vector<std::string_view> t = geo.expect_line("the header 'LSMGeometry 1.2'");
  if (t.size() != 2 || t[0] != "LSMGeometry")
    geo.fail("not an LSMGeometry file: expected the header 'LSMGeometry 1.2'");
  if (t[1] != "1.2") geo.fail("unsupported LSMGeometry version " + quoted(t[1]) + ", expected 1.2");

  bool have_box = false;
  bool have_periodic = false;
  bool have_dimension = false;
  for (;;) {
    t = geo.expect_line("BeginParticles");
    if (t[0] == "BeginParticles") {
      geo.expect_count(t, 1, "BeginParticles");
      break;
    }
    if (t[0] == "BoundingBox") {
      if (have_box) geo.fail("BoundingBox given twice");
      geo.expect_count(t, 7, "BoundingBox (xmin ymin zmin xmax ymax zmax)");
      for (int d = 0; d < 3; ++d) {
        out.box.lo[d] = geo.real(t[1 + d], "BoundingBox coordinate");
        out.box.hi[d] = geo.real(t[4 + d], "BoundingBox coordinate");
        if (!(out.box.hi[d] > out.box.lo[d]))
          geo.fail("BoundingBox has max <= min along axis " + std::to_string(d));
      }
      have_box = true;
    } else if (t[0] == "PeriodicBoundaries") {
      if (have_periodic) geo.fail("PeriodicBoundaries given twice");
      geo.expect_count(t, 4, "PeriodicBoundaries");
      for (int d = 1; d <= 3; ++d) {
        const std::int64_t flag = geo.integer(t[d], "PeriodicBoundaries flag");
        if (flag != 0)
          geo.fail("periodic boundaries are not supported (expected 'PeriodicBoundaries 0 0 0')");
      }
      have_periodic = true;
    } else if (t[0] == "Dimension" || t[0] == "Dimensions") {
      if (have_dimension) geo.fail("Dimension given twice");
      geo.expect_count(t, 2, "Dimension");
      if (t[1] == "2D") geo.fail("2D geometries are not supported (expected 'Dimension 3D')");
      if (t[1] != "3D") geo.fail("unknown dimension " + quoted(t[1]) + ", expected 3D");
      have_dimension = true;
    } else {
      geo.fail("unknown header line " + quoted(t[0]) +
               " (expected BoundingBox, PeriodicBoundaries, Dimension or BeginParticles)");
    }
  }
  if (!have_box) geo.fail("BeginParticles before BoundingBox");
  if (!have_periodic) geo.fail("BeginParticles before PeriodicBoundaries");
  if (!have_dimension) geo.fail("BeginParticles before Dimension");

  t = geo.expect_line("the particle type 'Simple'");
  if (t.size() != 1 || t[0] != "Simple")
    geo.fail("unsupported particle type " + quoted(t[0]) + ", expected 'Simple'");
  t = geo.expect_line("the particle count");
  geo.expect_count(t, 1, "particle count");
  const std::size_t n = geo.count(t[0], "particle count");

  std::unordered_map<std::int64_t, std::uint32_t> index_of;
  for (std::size_t k = 0; k < n; ++k) {
    t = geo.expect_line("particle " + std::to_string(k + 1) + " of " + std::to_string(n));
    if (t[0] == "EndParticles") {
      geo.fail("particle count mismatch: the header says " + std::to_string(n) + " particles, found " +
               std::to_string(k));
    }
    geo.expect_count(t, 6, "particle line (x y z r id tag)");
    const Eigen::Vector3d c(geo.real(t[0], "x"), geo.real(t[1], "y"), geo.real(t[2], "z"));
    const double radius = geo.real(t[3], "radius");
    if (!(radius > 0)) geo.fail("radius " + quoted(t[3]) + " must be positive");
    const std::int64_t id = geo.integer(t[4], "particle id");
    geo.integer(t[5], "tag");
    if (!index_of.emplace(id, static_cast<std::uint32_t>(k)).second) {
      geo.fail("duplicate particle id " + std::to_string(id));
    }
    out.centre.push_back(c);
    out.radius.push_back(radius);
  }
  t = geo.expect_line("EndParticles");
  if (t[0] != "EndParticles") {
    geo.fail("particle count mismatch: expected EndParticles after " + std::to_string(n) + " particles");
  }
  geo.expect_count(t, 1, "EndParticles");

  if (!geo.next(t)) return out;  // no BeginConnect block: no bonds
  if (t[0] != "BeginConnect")
    geo.fail("unexpected " + quoted(t[0]) + " after EndParticles, expected BeginConnect");
  geo.expect_count(t, 1, "BeginConnect");
  t = geo.expect_line("the connection count");
  geo.expect_count(t, 1, "connection count");
  const std::size_t m = geo.count(t[0], "connection count");
  std::unordered_set<std::uint64_t> seen;
  for (std::size_t k = 0; k < m; ++k) {
    t = geo.expect_line("connection " + std::to_string(k + 1) + " of " + std::to_string(m));
    if (t[0] == "EndConnect") {
      geo.fail("connection count mismatch: the header says " + std::to_string(m) + " connections, found " +
               std::to_string(k));
    }
    geo.expect_count(t, 3, "connection line (id1 id2 tag)");
    const std::int64_t id1 = geo.integer(t[0], "particle id");
    const std::int64_t id2 = geo.integer(t[1], "particle id");
    geo.integer(t[2], "tag");
    const auto a = index_of.find(id1);
    if (a == index_of.end()) geo.fail("connection to unknown particle id " + std::to_string(id1));
    const auto b = index_of.find(id2);
    if (b == index_of.end()) geo.fail("connection to unknown particle id " + std::to_string(id2));
    if (id1 == id2) geo.fail("self-connection of particle id " + std::to_string(id1));
    const std::uint32_t i = std::min(a->second, b->second);
    const std::uint32_t j = std::max(a->second, b->second);
    if (!seen.insert((std::uint64_t{i} << 32) | j).second) {
      geo.fail("duplicate connection between particle ids " + std::to_string(id1) + " and " +
               std::to_string(id2));
    }
    out.bonds.push_back({i, j});
  }
  t = geo.expect_line("EndConnect");
  if (t[0] != "EndConnect") {
    geo.fail("connection count mismatch: expected EndConnect after " + std::to_string(m) + " connections");
  }
  geo.expect_count(t, 1, "EndConnect");
  if (geo.next(t)) geo.fail("unexpected " + quoted(t[0]) + " after EndConnect");
  std::sort(out.bonds.begin(), out.bonds.end());
  return out;
}

void write_geo(const std::string& path, const Packing& packing) {
  check_arrays(packing, "write_geo");
  for (const auto& b : packing.bonds) {
    if (b[0] >= packing.centre.size() || b[1] >= packing.centre.size() || b[0] == b[1]) {
      throw std::invalid_argument("write_geo: bond (" + std::to_string(b[0]) + ", " + std::to_string(b[1]) +
                                  ") does not join two distinct particles of " +
                                  std::to_string(packing.centre.size()));
    }
  }
  // A name unique to this process and call, so concurrent writers (MPI ranks filling one cache)
  // never share a temporary file; rename() then replaces `path` atomically.
  static std::atomic<unsigned> counter{0};
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw std::runtime_error(tmp + ": cannot open for writing: " + std::strerror(errno));
  const Box& b = packing.box;
  std::fprintf(f, "LSMGeometry 1.2\nBoundingBox %.17g %.17g %.17g %.17g %.17g %.17g\n", b.lo.x(), b.lo.y(),
               b.lo.z(), b.hi.x(), b.hi.y(), b.hi.z());
  std::fprintf(f, "PeriodicBoundaries 0 0 0\nDimension 3D\nBeginParticles\nSimple\n%zu\n",
               packing.centre.size());
  for (std::size_t i = 0; i < packing.centre.size(); ++i) {
    const Eigen::Vector3d& c = packing.centre[i];
    std::fprintf(f, "%.17g %.17g %.17g %.17g %zu 0\n", c.x(), c.y(), c.z(), packing.radius[i], i);
  }
  std::fprintf(f, "EndParticles\nBeginConnect\n%zu\n", packing.bonds.size());
  for (const auto& bond : packing.bonds) std::fprintf(f, "%" PRIu32 " %" PRIu32 " 0\n", bond[0], bond[1]);
  std::fprintf(f, "EndConnect\n");
  const bool write_ok = std::ferror(f) == 0;
  const bool close_ok = std::fclose(f) == 0;
  if (!write_ok || !close_ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error(tmp + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot rename " + tmp + " to it: " + ec.message());
  }
}

std::string packing_key(const PackingSpec& spec) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64-bit offset basis
  const auto mix = [&h](std::uint64_t word) {
    for (int byte = 0; byte < 8; ++byte) {
      h ^= (word >> (8 * byte)) & 0xffu;
      h *= 1099511628211ull;  // FNV-1a 64-bit prime
    }
  };
  const auto bits = [](double v) {
    std::uint64_t u = 0;
    std::memcpy(&u, &v, sizeof u);
    return u;
  };
  mix(kGeneratorVersion);
  mix(static_cast<std::uint64_t>(spec.particles));
  mix(bits(spec.r_min));
  mix(bits(spec.r_max));
  mix(bits(spec.aspect));
  mix(bits(spec.porosity));
  mix(spec.seed);
  mix(bits(spec.bond_gap));
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, h);
  return buf;
}

Packing load_or_generate(const PackingSpec& spec, const std::string& cache_dir) {
  validate(spec);
  std::filesystem::create_directories(cache_dir);
  const std::string path =
      (std::filesystem::path(cache_dir) / ("packing-" + packing_key(spec) + ".geo")).string();
  // The cache is keyed by the spec and checked by content: the CRC-32 of the file as written sits
  // beside it, and a file that does not match (edited, damaged, or from before the checksums) is
  // generated again rather than trusted on its particle count.
  const std::string crc_path = path + ".crc32";
  const auto file_crc = [](const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return uq::crc32_of(bytes.data(), bytes.size());
  };
  if (std::filesystem::exists(path)) {
    std::ifstream in(crc_path);
    std::uint32_t recorded = 0;
    if (in >> std::hex >> recorded && recorded == file_crc(path)) return read_geo(path);
    std::fprintf(stderr, "rdea: the cached packing %s does not match its checksum: generating it again\n", path.c_str());
  }
  const auto start = std::chrono::steady_clock::now();
  Packing fresh = generate_packing(spec);
  write_geo(path, fresh);
  // Said, because validate makes it too (it needs the packing to check the study against it).
  std::fprintf(stderr, "rdea: generated a packing of %zu spheres at porosity %g in %.2g s; cached as %s\n",
               fresh.centre.size(), spec.porosity,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), path.c_str());
  // A temporary of this process's own (MPI ranks cache the same packing at once: a shared name
  // let one rank rename another's away, and its own rename failed).
  const std::string tmp = crc_path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp);
    out << std::hex << file_crc(path) << '\n';
    if (!out) throw std::runtime_error(crc_path + ": cannot write the packing's checksum");
  }
  std::filesystem::rename(tmp, crc_path);
  return fresh;
}

}  // namespace rdea::dem
