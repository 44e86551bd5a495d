// The contact model's normal law (model.md section 2): a linear spring-dashpot, clamped at no
// attraction, with its parameters per type pair (LinearNormal). It keeps no history but the
// contact's touching bit and reaches no further than touching. Composed with the tangential law
// in contact_laws.hpp (spring_dashpot). SI units.
#pragma once
#include <algorithm>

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

// The normal law: f_n = k_n delta - eta_n v_n (N, along n from j to i), eta_n = c_n sqrt(k_n m*),
// clamped at >= 0 with clamp_attractive. vn: the normal velocity of i relative to j (m/s);
// sqrt_mstar: sqrt(m*) (kg^1/2).
[[gnu::always_inline]] inline double normal_force(const LinearNormal& m, double sqrt_mstar,
                                                  double vn, double delta, const ContactOnset& o) {
  const double eta_n = o.damp * m.cn_sqrt_kn * sqrt_mstar;
  double fn = m.kn * delta - eta_n * vn;
  if (m.clamp_attractive) fn = std::max(fn, 0.0);
  return fn;
}

}  // namespace pellet::law
