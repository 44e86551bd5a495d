// Several runs side by side (viz/compare.hpp): the varied scene keys, the measures with their
// errors against values computed here by hand, and the flag on a run that has not settled.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "synthetic.hpp"
#include "viz/compare.hpp"
#include "viz/plot.hpp"
#include "viz/series_io.hpp"

using namespace pellet;
using namespace pellet::viz;
using namespace pellet::viz::test;
namespace fs = std::filesystem;

namespace {

void write_scene(const std::string& dir, double water, const std::string& out_dir, int threads) {
  std::ofstream o(dir + "/scene.cfg");
  o << "[particles]\nsettle_time = 0\n\n[liquid]\nwater_content = " << water
    << "\nsurface_tension = 0.0725\n\n[run]\nthreads = " << threads
    << "\n\n[output]\ndir = " << out_dir << "\n";
}

// Two coarse particles at fixed tilted-frame places (their highest points are known) and a fine
// one in the 8 mm one's bed cell, on top of it; with `overturn`, the two swap half way through
// the frames (the coarse one rises to the surface, the fine one sinks to the bottom).
std::string make_run(const std::string& dir, double y1, bool overturn, int frames = 8) {
  std::vector<ParticleFrame> fs_;
  for (int k = 0; k < frames; ++k) {
    ParticleFrame f = empty_frame(0.1 * k);
    const bool late = overturn && k >= frames / 2;
    add_tilt(f, 1, 0, 8e-3, {0.05, y1, late ? 30e-3 : 8e-3});
    add_tilt(f, 2, 1, 4e-3, {-0.05, 0.01, 4e-3});
    add_tilt(f, 3, 3, 1e-3, {0.05, y1, late ? 1e-3 : 40e-3});
    fs_.push_back(f);
  }
  write_run(dir, fs_, {pan_mesh(kBeta, 0, kOrigin)});
  return dir;
}

double height(double y, double z) { return std::sin(kBeta) * y + std::cos(kBeta) * z; }

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

TEST(Compare, SeriesStatsAreTheTimeMeanSpreadAndHalfDrift) {
  const double nan = std::nan("");
  // Hand values: mean 20 / 5 = 4; sd^2 = (9 + 4 + 1 + 0 + 36) / 4; halves {1, 2}, {4, 10}.
  const SeriesStats s = series_stats({1, 2, nan, 3, 4, 10});
  EXPECT_EQ(s.frames, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 4.0);
  EXPECT_DOUBLE_EQ(s.spread, std::sqrt(50.0 / 4));
  EXPECT_DOUBLE_EQ(s.drift, 7.0 - 1.5);
  const SeriesStats one = series_stats({2.5});
  EXPECT_DOUBLE_EQ(one.mean, 2.5);
  EXPECT_TRUE(std::isnan(one.spread));
  EXPECT_TRUE(std::isnan(one.drift));
  // sd of {1, 3} is sqrt(2); its standard error sqrt(2) / sqrt(2) = 1.
  const MeanError m = mean_and_error({1, 3});
  EXPECT_DOUBLE_EQ(m.mean, 2.0);
  EXPECT_DOUBLE_EQ(m.error, 1.0);
}

TEST(Compare, FindsTheVariedKeyAndMeasuresEachRun) {
  const std::string dir = scratch_dir("compare");
  const double ys[3] = {-0.02, 0.0, 0.03};
  const double waters[3] = {0, 0.04, 0.08};
  std::vector<std::string> runs;
  for (int r = 0; r < 3; ++r) {
    runs.push_back(make_run(dir + "/w" + std::to_string(r), ys[r], /*overturn=*/r == 2));
    // Different output folders and threads, the same everything else but the water.
    write_scene(runs.back(), waters[r], runs.back(), 1 + r);
    // The run's log: one row per frame, bridges 0, 10, ..., 70 (times r + 1).
    std::ofstream log(runs.back() + "/log.csv");
    log << "time,kinetic,contacts,bridges\n";
    for (int k = 0; k < 8; ++k)
      log << 0.1 * k << ",0.001," << 5 * k << "," << 10 * k * (r + 1) << "\n";
  }
  const Comparison c = compare_runs(runs, {"dry", "damp", "wet"});
  ASSERT_EQ(c.varied, std::vector<std::string>{"liquid.water_content"});
  ASSERT_EQ(c.runs.size(), 3u);
  for (int r = 0; r < 3; ++r) {
    const RunSummary& s = c.runs[size_t(r)];
    EXPECT_EQ(s.frames, 8u);
    // Highest points of the two coarse particles; the 8 mm one of the overturning run peaks at
    // its late height.
    const double h1 = height(ys[r], r == 2 ? 30e-3 : 8e-3), h2 = height(0.01, 4e-3);
    EXPECT_NEAR(s.max_height.mean, 0.5 * (h1 + h2), 1e-12) << s.label;
    EXPECT_NEAR(s.max_height.error, 0.5 * std::fabs(h1 - h2), 1e-12) << s.label;
    EXPECT_EQ(s.max_height.count, 2u);
  }
  EXPECT_EQ(c.runs[1].conditions.at("liquid.water_content"), "0.04");
  // The log's bridges of the second run: 0, 20, ..., 140. Mean 70; halves {0..60}, {80..140}:
  // drift 80; spread 20 x sd(0..7) = 20 x sqrt(6).
  const SeriesStats& br = c.runs[1].bridges;
  EXPECT_EQ(br.frames, 8u);
  EXPECT_DOUBLE_EQ(br.mean, 70);
  EXPECT_DOUBLE_EQ(br.drift, 80);
  EXPECT_NEAR(br.spread, 20 * std::sqrt(6.0), 1e-12);
  EXPECT_DOUBLE_EQ(c.runs[1].kinetic.mean, 0.001);
  EXPECT_DOUBLE_EQ(c.runs[1].contacts.mean, 17.5);
  // A run at rest: the same S_depth in every frame, no spread, no drift.
  EXPECT_NEAR(c.runs[0].s_depth.spread, 0, 1e-12);
  EXPECT_NEAR(c.runs[0].s_depth.drift, 0, 1e-12);
  // The overturning run, by hand. d = 1 - z / h_bed, h_bed the highest z + r of the bed cell; the
  // 4 mm particle is alone in its cell (d = 1 - 4/8). Early: bed top 41 mm (the fine one at 40
  // mm), late: 38 mm (the 8 mm one at 30 mm). S_depth = d_fine - mean d_coarse.
  const double early = 1.0 / 41 - 0.5 * (33.0 / 41 + 0.5);
  const double late = 37.0 / 38 - 0.5 * (8.0 / 38 + 0.5);
  EXPECT_NEAR(c.runs[0].s_depth.mean, early, 1e-12);
  EXPECT_NEAR(c.runs[2].s_depth.mean, 0.5 * (early + late), 1e-12);
  EXPECT_NEAR(c.runs[2].s_depth.drift, late - early, 1e-12);
  // Four frames at each value: sd = |late - early| / 2 * sqrt(8 / 7).
  EXPECT_NEAR(c.runs[2].s_depth.spread, 0.5 * (late - early) * std::sqrt(8.0 / 7), 1e-12);
  EXPECT_GT(c.runs[2].s_depth.drift, c.runs[2].s_depth.spread);

  write_comparison(c, dir + "/out");
  std::ifstream csv(dir + "/out/compare.csv");
  std::string header, row;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("run,label,dir,liquid.water_content,frames,t_min_s,coarse_particles,"
                         "max_height_mean_m,max_height_error_m",
                         0),
            0u)
      << header;
  std::getline(csv, row);
  std::getline(csv, row);  // the second run
  std::vector<std::string> cells;
  std::stringstream ss(row);
  for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
  ASSERT_GE(cells.size(), 9u) << row;
  EXPECT_EQ(cells[1], "damp");
  EXPECT_EQ(cells[3], "0.04");
  const double h1 = height(0.0, 8e-3), h2 = height(0.01, 4e-3);
  EXPECT_NEAR(std::stod(cells[7]), 0.5 * (h1 + h2), 1e-6 * std::fabs(h1 + h2));
  const std::string md = slurp(dir + "/out/compare.md");
  EXPECT_NE(md.find("the scene keys that differ: liquid.water_content"), std::string::npos) << md;
  const size_t flag = md.find("Not steady");
  ASSERT_NE(flag, std::string::npos) << md;
  EXPECT_NE(md.find("- wet: S_depth changed by", flag), std::string::npos) << md;
  EXPECT_EQ(md.find("- dry:", flag), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(dir + "/out/compare.html"));
  if (gnuplot_available()) {
    EXPECT_TRUE(fs::exists(dir + "/out/compare_height.png"));
  }
}

