// Toroidal closure against the exact Young-Laplace bridge (model.md: "2-6 % below at contact,
// further below as the gap grows").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "liquid/rupture.hpp"
#include "liquid/toroidal.hpp"
#include "liquid/young_laplace.hpp"

using namespace pellet::liquid;

namespace {
constexpr double kDeg = kPi / 180;
}

TEST(YoungLaplace, QuadratureConverged) {
  for (double dP : {0.0, 5.0, 200.0}) {
    const ExactBridgeProfile a = exact_profile(0.2, dP, 0.3, 24),
                             b = exact_profile(0.2, dP, 0.3, 96);
    ASSERT_TRUE(a.valid && b.valid);
    EXPECT_NEAR(a.volume / b.volume, 1, 1e-12);
    EXPECT_NEAR(a.half_gap, b.half_gap, 1e-13);
    // the axial force is the same at the neck (gorge form) and at the contact line (eq. 1)
    EXPECT_NEAR(a.force, 2 * kPi * a.neck + kPi * dP * a.neck * a.neck, 1e-12);
  }
}

TEST(YoungLaplace, ExactSolveHitsTargetsAndContactLimit) {
  for (double th_deg : {0.0, 40.0}) {
    const double th = th_deg * kDeg;
    const ExactBridge e = solve_exact(0.01, 0.05, th);
    ASSERT_TRUE(e.exists);
    const ExactBridgeProfile p = exact_profile(e.phi, e.dP, th);
    EXPECT_NEAR(p.volume / 0.01, 1, 1e-10);
    EXPECT_NEAR(p.half_gap, 0.025, 1e-11);
    const ExactBridge small = solve_exact(1e-10, 0.0, th);
    ASSERT_TRUE(small.exists);
    EXPECT_NEAR(small.force / (2 * kPi * std::cos(th)), 1, 2e-3);
  }
}

// Measured (V*, theta): toroidal eq. 1 below exact at contact by 0.6 / 2.1 / 4.1 / 6.3 / 7.2 %
// at V* = 1e-5 / 1e-3 / 1e-2 / 5e-2 / 0.1 for theta = 0, and by less for theta > 0
// (0.35 .. 1.8 % at 40 deg). Assert the deficit band per point with +-0.3 % margin, its growth
// with V*, and its growth with the gap.
TEST(YoungLaplace, ToroidalBelowExact) {
  struct Case {
    double v, th_deg, lo, hi;
  };
  const Case cases[] = {{1e-3, 0, 0.018, 0.024},
                        {1e-2, 0, 0.038, 0.044},
                        {5e-2, 0, 0.060, 0.066},
                        {1e-2, 20, 0.024, 0.030},
                        {1e-2, 40, 0.013, 0.019}};
  for (const Case& c : cases) {
    const double th = c.th_deg * kDeg;
    const ExactBridge e = solve_exact(c.v, 0.0, th);
    ASSERT_TRUE(e.exists);
    const ToroidalSolution t = solve_toroidal(c.v, 0.0, th);
    const double deficit = 1 - t.force_eq1 / e.force;
    std::printf("  V* %-6g theta %2.0f deg: exact %.5f toroidal %.5f (%.2f %% below) gorge %.5f\n",
                c.v, c.th_deg, e.force, t.force_eq1, 100 * deficit, t.force_gorge);
    EXPECT_GT(deficit, c.lo) << c.v << " " << c.th_deg;
    EXPECT_LT(deficit, c.hi) << c.v << " " << c.th_deg;
    EXPECT_LT(t.force_gorge, e.force);  // gorge is also low, but closer
    EXPECT_GT(t.force_gorge, t.force_eq1);
  }
  // the deficit grows with the gap (V* = 0.01, theta = 0)
  const double sc = zero_suction_rupture(0.01, 0.0).s_c;
  double prev = 0;
  for (double frac : {0.0, 0.25, 0.5, 0.75}) {
    const ExactBridge e = solve_exact(0.01, frac * sc, 0.0);
    ASSERT_TRUE(e.exists);
    EXPECT_GT(e.dP, 0);  // inside the zero-suction rupture gap the exact suction is positive
    const double deficit = 1 - solve_toroidal(0.01, frac * sc, 0.0).force_eq1 / e.force;
    std::printf("  V* 0.01 theta 0, s = %.2f S_c: toroidal %.1f %% below exact\n", frac,
                100 * deficit);
    EXPECT_GT(deficit, prev);
    prev = deficit;
  }
}
