#pragma once
/// Strain gauges on the specimen itself (docs/theory.md "Crack thresholds"): the lateral strain of
/// a prism between platens from the displacement of its outer particles normal to each side face,
/// in equal height bands of a zone away from the platens — each band a ring of four gauges, like
/// strain gauges round a core or a circumferential chain. The particle sets are chosen once per
/// packing (GaugeLayout); a realization reads them on its recorder's strain grid only
/// (GaugeTrack::sample, O(gauge particles) per grid point, nothing per step). With the curves, the
/// crack thresholds (crack_thresholds.hpp) are declared and written here for dem.ucs and
/// dem.triaxial.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dem/break_log.hpp"
#include "dem/models/modulus_fit.hpp"
#include "dem/simulation.hpp"
#include "dem/types.hpp"
#include "uq/core/diagnostics.hpp"
#include "uq/core/model.hpp"
#include "uq/core/params.hpp"

namespace rdea::dem {

struct GaugeSpec {
  double zone_lower = 0.25, zone_upper = 0.75;  ///< the zone the bands span, fractions of the height from the bottom [-]
  int bands = 3;                                ///< equal height bands in the zone [-]
  static GaugeSpec from(const nlohmann::json& params);
};

/// gauge_zone and gauge_bands, declared once for the tests with gauges, and their check.
void declare_gauge_params(uq::ParamDecl& d);
void check_gauge_params(const nlohmann::json& p, const std::string& path, uq::Diagnostics& diag);

/// Faces of the prism: 0 x_lo, 1 x_hi, 2 y_lo, 3 y_hi.
inline constexpr int kGaugeFaces = 4;

/// The gauges' particles: for each band and face, the particles whose surface lies within r_max
/// (the largest radius) of that face of the particles' extent and whose centre lies in the band.
class GaugeLayout {
 public:
  GaugeLayout() = default;
  /// An empty set is an InputError at /model/gauge_bands (with the count found and the fix).
  GaugeLayout(const std::vector<Vec3>& centre, const std::vector<double>& radius, const GaugeSpec& spec);
  [[nodiscard]] int bands() const { return bands_; }
  [[nodiscard]] bool empty() const { return bands_ == 0; }
  [[nodiscard]] const std::vector<std::uint32_t>& set(int band, int face) const {
    return sets_[static_cast<std::size_t>(band * kGaugeFaces + face)];
  }
  /// Particles in the smallest set.
  [[nodiscard]] std::size_t smallest_set() const;

 private:
  int bands_ = 0;
  std::vector<std::vector<std::uint32_t>> sets_;
};

/// The lateral strain of the gauges now against their reference positions [-], compression +:
/// per band ε_x = −(Δx̄_hi − Δx̄_lo) / (x̄⁰_hi − x̄⁰_lo) (x̄ the mean coordinate of a face's set,
/// Δ its change), ε_y alike, the band's ½(ε_x + ε_y); the mean over the bands.
class StrainGauges {
 public:
  /// The reference: the particles' positions `x` now.
  StrainGauges(const GaugeLayout& layout, const std::vector<Vec3>& x);
  [[nodiscard]] double lateral(const std::vector<Vec3>& x) const;

 private:
  [[nodiscard]] double mean(int band, int face, const std::vector<Vec3>& x) const;
  const GaugeLayout& layout_;
  std::vector<double> ref_;  // per band and face: the set's mean coordinate normal to the face [m]
};

/// What a recorder keeps on its strain grid for the thresholds: the gauges' lateral strain and
/// the breaks logged so far, from 0 at grid point 0 (the reference).
class GaugeTrack {
 public:
  GaugeTrack(const GaugeLayout& layout, const Simulation& sim) : gauges_(layout, sim.particles().x) {}
  /// One grid point: the reading now and `breaks`, the size of the break log.
  void sample(const Simulation& sim, std::size_t breaks) {
    lateral_.push_back(gauges_.lateral(sim.particles().x));
    marks_.push_back(breaks);
  }
  [[nodiscard]] const std::vector<double>& lateral() const { return lateral_; }
  [[nodiscard]] const std::vector<std::size_t>& marks() const { return marks_; }

 private:
  StrainGauges gauges_;
  std::vector<double> lateral_{0.0};
  std::vector<std::size_t> marks_{0};
};

/// The outputs of the gauges and thresholds. `prefix` names the gauges' curves and ν
/// (PREFIXlateral_strain, PREFIXvolumetric_strain, PREFIXpoisson_ratio: "" for dem.ucs, "gauge_"
/// where the names are taken); `stress` says what the stress is ("axial stress", "deviator stress").
std::vector<uq::OutputSpec> gauge_outputs(const std::string& prefix, const std::string& stress);

/// The curve and the test's results the thresholds are read from.
struct ThresholdInput {
  const std::vector<double>& stress;  ///< axial or deviator stress on the grid [Pa]
  double strain_step;                 ///< of the grid [-]
  double peak, peak_strain;           ///< [Pa], [-]
  double young;                       ///< E fitted by `rule` [Pa]
  const ModulusRule& rule;            ///< the points E (and ν) are fitted to
};
/// Writes gauge_outputs(prefix, ·) of `track` and `log` (before write_break_log moves it).
void write_gauge_outputs(const GaugeTrack& track, const ThresholdInput& in, const BreakLog& log, const std::string& prefix,
                         uq::Outputs& out);

}  // namespace rdea::dem
