#include "dem/locality.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

namespace rdea::dem {

namespace {

// Spreads the low 21 bits of v so that two zero bits separate each (for 3-D interleaving).
std::uint64_t spread(std::uint64_t v) {
  v &= 0x1fffffULL;
  v = (v | v << 32U) & 0x1f00000000ffffULL;
  v = (v | v << 16U) & 0x1f0000ff0000ffULL;
  v = (v | v << 8U) & 0x100f00f00f00f00fULL;
  v = (v | v << 4U) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2U) & 0x1249249249249249ULL;
  return v;
}

}  // namespace

std::vector<std::uint32_t> morton_order(const std::vector<Vec3>& centres) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (const Vec3& x : centres) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  const double extent = std::max((hi - lo).maxCoeff(), std::numeric_limits<double>::min());
  const double scale = static_cast<double>((1U << 21U) - 1U) / extent;
  std::vector<std::uint64_t> code(centres.size());
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const Vec3 s = (centres[i] - lo) * scale;
    code[i] = spread(static_cast<std::uint64_t>(s.x())) | spread(static_cast<std::uint64_t>(s.y())) << 1U |
              spread(static_cast<std::uint64_t>(s.z())) << 2U;
  }
  std::vector<std::uint32_t> order(centres.size());
  std::iota(order.begin(), order.end(), 0U);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return code[a] < code[b]; });
  return order;
}

void reorder_for_locality(Packing& packing) {
  const std::vector<std::uint32_t> order = morton_order(packing.centre);
  const std::size_t n = order.size();
  std::vector<std::uint32_t> new_index(n);
  std::vector<Vec3> centre(n);
  std::vector<double> radius(n);
  for (std::size_t k = 0; k < n; ++k) {
    new_index[order[k]] = static_cast<std::uint32_t>(k);
    centre[k] = packing.centre[order[k]];
    radius[k] = packing.radius[order[k]];
  }
  for (auto& b : packing.bonds) {
    const std::uint32_t a = new_index[b[0]];
    const std::uint32_t c = new_index[b[1]];
    b = {std::min(a, c), std::max(a, c)};
  }
  std::sort(packing.bonds.begin(), packing.bonds.end());
  packing.centre = std::move(centre);
  packing.radius = std::move(radius);
}

}  // namespace rdea::dem
