#include "core/reorder.hpp"

#include <algorithm>
#include <cmath>

namespace pellet {
namespace {
// Spreads the low 21 bits of v so that two zero bits separate each (for 3-d Morton codes).
uint64_t spread3(uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
}  // namespace

std::vector<uint32_t> space_filling_order(const std::vector<Vec3>& x,
                                          const std::vector<double>& radius) {
  const size_t n = x.size();
  std::vector<uint32_t> order(n);
  if (n == 0) return order;
  Vec3 lo = x[0];
  double rmin = radius[0];
  for (size_t i = 0; i < n; ++i) {
    lo = {std::min(lo.x, x[i].x), std::min(lo.y, x[i].y), std::min(lo.z, x[i].z)};
    rmin = std::min(rmin, radius[i]);
  }
  const double cell = 2 * rmin;
  auto q = [&](double v, double o) {
    return static_cast<uint64_t>(std::clamp(std::floor((v - o) / cell), 0.0, double(0x1fffff)));
  };
  std::vector<std::pair<uint64_t, uint32_t>> key(n);
  for (size_t i = 0; i < n; ++i)
    key[i] = {
        spread3(q(x[i].x, lo.x)) | spread3(q(x[i].y, lo.y)) << 1 | spread3(q(x[i].z, lo.z)) << 2,
        static_cast<uint32_t>(i)};
  std::sort(key.begin(), key.end());
  for (size_t k = 0; k < n; ++k) order[k] = key[k].second;
  return order;
}

void permute_wall_history(WallHistory& h, const std::vector<uint32_t>& order) {
  std::vector<bool> done;
  permute_rows_in_place(h.slots, kWallSlots, order, done);
  if (h.width > 0) permute_rows_in_place(h.history, kWallSlots * size_t(h.width), order, done);
}

}  // namespace pellet
