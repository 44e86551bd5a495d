// Precomputed liquid-bridge force table: the engine's per-contact fast path (no root find, no
// allocation). Built once at start-up for one BridgeParams (contact angle, closure, rupture).
//
// Layout: nodes x_i = ln V* uniform on [ln vstar_min, ln vstar_max] (n_v nodes) and
// t_j = s / s_c(V*) uniform on [0, 1] (n_s nodes). Stored: s_c(x_i) and F*(x_i, t_j) =
// F / (gamma r_eff). Lookup: 4-point (cubic Lagrange) interpolation in x for s_c, then a 4 x 4
// tensor-product cubic Lagrange in (x, t) for F*. Scaling the gap by s_c makes rupture the
// fixed line t = 1, so no cell straddles it. For the toroidal closure the table holds eq. 1
// unclamped (smooth through the zero crossing near rupture at theta ~ 0) and the lookup clamps
// at 0 afterwards, so the clamp adds no interpolation error. V* outside [vstar_min, vstar_max]
// is clamped to the range (covers() tells); gaps <= 0 use t = 0; t > 1 gives 0.
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

#include "liquid/bridge.hpp"

namespace pellet::liquid {

class BridgeTable {
 public:
  // n_v, n_s >= 4. Measures its own interpolation error on off-grid points (see below).
  BridgeTable(const BridgeParams& params, double vstar_min, double vstar_max, int n_v = 96,
              int n_s = 96);

  // Attractive force magnitude [N] >= 0 (as bridge_force_direct).
  double force(double r_eff, double volume, double gap) const {
    const double inv_r = 1 / r_eff;
    return gamma_ * r_eff * force_star(volume * inv_r * inv_r * inv_r, gap * inv_r);
  }
  // Rupture gap S_c [m].
  double rupture_gap(double r_eff, double volume) const {
    return r_eff * rupture_gap_star(volume / (r_eff * r_eff * r_eff));
  }

  // Per-bridge precomputation: everything that depends on (r_eff, V) only, which stay fixed
  // while a bridge lives. The engine may keep one in the contact history (64 bytes) and call
  // force(prepared, gap): no log, no division, one 4 x 4 stencil.
  struct Prepared {
    const double* rows = nullptr;  // first table row of the V* stencil
    double wx[4] = {0, 0, 0, 0};   // V* interpolation weights
    double rupture_gap = 0;        // S_c [m]
    double t_scale = 0;            // (n_s - 1) / S_c [1/m]
    double force_scale = 0;        // gamma r_eff [N]
  };
  Prepared prepare(double r_eff, double volume) const {
    Prepared b;
    int bx;
    stencil(x_coord(volume / (r_eff * r_eff * r_eff)), n_v_, bx, b.wx);
    const double* sc = &sc_[bx];
    const double s_c = b.wx[0] * sc[0] + b.wx[1] * sc[1] + b.wx[2] * sc[2] + b.wx[3] * sc[3];
    b.rows = &f_[static_cast<size_t>(bx) * n_s_];
    b.rupture_gap = s_c * r_eff;
    b.t_scale = s_c > 0 ? (n_s_ - 1) / b.rupture_gap : 0.0;
    b.force_scale = gamma_ * r_eff;
    return b;
  }
  // Force [N] of a prepared bridge at surface gap [m]; same value as force(r_eff, V, gap).
  double force(const Prepared& b, double gap) const {
    int bt;
    double wt[4];
    if (!gap_stencil(gap, b.rupture_gap, b.t_scale, bt, wt)) return 0.0;
    double f = 0;
    for (int k = 0; k < 4; ++k) {
      const double* row = b.rows + k * n_s_ + bt;
      f += b.wx[k] * (wt[0] * row[0] + wt[1] * row[1] + wt[2] * row[2] + wt[3] * row[3]);
    }
    return b.force_scale * std::max(f, 0.0);
  }

  // One bridge's force against the gap alone: the four V* rows of its stencil combined once,
  // F*(V*, t_j) on the n_s gap nodes, so a lookup is one 4-point stencil instead of 4 x 4 (the
  // engine's per-type-pair bridges, core/bridge_cohesion.hpp). The same force as
  // force(Prepared, gap) up to the order of the sums (round-off, ~1e-16 relative).
  struct Row {
    std::vector<double> f;                                 // F* at the bridge's V*, n_s gap nodes
    double rupture_gap = 0, t_scale = 0, force_scale = 0;  // as in Prepared
  };
  Row row(const Prepared& b) const {
    Row r;
    r.f.resize(n_s_);
    for (int t = 0; t < n_s_; ++t)
      r.f[t] = b.wx[0] * b.rows[t] + b.wx[1] * b.rows[n_s_ + t] + b.wx[2] * b.rows[2 * n_s_ + t] +
               b.wx[3] * b.rows[3 * n_s_ + t];
    r.rupture_gap = b.rupture_gap;
    r.t_scale = b.t_scale;
    r.force_scale = b.force_scale;
    return r;
  }
  double force(const Row& r, double gap) const {
    int bt;
    double wt[4];
    if (!gap_stencil(gap, r.rupture_gap, r.t_scale, bt, wt)) return 0.0;
    const double* q = r.f.data() + bt;
    return r.force_scale * std::max(wt[0] * q[0] + wt[1] * q[1] + wt[2] * q[2] + wt[3] * q[3], 0.0);
  }

