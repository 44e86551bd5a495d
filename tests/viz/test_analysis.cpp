// Analysis on synthetic frames with answers worked out by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "synthetic.hpp"
#include "viz/analysis.hpp"

using namespace pellet;
using namespace pellet::viz;
using namespace pellet::viz::test;

TEST(TiltFrame, PointByHand) {
  const double c = std::cos(kBeta), s = std::sin(kBeta);
  // p_tilt = (0.01, 0.05, 0.02) -> world = origin + (x, c y - s z, s y + c z).
  const Vec3 pw{kOrigin.x + 0.01, kOrigin.y + 0.05 * c - 0.02 * s, kOrigin.z + 0.05 * s + 0.02 * c};
  const Vec3 pt = to_tilt_frame(pw, kBeta, kOrigin);
  EXPECT_NEAR(pt.x, 0.01, 1e-15);
  EXPECT_NEAR(pt.y, 0.05, 1e-15);
  EXPECT_NEAR(pt.z, 0.02, 1e-15);
  EXPECT_NEAR(downslope_coordinate(pt), -0.05, 1e-15);
  EXPECT_NEAR(height_above_centre(pw, kOrigin), 0.05 * s + 0.02 * c, 1e-15);
}

TEST(TiltFrame, DownSlopeIsMinusYTilt) {
  // Gravity (world -z) seen in the tilted frame is (0, -sin b, -cos b): in-plane part along -y.
  const Vec3 g = dir_to_tilt_frame({0, 0, -1}, kBeta);
  EXPECT_NEAR(g.x, 0, 1e-15);
  EXPECT_NEAR(g.y, -std::sin(kBeta), 1e-15);
  EXPECT_NEAR(g.z, -std::cos(kBeta), 1e-15);
  // Of two points on the pan bottom, the one further down-slope is lower in the world,
  // by sin(beta) per metre of down-slope distance.
  const Mat3 rx = tilt_rotation(kBeta);
  const Vec3 a = kOrigin + rx * Vec3{0.02, 0.10, 0}, b = kOrigin + rx * Vec3{0.02, -0.10, 0};
  const double sa = downslope_coordinate(to_tilt_frame(a, kBeta, kOrigin));
  const double sb = downslope_coordinate(to_tilt_frame(b, kBeta, kOrigin));
  EXPECT_NEAR(sb - sa, 0.2, 1e-15);
  EXPECT_NEAR(a.z - b.z, 0.2 * std::sin(kBeta), 1e-15);
  // x_tilt stays horizontal.
  EXPECT_NEAR((rx * Vec3{1, 0, 0}).z, 0, 1e-15);
}

// Two 8 mm particles on circles about the axis (r = 4 cm and 12 cm) at the same spin rate: speeds
// 0.2 and 0.6 m/s. Every cell the inner one visits has mean 0.2 (normalised 1/3), the outer 0.6
// (1).
TEST(VelocityMap, CirclesGiveKnownCellSpeeds) {
  const double w = 5, r1 = 0.04, r2 = 0.12, rad = 4e-3;
  std::vector<ParticleFrame> frames;
  for (int k = 0; k < 720; ++k) {
    const double t = k * 2 * kPi / w / 720, a = w * t;
    ParticleFrame f = empty_frame(t);
    add_tilt(f, 1, 1, rad, {r1 * std::cos(a), r1 * std::sin(a), rad},
             {-w * r1 * std::sin(a), w * r1 * std::cos(a), 0});
    add_tilt(f, 2, 1, rad, {r2 * std::cos(a + 1), r2 * std::sin(a + 1), rad},
             {-w * r2 * std::sin(a + 1), w * r2 * std::cos(a + 1), 0});
    // A 16 mm particle at rest: its own class, speed 0 everywhere.
    add_tilt(f, 3, 0, 8e-3, {0.005, -0.09, 8e-3});
    frames.push_back(f);
  }
  const RunAnalysis r = analyze_frames(frames);
  ASSERT_EQ(r.velocity.size(), 2u);
  const VelocityMap& big = r.velocity[0];
  const VelocityMap& m = r.velocity[1];
  EXPECT_EQ(m.size_class, 1);
  EXPECT_NEAR(m.diameter, 8e-3, 1e-15);
  EXPECT_EQ(m.nx, 16);  // 2 * 0.16 / 0.02
  EXPECT_NEAR(m.max_mean_speed, 0.6, 1e-12);
  int inner = 0, outer = 0;
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i) {
      const size_t k = static_cast<size_t>(j) * m.nx + i;
      const double xc = m.x0 + (i + 0.5) * m.cell, yc = m.y0 + (j + 0.5) * m.cell;
      if (m.samples[k] == 0) {
        EXPECT_TRUE(std::isnan(m.mean_speed[k]));
        continue;
      }
      if (std::hypot(xc, yc) < 0.08) {
        ++inner;
        EXPECT_NEAR(m.mean_speed[k], 0.2, 1e-12);
        EXPECT_NEAR(m.normalised[k], 1.0 / 3, 1e-12);
      } else {
        ++outer;
        EXPECT_NEAR(m.mean_speed[k], 0.6, 1e-12);
        EXPECT_NEAR(m.normalised[k], 1.0, 1e-12);
      }
    }
  EXPECT_GE(inner, 8);
  EXPECT_GE(outer, 24);
  // The cell holding (r1 cos 45, r1 sin 45) = (0.0283, 0.0283): i = j = floor(0.1883 / 0.02) = 9.
  EXPECT_GT(m.samples[9 * 16 + 9], 0);
  EXPECT_NEAR(m.normalised[9 * 16 + 9], 1.0 / 3, 1e-12);
  // The resting particle at (0.005, -0.09): i = floor(0.165 / 0.02) = 8, j = floor(0.07 / 0.02)
  // = 3.
  EXPECT_EQ(big.samples[3 * 16 + 8], 720);
  EXPECT_EQ(big.mean_speed[3 * 16 + 8], 0.0);
  EXPECT_EQ(big.normalised[3 * 16 + 8], 0.0);
}

