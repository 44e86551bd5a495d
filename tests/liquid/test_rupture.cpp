// Zero-suction (catenoid) and Lian rupture distances.
#include <gtest/gtest.h>

#include <cmath>

#include "liquid/rupture.hpp"
#include "liquid/toroidal.hpp"
#include "liquid/young_laplace.hpp"

using namespace pellet::liquid;

namespace {
constexpr double kDeg = kPi / 180;
}

// model.md's worked example: V* = 0.01, theta = 0 -> a = 0.0731, S_c = 0.2154 R.
TEST(Rupture, ModelMdExample) {
  const CatenoidRupture r = zero_suction_rupture(0.01, 0.0);
  EXPECT_NEAR(r.a, 0.0731, 5e-5);
  EXPECT_NEAR(r.s_c, 0.2154, 5e-5);
  EXPECT_FALSE(r.saturated);
  // self-consistent with model.md's theta = 0 formulas (eq. 4 and the catenoid volume)
  EXPECT_NEAR(catenoid_volume_theta0(r.a), 0.01, 1e-14);
  EXPECT_NEAR(2 * hmax_theta0(r.a), r.s_c, 1e-13);
  // eq. 4 as printed in the paper: r2 ln((1 + sqrt(1 - r2)) / sqrt(r2)) + sqrt(1 - r2) - 1
  const double a = r.a;
  EXPECT_NEAR(hmax_theta0(a),
              a * std::log((1 + std::sqrt(1 - a)) / std::sqrt(a)) + std::sqrt(1 - a) - 1, 1e-15);
}

// The contact-angle construction reduces to model.md's theta = 0 formulas (a = sin^2 phi).
TEST(Rupture, GeneralConstructionReducesAtThetaZero) {
  for (double phi : {0.01, 0.1, 0.3, 0.6}) {
    const double a = std::sin(phi) * std::sin(phi);
    EXPECT_NEAR(catenoid_volume(phi, 0.0), catenoid_volume_theta0(a), 1e-14);
    EXPECT_NEAR(catenoid_half_gap(phi, 0.0), hmax_theta0(a), 1e-14);
  }
}

// Independent check of the catenoid closed forms by quadrature of the Young-Laplace meridian
// at dP = 0 (young_laplace.cpp integrates the Delaunay first integral numerically).
TEST(Rupture, CatenoidMatchesQuadrature) {
  for (double th_deg : {0.0, 20.0, 40.0})
    for (double phi : {0.05, 0.2, 0.4}) {
      const ExactBridgeProfile p = exact_profile(phi, 0.0, th_deg * kDeg, 48);
      ASSERT_TRUE(p.valid);
      EXPECT_NEAR(p.volume / catenoid_volume(phi, th_deg * kDeg), 1, 1e-10);
      EXPECT_NEAR(p.half_gap, catenoid_half_gap(phi, th_deg * kDeg), 1e-12);
      EXPECT_NEAR(p.neck, std::sin(phi) * std::sin(phi + th_deg * kDeg), 1e-14);
    }
}

// s_c is continuous in theta (0.25 deg steps change it by < 2 %; steepest near theta = 0 at
// small V*, about 1.3 % per step at V* = 1e-5) and of Lian's V*^(1/3) order.
// Trend (reported, asserted loosely): at theta = 0 the zero-suction gap matches Lian's V^(1/3)
// within 1.5 % for V* in [1e-3, 1e-2] (2.8 % at 2e-2); Lian grows with theta, the zero-suction gap
// rises only slightly (small V*) and then falls as the steeper meniscus reaches zero curvature
// sooner.
TEST(Rupture, ContinuousInThetaAndLianScale) {
  for (double v : {1e-5, 1e-4, 1e-3, 1e-2, 0.05}) {
    double prev = zero_suction_rupture(v, 0.0).s_c;
    for (int i = 1; i <= 160; ++i) {  // up to 40 deg (s_c falls steeply near saturation)
      const double th = 0.25 * i * kDeg;
      const CatenoidRupture r = zero_suction_rupture(v, th);
      if (r.saturated) break;
      EXPECT_LT(std::fabs(r.s_c - prev), 0.02 * prev) << v << " " << 0.25 * i;
      const double ratio = r.s_c / std::cbrt(v);
      EXPECT_GT(ratio, 0.3);
      EXPECT_LT(ratio, 1.2);
      prev = r.s_c;
    }
  }
  for (double v : {1e-3, 3e-3, 1e-2})
    EXPECT_NEAR(zero_suction_rupture(v, 0.0).s_c / lian_rupture_gap(v, 0.0), 1, 1.5e-2) << v;
  // monotone in V* at fixed theta (more liquid, longer bridge) over the scene's range
  for (double th_deg : {0.0, 20.0, 40.0}) {
    double prev = 0;
    for (int i = 0; i <= 40; ++i) {
      const double v = 1e-6 * std::pow(10.0, 0.1 * i);  // 1e-6 .. 1e-2 (at 40 deg s_c falls
                                                        // again above V* ~ 0.05)
      const double sc = zero_suction_rupture(v, th_deg * kDeg).s_c;
      EXPECT_GT(sc, prev);
      prev = sc;
    }
  }
}

TEST(Rupture, LianFormula) {
  EXPECT_NEAR(lian_rupture_gap(0.01, 0.0), 0.215443469003188, 1e-14);
  EXPECT_NEAR(lian_rupture_gap(1e-3, 30 * kDeg), (1 + kPi / 12) * 0.1, 1e-14);
  EXPECT_NEAR(lian_rupture_gap(8e-3, 60 * kDeg), (1 + kPi / 6) * 0.2, 1e-14);
  EXPECT_EQ(lian_rupture_gap(0.0, 0.0), 0.0);
}

TEST(Rupture, SaturatesBeyondLargestCatenoid) {
  const CatenoidRupture r = zero_suction_rupture(0.05, 60 * kDeg);  // largest is ~0.022
  EXPECT_TRUE(r.saturated);
  EXPECT_TRUE(std::isfinite(r.s_c));
  EXPECT_GE(r.s_c, 0.0);
  EXPECT_EQ(zero_suction_rupture(0.0, 0.0).s_c, 0.0);
}
