// The contact model's base laws as stateless inline functions (model.md section 2, Cundall &
// Strack 1979, linear Voigt model), each in its own header with the parameters it owns per type
// pair:
//  - normal_law.hpp (LinearNormal, normal_force): a spring-dashpot, clamped at no attraction;
//    no history but the contact's state bit, no reach beyond touching;
//  - tangential_law.hpp (CoulombTangential, tangential_force): a spring with a dashpot and
//    Coulomb slip; its history is one Vec3 per contact, the spring (NeighborList::spring,
//    WallSlot::spring), no reach beyond touching.
// spring_dashpot here composes them for one contact, pairs and walls alike; PairMaterial is both
// laws' parameters. The laws composed in at compile time after them (rolling resistance,
// cohesion) are in rolling_resistance.hpp and cohesion.hpp. No bookkeeping here: callers pass
// the contact geometry, the relative velocity and the history, and get forces back. SI units.
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/normal_law.hpp"
#include "core/tangential_law.hpp"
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

// Material of one contact: both base laws' parameters.
struct PairMaterial : LinearNormal, CoulombTangential {};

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

// One contact of the base laws: the normal force, then the tangential force it caps.
//  n: unit normal from j to i; delta: overlap (m, > 0); vc: velocity of i relative to j at the
//  contact point (m/s), for the normal dashpot; vc_t: the same for the tangential spring and
//  dashpot (the stepper passes its DashpotVelocity's and the half-step velocity,
//  core/stepper.hpp); xi: the tangential spring (m), updated in place; first_step: the surfaces
//  were apart at the previous step (contact_onset). sqrt_mstar: the square root of the reduced
//  mass m* (kg^1/2), which the dashpots scale with; spring_dashpot below takes m* itself.
//  cap: the dashpots' cap (normal_law.hpp's DashpotCap; none by default).
template <class V>
[[gnu::always_inline]] inline ContactForceT<V> spring_dashpot_sqrt_mass(
    const PairMaterial& m, double sqrt_mstar, const V& n, double delta, const V& vc, const V& vc_t,
    double dt, V& xi, bool first_step = false, const DashpotCap& cap = {}) {
  ContactForceT<V> c;
  const double vn = dot(vc, n);
  const ContactOnset o = contact_onset(vn, delta, dt, first_step);
  c.fn = normal_force(m, sqrt_mstar, vn, delta, o, cap);
  c.ft = tangential_force(m, sqrt_mstar, n, vc_t, dt, o, c.fn, xi, cap);
  c.force = c.fn * n + c.ft;
  return c;
}

template <class V>
[[gnu::always_inline]] inline ContactForceT<V> spring_dashpot(const PairMaterial& m, double mstar,
                                                              const V& n, double delta, const V& vc,
                                                              const V& vc_t, double dt, V& xi,
                                                              bool first_step = false,
                                                              const DashpotCap& cap = {}) {
  return spring_dashpot_sqrt_mass(m, std::sqrt(mstar), n, delta, vc, vc_t, dt, xi, first_step, cap);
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