TEST(Compare, RefusesTooFewRunsAndMismatchedLabels) {
  const std::string dir = scratch_dir("compare_err");
  const std::string a = make_run(dir + "/a", 0, false), b = make_run(dir + "/b", 0, false);
  EXPECT_THROW(compare_runs({a}, {}), std::invalid_argument);
  EXPECT_THROW(compare_runs({a, b}, {"only one"}), std::invalid_argument);
  // Without scene.cfg the conditions are unknown, and the comparison says so.
  const Comparison c = compare_runs({a, b}, {});
  EXPECT_TRUE(c.varied.empty());
  ASSERT_EQ(c.notes.size(), 4u);  // no scene.cfg, and no log.csv, in each
  EXPECT_NE(c.notes[0].find("no scene.cfg"), std::string::npos);
  EXPECT_NE(c.notes[2].find("has no log.csv"), std::string::npos);
  EXPECT_EQ(c.runs[0].bridges.frames, 0u);
  EXPECT_THROW(compare_runs({a, dir + "/missing"}, {}), std::runtime_error);
}

// Plots of a two-key sweep: against the numeric key with the most values, a line per value of
// the other; a key that is not numeric in every run is never the x axis.
TEST(Compare, PlotLayoutOneLinePerValueOfTheOtherKeys) {
  Comparison c;
  c.varied = {"liquid.water_content", "pan.rpm"};
  for (const char* w : {"0", "0.08"})
    for (const char* rpm : {"39", "20", "30"}) {
      RunSummary r;
      r.conditions = {{"liquid.water_content", w}, {"pan.rpm", rpm}};
      c.runs.push_back(r);
    }
  const PlotLayout l = plot_layout(c);
  EXPECT_EQ(l.x_key, "pan.rpm");  // 3 values against 2
  EXPECT_EQ(l.x, (std::vector<double>{39, 20, 30, 39, 20, 30}));
  ASSERT_EQ(l.lines.size(), 2u);
  EXPECT_EQ(l.lines[0].label, "liquid.water_content = 0");
  EXPECT_EQ(l.lines[0].runs, (std::vector<size_t>{1, 2, 0}));  // by increasing rpm
  EXPECT_EQ(l.lines[1].label, "liquid.water_content = 0.08");
  EXPECT_EQ(l.lines[1].runs, (std::vector<size_t>{4, 5, 3}));
  // A text value in one run: that key cannot be the axis; the other one is.
  c.runs[4].conditions["pan.rpm"] = "fast";
  const PlotLayout t = plot_layout(c);
  EXPECT_EQ(t.x_key, "liquid.water_content");
  ASSERT_EQ(t.lines.size(), 4u);  // pan.rpm = 39, 20, 30, fast
  EXPECT_EQ(t.lines[0].label, "pan.rpm = 39");
  EXPECT_EQ(t.lines[0].runs, (std::vector<size_t>{0, 3}));
  EXPECT_EQ(t.lines[3].runs, (std::vector<size_t>{4}));
  // No numeric key: one line against the run's number.
  c.varied = {"pan.mesh"};
  for (size_t r = 0; r < c.runs.size(); ++r) c.runs[r].conditions = {{"pan.mesh", "p.stl"}};
  c.runs[1].conditions["pan.mesh"] = "q.stl";
  const PlotLayout m = plot_layout(c);
  EXPECT_TRUE(m.x_key.empty());
  EXPECT_EQ(m.x, (std::vector<double>{1, 2, 3, 4, 5, 6}));
  ASSERT_EQ(m.lines.size(), 1u);
  EXPECT_EQ(m.lines[0].runs, (std::vector<size_t>{0, 1, 2, 3, 4, 5}));
}

