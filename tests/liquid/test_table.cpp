// Force table against the direct solve.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "liquid/bridge.hpp"
#include "liquid/bridge_table.hpp"
#include "liquid/toroidal.hpp"

using namespace pellet::liquid;

// Bound: 0.1 % of the contact force (the brief's target); measured max at the default
// 96 x 96 over V* in [1e-5, 0.1] is ~3e-6 .. 1.2e-4 depending on closure and theta.
TEST(BridgeTable, MatchesDirectSolve) {
  std::mt19937_64 rng(12345);  // independent of the table's own self-check sampling
  std::uniform_real_distribution<double> u(0, 1);
  for (Closure cl : {Closure::Toroidal, Closure::Gorge, Closure::Willett})
    for (double th_deg : {0.0, 20.0, 40.0}) {
      BridgeParams p;
      p.closure = cl;
      p.theta = th_deg * kPi / 180;
      const BridgeTable tab(p, 1e-5, 0.1);
      std::printf(
          "  closure %d theta %2.0f: self-check max error %.2e of contact force, "
          "s_c %.2e, build %.3f s\n",
          int(cl), th_deg, tab.max_relative_error(), tab.max_rupture_relative_error(),
          tab.build_seconds());
      EXPECT_LT(tab.max_relative_error(), 1e-3);
      EXPECT_LT(tab.max_rupture_relative_error(), 1e-3);
      EXPECT_GT(tab.samples(), 1000);
      double worst = 0;
      for (int k = 0; k < 300; ++k) {
        const double v = 1e-5 * std::pow(1e4, u(rng));
        const double sc = std::min(tab.rupture_gap_star(v), rupture_gap_star(v, p));
        const double s = u(rng) * sc;
        const double fc = force_star(v, 0.0, p);
        worst = std::max(worst, std::fabs(tab.force_star(v, s) - force_star(v, s, p)) / fc);
      }
      EXPECT_LT(worst, 1e-3) << int(cl) << " " << th_deg;
    }
}

TEST(BridgeTable, PhysicalUnitsAndEdges) {
  BridgeParams p;
  p.theta = 0.2;
  const BridgeTable tab(p, 1e-4, 0.1, 64, 64);
  EXPECT_LT(tab.build_seconds(), 5.0);  // ~0.03 s in Release; generous for sanitizer builds
  const double r = 0.5e-3, v = 0.01 * r * r * r;
  const double sc = tab.rupture_gap(r, v);
  EXPECT_NEAR(sc / rupture_gap(r, v, p), 1, 1e-3);
  for (double frac : {0.0, 0.3, 0.7, 0.95}) {
    const double direct = bridge_force_direct(r, v, frac * sc, p);
    EXPECT_NEAR(tab.force(r, v, frac * sc), direct, 1e-3 * bridge_force_direct(r, v, 0, p));
  }
  EXPECT_EQ(tab.force(r, v, -1e-5), tab.force(r, v, 0.0));  // overlap: contact value
  EXPECT_EQ(tab.force(r, v, 1.0001 * sc), 0.0);
  EXPECT_TRUE(tab.covers(0.01));
  EXPECT_FALSE(tab.covers(0.5));
  EXPECT_TRUE(std::isfinite(tab.force(r, 0.0, 0.0)));  // V* = 0 clamps to vstar_min
  EXPECT_TRUE(std::isfinite(tab.force(r, 10 * r * r * r, 0.0)));
  EXPECT_THROW(BridgeTable(p, 0.1, 0.01), std::invalid_argument);
}

// theta = 0 toroidal: eq. 1 crosses zero before rupture; the table clamps after interpolating.
TEST(BridgeTable, ClampNearRupture) {
  BridgeParams p;
  const BridgeTable tab(p, 1e-3, 0.05, 48, 48);
  const double v = 0.01, sc = tab.rupture_gap_star(v);
  for (int i = 0; i <= 200; ++i) {
    const double s = sc * i / 200;
    EXPECT_GE(tab.force_star(v, s), 0.0);
  }
  EXPECT_EQ(tab.force_star(v, 0.999 * sc), 0.0);
}

// The per-bridge row (the four V* rows combined once) gives the prepared path's force, up to
// the order of the sums, at and between the gap nodes, and 0 from rupture on.
TEST(BridgeTable, RowMatchesPrepared) {
  BridgeParams p;
  p.theta = 0.4;
  const BridgeTable tab(p, 1e-5, 0.1, 32, 32);
  for (double vs : {2e-5, 1e-3, 0.05})
    for (double r : {0.5e-3, 2e-3}) {
      const BridgeTable::Prepared b = tab.prepare(r, vs * r * r * r);
      const BridgeTable::Row row = tab.row(b);
      EXPECT_EQ(row.rupture_gap, b.rupture_gap);
      const double f0 = tab.force(b, 0.0);
      ASSERT_GT(f0, 0);
      for (int k = -3; k <= 340; ++k) {
        const double gap = k / 330.0 * b.rupture_gap;
        EXPECT_NEAR(tab.force(row, gap), tab.force(b, gap), 1e-14 * f0)
            << vs << " " << r << " " << k;
      }
      EXPECT_EQ(tab.force(row, 1.001 * b.rupture_gap), 0.0);
    }
}

// The per-bridge prepared path gives the same force as the plain lookup.
TEST(BridgeTable, PreparedMatchesPlain) {
  BridgeParams p;
  p.theta = 0.4;
  const BridgeTable tab(p, 1e-5, 0.1, 32, 32);
  for (double vs : {2e-5, 1e-3, 0.05})
    for (double r : {0.5e-3, 2e-3}) {
      const double v = vs * r * r * r;
      const BridgeTable::Prepared b = tab.prepare(r, v);
      EXPECT_NEAR(b.rupture_gap, tab.rupture_gap(r, v), 1e-15);
      for (double frac : {-0.1, 0.0, 0.2, 0.6, 0.99, 1.01}) {
        const double gap = frac * b.rupture_gap;
        EXPECT_NEAR(tab.force(b, gap), tab.force(r, v, gap), 1e-12 * tab.force(r, v, 0.0));
      }
    }
}
