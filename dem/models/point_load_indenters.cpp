#include "dem/models/point_load_indenters.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rdea::dem {

PointIndenters::PointIndenters(const Particles& p, double tip_radius, double strain_rate, double ramp_time,
                               double radius_multiplier)
    : ClosingPair(p, radius_multiplier), tip_(tip_radius) {
  const Box extent = surface_extent(p);
  x_ = 0.5 * (extent.lo.x() + extent.hi.x());
  y_ = 0.5 * (extent.lo.y() + extent.hi.y());
  // The tips touch the particle surfaces nearest to them along the axis: the lowest (highest)
  // point a tip centred on the axis can reach without overlap.
  double lo = extent.hi.z(), hi = extent.lo.z();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double reach = tip_ + p.radius[i], dx = p.x[i].x() - x_, dy = p.x[i].y() - y_;
    const double h2 = reach * reach - dx * dx - dy * dy;
    if (h2 <= 0.0) continue;  // the tip's sphere never meets this particle moving along z
    lo = std::min(lo, p.x[i].z() - std::sqrt(h2) + tip_);
    hi = std::max(hi, p.x[i].z() + std::sqrt(h2) - tip_);
  }
  if (!(lo < hi)) throw std::invalid_argument("point-load tips: no particle lies on the loading axis");
  s_.z_bottom = lo - tip_;
  s_.z_top = hi + tip_;
  s_.height0 = hi - lo;
  ramp_ = {0.5 * strain_rate * s_.height0, ramp_time};
}

void PointIndenters::apply(Particles& p) {
  // A particle overlapping a tip by δ = R_t + r − d is pushed along the centre line by k δ.
  double e = 0.0;
  const std::array<double, 2> z{s_.z_bottom, s_.z_top};
  std::array<double, 2> fz{};
  for (std::size_t w = 0; w < 2; ++w) {
    const Vec3 c(x_, y_, z[w]);
    for (std::uint32_t i : near_[w]) {
      const Vec3 d = p.x[i] - c;
      const double dist = d.norm(), overlap = tip_ + p.radius[i] - dist;
      if (!(overlap > 0.0) || !(dist > 0.0)) continue;
      const Vec3 f = (k_[i] * overlap / dist) * d;
      p.f[i] += f;
      fz[w] += w == 0 ? f.z() : -f.z();
      e += 0.5 * k_[i] * overlap * overlap;
    }
  }
  s_.force_bottom = fz[0];
  s_.force_top = fz[1];
  energy_ = e;
}

void PointIndenters::list_near(const Particles& p, double skin) {
  travel_since_list_ = 0.0;
  for (auto& list : near_) list.clear();
  const std::array<double, 2> z{s_.z_bottom, s_.z_top};
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    for (std::size_t w = 0; w < 2; ++w) {
      const double reach = tip_ + p.radius[i] + skin;
      if ((p.x[i] - Vec3(x_, y_, z[w])).squaredNorm() < reach * reach) near_[w].push_back(i);
    }
  }
}

void PointIndenters::list_mover(std::uint32_t i) {
  for (auto& near : near_) {
    if (std::find(near.begin(), near.end(), i) == near.end()) near.push_back(i);
  }
}

std::size_t PointIndenters::memory_bytes() const {
  return (near_[0].capacity() + near_[1].capacity()) * sizeof(std::uint32_t) + RigidBoundary::memory_bytes();
}

}  // namespace rdea::dem
