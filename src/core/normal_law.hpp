// The contact model's normal law (model.md section 2): a linear spring-dashpot, clamped at no
// attraction, with its parameters per type pair (LinearNormal). It keeps no history but the
// contact's touching bit and reaches no further than touching. Composed with the tangential law
// in contact_laws.hpp (spring_dashpot). SI units.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace pellet::law {

// The normal law's parameters for one contact (a pair of particle types, or a type and a wall).
struct LinearNormal {
  double kn = 1000;  // normal spring (N/m)
  // Normal damping factor the stepper uses: eta_n = cn sqrt(m* kn). cn_law is the continuous
  // law's (from e; t_c and the restitution to reach are that law's); cn equals it unless it was
  // re-derived for the discrete scheme at the run's dt (core/discrete_restitution.hpp).
  double cn = 0, cn_law = 0;
  bool clamp_attractive = true;  // clamp k delta - eta v_n at >= 0 (no dashpot suction)
  // Derived once (make_material): eta_n = cn sqrt(kn) sqrt(m*), so a contact takes one sqrt.
  double cn_sqrt_kn = 0;
};

// Where in the step a contact began (model.md section 2 and the stepper's notes).
//  first_step: the surfaces were apart at the previous step. The contact then began part way
//  through the step, tau = delta / (approach speed) before its end: `onset` = tau / dt of the
//  spring increment, and the dashpot forces, which kick-drift-kick applies over the interval
//  (t - dt/2, t + dt/2), are weighted `damp` = (tau + dt/2) / dt so their impulse covers the
//  time the contact really existed. Without this, a dashpot switching on at full strength
//  biases the restitution by O(dt / t_c), depending on where in a step the contact began.
struct ContactOnset {
  double onset = 1, damp = 1;
};
inline ContactOnset contact_onset(double vn, double delta, double dt, bool first_step) {
  ContactOnset o;
  if (first_step && vn < 0) {
    o.onset = std::min(1.0, delta / (-vn * dt));
    o.damp = o.onset + 0.5;
  }
  return o;
}

// The dashpot cap (System::dashpot_cap, core/stepper.hpp). With it each dashpot of a contact
// keeps (dt^2 / 4) k + (dt / 2) eta <= kDashpotCapFill m_split, m_split = 1 / inv_split the
// contact's share of its bodies' masses, inv_split = sum_k n_k / m_k over its bodies k (n_k: the
// contacts body k touches; tangentially n_k (1 / m_k + R_k^2 / I_k)). Summed over the contacts
// (Cauchy-Schwarz with weights n_k) that makes (dt^2 / 4) K + (dt / 2) D <= kDashpotCapFill M for
// the whole bed, which keeps the half-step scheme stable (for one mode it is the exact limit
// h^2 + 2 d < 4, core/timestep.hpp). Where the contact alone is that stable the cap does not bind,
// so at fine dt and in loose contacts the law is unchanged. inv_split = 0: no cap.
constexpr double kDashpotCapFill = 0.9;
struct DashpotCap {
  double inv_split_n = 0, inv_split_t = 0;  // (1/kg)
  double dt = 0;                            // (s)
};
// c ? a : b through a bit mask: no branch, and the selected value bit for bit.
[[gnu::always_inline]] inline double select_bits(bool c, double a, double b) {
  uint64_t ua, ub;
  std::memcpy(&ua, &a, sizeof ua);
  std::memcpy(&ub, &b, sizeof ub);
  const uint64_t m = -static_cast<uint64_t>(c);
  const uint64_t u = (ua & m) | (ub & ~m);
  double r;
  std::memcpy(&r, &u, sizeof r);
  return r;
}

// eta (kg/s) within the cap for spring k (N/m). Both outcomes are computed and one selected: in a
// dense bed at a coarse dt the cap binds in about half the normal dashpots, in no order a branch
// predictor learns (a branch there cost the dry paper bed 12 % of its step at dt = 1e-5 s).
[[gnu::always_inline]] inline double capped_eta(double eta, double k, double dt, double inv_split) {
  if (!(inv_split > 0)) return eta;
  const double half_k_dt = 0.5 * k * dt;
  const bool fits = (eta + half_k_dt) * dt * inv_split <= 2.0 * kDashpotCapFill;
  const double capped = std::max(2.0 * kDashpotCapFill / (dt * inv_split) - half_k_dt, 0.0);
  return select_bits(fits, eta, capped);
}

// The normal law: f_n = k_n delta - eta_n v_n (N, along n from j to i), eta_n = c_n sqrt(k_n m*),
// clamped at >= 0 with clamp_attractive, eta_n within the cap (DashpotCap). vn: the normal velocity
// of i relative to j (m/s); sqrt_mstar: sqrt(m*) (kg^1/2).
[[gnu::always_inline]] inline double normal_force(const LinearNormal& m, double sqrt_mstar,
                                                  double vn, double delta, const ContactOnset& o,
                                                  const DashpotCap& cap = {}) {
  const double eta_n =
      capped_eta(o.damp * m.cn_sqrt_kn * sqrt_mstar, m.kn, cap.dt, cap.inv_split_n);
  double fn = m.kn * delta - eta_n * vn;
  if (m.clamp_attractive) fn = std::max(fn, 0.0);
  return fn;
}

// The normal law as the contact model composes it (contact_laws.hpp, BaseLaws): its parameters
// are LinearNormal (a base of PairMaterial); it keeps no history (the touching bit is the
// stepper's) and acts only while the surfaces touch.
struct LinearSpringDashpot {
  using Params = LinearNormal;
  static constexpr int history = 0;   // Vec3 per contact
  static constexpr double reach = 0;  // m beyond touching
  [[gnu::always_inline]] static double force(const Params& m, double sqrt_mstar, double vn,
                                             double delta, const ContactOnset& o,
                                             const DashpotCap& cap) {
    return normal_force(m, sqrt_mstar, vn, delta, o, cap);
  }
};

}  // namespace pellet::law
