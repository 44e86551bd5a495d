// The accuracy report's cell-speed observable (scene/cell_speed.hpp, model.md sec. 6): known
// cell means of particles on circles in the pan's tilted frame, the frame and cells of
// viz::RunAnalyzer, and the relative L2 error on hand-made fields.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/pan_motion.hpp"
#include "scene/cell_speed.hpp"
#include "viz/analysis.hpp"

namespace pellet {
namespace {

constexpr double kPi = 3.14159265358979323846;
const double kTilt = 50 * kPi / 180;
const Vec3 kOrigin{0.1, -0.2, 0.3};

// World position and velocity of a particle at pan-frame position p moving with pan-frame
// velocity v (the frame is tilted by beta about world x, not spinning).
Vec3 world(const Vec3& p_tilt) { return kOrigin + tilt_rotation(kTilt) * p_tilt; }
Vec3 world_dir(const Vec3& v_tilt) { return tilt_rotation(kTilt) * v_tilt; }

// Cell index of a pan-plane point, computed here: 2 cm cells from -0.16 m, row-major j * 16 + i.
size_t cell_of(double x, double y) {
  return size_t(std::floor((y + 0.16) / 0.02)) * 16 + size_t(std::floor((x + 0.16) / 0.02));
}

// Two rigidly rotating rings (angular speeds w1, w2 about the pan axis, speed w rho) at radii
// 0.03 m and 0.11 m, so no cell holds both (ring 1 stays within |x|, |y| <= 0.03 m, ring 2 has
// max(|x|, |y|) >= 0.078 m); heights above the pan bottom vary and must not matter. Every cell
// a ring crosses has that ring's speed as its mean; all other cells are empty.
TEST(CellSpeed, RingsGiveKnownCellMeans) {
  CellSpeedField f;
  ASSERT_EQ(f.n(), 16);
  const double w1 = 2.0, w2 = 5.0, r1 = 0.03, r2 = 0.11;
  std::vector<double> expect(256, NAN);
  std::vector<long> count(256, 0);
  for (int ring = 0; ring < 2; ++ring) {
    const double rho = ring ? r2 : r1, w = ring ? w2 : w1;
    for (int k = 0; k < 360; ++k) {
      const double a = 2 * kPi * (k + 0.5) / 360;
      const Vec3 p{rho * std::cos(a), rho * std::sin(a), 0.004 * (k % 7)};
      const Vec3 v = w * cross(Vec3{0, 0, 1}, p);  // |v| = w rho
      f.add(world(p), world_dir(v), kTilt, kOrigin);
      const size_t c = cell_of(p.x, p.y);
      expect[c] = w * rho;
      ++count[c];
    }
  }
  const std::vector<double> m = f.means();
  int occupied = 0;
  for (size_t c = 0; c < 256; ++c) {
    EXPECT_EQ(f.samples()[c], count[c]) << "cell " << c;
    if (std::isnan(expect[c])) {
      EXPECT_TRUE(std::isnan(m[c])) << "cell " << c;
    } else {
      EXPECT_NEAR(m[c], expect[c], 1e-12) << "cell " << c;
      ++occupied;
    }
  }
  EXPECT_EQ(f.occupied(), occupied);
  EXPECT_GT(occupied, 30);
  // Two speeds in one cell: the mean over its samples. A point outside the grid is ignored.
  CellSpeedField g;
  g.add(world({0.05, -0.07, 0}), world_dir({1, 0, 0}), kTilt, kOrigin);
  g.add(world({0.055, -0.065, 0.02}), world_dir({0, 0, -3}), kTilt, kOrigin);
  g.add(world({0.2, 0, 0}), world_dir({1, 0, 0}), kTilt, kOrigin);
  EXPECT_NEAR(g.means()[cell_of(0.05, -0.07)], 2.0, 1e-12);
  EXPECT_EQ(g.occupied(), 1);
}

// The frame: +y_tilt is up the pan bottom (a point 0.1 m up-slope is 0.1 sin(beta) m higher in
// the world), x_tilt horizontal; and cells and means equal viz::RunAnalyzer's for one class.
TEST(CellSpeed, SameFrameAndCellsAsViz) {
  CellSpeedField f;
  f.add(kOrigin + Vec3{0.001, 0.1 * std::cos(kTilt), 0.1 * std::sin(kTilt)}, {1, 0, 0}, kTilt,
        kOrigin);
  EXPECT_EQ(f.samples()[cell_of(0.001, 0.1)], 1);

  viz::ParticleFrame fr;
  fr.pan_tilt = kTilt;
  fr.pan_origin = kOrigin;
  fr.has_pan_pose = true;
  CellSpeedField mine;
  for (int k = 0; k < 500; ++k) {
    const double a = 0.37 * k, rho = 0.15 * std::sqrt((k + 0.5) / 500.0);
    const Vec3 p{rho * std::cos(a), rho * std::sin(a), 0.01 * std::sin(3.0 * k)};
    const Vec3 v{std::sin(1.3 * k), 0.5 * std::cos(0.7 * k), 0.2};
    fr.position.push_back(world(p));
    fr.velocity.push_back(v);
    fr.radius.push_back(0.001);
    fr.id.push_back(k);
    fr.size_class.push_back(0);
    mine.add(world(p), v, kTilt, kOrigin);
  }
  const viz::RunAnalysis ra = viz::analyze_frames({fr});
  ASSERT_EQ(ra.velocity.size(), 1u);
  const viz::VelocityMap& vm = ra.velocity[0];
  ASSERT_EQ(vm.nx, mine.n());
  EXPECT_DOUBLE_EQ(vm.x0, mine.x0());
  const std::vector<double> m = mine.means();
  for (size_t c = 0; c < m.size(); ++c) {
    EXPECT_EQ(vm.samples[c], mine.samples()[c]) << c;
    if (vm.samples[c] > 0) {
      EXPECT_NEAR(vm.mean_speed[c], m[c], 1e-14) << c;
    }
  }
}

// A field with one sample of speed u_c at the centre of each listed cell (tilt 0, origin 0).
CellSpeedField field(const std::vector<std::pair<int, double>>& cells) {
  CellSpeedField f;
  for (auto [c, u] : cells) {
    const double x = -0.16 + 0.02 * (c % 16) + 0.01, y = -0.16 + 0.02 * (c / 16) + 0.01;
    f.add({x, y, 0}, {u, 0, 0}, 0, {0, 0, 0});
  }
  return f;
}

// err = sqrt(sum (a - r)^2 / sum r^2) over the cells occupied in both; the others are ignored.
TEST(CellSpeed, RelativeL2OverSharedCells) {
  const CellSpeedField a = field({{20, 1.0}, {21, 2.0}, {100, 5.0}});
  const CellSpeedField ref = field({{20, 1.5}, {21, 2.0}, {200, 3.0}});
  int shared = -1;
  // (0.5^2 + 0^2) / (1.5^2 + 2^2) = 0.25 / 6.25
  EXPECT_NEAR(cell_speed_rel_l2(a, ref, &shared), 0.2, 1e-15);
  EXPECT_EQ(shared, 2);
  EXPECT_NEAR(cell_speed_rel_l2(ref, a), std::sqrt(0.25 / 5.0), 1e-15);  // against a instead
  EXPECT_EQ(cell_speed_rel_l2(a, a), 0.0);
  // Scale free: both fields times 3.
  EXPECT_NEAR(cell_speed_rel_l2(field({{20, 3.0}, {21, 6.0}}), field({{20, 4.5}, {21, 6.0}})), 0.2,
              1e-15);
  // A cell's value is its mean: two samples 1 and 3 in cell 20 against 2.
  CellSpeedField two = field({{20, 1.0}});
  two.add({-0.16 + 0.02 * 4 + 0.015, -0.16 + 0.02 * 1 + 0.005, 0}, {0, 3.0, 0}, 0, {0, 0, 0});
  EXPECT_NEAR(cell_speed_rel_l2(two, field({{20, 2.0}})), 0.0, 1e-15);
  // Nothing shared, or different grids: undefined.
  EXPECT_TRUE(std::isnan(cell_speed_rel_l2(field({{1, 1.0}}), field({{2, 1.0}}), &shared)));
  EXPECT_EQ(shared, 0);
  EXPECT_TRUE(std::isnan(cell_speed_rel_l2(CellSpeedField(0.02, 0.2), ref)));
}

}  // namespace
}  // namespace pellet
