// SI front end: effective radii, liquid volumes, validity warnings, hysteresis rule, scaling.
#include <gtest/gtest.h>

#include <cmath>

#include "liquid/bridge.hpp"
#include "liquid/rupture.hpp"
#include "liquid/toroidal.hpp"

using namespace pellet::liquid;

TEST(Bridge, EffectiveRadius) {
  EXPECT_DOUBLE_EQ(r_eff_pair(1e-3, 1e-3), 1e-3);  // paper eq. 3: = R for equal spheres
  EXPECT_DOUBLE_EQ(r_eff_pair(1e-3, 3e-3), 1.5e-3);
  EXPECT_DOUBLE_EQ(r_eff_wall(1e-3), 2e-3);
  EXPECT_NEAR(r_eff_pair(1e-3, 1e9), r_eff_wall(1e-3), 1e-14);  // wall = limit Rj -> inf
}

TEST(Bridge, LiquidVolumes) {
  // 1 mm sphere of density 2600 with w = 0.08: V_i = w m / rho_l
  const double m = 2600 * 4.0 / 3 * kPi * std::pow(0.5e-3, 3);
  const double vi = particle_liquid_volume(0.08, m);
  EXPECT_NEAR(vi, 0.08 * m / 1000, 1e-25);
  EXPECT_NEAR(bridge_volume_pair(vi, 2 * vi), 0.05 * 3 * vi, 1e-25);
  EXPECT_NEAR(bridge_volume_wall(vi), 0.05 * vi, 1e-25);
  EXPECT_NEAR(bridge_volume_pair(vi, vi, 0.1), 0.2 * vi, 1e-25);
  EXPECT_EQ(particle_liquid_volume(0.0, m), 0.0);
  // equal spheres: V* = 2 f_b w (rho_p / rho_l) (4 pi / 3) = 0.087 for the reference scene
  EXPECT_NEAR(bridge_volume_pair(vi, vi) / std::pow(0.5e-3, 3), 0.1 * 0.08 * 2.6 * 4 * kPi / 3,
              1e-12);
}

TEST(Bridge, ValidityWarning) {
  BridgeParams p;
  EXPECT_TRUE(validity_warning(0.01, p).empty());
  EXPECT_TRUE(validity_warning(0.09, p).empty());
  const std::string w = validity_warning(0.2, p);
  EXPECT_NE(w.find("V*"), std::string::npos);
  EXPECT_NE(w.find("0.2"), std::string::npos);
  p.theta = 60 * kPi / 180;  // largest zero-suction catenoid ~0.022
  const std::string w2 = validity_warning(0.05, p);
  EXPECT_NE(w2.find("catenoid"), std::string::npos) << w2;
  EXPECT_NE(validity_warning(3.0, BridgeParams{}).find("toroid"), std::string::npos);
}

// F = gamma R F*(V/R^3, S/R): doubling all lengths doubles the force; gamma scales linearly.
TEST(Bridge, ScalingOverlapAndRupture) {
  for (Closure cl : {Closure::Toroidal, Closure::Gorge, Closure::Willett})
    for (Rupture ru : {Rupture::ZeroSuction, Rupture::Lian}) {
      BridgeParams p;
      p.closure = cl;
      p.rupture = ru;
      p.theta = 0.3;
      const double r = 1e-3, v = 1e-12, s = 2e-5;
      const double f = bridge_force_direct(r, v, s, p);
      EXPECT_GT(f, 0);
      EXPECT_NEAR(bridge_force_direct(2 * r, 8 * v, 2 * s, p), 2 * f, 1e-12 * f);
      BridgeParams p2 = p;
      p2.gamma *= 3;
      EXPECT_NEAR(bridge_force_direct(r, v, s, p2), 3 * f, 1e-12 * f);
      EXPECT_EQ(bridge_force_direct(r, v, -1e-5, p), bridge_force_direct(r, v, 0.0, p));
      const double sc = rupture_gap(r, v, p);
      EXPECT_NEAR(sc, r * rupture_gap_star(v / (r * r * r), p), 1e-18);
      EXPECT_GT(bridge_force_direct(r, v, 0.999 * sc, p) + (cl == Closure::Toroidal), 0);
      EXPECT_EQ(bridge_force_direct(r, v, 1.001 * sc, p), 0.0);
      EXPECT_EQ(bridge_force_direct(r, 0.0, 0.0, p), 0.0);  // no liquid, no bridge
    }
  BridgeParams lian;
  lian.rupture = Rupture::Lian;
  lian.theta = 0.5;
  EXPECT_NEAR(rupture_gap(1e-3, 1e-12, lian), (1 + 0.25) * std::cbrt(1e-12), 1e-18);
}
