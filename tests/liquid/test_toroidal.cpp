// Toroidal closure, gorge method and Willett: analytic limits, volume closure, force curves.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "liquid/bridge.hpp"
#include "liquid/rupture.hpp"
#include "liquid/toroidal.hpp"

using namespace pellet::liquid;

namespace {
constexpr double kDeg = kPi / 180;

// model.md's closed-form toroid volume, transcribed literally (independent of the stable
// rewrite in toroidal.cpp; accurate while phi + theta stays well below pi/2).
double volume_closed_form(double phi, double s, double theta) {
  const double h = s / 2;
  const double c = std::cos(phi + theta), sn = std::sin(phi + theta);
  const double r1 = ((1 - std::cos(phi)) + h) / c;
  const double r2 = std::sin(phi) - r1 * (1 - sn);
  const double A = r1 + r2;
  const double omc = 1 - std::cos(phi);
  return 2 * kPi *
             ((r1 * r1 + A * A) * r1 * c - r1 * r1 * r1 * c * c * c / 3 -
              A * r1 * r1 * (c * sn + kPi / 2 - (phi + theta))) -
         (2 * kPi / 3) * omc * omc * (2 + std::cos(phi));
}
}  // namespace

// As V -> 0 at contact every closure tends to F* = 2 pi cos(theta) (Fisher / Hotta limit).
// The toroid's correction is O(phi) ~ V*^(1/4) (measured: 0.6 % at V* = 1e-5), so at
// V* = 1e-12 (phi ~ 1e-3) a 2e-3 tolerance holds with margin; Willett is exact at contact.
TEST(Toroidal, ContactLimitSmallVolume) {
  for (double th_deg : {0.0, 20.0, 40.0, 60.0}) {
    const double th = th_deg * kDeg, f0 = 2 * kPi * std::cos(th);
    double prev_err = 1;
    for (double v : {1e-6, 1e-8, 1e-10, 1e-12}) {
      const ToroidalSolution t = solve_toroidal(v, 0.0, th);
      ASSERT_TRUE(t.exists);
      const double err = std::fabs(t.force_eq1 / f0 - 1);
      EXPECT_LT(err, prev_err) << "theta " << th_deg << " V* " << v;  // converges
      prev_err = err;
      EXPECT_NEAR(t.force_gorge / f0, 1, 5e-2) << v;
    }
    EXPECT_LT(prev_err, 2e-3) << th_deg;
    const ToroidalSolution t = solve_toroidal(1e-12, 0.0, th);
    EXPECT_NEAR(t.force_gorge / f0, 1, 2e-3);
    EXPECT_DOUBLE_EQ(willett_force(1e-12, 0.0, th), f0);
    EXPECT_DOUBLE_EQ(willett_force(0.05, 0.0, th), f0);
  }
}

// Physical units: sphere-sphere (unequal) -> 2 pi gamma r_eff cos(theta); sphere-wall ->
// 4 pi gamma R cos(theta) through r_eff = 2 R.
TEST(Toroidal, ContactLimitPhysicalUnits) {
  // V* ~ 2e-13 (pair) and 3e-14 (wall): the toroid is within ~1e-3 of the limit there
  const double ri = 1e-3, rj = 4e-3, v = 1e-21;
  for (Closure cl : {Closure::Toroidal, Closure::Gorge, Closure::Willett}) {
    for (double th_deg : {0.0, 30.0, 60.0}) {
      BridgeParams p;
      p.closure = cl;
      p.theta = th_deg * kDeg;
      const double re = r_eff_pair(ri, rj);
      EXPECT_NEAR(bridge_force_direct(re, v, 0.0, p) / (2 * kPi * p.gamma * re * std::cos(p.theta)),
                  1, 3e-3);
      EXPECT_NEAR(bridge_force_direct(r_eff_wall(ri), v, 0.0, p) /
                      (4 * kPi * p.gamma * ri * std::cos(p.theta)),
                  1, 3e-3);
    }
  }
}

// The solved phi reproduces the requested volume (checked with the literal closed form).
TEST(Toroidal, VolumeClosure) {
  int n = 0;
  for (double th_deg : {0.0, 20.0, 40.0}) {
    const double th = th_deg * kDeg;
    for (int iv = 0; iv <= 16; ++iv) {
      const double v = 1e-5 * std::pow(1e4, iv / 16.0);
      const double sc = zero_suction_rupture(v, th).s_c;
      for (int is = 0; is <= 12; ++is) {
        const double s = 0.9 * sc * is / 12;
        const ToroidalSolution t = solve_toroidal(v, s, th);
        ASSERT_TRUE(t.exists) << v << " " << s << " " << th_deg;
        ASSERT_FALSE(t.saturated);
        EXPECT_LT(t.volume_rel_error, 1e-12);
        EXPECT_LT(std::fabs(volume_closed_form(t.phi, s, th) / v - 1), 1e-10)
            << "V* " << v << " s " << s << " theta " << th_deg;
        // geometry identities of model.md
        const double r1 = ((1 - std::cos(t.phi)) + s / 2) / std::cos(t.phi + th);
        EXPECT_NEAR(t.r1 / r1, 1, 1e-12);
        EXPECT_NEAR(t.r2, std::sin(t.phi) - r1 * (1 - std::sin(t.phi + th)), 1e-12);
        EXPECT_NEAR(t.dP, 1 / t.r1 - 1 / t.r2, 1e-9 * std::fabs(1 / t.r1));
        ++n;
      }
    }
  }
  EXPECT_EQ(n, 3 * 17 * 13);
}

