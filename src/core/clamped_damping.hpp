// Damping of the clamped linear spring-dashpot (normal force max(k delta - eta v_n, 0)) chosen so
// that its restitution is exactly the requested e (scene option contact.damping = exact_clamped).
//
// Dimensionless impact (overlap in units of v0 / w0, time in 1 / w0, w0 = sqrt(k / m*),
// damping ratio z = eta / (2 sqrt(k m*))): x'' = -(x + 2 z x') while f = x + 2 z x' > 0,
// x(0) = 0, x'(0) = 1. The force reaches zero before the overlap does (f(x = 0) = 2 z x' < 0
// on the way out), and from then on the bodies coast apart, so the contact ends at f = 0.
// Underdamped, x = exp(-z t) sin(w t) / w with w = sqrt(1 - z^2), and f = 0 at
// w t* = pi - 2 asin(z) = 2 acos(z), where x' = -exp(-z t*). Hence (derived here; the same
// expressions continue analytically through z = 1 to the overdamped branch, acos -> acosh):
//   t* = 2 G(z),   e(z) = exp(-2 z G(z)),
//   G(z) = acos(z) / sqrt(1 - z^2) (z < 1),  1 (z = 1),  acosh(z) / sqrt(z^2 - 1) (z > 1).
// e(z) falls monotonically from 1 (z = 0) to 0 (e ~ 1 / (4 z^2) for z >> 1). With model.md's
// unclamped factor for e = 0.1 (z = 0.591) the clamped law gives e = 0.253; exact: z = 1.2432.
#pragma once

#include "core/contact_laws.hpp"

namespace pellet::law {

// How the normal damping factor is derived from the restitution e.
enum class Damping {
  model,          // model.md: c = 2 |ln e| / sqrt(pi^2 + ln^2 e), exact for the unclamped law
  exact_clamped,  // c = 2 z with e_clamped(z) = e: exact for the clamped law
};

// G(z) above (dimensionless, z >= 0).
double clamped_time_factor(double zeta);
// Restitution of the clamped law at damping ratio z: exp(-2 z G(z)).
double clamped_restitution_of_ratio(double zeta);
// Duration of the clamped contact in units of 1 / w0: 2 G(z) (pi at z = 0, 2 at z = 1).
double clamped_contact_time(double zeta);
// Inverse of clamped_restitution_of_ratio (e in (0, 1]): Brent on 2 z G(z) = -ln e, bracketed
// by doubling. e = 0.1 -> 1.2432 (overdamped), 0.5 -> 0.2553, 0.01 -> 4.807, 1 -> 0.
double clamped_damping_ratio(double restitution);
// Damping factor c with eta = c sqrt(m* k) for the clamped law: 2 clamped_damping_ratio(e).
inline double clamped_damping_factor(double restitution) {
  return 2 * clamped_damping_ratio(restitution);
}
// Duration of a clamped contact (s): t* = 2 G(z) / w0, finite for any damping.
double clamped_contact_duration(double k, double mstar, double eta);

// make_material with the normal damping chosen by `damping`. exact_clamped needs
// clamp_attractive (the unclamped law is exact with Damping::model). The tangential dashpot
// keeps model.md's factor in both modes (it is not clamped, and e is a normal property).
PairMaterial make_material(double kn, double kt, double restitution, double mu,
                           bool clamp_attractive, Damping damping);

}  // namespace pellet::law
