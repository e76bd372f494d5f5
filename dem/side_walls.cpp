#include "dem/side_walls.hpp"

#include <algorithm>
#include <cmath>

#include "dem/energy_report.hpp"

namespace rdea::dem {

namespace {
constexpr int axis_of(int k) { return k / 2; }
/// +1 for the lower wall of an axis (inward is +), −1 for the upper one.
constexpr double inward(int k) { return k % 2 == 0 ? 1.0 : -1.0; }
}  // namespace

SideWalls::SideWalls(const Particles& p, double radius_multiplier) : RigidBoundary(p, radius_multiplier) {
  const Box extent = surface_extent(p);
  s_.position = {extent.lo.x(), extent.hi.x(), extent.lo.y(), extent.hi.y()};
}

void SideWalls::move(double /*t_mid*/, double dt) {
  old_position_ = s_.position;
  old_force_ = s_.force;
  for (int k = 0; k < kSideWalls; ++k) {
    const auto w = static_cast<std::size_t>(k);
    s_.position[w] += inward(k) * speed_[w] * dt;
    travel_[w] += std::abs(speed_[w]) * dt;
    travel_since_list_ = std::max(travel_since_list_, travel_[w]);
  }
}

void SideWalls::apply(Particles& p) {
  double e = 0.0;
  for (int k = 0; k < kSideWalls; ++k) {
    const auto w = static_cast<std::size_t>(k);
    const int a = axis_of(k);
    const double sign = inward(k), wall = s_.position[w];
    double force = 0.0, stiffness = 0.0;
    for (std::uint32_t i : near_[w]) {
      // Overlap of particle i's surface past the wall, measured inward.
      const double overlap = sign * (wall - p.x[i][a]) + p.radius[i];
      if (overlap > 0.0) {
        const double f = k_[i] * overlap;
        p.f[i][a] += sign * f;
        force += f;
        stiffness += k_[i];
        e += 0.5 * f * overlap;
      }
    }
    s_.force[w] = force;
    s_.contact_stiffness[w] = stiffness;
  }
  energy_ = e;
}

void SideWalls::add_work() {
  for (int k = 0; k < kSideWalls; ++k) {
    const auto w = static_cast<std::size_t>(k);
    work_ += 0.5 * (old_force_[w] + s_.force[w]) * inward(k) * (s_.position[w] - old_position_[w]);
  }
}

void SideWalls::list_near(const Particles& p, double skin) {
  travel_since_list_ = 0.0;
  travel_.fill(0.0);
  for (auto& list : near_) list.clear();
  const auto n = static_cast<std::uint32_t>(p.size());
  for (std::uint32_t i = 0; i < n; ++i) {
    for (int k = 0; k < kSideWalls; ++k) {
      const auto w = static_cast<std::size_t>(k);
      if (inward(k) * (s_.position[w] - p.x[i][axis_of(k)]) + p.radius[i] + skin > 0.0) near_[w].push_back(i);
    }
  }
}

void SideWalls::list_mover(std::uint32_t i) {
  for (auto& near : near_) {
    if (std::find(near.begin(), near.end(), i) == near.end()) near.push_back(i);
  }
}

void SideWalls::report_work(EnergyReport& e) const { e.wall_work += work_; }

std::size_t SideWalls::memory_bytes() const {
  std::size_t b = RigidBoundary::memory_bytes();
  for (const auto& list : near_) b += list.capacity() * sizeof(std::uint32_t);
  return b;
}

}  // namespace rdea::dem
