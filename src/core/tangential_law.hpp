// The contact model's tangential law (model.md section 2): a spring with a dashpot and Coulomb
// slip, with its parameters per type pair (CoulombTangential). Its history is one Vec3 per
// contact, the spring xi (NeighborList::spring, WallSlot::spring: zero while the contact has no
// state, carried over list rebuilds, saved in checkpoints); it reaches no further than touching.
// Composed with the normal law in contact_laws.hpp (spring_dashpot). SI units.
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/normal_law.hpp"
#include "geometry/vec3.hpp"

namespace pellet::law {

// The tangential law's parameters for one contact.
struct CoulombTangential {
  double kt = 2000.0 / 7.0;  // tangential spring (N/m), default (2/7) kn
  double ct = 0;             // tangential damping factor; eta_t = ct sqrt(m* kt)
  double mu = 0.5;           // Coulomb friction coefficient
  // Derived once (make_material): ct sqrt(kt); -1 / kt (m/N, 0 when kt = 0) for the slip
  // rule's spring, so a contact takes no division.
  double ct_sqrt_kt = 0;
  double neg_inv_kt = -1.0 / (2000.0 / 7.0);
};

// The tangential law: the spring xi (m), updated in place: rotated into the current tangent
// plane (length kept), advanced by v_t dt (the part of the step the contact existed), and on
// slip reset to the length that gives the Coulomb force, xi = -(F_t + eta_t v_t) / k_t; returns
// F_t = -k_t xi - eta_t v_t, |F_t| <= mu max(fn, 0) (N), eta_t within the cap (DashpotCap).
// vc_t: the contact velocity for the spring and dashpot (the half-step one, core/stepper.hpp).
template <class V>
[[gnu::always_inline]] inline V tangential_force(const CoulombTangential& m, double sqrt_mstar,
                                                 const V& n, const V& vc_t, double dt,
                                                 const ContactOnset& o, double fn, V& xi,
                                                 const DashpotCap& cap = {}) {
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
  xi += (o.onset * dt) * vt;

  const double eta_t = capped_eta(o.damp * m.ct_sqrt_kt * sqrt_mstar, m.kt, dt, cap.inv_split_t);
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
  return ft;
}

// The tangential law as the contact model composes it (contact_laws.hpp, BaseLaws): its
// parameters are CoulombTangential (a base of PairMaterial); its history is one Vec3 per
// contact, the spring xi, which the pair list and the wall slots hold (NeighborList::spring,
// WallSlot::spring: zeroed when the contact ends, carried over rebuilds, checkpointed); it acts
// only while the surfaces touch.
struct CoulombSpring {
  using Params = CoulombTangential;
  static constexpr int history = 1;   // Vec3 per contact: the spring
  static constexpr double reach = 0;  // m beyond touching
  template <class V>
  [[gnu::always_inline]] static V force(const Params& m, double sqrt_mstar, const V& n,
                                        const V& vc_t, double dt, const ContactOnset& o, double fn,
                                        V& xi, const DashpotCap& cap) {
    return tangential_force(m, sqrt_mstar, n, vc_t, dt, o, fn, xi, cap);
  }
};

}  // namespace pellet::law
