// Contact force laws as stateless inline functions (model.md section 2, Cundall & Strack 1979,
// linear Voigt model). No bookkeeping here: callers pass the contact geometry, the relative
// velocity and the tangential spring, and get forces back. SI units.
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/vec3.hpp"

namespace pellet::law {

constexpr double kPi = 3.14159265358979323846;

// Damping factor c(e) with eta = c(e) sqrt(m* k): exact restitution e for the linear
// spring-dashpot without force clamping: c = 2 |ln e| / sqrt(pi^2 + ln^2 e). c(1) = 0.
inline double damping_factor(double restitution) {
  const double l = std::log(restitution);
  return 2.0 * std::fabs(l) / std::sqrt(kPi * kPi + l * l);
}

// Contact duration of the linear spring-dashpot (model.md section 5):
// t_c = pi / sqrt(k/m* - (eta / (2 m*))^2)  (s). Infinite when overdamped.
inline double contact_duration(double k, double mstar, double eta) {
  const double w2 = k / mstar - (eta / (2 * mstar)) * (eta / (2 * mstar));
  return w2 > 0 ? kPi / std::sqrt(w2) : INFINITY;
}

// Which velocity the stepper's normal dashpot sees at x(t + dt) (core/stepper.hpp; the limits
// of each in core/timestep.hpp):
//  half_step: v(t + dt/2), the velocity that moved the particles (the central-difference
//             scheme of LAMMPS and LIGGGHTS): stable for h^2 + 4 h z < 4 (h = w0 dt);
//  predicted: v(t + dt/2) + dt/2 a(t), an estimate of v(t + dt): h^2 + 8 h z < 4.
enum class DashpotVelocity { half_step, predicted };

// Material of one contact (one pair of particle types, or a particle type and a wall).
struct PairMaterial {
  double kn = 1000;          // normal spring (N/m)
  double kt = 2000.0 / 7.0;  // tangential spring (N/m), default (2/7) kn
  // Normal damping factor the stepper uses: eta_n = cn sqrt(m* kn). cn_law is the continuous
  // law's (from e; t_c and the restitution to reach are that law's); cn equals it unless it was
  // re-derived for the discrete scheme at the run's dt (core/discrete_restitution.hpp).
  double cn = 0, cn_law = 0;
  double ct = 0;                 // tangential damping factor; eta_t = ct sqrt(m* kt)
  double mu = 0.5;               // Coulomb friction coefficient
  bool clamp_attractive = true;  // clamp k delta - eta v_n at >= 0 (no dashpot suction)
  // Derived once (make_material): eta = c sqrt(k) sqrt(m*), so a contact takes one sqrt; and
  // -1 / kt (m/N, 0 when kt = 0) for the slip rule's spring, so a contact takes no division.
  double cn_sqrt_kn = 0, ct_sqrt_kt = 0;
  double neg_inv_kt = -1.0 / (2000.0 / 7.0);
};

inline PairMaterial make_material(double kn, double kt, double restitution, double mu,
                                  bool clamp_attractive = true) {
  PairMaterial m;
  m.kn = kn;
  m.kt = kt;
  m.cn = m.cn_law = damping_factor(restitution);
  m.ct = m.cn;  // eta_t from the same formula with k_t (model.md section 2)
  m.mu = mu;
  m.clamp_attractive = clamp_attractive;
  m.cn_sqrt_kn = m.cn * std::sqrt(kn);
  m.ct_sqrt_kt = m.ct * std::sqrt(kt);
  m.neg_inv_kt = kt > 0 ? -1.0 / kt : 0.0;
  return m;
}

// Result of one spring-dashpot contact: force on the first body and the tangential part.
// V: Vec3, or V4 (core/vec4.hpp) in the pair loop.
template <class V = Vec3>
struct ContactForceT {
  V force;        // total contact force on body i (N) = fn n + ft
  V ft;           // tangential part (N); torque on i is (-R_i n) x ft
  double fn = 0;  // normal force magnitude along n (N), >= 0 when clamped
};
using ContactForce = ContactForceT<Vec3>;

// Linear spring-dashpot normal force + tangential spring with history, dashpot and Coulomb
// slip (model.md section 2).
//  n: unit normal from j to i; delta: overlap (m, > 0); vc: velocity of i relative to j at the
//  contact point (m/s), for the normal dashpot; vc_t: the same for the tangential spring and
//  dashpot (the stepper passes its DashpotVelocity's and the half-step velocity, core/stepper.hpp);
//  xi: tangential spring (m), updated in place: rotated into the current tangent plane (length
//  kept), advanced by v_t dt, and reset on slip to the length that gives the Coulomb force:
//  xi = -(F_t + eta_t v_t) / k_t.
//  first_step: the surfaces were apart at the previous step. The contact then began part way
//  through the step, tau = delta / (approach speed) before its end. The spring increment
//  covers tau only, and the dashpot forces, which kick-drift-kick applies over the interval
//  (t - dt/2, t + dt/2), are weighted (tau + dt/2) / dt so their impulse covers the time the
//  contact really existed. Without this, a dashpot switching on at full strength biases the
//  restitution by O(dt / t_c), depending on where in the step the contact began.
//  sqrt_mstar: the square root of the reduced mass m* (kg^1/2), which the dashpots scale with;
//  spring_dashpot below takes m* itself.
template <class V>
[[gnu::always_inline]] inline ContactForceT<V> spring_dashpot_sqrt_mass(
    const PairMaterial& m, double sqrt_mstar, const V& n, double delta, const V& vc, const V& vc_t,
    double dt, V& xi, bool first_step = false) {
  ContactForceT<V> c;
  const double vn = dot(vc, n);
  double onset = 1, damp = 1;
  if (first_step && vn < 0) {
    onset = std::min(1.0, delta / (-vn * dt));
    damp = onset + 0.5;
  }
  const double sqrt_m = sqrt_mstar;
  const double eta_n = damp * m.cn_sqrt_kn * sqrt_m;
  double fn = m.kn * delta - eta_n * vn;
  if (m.clamp_attractive) fn = std::max(fn, 0.0);
  const V vt = vc_t - dot(vc_t, n) * n;

  // Rotate the spring into the current tangent plane, keeping its length: p = xi - (xi.n) n,
  // xi = p |xi| / |p| = p (1 - u)^(-1/2) with u = (xi.n)^2 / |xi|^2.
  const double xi_len2 = norm2(xi);
  if (xi_len2 > 0) {
    const double c = dot(xi, n);
    const V p = xi - c * n;
    // 1 / |xi|^2 needs only the stored spring, so it does not wait for n. The normal turns by
    // a small angle per step (u ~ angle^2): there the series 1 + u/2 + 3u^2/8 + 5u^3/16 is the
    // rescale to within 35/128 u^4 < 3e-17 (u < 1e-4), without a square root and a division
    // on the contact's longest chain of dependent operations (the pair stage waits on it).
    const double u = c * c * (1.0 / xi_len2);
    if (u < 1e-4) {
      xi = p * (1.0 + u * (0.5 + u * (0.375 + u * 0.3125)));
    } else {
      const double p_len2 = norm2(p);
      xi = p_len2 > 0 ? p * std::sqrt(xi_len2 / p_len2) : V{};
    }
  }
  xi += (onset * dt) * vt;

  const double eta_t = damp * m.ct_sqrt_kt * sqrt_m;
  V ft = -m.kt * xi - eta_t * vt;
  const double ft_max = m.mu * std::max(fn, 0.0);
  const double ft2 = norm2(ft);
  // Coulomb slip, both outcomes computed and one selected: 40 % of the contacts of the rotating
  // paper bed slip, in no order a branch predictor learns. Slip implies ft2 > 0, so the floor
  // under ft2 changes only the unselected value.
  const bool slip = ft2 > ft_max * ft_max;
  const double slip_scale =
      ft_max / std::sqrt(std::max(ft2, std::numeric_limits<double>::denorm_min()));
  ft = select(slip, ft * slip_scale, ft);
  xi = select(slip, select(m.kt > 0, m.neg_inv_kt * (ft + eta_t * vt), V{}), xi);
  c.fn = fn;
  c.ft = ft;
  c.force = fn * n + ft;
  return c;
}

template <class V>
[[gnu::always_inline]] inline ContactForceT<V> spring_dashpot(const PairMaterial& m, double mstar,
                                                              const V& n, double delta, const V& vc,
                                                              const V& vc_t, double dt, V& xi,
                                                              bool first_step = false) {
  return spring_dashpot_sqrt_mass(m, std::sqrt(mstar), n, delta, vc, vc_t, dt, xi, first_step);
}

// Relative velocity of i against j at the contact point (model.md section 2):
// v_c = (v_i - v_j) + w_i x (-a_i n) - w_j x (a_j n), with lever arms a_i, a_j from the centres
// to the contact point. model.md uses a = R; particle pairs here use a_i = d R_i / (R_i + R_j)
// (so a_i + a_j = d, the centre distance), which makes the pair torques conserve angular
// momentum exactly and stays positive for any overlap; it differs from R by O(delta).
// Only the products a n enter: the stepper passes (a_i / d, the centre-to-centre vector).
template <class V>
[[gnu::always_inline]] inline V contact_velocity(const V& vi, const V& wi, double ai, const V& vj,
                                                 const V& wj, double aj, const V& n) {
  return (vi - vj) - ai * cross(wi, n) - aj * cross(wj, n);
}

}  // namespace pellet::law
