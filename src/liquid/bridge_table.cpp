// Building and self-checking the liquid-bridge force table (see bridge_table.hpp).
#include "liquid/bridge_table.hpp"

#include <chrono>
#include <cstdint>
#include <stdexcept>

#include "liquid/toroidal.hpp"

namespace pellet::liquid {

BridgeTable::BridgeTable(const BridgeParams& params, double vstar_min, double vstar_max, int n_v,
                         int n_s)
    : params_(params),
      gamma_(params.gamma),
      vstar_min_(vstar_min),
      vstar_max_(vstar_max),
      n_v_(n_v),
      n_s_(n_s) {
  if (!(vstar_min > 0) || !(vstar_max > vstar_min) || n_v < 4 || n_s < 4)
    throw std::invalid_argument("BridgeTable: need 0 < vstar_min < vstar_max and n_v, n_s >= 4");
  const auto t0 = std::chrono::steady_clock::now();
  x0_ = std::log(vstar_min);
  const double dx = (std::log(vstar_max) - x0_) / (n_v - 1);
  inv_dx_ = 1 / dx;
  sc_.resize(n_v);
  f_.resize(static_cast<size_t>(n_v) * n_s);
  for (int i = 0; i < n_v; ++i) {
    const double vstar = std::exp(x0_ + i * dx);
    sc_[i] = liquid::rupture_gap_star(vstar, params);
    for (int j = 0; j < n_s; ++j)
      f_[static_cast<size_t>(i) * n_s + j] =
          closure_force_star(vstar, sc_[i] * j / (n_s - 1), params, false);
  }

  // Self-check on pseudo-random off-grid points (fixed seed: the same table every run).
  uint64_t state = 0x9E3779B97F4A7C15ull;
  auto uniform = [&state]() {  // splitmix64 -> [0, 1)
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return double(z >> 11) * 0x1.0p-53;
  };
  const int n_vs = 4 * n_v, n_per_v = 8;
  for (int k = 0; k < n_vs; ++k) {
    const double vstar = std::exp(x0_ + uniform() * (n_v - 1) * dx);
    const double sc_direct = liquid::rupture_gap_star(vstar, params);
    const double sc_table = rupture_gap_star(vstar);
    if (sc_direct > 0)
      max_rupture_rel_error_ =
          std::max(max_rupture_rel_error_, std::fabs(sc_table - sc_direct) / sc_direct);
    const double f_contact = liquid::force_star(vstar, 0.0, params);
    if (!(f_contact > 0)) continue;
    const double s_top = std::min(sc_direct, sc_table);
    for (int m = 0; m < n_per_v; ++m) {
      const double s = (m == 0 ? 0.0 : uniform()) * s_top;
      const double err = std::fabs(force_star(vstar, s) - liquid::force_star(vstar, s, params));
      max_rel_error_ = std::max(max_rel_error_, err / f_contact);
      ++samples_;
    }
  }
  build_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace pellet::liquid