// A sweep folder's completed runs, from its index (quoted values with commas included).
TEST(Compare, CompletedSweepRunsFromTheIndex) {
  const std::string dir = scratch_dir("compare_sweep");
  std::ofstream(dir + "/sweep.csv") << "run,particles.counts,pan.rpm,status,wall_s\n"
                                       "counts-10_300_rpm-20,\"10,300\",20,done,1.5\n"
                                       "counts-10_300_rpm-39,\"10,300\",39,stopped by a guard,0.4\n"
                                       "counts-5_100_rpm-20,\"5,100\",20,done,1.1\n"
                                       "counts-5_100_rpm-39,\"5,100\",39,not run,\n";
  EXPECT_EQ(completed_sweep_runs(dir), (std::vector<std::string>{dir + "/counts-10_300_rpm-20",
                                                                 dir + "/counts-5_100_rpm-20"}));
  std::ofstream(dir + "/sweep.csv") << "run,pan.rpm,status,wall_s\nrpm-20,20,done\n";
  EXPECT_THROW(completed_sweep_runs(dir), std::runtime_error);  // a field short
  std::ofstream(dir + "/sweep.csv") << "name,pan.rpm\n";
  EXPECT_THROW(completed_sweep_runs(dir), std::runtime_error);  // not a sweep's header
  EXPECT_THROW(completed_sweep_runs(dir + "/nowhere"), std::runtime_error);
}