  // Dimensionless forms: F / (gamma r_eff) at V* and s = S / r_eff; s_c(V*).
  double force_star(double vstar, double s) const {
    int bx;
    double wx[4];
    stencil(x_coord(vstar), n_v_, bx, wx);
    const double* sc = &sc_[bx];
    const double s_c = wx[0] * sc[0] + wx[1] * sc[1] + wx[2] * sc[2] + wx[3] * sc[3];
    s = std::max(s, 0.0);
    if (s > s_c) return 0.0;
    int bt;
    double wt[4];
    stencil(s / s_c * (n_s_ - 1), n_s_, bt, wt);
    double f = 0;
    for (int k = 0; k < 4; ++k) {
      const double* row = &f_[(bx + k) * n_s_ + bt];
      f += wx[k] * (wt[0] * row[0] + wt[1] * row[1] + wt[2] * row[2] + wt[3] * row[3]);
    }
    return std::max(f, 0.0);
  }
  double rupture_gap_star(double vstar) const {
    int bx;
    double wx[4];
    stencil(x_coord(vstar), n_v_, bx, wx);
    const double* sc = &sc_[bx];
    return wx[0] * sc[0] + wx[1] * sc[1] + wx[2] * sc[2] + wx[3] * sc[3];
  }

  // Largest |F_table - F_direct| / F_direct(V*, 0) over off-grid sample points (V* log-uniform
  // in the range, s uniform in [0, s_c)), measured at build time.
  double max_relative_error() const { return max_rel_error_; }
  // Largest |s_c,table - s_c,direct| / s_c,direct over the same sample V*.
  double max_rupture_relative_error() const { return max_rupture_rel_error_; }
  double build_seconds() const { return build_seconds_; }  // wall time of the constructor
  int samples() const { return samples_; }
  bool covers(double vstar) const { return vstar >= vstar_min_ && vstar <= vstar_max_; }
  double vstar_min() const { return vstar_min_; }
  double vstar_max() const { return vstar_max_; }
  const BridgeParams& params() const { return params_; }

 private:
  // Fractional node coordinate of ln V*, clamped to the table.
  double x_coord(double vstar) const {
    const double fx = (std::log(vstar) - x0_) * inv_dx_;
    return std::min(std::max(fx, 0.0), double(n_v_ - 1));  // NaN-safe order: vstar <= 0 -> 0
  }
  // Gap stencil of a prepared bridge (gaps <= 0 use t = 0); false from rupture on (force 0).
  bool gap_stencil(double gap, double rupture_gap, double t_scale, int& bt, double wt[4]) const {
    gap = std::max(gap, 0.0);
    if (!(gap <= rupture_gap)) return false;
    stencil(gap * t_scale, n_s_, bt, wt);
    return true;
  }
  // 4-point Lagrange weights for fractional node coordinate u in [0, n - 1]; stencil nodes
  // base..base+3, base clamped so the stencil stays inside the table (one-sided at the ends).
  static void stencil(double u, int n, int& base, double w[4]) {
    int i = static_cast<int>(u);
    base = std::min(std::max(i - 1, 0), n - 4);
    const double f = u - base - 1;  // position relative to node base + 1
    const double fm1 = f - 1, fm2 = f - 2, fp1 = f + 1;
    w[0] = -f * fm1 * fm2 * (1.0 / 6);
    w[1] = fp1 * fm1 * fm2 * 0.5;
    w[2] = -fp1 * f * fm2 * 0.5;
    w[3] = fp1 * f * fm1 * (1.0 / 6);
  }

  BridgeParams params_;
  double gamma_;
  double vstar_min_, vstar_max_;
  int n_v_, n_s_;
  double x0_, inv_dx_;
  std::vector<double> sc_;  // s_c at the x nodes [n_v]
  std::vector<double> f_;   // F* [n_v x n_s], row-major in x
  double max_rel_error_ = 0, max_rupture_rel_error_ = 0, build_seconds_ = 0;
  int samples_ = 0;
};

}  // namespace pellet::liquid