// Near phi + theta -> pi/2 the literal formula cancels badly; the stable form must stay smooth
// and monotone in phi (V(phi) rises between r2 = 0 and pi/2 - theta).
TEST(Toroidal, VolumeMonotoneInPhi) {
  for (double th_deg : {0.0, 20.0, 40.0, 70.0}) {
    const double th = th_deg * kDeg;
    for (double s : {0.0, 0.05, 0.3}) {
      double prev = -1e300;
      for (int i = 0; i <= 2000; ++i) {
        const double phi = (0.5 * kPi - th - 1e-6) * i / 2000;
        if (toroidal_geometry(phi, s, th).r2 < 0) continue;
        const double v = toroidal_volume(phi, s, th);
        ASSERT_TRUE(std::isfinite(v));
        EXPECT_GE(v, prev) << th_deg << " " << s << " " << phi;
        prev = v;
      }
    }
  }
}

// Force-separation curves: finite, non-negative, monotone decreasing up to rupture, zero beyond.
TEST(Toroidal, ForceCurvesMonotoneAndFinite) {
  for (Closure cl : {Closure::Toroidal, Closure::Gorge, Closure::Willett}) {
    for (double th_deg : {0.0, 20.0, 40.0}) {
      for (double v : {1e-5, 1e-3, 1e-2, 0.1}) {
        BridgeParams p;
        p.closure = cl;
        p.theta = th_deg * kDeg;
        const double sc = rupture_gap_star(v, p);
        double prev = 1e300;
        for (int i = 0; i <= 1000; ++i) {
          const double s = 1.5 * sc * i / 1000;
          const double f = force_star(v, s, p);
          ASSERT_TRUE(std::isfinite(f));
          ASSERT_GE(f, 0.0);
          if (s > sc) {
            EXPECT_EQ(f, 0.0);
          } else {
            EXPECT_LE(f, prev * (1 + 1e-12)) << int(cl) << " " << th_deg << " " << v << " " << s;
            prev = f;
          }
        }
      }
    }
  }
}

// theta = 0: eq. 1 turns repulsive shortly before the zero-suction rupture; it is clamped at 0.
TEST(Toroidal, RepulsiveBranchClamped) {
  const double v = 0.01, sc = zero_suction_rupture(v, 0.0).s_c;
  const ToroidalSolution t = solve_toroidal(v, sc, 0.0);
  ASSERT_TRUE(t.exists);
  EXPECT_LT(t.force_eq1_raw, 0.0);
  EXPECT_EQ(t.force_eq1, 0.0);
  EXPECT_GT(t.force_gorge, 0.0);  // pi r2 (1 + r2 / r1) > 0 always
  BridgeParams p;
  EXPECT_EQ(force_star(v, 0.999 * sc, p), 0.0);
}

// No NaN anywhere: tiny and huge volumes, huge gaps, contact angles up to 89.9 deg.
TEST(Toroidal, NoNaNAtExtremes) {
  for (double th_deg : {0.0, 45.0, 80.0, 89.9})
    for (double v : {0.0, 1e-14, 1e-8, 0.1, 0.5, 3.0, 100.0})
      for (double s : {-1.0, 0.0, 1e-9, 0.01, 0.3, 1.0, 10.0}) {
        const ToroidalSolution t = solve_toroidal(v, s, th_deg * kDeg);
        for (double x : {t.phi, t.r1, t.r2, t.dP, t.force_eq1, t.force_gorge})
          ASSERT_TRUE(std::isfinite(x)) << th_deg << " " << v << " " << s;
        EXPECT_GE(t.force_eq1, 0.0);
        EXPECT_TRUE(std::isfinite(willett_force(v, s, th_deg * kDeg)));
        for (Closure cl : {Closure::Toroidal, Closure::Gorge, Closure::Willett}) {
          BridgeParams p;
          p.closure = cl;
          p.theta = th_deg * kDeg;
          ASSERT_TRUE(std::isfinite(force_star(v, s, p)));
        }
      }
  EXPECT_TRUE(solve_toroidal(100.0, 0.0, 0.0).saturated);
  EXPECT_FALSE(solve_toroidal(0.0, 0.0, 0.0).exists);
}
