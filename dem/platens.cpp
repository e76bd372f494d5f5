#include "dem/platens.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace rdea::dem {

Box surface_extent(const Particles& p) {
  Box b{Vec3::Constant(std::numeric_limits<double>::infinity()), Vec3::Constant(-std::numeric_limits<double>::infinity())};
  for (std::size_t i = 0; i < p.size(); ++i) {
    b.lo = b.lo.cwiseMin(p.x[i] - Vec3::Constant(p.radius[i]));
    b.hi = b.hi.cwiseMax(p.x[i] + Vec3::Constant(p.radius[i]));
  }
  return b;
}

std::vector<double> wall_stiffness(const Particles& p, double radius_multiplier) {
  std::vector<double> k(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double R = radius_multiplier * p.radius[i];
    k[i] = p.young[i] * std::numbers::pi * R * R / p.radius[i];
  }
  return k;
}

Platens::Platens(const Particles& p, const PlatenOptions& options, double radius_multiplier) : opt_(options) {
  if (!std::isfinite(opt_.strain_rate) || opt_.strain_rate == 0.0) {
    throw std::invalid_argument("platen strain rate must be finite and non-zero (negative: the platens move apart)");
  }
  const std::size_t n = p.size();
  const Box extent = surface_extent(p);
  const Vec3 lo = extent.lo, hi = extent.hi;
  s_.z_bottom = lo.z();
  s_.z_top = hi.z();
  s_.height0 = hi.z() - lo.z();
  s_.area = (hi.x() - lo.x()) * (hi.y() - lo.y());
  k_ = wall_stiffness(p, radius_multiplier);
  if (opt_.glue_band > 0.0) {
    is_glued_.assign(n, 0);
    const double x_mid = 0.5 * (lo.x() + hi.x());
    for (std::uint32_t i = 0; i < n; ++i) {
      if (std::abs(p.x[i].x() - x_mid) > opt_.glue_halfwidth) continue;
      const double gap_bottom = p.x[i].z() - p.radius[i] - s_.z_bottom;
      const double gap_top = s_.z_top - p.x[i].z() - p.radius[i];
      if (gap_bottom <= opt_.glue_band) {
        glued_bottom_.push_back(i);
        rest_bottom_.push_back(gap_bottom);
        is_glued_[i] = 1;
      } else if (gap_top <= opt_.glue_band) {
        glued_top_.push_back(i);
        rest_top_.push_back(gap_top);
        is_glued_[i] = 1;
      }
    }
  }
}

double Platens::travel(double t) const {
  // The integral of speed(): quadratic during the ramp, linear after it.
  const double v = 0.5 * opt_.strain_rate * s_.height0;
  const double ramp = opt_.ramp_time;
  if (ramp > 0.0 && t < ramp) return v * t * t / (2.0 * ramp);
  return v * (t - 0.5 * ramp);
}

void Platens::move(double t_mid, double dt) {
  fb_old_ = s_.force_bottom;
  ft_old_ = s_.force_top;
  zb_old_ = s_.z_bottom;
  zt_old_ = s_.z_top;
  const double v = speed(t_mid);
  s_.z_bottom += v * dt;
  s_.z_top -= v * dt;
  travel_since_list_ += std::abs(v) * dt;  // the Verlet criterion's margin: either way
}

void Platens::apply(Particles& p) {
  // Serial over the (surface) particles near the platens.
  double fb = 0.0, ft = 0.0, e = 0.0, kb = 0.0, kt = 0.0;
  for (std::uint32_t i : near_bottom_) {
    const double overlap = s_.z_bottom - (p.x[i].z() - p.radius[i]);
    if (overlap > 0.0) {
      const double force = k_[i] * overlap;
      p.f[i].z() += force;
      fb += force;
      kb += k_[i];
      e += 0.5 * force * overlap;
    }
  }
  for (std::uint32_t i : near_top_) {
    const double overlap = p.x[i].z() + p.radius[i] - s_.z_top;
    if (overlap > 0.0) {
      const double force = k_[i] * overlap;
      p.f[i].z() -= force;
      ft += force;
      kt += k_[i];
      e += 0.5 * force * overlap;
    }
  }
  // Glued particles: a spring from their initial gap, in tension as in compression.
  const auto glued = [&](const std::vector<std::uint32_t>& set, const std::vector<double>& rest, double sign,
                         double z_platen) {
    double total = 0.0;
    for (std::size_t k = 0; k < set.size(); ++k) {
      const std::uint32_t i = set[k];
      const double closing = rest[k] - (sign * (p.x[i].z() - z_platen) - p.radius[i]);
      const double force = k_[i] * closing;
      p.f[i].z() += sign * force;
      total += force;
      e += 0.5 * force * closing;
    }
    return total;
  };
  fb += glued(glued_bottom_, rest_bottom_, 1.0, s_.z_bottom);
  ft += glued(glued_top_, rest_top_, -1.0, s_.z_top);
  s_.force_bottom = fb;
  s_.force_top = ft;
  s_.stiffness_bottom = kb;
  s_.stiffness_top = kt;
  energy_ = e;
}

void Platens::list_near(const Particles& p, double skin) {
  travel_since_list_ = 0.0;
  near_bottom_.clear();
  near_top_.clear();
  const auto n = static_cast<std::uint32_t>(p.size());
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!is_glued_.empty() && is_glued_[i] != 0U) continue;
    if (p.x[i].z() - p.radius[i] - skin < s_.z_bottom) near_bottom_.push_back(i);
    if (p.x[i].z() + p.radius[i] + skin > s_.z_top) near_top_.push_back(i);
  }
}

void Platens::list_near_both(std::uint32_t i) {
  if (!is_glued_.empty() && is_glued_[i] != 0U) return;
  for (auto* near : {&near_bottom_, &near_top_}) {
    if (std::find(near->begin(), near->end(), i) == near->end()) near->push_back(i);
  }
}

double Platens::max_stiffness() const {
  double k_max = 0.0;
  for (double k : k_) k_max = std::max(k_max, k);
  return k_max;
}

std::size_t Platens::memory_bytes() const {
  return (near_bottom_.capacity() + near_top_.capacity() + glued_bottom_.capacity() + glued_top_.capacity()) *
             sizeof(std::uint32_t) +
         (k_.capacity() + rest_bottom_.capacity() + rest_top_.capacity()) * sizeof(double) + is_glued_.capacity();
}

}  // namespace rdea::dem
