#include "dem/models/strain_gauges.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dem/models/crack_thresholds.hpp"

namespace rdea::dem {

using nlohmann::json;

namespace {

// The most bands: each needs outer particles on all four faces; 20 bands of a 2:1 prism are
// already less than two of the largest particles high.
constexpr int kMaxGaugeBands = 20;

const char* const kFaceName[kGaugeFaces] = {"x_lo", "x_hi", "y_lo", "y_hi"};

int face_axis(int face) { return face / 2; }  // 0 x, 1 y

}  // namespace

GaugeSpec GaugeSpec::from(const json& params) {
  const auto zone = params.at("gauge_zone").get<std::vector<double>>();
  GaugeSpec s;
  s.zone_lower = zone.at(0);
  s.zone_upper = zone.at(1);
  s.bands = params.at("gauge_bands").get<int>();
  return s;
}

void declare_gauge_params(uq::ParamDecl& d) {
  d.add("gauge_zone", uq::ParamType::number_list).with_unit("1").at_least(0).at_most(1)
      .with_default(json::array({0.25, 0.75}))
      .with_doc("[lower, upper] fractions of the specimen's height (from the bottom) that the lateral strain gauges "
                "span: the middle half by default, half a width or more from the platens.");
  d.add("gauge_bands", uq::ParamType::integer).at_least(1).at_most(kMaxGaugeBands).with_default(3)
      .with_doc("Equal height bands of gauge_zone, each a ring of four gauges: the particles within the largest radius "
                "of a side face, their mean displacement normal to it. The lateral strain is the bands' mean.");
}

void check_gauge_params(const json& p, const std::string& path, uq::Diagnostics& diag) {
  const auto z = p.at("gauge_zone").get<std::vector<double>>();
  if (z.size() != 2 || !(z[0] >= 0 && z[0] < z[1] && z[1] <= 1)) {
    diag.error(uq::pointer_append(path, "gauge_zone"), "must be [lower, upper] with 0 <= lower < upper <= 1");
  }
}

GaugeLayout::GaugeLayout(const std::vector<Vec3>& centre, const std::vector<double>& radius, const GaugeSpec& spec)
    : bands_(spec.bands), sets_(static_cast<std::size_t>(spec.bands * kGaugeFaces)) {
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  double rmax = 0.0;
  for (std::size_t i = 0; i < centre.size(); ++i) {
    lo = lo.cwiseMin(centre[i] - Vec3::Constant(radius[i]));
    hi = hi.cwiseMax(centre[i] + Vec3::Constant(radius[i]));
    rmax = std::max(rmax, radius[i]);
  }
  const double height = hi.z() - lo.z();
  const double z0 = lo.z() + spec.zone_lower * height;
  const double band_height = (spec.zone_upper - spec.zone_lower) * height / spec.bands;
  for (std::size_t i = 0; i < centre.size(); ++i) {
    const double u = (centre[i].z() - z0) / band_height;
    if (!(u >= 0) || u >= spec.bands) continue;
    const int band = std::min(spec.bands - 1, static_cast<int>(u));
    for (int f = 0; f < kGaugeFaces; ++f) {
      const int a = face_axis(f);
      const bool outer = f % 2 == 0 ? centre[i][a] - radius[i] <= lo[a] + rmax : centre[i][a] + radius[i] >= hi[a] - rmax;
      if (outer) sets_[static_cast<std::size_t>(band * kGaugeFaces + f)].push_back(static_cast<std::uint32_t>(i));
    }
  }
  for (int b = 0; b < bands_; ++b) {
    for (int f = 0; f < kGaugeFaces; ++f) {
      if (!set(b, f).empty()) continue;
      std::ostringstream m;
      m << "gauge band " << b + 1 << " of " << bands_ << " has no particle on face " << kFaceName[f] << " (of "
        << centre.size() << " particles): use fewer gauge_bands or a wider gauge_zone";
      throw uq::InputError("/model/gauge_bands", m.str());
    }
  }
}

std::size_t GaugeLayout::smallest_set() const {
  std::size_t n = sets_.empty() ? 0 : sets_.front().size();
  for (const auto& s : sets_) n = std::min(n, s.size());
  return n;
}

StrainGauges::StrainGauges(const GaugeLayout& layout, const std::vector<Vec3>& x) : layout_(layout) {
  for (int b = 0; b < layout.bands(); ++b) {
    for (int f = 0; f < kGaugeFaces; ++f) ref_.push_back(mean(b, f, x));
  }
}

double StrainGauges::mean(int band, int face, const std::vector<Vec3>& x) const {
  const auto& s = layout_.set(band, face);
  const int a = face_axis(face);
  double sum = 0.0;
  for (const std::uint32_t i : s) sum += x[i][a];
  return sum / static_cast<double>(s.size());
}

double StrainGauges::lateral(const std::vector<Vec3>& x) const {
  double sum = 0.0;
  for (int b = 0; b < layout_.bands(); ++b) {
    const double* r = &ref_[static_cast<std::size_t>(b * kGaugeFaces)];
    double band = 0.0;
    for (int a = 0; a < 2; ++a) {  // x (faces 0, 1), then y (faces 2, 3)
      const double lo = mean(b, 2 * a, x) - r[2 * a], hi = mean(b, 2 * a + 1, x) - r[2 * a + 1];
      band += -0.5 * (hi - lo) / (r[2 * a + 1] - r[2 * a]);
    }
    sum += band;
  }
  return sum / static_cast<double>(layout_.bands());
}

std::vector<uq::OutputSpec> gauge_outputs(const std::string& prefix, const std::string& stress) {
  const std::string grid = "axial strain", step = "strain_step";
  return {
      {prefix + "poisson_ratio", uq::OutputKind::scalar, "1",
       "-(slope of the gauges' lateral strain against the axial strain) over the points E is fitted to"},
      {"sigma_ci_cvs", uq::OutputKind::scalar, "Pa",
       "crack initiation, crack volumetric strain method: the " + stress +
           " from which eps_cv = eps_v - (1 - 2 nu) s / E stays beyond its level on the linear part by more than 3 x its "
           "scatter there, up to sigma_cd (sigma_cd if it does not)"},
      {"sigma_ci_cvs_ratio", uq::OutputKind::scalar, "1", "sigma_ci_cvs / the peak"},
      {"sigma_ci_cvs_found", uq::OutputKind::scalar, "1", "1 where eps_cv departed before sigma_cd, else 0"},
      {"sigma_ci_lsr", uq::OutputKind::scalar, "Pa",
       "crack initiation, lateral strain response method: the " + stress +
           " where the line from the origin to the sigma_cd point exceeds the lateral expansion most, if by more than 3 x "
           "the lateral strain's scatter on the linear part (else sigma_cd)"},
      {"sigma_ci_lsr_ratio", uq::OutputKind::scalar, "1", "sigma_ci_lsr / the peak"},
      {"sigma_ci_lsr_found", uq::OutputKind::scalar, "1", "1 where the lateral expansion fell below that line by more than the tolerance, else 0"},
      {"sigma_cd", uq::OutputKind::scalar, "Pa",
       "crack damage: the " + stress + " at the largest volumetric strain up to the peak (the peak without a reversal)"},
      {"sigma_cd_ratio", uq::OutputKind::scalar, "1", "sigma_cd / the peak"},
      {"sigma_cd_reversal", uq::OutputKind::scalar, "1", "1 where the volumetric strain reversed before the peak, else 0"},
      {"first_break_stress", uq::OutputKind::scalar, "Pa",
       "the " + stress + " at the axial strain of the first bond break (the peak if none broke)"},
      {"first_break_ratio", uq::OutputKind::scalar, "1", "first_break_stress / the peak"},
      {"prepeak_cracks", uq::OutputKind::scalar, "1",
       "cracks logged up to the peak's strain (a parallel bond's break, a flat joint's element break: one each)"},
      {"prepeak_tensile_share", uq::OutputKind::scalar, "1",
       "share of prepeak_cracks that opened in tension or bending (break_mode 0 or 2, the bond's tensile fibre); "
       "0 when none broke. Rock: mostly tensile"},
      {prefix + "lateral_strain", uq::OutputKind::series, "1",
       "lateral strain of the gauges on the specimen (compression +, expansion -) on the grid", grid, step},
      {prefix + "volumetric_strain", uq::OutputKind::series, "1",
       "axial strain + 2 x " + prefix + "lateral_strain (compaction +) on the grid", grid, step},
      {"crack_volumetric_strain", uq::OutputKind::series, "1",
       prefix + "volumetric_strain - (1 - 2 nu) s / E, s the " + stress + " (Martin & Chandler 1994), on the grid", grid, step},
      {"cracks_tension", uq::OutputKind::series, "1", "bonds broken in tension (break_mode 0) so far, on the grid", grid, step},
      {"cracks_shear", uq::OutputKind::series, "1", "bonds broken in shear (break_mode 1) so far, on the grid", grid, step},
      {"cracks_bending", uq::OutputKind::series, "1", "bonds broken in bending (break_mode 2) so far, on the grid", grid, step},
      {"cracks_twisting", uq::OutputKind::series, "1", "bonds broken in twisting (break_mode 3) so far, on the grid", grid, step},
  };
}

void write_gauge_outputs(const GaugeTrack& track, const ThresholdInput& in, const BreakLog& log, const std::string& prefix,
                         uq::Outputs& out) {
  // The gauges were read at the same grid points as the stress: the curves have one length.
  const std::size_t n = std::min(in.stress.size(), track.lateral().size());
  const std::vector<double> stress(in.stress.begin(), in.stress.begin() + static_cast<std::ptrdiff_t>(n));
  const std::vector<double> lateral(track.lateral().begin(), track.lateral().begin() + static_cast<std::ptrdiff_t>(n));
  const double nu = poisson_ratio_fit(stress, lateral, in.strain_step, in.peak, in.peak_strain, in.rule).value_or(0.0);
  std::vector<double> vol = volumetric_strain(lateral, in.strain_step);
  std::vector<double> cv = crack_volumetric_strain(vol, stress, in.young, nu);
  const std::size_t k_peak = peak_index(n, in.strain_step, in.peak_strain);
  const CrackDamage cd = crack_damage(vol, stress, k_peak, in.peak);
  const auto ci_cvs = crack_initiation_cvs(cv, stress, in.strain_step, in.peak, in.peak_strain, in.rule, cd.index);
  const double lsr_tolerance =
      kCvsDepartures * linear_scatter(lateral, stress, in.strain_step, in.peak, in.peak_strain, in.rule);
  const double lsr_from = in.rule.kind == ModulusRule::Kind::stress ? in.rule.lower * in.peak : 0.0;
  const auto ci_lsr = crack_initiation_lsr(lateral, stress, cd.index, lsr_tolerance, lsr_from);
  const double first = log.at.empty() ? in.peak : stress_at(stress, in.strain_step, log.at.front());
  const double peak = in.peak > 0 ? in.peak : 1.0;
  out.set(prefix + "poisson_ratio", nu);
  out.set("sigma_ci_cvs", ci_cvs.value_or(cd.stress));
  out.set("sigma_ci_cvs_ratio", ci_cvs.value_or(cd.stress) / peak);
  out.set("sigma_ci_cvs_found", ci_cvs ? 1.0 : 0.0);
  out.set("sigma_ci_lsr", ci_lsr.value_or(cd.stress));
  out.set("sigma_ci_lsr_ratio", ci_lsr.value_or(cd.stress) / peak);
  out.set("sigma_ci_lsr_found", ci_lsr ? 1.0 : 0.0);
  out.set("sigma_cd", cd.stress);
  out.set("sigma_cd_ratio", cd.stress / peak);
  out.set("sigma_cd_reversal", cd.reversal ? 1.0 : 0.0);
  out.set("first_break_stress", first);
  out.set("first_break_ratio", first / peak);
  const PrePeakCracks pre = prepeak_cracks(log.mode, log.at, in.peak_strain);
  out.set("prepeak_cracks", pre.count);
  out.set("prepeak_tensile_share", pre.tensile_share);
  std::vector<std::size_t> marks(track.marks().begin(), track.marks().begin() + static_cast<std::ptrdiff_t>(n));
  auto counts = crack_counts(log.mode, marks);
  out.set_series(prefix + "lateral_strain", lateral);
  out.set_series(prefix + "volumetric_strain", std::move(vol));
  out.set_series("crack_volumetric_strain", std::move(cv));
  out.set_series("cracks_tension", std::move(counts[0]));
  out.set_series("cracks_shear", std::move(counts[1]));
  out.set_series("cracks_bending", std::move(counts[2]));
  out.set_series("cracks_twisting", std::move(counts[3]));
}

}  // namespace rdea::dem
