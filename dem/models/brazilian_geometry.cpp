#include "dem/models/brazilian_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "uq/core/diagnostics.hpp"

namespace rdea::dem {

double disc_box_aspect(std::size_t particles, double r_min, double r_max, double porosity, double ratio, double trim) {
  // E[r³] of radii uniform in [r_min, r_max]; the box holds their volume at the porosity.
  const double r3 = r_max > r_min ? (std::pow(r_max, 4) - std::pow(r_min, 4)) / (4.0 * (r_max - r_min)) : std::pow(r_min, 3);
  const double volume = static_cast<double>(particles) * 4.0 / 3.0 * std::numbers::pi * r3 / (1.0 - porosity);
  const double cut = 2.0 * trim * r_max;
  // t = aspect · W, D = W − cut with W = (volume / aspect)^(1/3): a fixed point, contracting since
  // W changes as aspect^(-1/3).
  double aspect = ratio;
  for (int k = 0; k < 60; ++k) {
    const double width = std::cbrt(volume / aspect);
    if (width <= cut) {
      throw uq::InputError("/model/particles", std::to_string(particles) + " particles make a box " +
                                                   uq::format_g(width * 1e3) + " mm wide, and rim_trim cuts " +
                                                   uq::format_g(cut * 1e3) + " mm off its width: use more particles "
                                                                               "or a smaller rim_trim");
    }
    aspect = ratio * (width - cut) / width;
  }
  return aspect;
}

Packing cut_disc(const Packing& box_packing, double trim) {
  const Box& box = box_packing.box;
  const double r_max = *std::max_element(box_packing.radius.begin(), box_packing.radius.end());
  const double xc = 0.5 * (box.lo.x() + box.hi.x()), yc = 0.5 * (box.lo.y() + box.hi.y());
  const double radius = 0.5 * std::min(box.size().x(), box.size().y()) - trim * r_max;
  Packing disc;
  std::vector<std::int64_t> index(box_packing.centre.size(), -1);
  for (std::size_t i = 0; i < box_packing.centre.size(); ++i) {
    const Vec3& c = box_packing.centre[i];
    const double r = box_packing.radius[i];
    if (std::hypot(c.x() - xc, c.y() - yc) + r > radius) continue;
    index[i] = static_cast<std::int64_t>(disc.centre.size());
    disc.centre.emplace_back(c.x(), -c.z(), c.y());  // 90° about x: y' = −z, z' = y
    disc.radius.push_back(r);
  }
  for (const auto& [i, j] : box_packing.bonds) {
    if (index[i] >= 0 && index[j] >= 0) {
      disc.bonds.push_back({static_cast<std::uint32_t>(index[i]), static_cast<std::uint32_t>(index[j])});
    }
  }
  if (disc.centre.size() < 2 || disc.bonds.empty()) {
    throw uq::InputError("/model/rim_trim", "the disc cut " + uq::format_g(trim) + " x the largest radius inside the box holds " +
                                                std::to_string(disc.centre.size()) + " particles and " +
                                                std::to_string(disc.bonds.size()) + " bonds: lower rim_trim or use more particles");
  }
  // The disc's square bounding box (the box's z faces are its faces, now at y = −z).
  disc.box.lo = Vec3(xc - radius, -box.hi.z(), yc - radius);
  disc.box.hi = Vec3(xc + radius, -box.lo.z(), yc + radius);
  return disc;
}

double hondros_hoop(double rho, double alpha) {
  if (alpha <= 0.0) return 1.0;  // point loads: uniform tension along the loaded diameter
  const double r2 = rho * rho;
  const double ring = (1.0 - r2) * std::sin(2.0 * alpha) / (1.0 - 2.0 * r2 * std::cos(2.0 * alpha) + r2 * r2);
  const double arc = std::atan((1.0 + r2) / (1.0 - r2) * std::tan(alpha));
  return (ring - arc) / alpha;
}

double hondros_band_mean(double b, double alpha) {
  constexpr int n = 400;  // even
  const double h = b / n;
  double sum = hondros_hoop(0.0, alpha) + hondros_hoop(b, alpha);
  for (int k = 1; k < n; ++k) sum += (k % 2 == 1 ? 4.0 : 2.0) * hondros_hoop(k * h, alpha);
  return sum * h / 3.0 / b;
}

}  // namespace rdea::dem