// Sorted stack in one 2 cm cell: four 2 mm fines on the bottom (centres at z = 1 mm), one 8 mm on
// top of them (z = 6 mm). Bed top 10 mm: d_fine = 1 - 1/10 = 0.9, d_coarse = 1 - 6/10 = 0.4.
TEST(Segregation, SortedStackGivesKnownIndex) {
  ParticleFrame f = empty_frame(1.0);
  for (int k = 0; k < 4; ++k)
    add_tilt(f, k, 3, 1e-3, {0.005 + 0.01 * (k % 2), 0.005 + 0.01 * (k / 2), 1e-3});
  add_tilt(f, 9, 1, 4e-3, {0.01, 0.01, 6e-3});
  const std::vector<double> d = normalised_depths(f, 0.02);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(d[k], 0.9, 1e-12);
  EXPECT_NEAR(d[4], 0.4, 1e-12);
  const SegregationSample s = segregation_of_frame(f, AnalysisOptions{});
  EXPECT_NEAR(s.fine_norm_depth, 0.9, 1e-12);
  EXPECT_NEAR(s.coarse_norm_depth, 0.4, 1e-12);
  EXPECT_NEAR(s.index_depth, 0.5, 1e-12);
  EXPECT_NEAR(s.index_downslope, 0.0, 1e-12);
  ASSERT_EQ(s.classes.size(), 2u);
  EXPECT_EQ(s.classes[0].size_class, 1);
  EXPECT_EQ(s.classes[1].count, 4u);
  EXPECT_NEAR(s.classes[1].mean_downslope, -0.01, 1e-12);

  // Reversed stack (coarse at the bottom, fines on top of it): the index changes sign.
  ParticleFrame g = empty_frame(1.0);
  add_tilt(g, 9, 1, 4e-3, {0.01, 0.01, 4e-3});
  for (int k = 0; k < 4; ++k)
    add_tilt(g, k, 3, 1e-3, {0.005 + 0.01 * (k % 2), 0.005 + 0.01 * (k / 2), 9e-3});
  // top = 10 mm: d_coarse = 0.6, d_fine = 0.1 -> S = 0.1 - 0.6 = -0.5.
  EXPECT_NEAR(segregation_of_frame(g, AnalysisOptions{}).index_depth, -0.5, 1e-12);
}

// Coarse alone at the lower side (y_tilt = -0.09), fines in two layers up-slope (y = 0.05):
// S_downslope = 0.09 - (-0.05) = 0.14 m, S_depth = <0.75, 0.25> - 0.5 = 0.
TEST(Segregation, DownSlopeSeparation) {
  ParticleFrame f = empty_frame(2.0);
  add_tilt(f, 1, 0, 4e-3, {0.001, -0.09, 4e-3});
  add_tilt(f, 2, 2, 1e-3, {0.001, 0.05, 1e-3});
  add_tilt(f, 3, 2, 1e-3, {0.002, 0.05, 3e-3});
  const SegregationSample s = segregation_of_frame(f, AnalysisOptions{});
  EXPECT_NEAR(s.coarse_downslope, 0.09, 1e-12);
  EXPECT_NEAR(s.fine_downslope, -0.05, 1e-12);
  EXPECT_NEAR(s.index_downslope, 0.14, 1e-12);
  EXPECT_NEAR(s.coarse_norm_depth, 0.5, 1e-12);
  EXPECT_NEAR(s.fine_norm_depth, 0.5, 1e-12);
  EXPECT_NEAR(s.index_depth, 0.0, 1e-12);
  // Through the run summary: time mean over two frames with the same state.
  ParticleFrame g = f;
  g.time = 3.0;
  const RunAnalysis r = analyze_frames({f, g});
  EXPECT_EQ(r.segregation_summary.frames, 2u);
  EXPECT_NEAR(r.segregation_summary.mean_index_downslope, 0.14, 1e-12);
  EXPECT_NEAR(r.segregation_summary.final_index_depth, 0.0, 1e-12);
}

