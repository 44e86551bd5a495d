#include "core/discrete_restitution.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/clamped_damping.hpp"

namespace pellet::law {

double discrete_restitution_at_phase(double h, double c, bool clamp, DashpotVelocity velocity,
                                     double phase, bool cap) {
  PairMaterial m = make_material(1.0, 0.0, 1.0, 0.0, clamp);
  m.cn = m.cn_law = c;
  m.cn_sqrt_kn = c;
  // Body i approaches j along -x: n = +x, overlap delta = R_i + R_j - distance.
  const Vec3 n{1, 0, 0};
  double delta = -phase * h, v = -1, a = 0;
  bool touching = false;
  Vec3 spring{};
  // The cap of a pair that touches nothing else: m_split = 1 / (1/m_i + 1/m_j) = m* = 1.
  DashpotCap dashpot_cap;
  if (cap) dashpot_cap = {1.0, 1.0, h};
  // A contact lasts about pi (undamped) to ~2 c (overdamped) time units: bound the steps far
  // above that.
  const long max_steps = static_cast<long>(100.0 * (4.0 + c) / h) + 100;
  for (long k = 0; k < max_steps; ++k) {
    const double v_half = v + 0.5 * h * a;  // kick-drift-kick, as Stepper
    delta -= h * v_half;
    double a_new = 0;
    if (delta > 0) {
      const double vd = velocity == DashpotVelocity::half_step ? v_half : v_half + 0.5 * h * a;
      const ContactForce f = spring_dashpot(m, 1.0, n, delta, Vec3{vd, 0, 0}, Vec3{v_half, 0, 0}, h,
                                            spring, !touching, dashpot_cap);
      a_new = f.fn;
      touching = true;
    } else if (touching) {
      return v_half;  // apart: no force from here on
    }
    a = a_new;
    v = v_half + 0.5 * h * a;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

DiscreteRestitution discrete_restitution(double h, double c, bool clamp, DashpotVelocity velocity,
                                         int phases, bool cap) {
  DiscreteRestitution r;
  r.lo = INFINITY, r.hi = -INFINITY;
  double sum = 0;
  for (int k = 0; k < phases; ++k) {
    const double e = discrete_restitution_at_phase(h, c, clamp, velocity, (k + 0.5) / phases, cap);
    sum += e;
    r.lo = std::min(r.lo, e), r.hi = std::max(r.hi, e);
  }
  r.mean = sum / phases;
  return r;
}

double discrete_damping_factor(double h, double target, bool clamp, DashpotVelocity velocity,
                               double c_guess, bool cap) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto e_of = [&](double c) {
    return discrete_restitution(h, c, clamp, velocity, kOnsetPhases, cap).mean;
  };
  if (!(e_of(0.0) > target)) return nan;
  double lo = 0, hi = std::max(c_guess, 0.01);
  while (!(e_of(hi) < target)) {
    lo = hi;
    hi *= 2;
    if (hi > 64 * std::max(c_guess, 0.01)) return nan;
  }
  while (hi - lo > 1e-13) {
    const double mid = 0.5 * (lo + hi);
    (e_of(mid) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double law_restitution(const PairMaterial& m) {
  const double z = 0.5 * m.cn_law;
  if (m.clamp_attractive) return clamped_restitution_of_ratio(z);
  // Unclamped: e = exp(-z pi / sqrt(1 - z^2)) underdamped (damping_factor's inverse).
  return z < 1 ? std::exp(-z * kPi / std::sqrt(1 - z * z)) : 0.0;
}

}  // namespace pellet::law

namespace pellet {

std::vector<DiscreteDampingLine> derive_discrete_damping(ContactTable& table,
                                                         const std::vector<double>& type_mass,
                                                         bool with_walls, double dt,
                                                         law::DashpotVelocity velocity, bool cap) {
  std::vector<DiscreteDampingLine> lines;
  auto derive = [&](law::PairMaterial m, double mstar, const std::string& name) {
    DiscreteDampingLine l;
    l.name = name;
    l.h = dt * std::sqrt(m.kn / mstar);
    l.cn_law = m.cn_law;
    l.target = law::law_restitution(m);
    const double c =
        law::discrete_damping_factor(l.h, l.target, m.clamp_attractive, velocity, m.cn_law, cap);
    l.derived = std::isfinite(c);
    l.cn = l.derived ? c : m.cn_law;
    l.e =
        law::discrete_restitution(l.h, l.cn, m.clamp_attractive, velocity, law::kOnsetPhases, cap);
    m.cn = l.cn;
    m.cn_sqrt_kn = m.cn * std::sqrt(m.kn);
    lines.push_back(l);
    return m;
  };
  const int n = table.n_types();
  for (int a = 0; a < n; ++a)
    for (int b = a; b < n; ++b) {
      const double ma = type_mass[a], mb = type_mass[b];
      table.set_pair(a, b,
                     derive(table.pair(a, b), ma * mb / (ma + mb),
                            "type " + std::to_string(a) + " - type " + std::to_string(b)));
    }
  if (with_walls)
    for (int w = 0; w < table.n_wall_materials(); ++w)
      for (int a = 0; a < n; ++a)
        table.set_wall(w, a,
                       derive(table.wall(w, a), type_mass[a],
                              "type " + std::to_string(a) + " - wall " + std::to_string(w)));
  return lines;
}

}  // namespace pellet
