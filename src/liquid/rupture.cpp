// Zero-suction catenoid rupture (see rupture.hpp for the construction and sources).
#include "liquid/rupture.hpp"

#include <algorithm>

#include "liquid/root_find.hpp"
#include "liquid/toroidal.hpp"

namespace pellet::liquid {

double catenoid_volume(double phi, double theta) {
  const double u = 0.5 * kPi - phi - theta;  // pi/2 - psi; cos(psi) = sin u, sin(psi) = cos u
  const double sp = std::sin(phi), cu = std::cos(u);
  const double a = sp * cu;
  const double zc = a * std::asinh(std::tan(u));
  const double sh = std::sin(0.5 * phi);
  const double q = 2 * sh * sh;  // 1 - cos(phi)
  // pi a^3 cos(psi) / sin^2(psi) = pi sin^3(phi) cos(u) sin(u)
  return kPi * a * a * zc + kPi * sp * sp * sp * cu * std::sin(u) - (2 * kPi / 3) * q * q * (3 - q);
}

double catenoid_half_gap(double phi, double theta) {
  const double u = 0.5 * kPi - phi - theta;
  const double a = std::sin(phi) * std::cos(u);
  const double sh = std::sin(0.5 * phi);
  return a * std::asinh(std::tan(u)) - 2 * sh * sh;
}

double catenoid_volume_theta0(double a) {
  const double c = std::sqrt(1 - a);
  return kPi * a * a * a * std::acosh(1 / std::sqrt(a)) + kPi * a * a * c -
         (2 * kPi / 3) * (1 - c) * (1 - c) * (2 + c);
}

double hmax_theta0(double a) { return a * std::acosh(1 / std::sqrt(a)) - (1 - std::sqrt(1 - a)); }

namespace {
// phi of the largest catenoid volume for this theta (golden-section search; V is unimodal on
// (0, pi/2 - theta)). Cached per theta by the caller if it matters; ~60 evaluations.
double phi_of_max_volume(double theta) {
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double lo = 0, hi = 0.5 * kPi - theta;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = catenoid_volume(x1, theta), f2 = catenoid_volume(x2, theta);
  while (hi - lo > 1e-12) {
    if (f1 < f2) {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = catenoid_volume(x2, theta);
    } else {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = catenoid_volume(x1, theta);
    }
  }
  return 0.5 * (lo + hi);
}
}  // namespace

CatenoidRupture zero_suction_rupture(double vstar, double theta) {
  CatenoidRupture out;
  if (!(vstar > 0)) return out;
  const double phi_top = phi_of_max_volume(theta);
  const double v_top = catenoid_volume(phi_top, theta);
  double phi;
  if (vstar >= v_top) {
    out.saturated = vstar > v_top;
    phi = phi_top;
  } else {
    auto f = [&](double p) { return catenoid_volume(p, theta) - vstar; };
    phi = brent(f, 0.0, phi_top, -vstar, v_top - vstar, 1e-14 * vstar, 0.0).x;
  }
  out.phi = phi;
  out.a = std::sin(phi) * std::sin(phi + theta);
  out.s_c = std::fmax(0.0, 2 * catenoid_half_gap(phi, theta));
  return out;
}

}  // namespace pellet::liquid
