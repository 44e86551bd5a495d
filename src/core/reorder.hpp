// Reordering particles along a space-filling (Morton, Z-order) curve so that neighbours in
// space are neighbours in memory: the force loop then reads mostly cached data.
#pragma once
#include <algorithm>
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

// Applies `order` (new row k = old row order[k]) to the rows of `per` consecutive elements of
// a, in place: it follows the permutation's cycles, moving each row once, so no copy of the
// array is made (a copy of System::partner_data alone is 128 B per particle, the largest
// transient of a step). `done`: scratch, one bit per row. Arrays of another size are left alone.
template <class T>
void permute_rows_in_place(std::vector<T>& a, size_t per, const std::vector<uint32_t>& order,
                           std::vector<bool>& done) {
  const size_t n = order.size();
  if (a.size() != n * per || n == 0) return;
  done.assign(n, false);
  std::vector<T> row(per);
  for (size_t first = 0; first < n; ++first) {
    if (done[first]) continue;
    done[first] = true;
    if (order[first] == first) continue;
    std::move(a.begin() + first * per, a.begin() + (first + 1) * per, row.begin());
    for (size_t k = first;;) {
      const size_t from = order[k];
      if (from == first) {
        std::move(row.begin(), row.end(), a.begin() + k * per);
        break;
      }
      std::move(a.begin() + from * per, a.begin() + (from + 1) * per, a.begin() + k * per);
      done[from] = true;
      k = from;
    }
  }
}

// Applies `order` to per-particle arrays in place (arrays of another size are left alone).
template <class... Arrays>
void permute_vectors(const std::vector<uint32_t>& order, Arrays&... arrays) {
  std::vector<bool> done;
  (permute_rows_in_place(arrays, 1, order, done), ...);
}

}  // namespace pellet
