// Exact Young-Laplace bridge by quadrature of the Delaunay first integral (see header).
#include "liquid/young_laplace.hpp"

#include <cmath>

#include "liquid/toroidal.hpp"

namespace pellet::liquid {

ExactBridgeProfile exact_profile(double phi, double dP, double theta, int panels) {
  // 5-point Gauss-Legendre on [-1, 1] (Abramowitz & Stegun 25.4.30).
  static constexpr double kNode[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                      0.5384693101056831, 0.9061798459386640};
  static constexpr double kWeight[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                        0.4786286704993665, 0.2369268850561891};
  ExactBridgeProfile p;
  const double xc = std::sin(phi), psi = phi + theta;
  const double C = xc * std::sin(psi) + 0.5 * dP * xc * xc;
  p.force = 2 * kPi * C;
  const double disc = 1 + 2 * dP * C;
  if (!(disc > 0) || !(C > 0)) return p;  // no neck
  // x0 + (dP/2) x0^2 = C, root x0 = 2C / (1 + sqrt(1 + 2 dP C)) (no cancellation)
  const double x0 = 2 * C / (1 + std::sqrt(disc));
  p.neck = x0;
  if (!(x0 < xc)) return p;
  const double L = xc - x0;
  double z = 0, vol = 0;
  const double dt = 1.0 / panels;
  for (int k = 0; k < panels; ++k) {
    for (int i = 0; i < 5; ++i) {
      const double t = (k + 0.5 + 0.5 * kNode[i]) * dt;
      const double x = x0 + L * t * t;
      const double g = C - 0.5 * dP * x * x;
      const double arg = (1 + 0.5 * dP * (x + x0)) * (x + g);
      if (!(g > 0) || !(arg > 0)) return p;  // meridian turns back: not a necked bridge
      // dz/dt = g * 2 L t / sqrt((x - x0)(1 + dP (x + x0)/2)(x + g)) = 2 g sqrt(L) / sqrt(...)
      const double dzdt = 2 * g * std::sqrt(L) / std::sqrt(arg);
      const double w = 0.5 * dt * kWeight[i];
      z += w * dzdt;
      vol += w * kPi * x * x * dzdt;
    }
  }
  const double sh = std::sin(0.5 * phi);
  const double q = 2 * sh * sh;  // 1 - cos(phi): cap height
  p.half_gap = z - q;
  p.volume = 2 * (vol - (kPi / 3) * q * q * (3 - q));  // two halves, minus one cap each
  p.valid = true;
  return p;
}

namespace {
// Damped 2-D Newton on (phi, dP) for half gap h and volume V*, from (phi, dP). True on
// convergence (|h error| < 1e-12, |V / V* - 1| < 1e-11).
bool newton_exact(double vstar, double h, double theta, double& phi, double& dP, int& iters) {
  auto residual = [&](double ph, double dp, double r[2]) {
    const ExactBridgeProfile p = exact_profile(ph, dp, theta);
    r[0] = p.half_gap - h;
    r[1] = p.volume / vstar - 1;
    return p.valid;
  };
  double r[2];
  if (!residual(phi, dP, r)) return false;
  for (int it = 0; it < 60; ++it, ++iters) {
    if (std::fabs(r[0]) < 1e-12 && std::fabs(r[1]) < 1e-11) return true;
    // forward-difference Jacobian
    const double dphi = 1e-7 * phi, ddp = 1e-7 * (std::fabs(dP) + 1 / (phi * phi));
    double ra[2], rb[2];
    if (!residual(phi + dphi, dP, ra) || !residual(phi, dP + ddp, rb)) return false;
    const double j00 = (ra[0] - r[0]) / dphi, j10 = (ra[1] - r[1]) / dphi;
    const double j01 = (rb[0] - r[0]) / ddp, j11 = (rb[1] - r[1]) / ddp;
    const double det = j00 * j11 - j01 * j10;
    if (!(std::fabs(det) > 0)) return false;
    const double sphi = -(j11 * r[0] - j01 * r[1]) / det;
    const double sdp = -(-j10 * r[0] + j00 * r[1]) / det;
    // damped step: halve until the bridge is valid and the residual norm drops
    const double n0 = std::hypot(r[0], r[1]);
    double lam = 1;
    for (; lam > 1e-4; lam *= 0.5) {
      double rn[2];
      const double pn = phi + lam * sphi, dn = dP + lam * sdp;
      if (pn > 0 && pn + theta < 0.5 * kPi && residual(pn, dn, rn) &&
          std::hypot(rn[0], rn[1]) < n0) {
        phi = pn;
        dP = dn;
        r[0] = rn[0];
        r[1] = rn[1];
        break;
      }
    }
    if (lam <= 1e-4) return false;
  }
  return false;
}
}  // namespace

ExactBridge solve_exact(double vstar, double s, double theta) {
  ExactBridge out;
  const double h = 0.5 * std::fmax(s, 0.0);
  if (!(vstar > 0)) return out;
  // Quasi-static separation at constant volume: start at contact from the toroidal solution,
  // then continue in the gap (40 steps), each Newton solve warm-started from the previous one.
  // (Several exact bridges can share (V*, s) near rupture; continuation keeps the one reached
  // by pulling the spheres apart.)
  const ToroidalSolution start = solve_toroidal(vstar, 0.0, theta);
  if (!start.exists) return out;
  double phi = start.phi, dP = start.dP;
  const int steps = h > 0 ? 40 : 0;
  for (int k = 0; k <= steps; ++k) {
    const double hk = steps ? h * k / steps : 0.0;
    if (!newton_exact(vstar, hk, theta, phi, dP, out.iterations)) return out;
  }
  const ExactBridgeProfile p = exact_profile(phi, dP, theta);
  out.exists = true;
  out.phi = phi;
  out.dP = dP;
  out.neck = p.neck;
  out.force = p.force;
  return out;
}

}  // namespace pellet::liquid
