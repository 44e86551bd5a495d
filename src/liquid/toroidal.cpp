// Toroidal liquid-bridge closure, gorge method (see toroidal.hpp for the formulas and sources).
#include "liquid/toroidal.hpp"

#include <algorithm>

#include "liquid/root_find.hpp"

namespace pellet::liquid {
namespace {

constexpr double kUMin = 1e-6;  // upper bracket: phi + theta <= pi/2 - kUMin [rad]

// k(u) = 2 sin u - sin u cos u - u  and  g(u) = k(u) - sin^3(u) / 3.
// Taylor series with t_n = (-1)^n u^(2n+1) / (2n+1)!:
//   2 sin u -> 2 t_n,  sin u cos u = sin(2u)/2 -> 4^n t_n,  sin^3 u = (3 sin u - sin 3u)/4,
// so k = sum_{n>=1} (2 - 4^n) t_n  and  g = sum_{n>=2} (2 - 4^n + (3^(2n+1) - 3) / 12) t_n
// (k = u^3/3 - ..., g = u^5/20 - u^7/42 + ...). 18 terms reach double precision for u < 1.
void k_and_g(double u, double& k, double& g) {
  if (u >= 1.0) {
    const double su = std::sin(u), cu = std::cos(u);
    k = 2 * su - su * cu - u;
    g = k - su * su * su / 3;
    return;
  }
  const double u2 = u * u;
  double t = u;             // t_0
  double p4 = 1, p9x3 = 3;  // 4^n, 3^(2n+1)
  k = 0;
  g = 0;
  for (int n = 1; n <= 18; ++n) {
    t *= -u2 / ((2.0 * n) * (2.0 * n + 1));
    p4 *= 4;
    p9x3 *= 9;
    k += (2 - p4) * t;
    g += (2 - p4 + (p9x3 - 3) / 12) * t;
  }
}

}  // namespace

ToroidalGeometry toroidal_geometry(double phi, double s, double theta) {
  const double h = 0.5 * std::fmax(s, 0.0);
  const double sh = std::sin(0.5 * phi);
  const double q = 2 * sh * sh;              // 1 - cos(phi)
  const double u = 0.5 * kPi - phi - theta;  // pi/2 - (phi + theta)
  const double H = q + h;                    // half height of the bridge = r1 cos(phi+theta)
  ToroidalGeometry g;
  g.phi = phi;
  g.r1 = H / std::sin(u);
  g.r2 = std::sin(phi) - H * std::tan(0.5 * u);  // r1 (1 - sin(phi+theta)) = H tan(u/2)
  g.dP = 1 / g.r1 - 1 / g.r2;
  return g;
}

double toroidal_volume(double phi, double s, double theta) {
  const double h = 0.5 * std::fmax(s, 0.0);
  const double sh = std::sin(0.5 * phi);
  const double q = 2 * sh * sh;
  const double u = 0.5 * kPi - phi - theta;
  const double H = q + h;
  const double su = std::sin(u);
  const double r2 = std::sin(phi) - H * std::tan(0.5 * u);
  double k, g;
  k_and_g(u, k, g);
  // r1^2 k = H^2 k / sin^2 u,  r1^3 g = H^3 g / sin^3 u  (r1 = H / sin u)
  const double a = H / su;
  const double toroid = 2 * kPi * (r2 * r2 * H + a * a * (r2 * k + a * g));
  const double caps = (2 * kPi / 3) * q * q * (3 - q);  // two caps, 2 + cos(phi) = 3 - q
  return toroid - caps;
}

ToroidalSolution solve_toroidal(double vstar, double s, double theta) {
  ToroidalSolution out;
  s = std::fmax(s, 0.0);
  const double h = 0.5 * s;
  const double phi_max = 0.5 * kPi - theta - kUMin;
  if (!(vstar > 0) || !(phi_max > 0)) return out;

  // Lower bracket: r2(phi_0) = 0 (phi_0 = 0 at contact); r2 rises with phi on the bracket.
  double phi_lo = 0;
  if (h > 0) {
    auto r2 = [&](double phi) { return toroidal_geometry(phi, s, theta).r2; };
    const double r2_hi = r2(phi_max);
    if (!(r2_hi > 0)) return out;
    phi_lo = brent(r2, 0.0, phi_max, r2(0.0), r2_hi, 0.0, 1e-15).x;
  }
  auto f = [&](double phi) { return toroidal_volume(phi, s, theta) - vstar; };
  const double f_lo = f(phi_lo);
  if (f_lo > 0) return out;  // less liquid than the thinnest toroid at this gap holds
  const double f_hi = f(phi_max);
  double phi;
  if (f_hi < 0) {
    out.saturated = true;
    phi = phi_max;
  } else {
    const RootResult r = brent(f, phi_lo, phi_max, f_lo, f_hi, 1e-13 * vstar, 0.0);
    phi = r.x;
    out.iterations = r.iterations;
  }
  const ToroidalGeometry g = toroidal_geometry(phi, s, theta);
  if (!(g.r2 > 0) || !(g.r1 > 0)) return out;  // root sits on the r2 = 0 end: no bridge
  out.exists = true;
  out.phi = phi;
  out.r1 = g.r1;
  out.r2 = g.r2;
  out.dP = g.dP;
  const double sp = std::sin(phi);
  // Paper eq. 1 [gamma R]: pressure on the wetted cap + axial surface tension at the contact line.
  out.force_eq1_raw = kPi * g.dP * sp * sp + 2 * kPi * sp * std::sin(phi + theta);
  out.force_eq1 = std::fmax(out.force_eq1_raw, 0.0);
  // Gorge method [gamma R]: surface tension + suction at the neck, = pi r2 (1 + r2 / r1) > 0.
  out.force_gorge = 2 * kPi * g.r2 + kPi * g.r2 * g.r2 * g.dP;
  out.volume_rel_error = std::fabs(toroidal_volume(phi, s, theta) - vstar) / vstar;
  return out;
}

}  // namespace pellet::liquid
