// Reordering particles along a space-filling (Morton, Z-order) curve so that neighbours in
// space are neighbours in memory: the force loop then reads mostly cached data.
#pragma once
#include <cstdint>
#include <vector>

#include "core/wall_history.hpp"
#include "geometry/vec3.hpp"

namespace pellet {

// Order (new index k holds old particle order[k]) sorting particles by the Morton code of
// their position on a grid of the smallest diameter.
std::vector<uint32_t> space_filling_order(const std::vector<Vec3>& x,
                                          const std::vector<double>& radius);

void permute_wall_history(WallHistory& h, const std::vector<uint32_t>& order);

// Applies `order` to per-particle arrays (arrays of another size are left alone).
template <class... Arrays>
void permute_vectors(const std::vector<uint32_t>& order, Arrays&... arrays) {
  auto one = [&](auto& a) {
    if (a.size() != order.size()) return;
    auto out = a;
    for (size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
    a.swap(out);
  };
  (one(arrays), ...);
}

}  // namespace pellet
