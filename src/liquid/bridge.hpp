// Liquid-bridge force per contact in SI units: the front end the engine calls (model.md
// section 3). Stateless: bridge existence (forms at touch, breaks beyond S_c, re-forms only at
// the next touch) lives in the engine's contact history; core/cohesion.hpp's bridge_alive() is that
// rule.
//
// Every closure is scale free: F = gamma r_eff F*(V*, s, theta), V* = V / r_eff^3,
// s = S / r_eff, with r_eff = 2 Ri Rj / (Ri + Rj) (paper eq. 3; = R for equal spheres) and
// r_eff = 2 Ri for a sphere-wall bridge (limit Rj -> infinity).
#pragma once
#include <string>
#include <vector>

namespace pellet::liquid {

enum class Closure {
  Toroidal,  // paper eq. 1 on the toroidal (circular-arc) meniscus, clamped at >= 0
  Gorge,     // gorge (neck) method on the same toroid: F* = 2 pi r2 + pi r2^2 dP
  Willett    // Willett et al. (2000) closed form
};
enum class Rupture {
  ZeroSuction,  // paper eq. 4: S_c where the meniscus holding V is a catenoid (dP = 0)
  Lian          // Lian et al. (1993): S_c = (1 + theta/2) V^(1/3)
};

// The names the scene keys (liquid.closure, liquid.rupture) and `pelletizer bridge` use, and
// the enums they name: false, and `out` untouched, for a name that is none of them.
inline constexpr const char* kClosureNames = "toroidal, gorge, willett";
inline constexpr const char* kRuptureNames = "zero-suction, lian";
inline bool closure_from_name(const std::string& name, Closure* out) {
  if (name == "toroidal") return *out = Closure::Toroidal, true;
  if (name == "gorge") return *out = Closure::Gorge, true;
  if (name == "willett") return *out = Closure::Willett, true;
  return false;
}
inline bool rupture_from_name(const std::string& name, Rupture* out) {
  if (name == "zero-suction") return *out = Rupture::ZeroSuction, true;
  if (name == "lian") return *out = Rupture::Lian, true;
  return false;
}

struct BridgeParams {
  double gamma = 0.0725;  // surface tension [N/m] (paper Table 1, water)
  double theta = 0;       // contact angle [rad], in [0, pi/2)
  Closure closure = Closure::Toroidal;
  Rupture rupture = Rupture::ZeroSuction;
};

// Effective radius [m] (paper eq. 3) for two spheres, and for a sphere on a wall.
inline double r_eff_pair(double ri, double rj) { return 2 * ri * rj / (ri + rj); }
inline double r_eff_wall(double ri) { return 2 * ri; }

// Dimensionless rupture gap s_c = S_c / r_eff for V* = V / r_eff^3 (0 for V* <= 0).
double rupture_gap_star(double vstar, const BridgeParams& p);
// Dimensionless force F / (gamma r_eff) >= 0 at full gap s = S / r_eff (s <= 0: contact value),
// 0 beyond s_c(V*). Direct solve (Brent root find for the toroidal closures): ~1-3 us.
double force_star(double vstar, double s, const BridgeParams& p);

// The closure's F* at (V*, s) without the rupture cut-off; clamp_eq1 = false leaves the toroidal
// eq. 1 unclamped (smooth through its zero crossing, for the table nodes).
double closure_force_star(double vstar, double s, const BridgeParams& p, bool clamp_eq1);

// Rupture gap S_c [m] of a bridge of volume [m^3] on spheres of effective radius r_eff [m].
double rupture_gap(double r_eff, double volume, const BridgeParams& p);
// Attractive force magnitude [N] >= 0 at surface gap [m]; gap <= 0 (overlap) uses the
// contact value (gap = 0); 0 beyond S_c. Direct solve, no table.
double bridge_force_direct(double r_eff, double volume, double gap, const BridgeParams& p);

// Liquid volumes (model.md section 3; the paper does not state how water is shared):
// water content w = water mass / dry solid mass, so particle i carries V_i = w m_i / rho_l [m^3].
inline constexpr double kWaterDensity = 1000.0;  // rho_l [kg/m^3]
inline constexpr double kBridgeFraction = 0.05;  // f_b, default share of liquid per bridge
inline double particle_liquid_volume(double water_content, double mass,
                                     double rho_liquid = kWaterDensity) {
  return water_content * mass / rho_liquid;
}
// Particle-particle bridge V_b = f_b (V_i + V_j); particle-wall bridge V_b = f_b V_i [m^3].
inline double bridge_volume_pair(double vi, double vj, double f_b = kBridgeFraction) {
  return f_b * (vi + vj);
}
inline double bridge_volume_wall(double vi, double f_b = kBridgeFraction) { return f_b * vi; }

// V* above which the closures leave their validity (Willett 2000 fitted V* <= ~0.1; the
// toroid then wets phi ~ 30 deg and more).
inline constexpr double kVstarValidityLimit = 0.1;
// Empty when V* is inside the closures' validity; otherwise a one-line warning naming V*,
// what is wrong and what the code does (e.g. V* beyond what a toroid / catenoid can hold at
// this contact angle: the values saturate at the largest bridge).
std::string validity_warning(double vstar, const BridgeParams& p);
// What saturates at this V* (a toroid or catenoid cannot hold the volume at this contact angle),
// one note each; empty when nothing does.
std::vector<std::string> saturation_notes(double vstar, const BridgeParams& p);

}  // namespace pellet::liquid
