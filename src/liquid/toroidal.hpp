// Dimensionless liquid-bridge closures between two equal spheres of radius R = 1 with surface
// tension gamma = 1 (model.md section 3). Physical values: force F = gamma R F*, gaps S = R s,
// volumes V = R^3 V*, pressures dP = (gamma / R) dP*. For unequal spheres R is
// r_eff = 2 Ri Rj / (Ri + Rj) (paper eq. 3); for a sphere-wall bridge r_eff = 2 Ri.
//
// Geometry (paper Fig. 3): sphere centres on the z axis at z = +-(h + 1), h = s / 2 the half
// gap; the liquid wets each sphere up to the half-filling angle phi (measured at the sphere
// centre from the axis); the free surface meets the sphere at contact angle theta. All angles
// in radians.
#pragma once
#include <cmath>

namespace pellet::liquid {

inline constexpr double kPi = 3.14159265358979323846;

// Toroidal (circular-arc meridian) bridge at a given half-filling angle.
struct ToroidalGeometry {
  double phi = 0;  // half-filling angle [rad]
  double r1 = 0;   // meridional radius of the arc [R]; > 0 for a concave (necked) meridian
  double r2 = 0;   // neck radius [R]
  double dP = 0;   // suction dP* = 1/r1 - 1/r2 [gamma / R], > 0 pulls (paper eq. 2)
};

// r1, r2, dP at half-filling angle phi, full gap s, contact angle theta (model.md section 3):
//   r1 = [(1 - cos phi) + h] / cos(phi + theta),  r2 = sin phi - r1 [1 - sin(phi + theta)].
// Written with u = pi/2 - phi - theta as r1 = (2 sin^2(phi/2) + h) / sin u and
// r1 [1 - sin(phi + theta)] = (2 sin^2(phi/2) + h) tan(u / 2), exact rewrites that keep full
// precision for small phi and for phi + theta near pi/2. Requires 0 < u <= pi/2.
ToroidalGeometry toroidal_geometry(double phi, double s, double theta);

// Bridge volume V* of the toroidal bridge at (phi, s, theta): the solid of revolution of the arc
// between the two contact planes minus the two spherical caps (model.md section 3):
//   V = 2 pi {(r1^2 + (r1+r2)^2) r1 c - r1^3 c^3/3 - (r1+r2) r1^2 [c s + pi/2 - (phi+theta)]}
//       - (2 pi / 3) (1 - cos phi)^2 (2 + cos phi),   c = cos(phi+theta), s = sin(phi+theta).
// Evaluated in the algebraically identical form
//   V = 2 pi [r2^2 H + r1^2 r2 k(u) + r1^3 g(u)] - (2 pi / 3) q^2 (3 - q),
//   H = r1 c = q + h, q = 2 sin^2(phi/2), k(u) = 2 sin u - sin u cos u - u,
//   g(u) = k(u) - sin^3(u) / 3,
// where k = O(u^3) and g = O(u^5) are summed from their Taylor series for u < 1, so the large
// cancellation of the closed form as phi + theta -> pi/2 (r1 -> infinity) is gone.
double toroidal_volume(double phi, double s, double theta);

// The toroidal closure solved at given (V*, s, theta).
struct ToroidalSolution {
  bool exists = false;     // false: no toroid with r2 >= 0 holds V* at this gap (force 0)
  bool saturated = false;  // V* exceeds what a toroid with phi + theta < pi/2 can hold at this
                           // gap; the values are those at the upper bracket (closure invalid)
  double phi = 0, r1 = 0, r2 = 0, dP = 0;  // see ToroidalGeometry
  double force_eq1_raw = 0;     // paper eq. 1, F* = pi dP sin^2 phi + 2 pi sin phi sin(phi+theta),
                                // unclamped (turns negative shortly before rupture for theta ~ 0)
  double force_eq1 = 0;         // max(0, force_eq1_raw): a liquid bridge never pushes [gamma R]
  double force_gorge = 0;       // gorge (neck) method on the same toroid: F* = 2 pi r2 + pi r2^2 dP
  double volume_rel_error = 0;  // |V(phi) - V*| / V* of the returned phi
  int iterations = 0;           // Brent steps of the volume solve
};

// Solves phi from toroidal_volume(phi, s, theta) = V* with Brent's method on
// [phi_0, pi/2 - theta - 1e-6], phi_0 the angle where r2 = 0 (0 at contact), to a volume
// relative accuracy of 1e-13 (|V - V*| / V*). V* <= 0 gives exists = false. s < 0 is treated
// as s = 0 (overlapping spheres use the contact value). theta in [0, pi/2).
ToroidalSolution solve_toroidal(double vstar, double s, double theta);

// Willett, Adams, Johnson & Seville (2000), Langmuir 16, 9396, eq. for equal spheres:
//   F* = 2 pi cos(theta) / (1 + 2.1 S+ + 10 S+^2),  S+ = (s / 2) sqrt(1 / V*)   [gamma R].
// Returns 0 for V* <= 0. Closed form, no rupture criterion of its own.
inline double willett_force(double vstar, double s, double theta) {
  if (!(vstar > 0)) return 0.0;
  const double sp = 0.5 * std::fmax(s, 0.0) / std::sqrt(vstar);  // S+ (dimensionless)
  return 2 * kPi * std::cos(theta) / (1 + 2.1 * sp + 10 * sp * sp);
}

}  // namespace pellet::liquid