// Particle 1 (16 mm) circles the axis at radius 0.1 m resting on the bottom: its highest point is
// y_tilt = 0.1, height sin(b) 0.1 + cos(b) r. Particle 2 (8 mm) sits still down-slope. A 2 mm
// particle placed high must not count (not coarse).
TEST(MaxHeight, KnownPathGivesKnownMaximum) {
  const double s = std::sin(kBeta), c = std::cos(kBeta);
  std::vector<ParticleFrame> frames;
  for (int k = 0; k < 36; ++k) {
    const double a = 2 * kPi * k / 36;  // k = 9: a = 90 deg, top of the circle
    ParticleFrame f = empty_frame(0.1 * k);
    add_tilt(f, 1, 0, 8e-3, {0.1 * std::cos(a), 0.1 * std::sin(a), 8e-3});
    add_tilt(f, 2, 1, 4e-3, {0.0, -0.05, 4e-3});
    add_tilt(f, 3, 3, 1e-3, {0.0, 0.13, 0.05});
    frames.push_back(f);
  }
  AnalysisOptions opt;
  const RunAnalysis r = analyze_frames(frames, opt);
  ASSERT_EQ(r.heights.particles.size(), 2u);
  const double h1 = 0.1 * s + 8e-3 * c, h2 = -0.05 * s + 4e-3 * c;
  EXPECT_EQ(r.heights.particles[0].id, 1);
  EXPECT_NEAR(r.heights.particles[0].max_height, h1, 1e-12);
  EXPECT_NEAR(r.heights.particles[0].time_of_max, 0.9, 1e-12);
  EXPECT_NEAR(r.heights.particles[0].tilt_at_max.y, 0.1, 1e-12);
  EXPECT_NEAR(r.heights.particles[1].max_height, h2, 1e-12);
  EXPECT_EQ(r.heights.all.count, 2u);
  EXPECT_NEAR(r.heights.all.max, h1, 1e-12);
  EXPECT_NEAR(r.heights.all.min, h2, 1e-12);
  EXPECT_NEAR(r.heights.all.mean, 0.5 * (h1 + h2), 1e-12);
  EXPECT_NEAR(r.heights.all.p50, 0.5 * (h1 + h2), 1e-12);
  EXPECT_NEAR(r.heights.all.p90, h2 + 0.9 * (h1 - h2), 1e-12);
  EXPECT_EQ(r.heights.by_class.at(0).count, 1u);
  EXPECT_EQ(r.trajectories.size(), 72u);
  // t_min skips the first frames: then the maximum is reached later on the next lap only if any;
  // with t_min = 1.0 s the top (t = 0.9 s) is missed and a = 100 deg is the best sample.
  opt.t_min = 1.0;
  const RunAnalysis late = analyze_frames(frames, opt);
  EXPECT_NEAR(late.heights.particles[0].max_height, 0.1 * std::sin(100 * kPi / 180) * s + 8e-3 * c,
              1e-12);
}

// A particle that has escaped far away must not break the cell arithmetic.
TEST(Analysis, FarAwayParticleIsOutsideTheMap) {
  ParticleFrame f = empty_frame(0);
  add_tilt(f, 1, 0, 8e-3, {0.005, 0.005, 8e-3}, {1, 0, 0});
  add_tilt(f, 2, 1, 8e-3, {1e30, -1e30, 8e-3}, {2, 0, 0});
  const RunAnalysis r = analyze_frames({f});
  EXPECT_NEAR(r.velocity[0].max_mean_speed, 1.0, 1e-12);
  EXPECT_NEAR(r.segregation[0].classes[0].mean_norm_depth, 0.5, 1e-12);
}

TEST(HeightStats, Percentiles) {
  const HeightStats s = height_stats({4, 1, 3, 2, 5});
  EXPECT_EQ(s.count, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_DOUBLE_EQ(s.p50, 3);
  EXPECT_DOUBLE_EQ(s.p90, 4.6);
  EXPECT_DOUBLE_EQ(s.p95, 4.8);
  EXPECT_TRUE(std::isnan(height_stats({}).mean));
}

TEST(Analysis, MissingArraysNameTheArray) {
  ParticleFrame f = empty_frame(0);
  add_tilt(f, 1, 0, 8e-3, {0, 0, 8e-3});
  f.source = "run/particles_000007.vtu";
  f.velocity.clear();
  RunAnalyzer a;
  try {
    a.add(f);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("particles_000007.vtu"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'velocity'"), std::string::npos) << e.what();
  }
  ParticleFrame g = empty_frame(0);
  add_tilt(g, 1, 0, 8e-3, {0, 0, 8e-3});
  g.has_pan_pose = false;
  EXPECT_THROW(a.add(g), std::runtime_error);
}
