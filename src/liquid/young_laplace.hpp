// Exact (Young-Laplace) axisymmetric liquid bridge between two equal spheres, R = gamma = 1,
// no gravity: a reference to measure the toroidal closure against. Slow (milliseconds per
// solve); never on the hot path.
//
// The meridian x(z) of a constant-mean-curvature surface of revolution has the first integral
//   x / sqrt(1 + x'^2) + (dP / 2) x^2 = C,   F* = 2 pi C          (dP = suction [gamma/R])
// (Delaunay; 2 pi C is the axial force, the same through every cross-section). At the neck
// (x = x0, x' = 0) it gives the gorge force F* = 2 pi x0 + pi dP x0^2, at the contact line
// (x = sin phi, x' = cot(phi + theta)) the paper's eq. 1, which is therefore exact for the
// exact (phi, dP). So a bridge is fixed by (phi, dP): C from the contact line, x0 from
// x0 + (dP/2) x0^2 = C, and the height and volume by quadrature of
//   dz/dx = g / sqrt(x^2 - g^2),  g(x) = C - (dP/2) x^2,  x from x0 to sin(phi),
// with x = x0 + (sin(phi) - x0) t^2 and x - g = (x - x0)(1 + dP (x + x0) / 2), which removes the
// inverse-square-root end point singularity (composite 5-point Gauss-Legendre in t).
// Solving (V*, s) -> (phi, dP) is a damped 2-D Newton iteration (finite-difference Jacobian)
// started from the toroidal solution, which lies within ~1 % in phi: at fixed phi the gap is
// not monotone in dP (two bridges share it), and the toroidal start selects the physical one.
#pragma once

namespace pellet::liquid {

struct ExactBridgeProfile {
  double neck = 0;      // x0 [R]
  double half_gap = 0;  // h = z(contact) - (1 - cos phi) [R]
  double volume = 0;    // V* [R^3]
  double force = 0;     // F* = 2 pi C [gamma R]
  bool valid = false;   // false: no necked meridian for this (phi, dP) (dP too negative)
};
// The bridge with half-filling angle phi and suction dP. panels: quadrature panels.
ExactBridgeProfile exact_profile(double phi, double dP, double theta, int panels = 24);

struct ExactBridge {
  bool exists = false;  // false: Newton did not converge to a valid necked bridge
  double phi = 0, dP = 0, neck = 0, force = 0;
  int iterations = 0;
};
// The exact bridge holding V* at full gap s >= 0, theta in [0, pi/2); converged to
// |h - s/2| < 1e-12 and |V - V*| < 1e-11 V*.
ExactBridge solve_exact(double vstar, double s, double theta);

}  // namespace pellet::liquid
