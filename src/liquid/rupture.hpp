// Rupture distance of a liquid bridge between two equal spheres, R = 1 (r_eff for unequal
// spheres, 2 Ri for a sphere-wall bridge). Gaps are full surface gaps s = S / R.
#pragma once
#include <cmath>

namespace pellet::liquid {

// Zero-suction (catenoid) rupture, the paper's criterion (eq. 4) used self-consistently: the
// bridge breaks at the gap where the meniscus holding V* has zero mean curvature (dP = 0), i.e.
// is a catenoid x(z) = a cosh(z / a) (neck radius a, midplane z = 0).
//
// Construction for any contact angle theta (model.md leaves theta > 0 open): let the catenoid
// wet the sphere up to half-filling angle phi and meet it at angle theta, psi = phi + theta.
// The meniscus slope at the contact line is dx/dz = cot(psi) (the same angle as in the toroidal
// closure), so sinh(zc / a) = cot(psi), cosh(zc / a) = 1 / sin(psi) and x(zc) = sin(phi) give
//   a  = sin(phi) sin(psi)                          neck radius [R]
//   zc = a asinh(cot psi)                           height of the contact plane [R]
//   h  = zc - (1 - cos phi)                         half gap [R]
//   V* = pi a^2 zc + pi a^3 cos(psi) / sin^2(psi)   catenoid volume between the contact planes
//        - (2 pi / 3) (1 - cos phi)^2 (2 + cos phi) minus the two spherical caps
// (volume from int pi a^2 cosh^2(z/a) dz = pi a^2 [z + (a/2) sinh(2z/a)]). For theta = 0,
// a = sin^2(phi) and these reduce to model.md's formulas, h = Hmax(a) of eq. 4.
// V*(phi) rises from 0 to a maximum (0.477 at theta = 0, 0.135 at 40 deg, 0.022 at 60 deg) and
// then falls; the physical branch is the rising one. phi is solved from V* on it by Brent.
struct CatenoidRupture {
  double a = 0;            // neck radius of the zero-suction catenoid [R]
  double phi = 0;          // its half-filling angle [rad]
  double s_c = 0;          // rupture gap S_c / R = 2 h, clamped at >= 0
  bool saturated = false;  // V* above the largest catenoid volume for this theta: values at
                           // that maximum (closure out of its validity anyway)
};
CatenoidRupture zero_suction_rupture(double vstar, double theta);

// The pieces of the construction above, for tests and for the exact Young-Laplace solver.
double catenoid_volume(double phi, double theta);    // V* [R^3]
double catenoid_half_gap(double phi, double theta);  // h [R]
// model.md's theta = 0 forms in terms of the neck a = r2 / R:
//   V*(a) = pi a^3 arccosh(1/sqrt a) + pi a^2 sqrt(1-a) - (2 pi/3)(1 - sqrt(1-a))^2 (2 + sqrt(1-a))
//   Hmax(a) = a arccosh(1/sqrt a) - (1 - sqrt(1-a))     (paper eq. 4, half gap)
double catenoid_volume_theta0(double a);
double hmax_theta0(double a);

// Lian, Thornton & Adams (1993), J. Colloid Interface Sci. 161, 138:
//   S_c = (1 + theta / 2) V^(1/3), theta in rad; in units of R: s_c = (1 + theta/2) V*^(1/3).
inline double lian_rupture_gap(double vstar, double theta) {
  return vstar > 0 ? (1 + 0.5 * theta) * std::cbrt(vstar) : 0.0;
}

}  // namespace pellet::liquid
