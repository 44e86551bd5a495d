// SI front end of the liquid-bridge closures (see bridge.hpp).
#include "liquid/bridge.hpp"

#include <cmath>
#include <cstdio>

#include "liquid/rupture.hpp"
#include "liquid/toroidal.hpp"

namespace pellet::liquid {

double rupture_gap_star(double vstar, const BridgeParams& p) {
  if (!(vstar > 0)) return 0.0;
  return p.rupture == Rupture::Lian ? lian_rupture_gap(vstar, p.theta)
                                    : zero_suction_rupture(vstar, p.theta).s_c;
}

double closure_force_star(double vstar, double s, const BridgeParams& p, bool clamp_eq1) {
  switch (p.closure) {
    case Closure::Willett:
      return willett_force(vstar, s, p.theta);
    case Closure::Gorge: {
      const ToroidalSolution t = solve_toroidal(vstar, s, p.theta);
      return t.exists ? t.force_gorge : 0.0;
    }
    case Closure::Toroidal:
    default: {
      const ToroidalSolution t = solve_toroidal(vstar, s, p.theta);
      return t.exists ? (clamp_eq1 ? t.force_eq1 : t.force_eq1_raw) : 0.0;
    }
  }
}

double force_star(double vstar, double s, const BridgeParams& p) {
  if (!(vstar > 0)) return 0.0;
  s = std::fmax(s, 0.0);
  if (s > rupture_gap_star(vstar, p)) return 0.0;
  return closure_force_star(vstar, s, p, true);
}

double rupture_gap(double r_eff, double volume, const BridgeParams& p) {
  return r_eff * rupture_gap_star(volume / (r_eff * r_eff * r_eff), p);
}

double bridge_force_direct(double r_eff, double volume, double gap, const BridgeParams& p) {
  return p.gamma * r_eff * force_star(volume / (r_eff * r_eff * r_eff), gap / r_eff, p);
}

std::vector<std::string> saturation_notes(double vstar, const BridgeParams& p) {
  std::vector<std::string> notes;
  if (vstar > 0 && p.closure != Closure::Willett && solve_toroidal(vstar, 0.0, p.theta).saturated)
    notes.push_back("no toroid with phi + theta < 90 deg holds this volume, the force saturates");
  if (vstar > 0 && p.rupture == Rupture::ZeroSuction &&
      zero_suction_rupture(vstar, p.theta).saturated)
    notes.push_back("no zero-suction catenoid holds this volume, the rupture gap saturates");
  return notes;
}

std::string validity_warning(double vstar, const BridgeParams& p) {
  std::string w;
  char buf[256];
  if (vstar > kVstarValidityLimit) {
    std::snprintf(buf, sizeof buf,
                  "V* = V/r_eff^3 = %.4g exceeds %.2g: the liquid-bridge closures are beyond "
                  "their validity (pendular regime, small bridges)",
                  vstar, kVstarValidityLimit);
    w = buf;
  }
  for (const std::string& note : saturation_notes(vstar, p)) {
    if (w.empty()) {
      std::snprintf(buf, sizeof buf, "V* = V/r_eff^3 = %.4g at theta = %.4g deg: ", vstar,
                    p.theta * 180 / kPi);
      w = buf + note;
    } else {
      w += "; " + note;
    }
  }
  return w;
}

}  // namespace pellet::liquid
