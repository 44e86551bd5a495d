// The contact model's base laws as stateless inline functions (model.md section 2, Cundall &
// Strack 1979, linear Voigt model), each in its own header with the parameters it owns per type
// pair:
//  - normal_law.hpp (LinearNormal, normal_force): a spring-dashpot, clamped at no attraction;
//    no history but the contact's state bit, no reach beyond touching;
//  - tangential_law.hpp (CoulombTangential, tangential_force): a spring with a dashpot and
//    Coulomb slip; its history is one Vec3 per contact, the spring (NeighborList::spring,
//    WallSlot::spring), no reach beyond touching.
// BaseLaws here composes a normal and a tangential law at compile time for one contact, pairs
// and walls alike (the Stepper's Base parameter; SpringDashpotCoulomb, the two above, is the
// default, and spring_dashpot calls it); PairMaterial holds both laws' parameters. The laws
// composed in after them (rolling resistance, cohesion) are in rolling_resistance.hpp and
// cohesion.hpp. No bookkeeping here: callers pass the contact geometry, the relative velocity and
// the history, and get forces back. SI units.
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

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

// The base laws of a contact model: a normal law and a tangential law, composed at compile time.
// A law is a type with
//   using Params = ...;                its parameters per type pair, a base of PairMaterial;
//   static constexpr int history;      the Vec3 it keeps per contact (the normal law none, the
//                                      tangential law one: the spring the pair list and the wall
//                                      slots hold);
//   static constexpr double reach;     how far beyond touching it acts (m): 0, the stepper
//                                      evaluates the base laws only where the surfaces touch (a
//                                      law that reaches further composes as cohesion does);
//   static force(...)                  the normal force magnitude (LinearSpringDashpot::force), or
//                                      the tangential force for that normal force
//                                      (CoulombSpring::force).
// contact() evaluates one contact: the normal force, then the tangential force it caps.
//  n: unit normal from j to i; delta: overlap (m, > 0); vc: velocity of i relative to j at the
//  contact point (m/s), for the normal dashpot; vc_t: the same for the tangential spring and
//  dashpot (the stepper passes its DashpotVelocity's and the half-step velocity,
//  core/stepper.hpp); xi: the tangential spring (m), updated in place; first_step: the surfaces
//  were apart at the previous step (contact_onset). sqrt_mstar: the square root of the reduced
//  mass m* (kg^1/2), which the dashpots scale with. cap: the dashpots' cap (normal_law.hpp's
//  DashpotCap; none by default).
template <class Normal, class Tangential>
struct BaseLaws {
  static_assert(std::is_base_of_v<typename Normal::Params, PairMaterial> &&
                    std::is_base_of_v<typename Tangential::Params, PairMaterial>,
                "a base law's parameters are part of PairMaterial (the contact table's entry)");
  static_assert(Normal::history == 0 && Tangential::history == 1,
                "the pair list and the wall slots hold one Vec3 per contact, the tangential "
                "spring; a law with more history composes as rolling resistance does");
  static constexpr int history = Normal::history + Tangential::history;
  static constexpr double reach = std::max(Normal::reach, Tangential::reach);

  template <class V>
  [[gnu::always_inline]] static ContactForceT<V> contact(const PairMaterial& m, double sqrt_mstar,
                                                         const V& n, double delta, const V& vc,
                                                         const V& vc_t, double dt, V& xi,
                                                         bool first_step = false,
                                                         const DashpotCap& cap = {}) {
    ContactForceT<V> c;
    const double vn = dot(vc, n);
    const ContactOnset o = contact_onset(vn, delta, dt, first_step);
    c.fn = Normal::force(m, sqrt_mstar, vn, delta, o, cap);
    c.ft = Tangential::force(m, sqrt_mstar, n, vc_t, dt, o, c.fn, xi, cap);
    c.force = c.fn * n + c.ft;
    return c;
  }
};

// model.md section 2's laws: the linear spring-dashpot and the Coulomb spring.
using SpringDashpotCoulomb = BaseLaws<LinearSpringDashpot, CoulombSpring>;

// One contact of SpringDashpotCoulomb (BaseLaws::contact) for reduced mass mstar (kg).
template <class V>
[[gnu::always_inline]] inline ContactForceT<V> spring_dashpot(const PairMaterial& m, double mstar,
                                                              const V& n, double delta, const V& vc,
                                                              const V& vc_t, double dt, V& xi,
                                                              bool first_step = false,
                                                              const DashpotCap& cap = {}) {
  return SpringDashpotCoulomb::contact(m, std::sqrt(mstar), n, delta, vc, vc_t, dt, xi, first_step,
                                       cap);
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
