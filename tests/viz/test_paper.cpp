// The paper comparison's measures (viz/paper.hpp) on frames whose answers are known in closed
// form, tile_pngs, and `pelletizer-viz paper` end to end on synthetic dry, wet and twin runs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "synthetic.hpp"
#include "viz/paper.hpp"
#include "viz/render.hpp"
#include "viz/series_io.hpp"

using namespace pellet;
using namespace pellet::viz;
using namespace pellet::viz::test;
namespace fs = std::filesystem;

namespace {

// Heights h(t) = amp sin(2 pi t / period), 1 / dt samples a second, of one particle.
std::vector<TrajectorySample> sinusoid(std::int64_t id, double amp, double period, double dt,
                                       double t_end, double t0 = 0) {
  std::vector<TrajectorySample> s;
  for (int k = 0; t0 + k * dt <= t_end + 1e-12; ++k) {
    const double t = t0 + k * dt;
    s.push_back({t, id, 1, 4e-3, {0, 0, 0}, amp * std::sin(2 * kPi * t / period), {0, 0, 0}});
  }
  return s;
}

}  // namespace

TEST(Passes, ASinusoidMakesOnePassAPeriodWithItsAmplitude) {
  // 20 samples a period, the extremes sampled exactly. The troughs (phase 270 deg) at 0.75 P,
  // 1.75 P, ..., 4.75 P bound 4 complete passes over 5 periods, each peaking at amp, each P long.
  // The particle's diameter (8 mm) is well below the 6 cm swing.
  const double amp = 0.03, period = 0.4;
  const auto s = sinusoid(7, amp, period, period / 20, 5 * period);
  const auto passes = find_passes(s);
  ASSERT_EQ(passes.size(), 4u);
  for (size_t k = 0; k < passes.size(); ++k) {
    const Pass& p = passes[k];
    EXPECT_EQ(p.id, 7);
    EXPECT_NEAR(p.t_start, (k + 0.75) * period, 1e-9);
    EXPECT_NEAR(p.cycle(), period, 1e-9);
    EXPECT_NEAR(p.max_height, amp, 1e-12);
    EXPECT_NEAR(p.t_of_max, (k + 1.25) * period, 1e-9);
  }
  const auto st = pass_stats(passes);
  EXPECT_EQ(st.at(1).passes, 4u);
  EXPECT_EQ(st.at(1).particles, 1u);
  EXPECT_NEAR(st.at(1).mean_height, amp, 1e-12);
  EXPECT_NEAR(st.at(1).mean_cycle, period, 1e-9);
  EXPECT_NEAR(st.at(1).se_height, 0, 1e-12);
  // A swing smaller than the particle's diameter is no pass: amp 3 mm, swing 6 mm < 8 mm.
  EXPECT_TRUE(find_passes(sinusoid(7, 0.003, period, period / 20, 5 * period)).empty());
}

TEST(Passes, StatsOverPassesOfDifferentHeights) {
  // Two particles, amplitudes 1 and 3 cm: 4 passes each over 2 s, mean 2 cm, sd of the 8 pass
  // heights sqrt(8 / 7) cm, se = sd / sqrt(8).
  auto s = sinusoid(1, 0.01, 0.4, 0.02, 2.0);
  const auto b = sinusoid(2, 0.03, 0.4, 0.02, 2.0);
  s.insert(s.end(), b.begin(), b.end());
  const auto st = pass_stats(find_passes(s));
  ASSERT_EQ(st.at(1).passes, 8u);
  EXPECT_EQ(st.at(1).particles, 2u);
  EXPECT_NEAR(st.at(1).mean_height, 0.02, 1e-12);
  EXPECT_NEAR(st.at(1).sd_height, 0.01 * std::sqrt(8.0 / 7.0), 1e-12);
  EXPECT_NEAR(st.at(1).se_height, st.at(1).sd_height / std::sqrt(8.0), 1e-15);
}

TEST(Passes, AWobbleDoesNotSplitAPassAndAGapStartsAfresh) {
  // Diameter 8 mm: the rise a peak or trough must stand out by.
  auto at = [](double t, double h) {
    return TrajectorySample{t, 3, 1, 4e-3, {0, 0, 0}, h, {0, 0, 0}};
  };
  // Down to a trough 0 at 0.0, a rise to 0.02 with a 5 mm wobble on the way (0.012 -> 0.007),
  // down to 0 at 0.3, up to 0.03 at 0.4, down to 0 at 0.5 and up again: two passes, peaks 0.02
  // and 0.03. (The record's first sample is no turning point.)
  std::vector<TrajectorySample> s{at(-0.05, 0.01), at(0.0, 0.0),   at(0.05, 0.012), at(0.1, 0.007),
                                  at(0.15, 0.02),  at(0.2, 0.01),  at(0.3, 0.0),    at(0.35, 0.015),
                                  at(0.4, 0.03),   at(0.45, 0.01), at(0.5, 0.0),    at(0.55, 0.02)};
  auto p = find_passes(s);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p[0].t_start, 0.0);
  EXPECT_DOUBLE_EQ(p[0].t_end, 0.3);
  EXPECT_DOUBLE_EQ(p[0].max_height, 0.02);
  EXPECT_DOUBLE_EQ(p[0].t_of_max, 0.15);
  EXPECT_DOUBLE_EQ(p[1].t_start, 0.3);
  EXPECT_DOUBLE_EQ(p[1].t_end, 0.5);
  EXPECT_DOUBLE_EQ(p[1].max_height, 0.03);
  // The same with the particle gone for 0.2 s after 0.35: neither record holds a whole pass.
  for (auto& x : s)
    if (x.time > 0.36) x.time += 0.2;
  p = find_passes(s);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_DOUBLE_EQ(p[0].t_end, 0.3);
}

TEST(Adhesion, CountsWallBridgedParticlesOffTheBedBySize) {
  ParticleFrame f = empty_frame(1.0);
  // The bed: a column of 4 mm spheres 2 cm high in one square, every one on a wall bridge.
  for (int k = 0; k < 5; ++k) add_tilt(f, k, 2, 2e-3, {-0.09, -0.09, 2e-3 + 4e-3 * k});
  // Off the bed, up-slope: 1 mm fines held by a bridge while touching (3), touching only (1),
  // free (0); and one in flight off the bed.
  add_tilt(f, 10, 4, 0.5e-3, {0.01, 0.1, 0.5e-3});
  add_tilt(f, 11, 4, 0.5e-3, {0.05, 0.1, 0.5e-3});
  add_tilt(f, 12, 4, 0.5e-3, {-0.03, 0.07, 0.5e-3});
  add_tilt(f, 13, 4, 0.5e-3, {0.09, 0.0, 5e-3});  // off the bed, in flight, no wall
  f.wall = {2, 2, 2, 2, 3, 3, 1, 0, 0};
  const AdhesionSample a = adhesion_of_frame(f);
  EXPECT_EQ(a.held_total, 1);
  EXPECT_EQ(a.held.at(4), 1);
  EXPECT_EQ(a.held.at(2), 0);  // in the bed
  EXPECT_EQ(a.on_wall_off_bed_total, 2);
  EXPECT_EQ(a.upslope_total, 3);
  EXPECT_EQ(a.upslope.at(2), 0);
  f.wall.clear();
  EXPECT_THROW(adhesion_of_frame(f), std::runtime_error);
}

TEST(VelocityMaps, RmsDifferenceAndFastCentre) {
  VelocityMap a, b;
  a.nx = b.nx = 2, a.ny = b.ny = 2;
  a.x0 = b.x0 = -0.02, a.y0 = b.y0 = -0.02, a.cell = b.cell = 0.02;
  const double nan = std::nan("");
  a.normalised = {1.0, 0.5, nan, 0.2};
  b.normalised = {0.8, 0.5, 0.3, nan};
  // Cells filled in both: 0 and 1; differences 0.2 and 0.
  EXPECT_NEAR(map_rms_difference(a, b), std::sqrt(0.02), 1e-15);
  // Cells >= 0.8: a has only cell 0 (centre -0.01, -0.01); b too.
  const auto c = map_fast_centre(a);
  EXPECT_NEAR(c[0], -0.01, 1e-15);
  EXPECT_NEAR(c[1], -0.01, 1e-15);
  // At threshold 0.4: cells 0 (weight 1) and 1 (0.5, centre 0.01): x = (-0.01 + 0.005) / 1.5.
  EXPECT_NEAR(map_fast_centre(a, 0.4)[0], (-0.01 + 0.5 * 0.01) / 1.5, 1e-15);
  a.normalised.assign(4, nan);
  EXPECT_TRUE(std::isnan(map_rms_difference(a, b)));
  EXPECT_TRUE(std::isnan(map_fast_centre(a)[0]));
}

TEST(Images, TilePngsLaysImagesOutInAGrid) {
  const std::string dir = scratch_dir("tile");
  auto solid = [&](int w, int h, unsigned char r, unsigned char g, unsigned char b) {
    RgbImage im;
    im.width = w, im.height = h;
    for (int k = 0; k < w * h; ++k) im.rgb.insert(im.rgb.end(), {r, g, b});
    const std::string p = dir + "/" + std::to_string(r) + std::to_string(g) + ".png";
    write_png(im, p);
    return p;
  };
  const std::string red = solid(20, 10, 255, 0, 0), green = solid(10, 30, 0, 255, 0);
  const std::string blue = solid(20, 30, 0, 0, 255);
  tile_pngs({{red, green}, {blue}}, dir + "/tile.png");
  const RgbImage t = read_png(dir + "/tile.png");
  ASSERT_EQ(t.width, 40);         // two columns of the widest (20)
  ASSERT_EQ(t.height, 60);        // two rows of the tallest (30)
  EXPECT_EQ(t.at(5, 5).r, 255);   // red, top left
  EXPECT_EQ(t.at(5, 20).g, 255);  // below red's 10 rows: white
  EXPECT_EQ(t.at(5, 20).b, 255);
  EXPECT_EQ(t.at(25, 25).g, 255);  // green
  EXPECT_EQ(t.at(25, 25).r, 0);
  EXPECT_EQ(t.at(5, 45).b, 255);  // blue, second row
  EXPECT_EQ(t.at(5, 45).r, 0);
  EXPECT_EQ(t.at(30, 45).r, 255);  // no image there: white
}

namespace {
const std::string kExe = std::string(PELLET_BINARY_DIR) + "/viz/pelletizer-viz";

// A run of 3 s (3 revolutions at 60 rpm), 50 frames a second: one 8 mm particle rising and falling
// in the pan plane, y_tilt = -0.1 + amp sin(2 pi t / 0.4), on the bottom; and three 1 mm fines
// off the bed, up-slope, with the wall bits `wall`.
std::string synthetic_run(const std::string& dir, double amp, int wall) {
  std::vector<ParticleFrame> frames;
  for (int k = 0; k <= 150; ++k) {
    const double t = k / 50.0;
    ParticleFrame f = empty_frame(t);
    add_tilt(f, 1, 1, 4e-3, {0.0, -0.1 + amp * std::sin(2 * kPi * t / 0.4), 4e-3});
    for (int j = 0; j < 3; ++j) add_tilt(f, 10 + j, 4, 0.5e-3, {-0.06 + 0.05 * j, 0.1, 0.5e-3});
    f.wall = {0, wall, wall, wall};
    frames.push_back(f);
  }
  write_run(dir, frames, {pan_mesh(kBeta, 0, kOrigin)});
  std::ofstream(dir + "/scene.cfg") << "[pan]\nrpm = 60\n[particles]\nsettle_time = 0\n";
  return dir;
}

std::map<std::string, std::vector<std::string>> csv_rows(const std::string& path) {
  std::map<std::string, std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (f.size() > 2) rows[f[0] + "|" + f[1]] = f;
  }
  return rows;
}
}  // namespace

TEST(PaperCli, WetAgainstDryWithTheTwinsFloor) {
  if (!fs::exists(kExe)) GTEST_SKIP() << kExe << " not built";
  const std::string dir = scratch_dir("paper");
  synthetic_run(dir + "/dry", 0.02, 1);
  synthetic_run(dir + "/wet", 0.04, 2);
  synthetic_run(dir + "/dry_twin", 0.02 + 1e-5, 1);
  synthetic_run(dir + "/wet_twin", 0.04, 2);
  const std::string cmd = "env -u DISPLAY " + kExe + " paper " + dir + "/dry " + dir +
                          "/wet --twins " + dir + "/dry_twin," + dir +
                          "/wet_twin --snapshots 0 --out " + dir + "/res >" + dir + "/out.txt 2>" +
                          dir + "/err.txt";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  for (const char* f : {"summary.md", "measures.csv", "velocity_maps.csv", "passes_dry.csv",
                        "passes_wet.csv", "adhesion.csv", "dry/trajectories.csv"})
    EXPECT_TRUE(fs::exists(dir + "/res/" + f)) << f;
  auto rows = csv_rows(dir + "/res/measures.csv");
  // Height of the 8 mm particle's peak: sin(beta) y_max + cos(beta) z, sampled exactly.
  auto peak = [](double amp) { return std::sin(kBeta) * (-0.1 + amp) + std::cos(kBeta) * 4e-3; };
  const auto& h = rows.at("height per pass|8 mm");
  // Columns: measure,size,unit,dry,dry_err,wet,wet_err,wet-dry,err,floor_dry,floor_wet,...
  // (6 significant digits in the CSV).
  EXPECT_NEAR(std::stod(h[3]), peak(0.02), 1e-6 * std::fabs(peak(0.02)));
  EXPECT_NEAR(std::stod(h[5]), peak(0.04), 1e-6 * std::fabs(peak(0.04)));
  EXPECT_NEAR(std::stod(h[7]), peak(0.04) - peak(0.02), 1e-6 * (peak(0.04) - peak(0.02)));
  EXPECT_NEAR(std::stod(h[9]), std::sin(kBeta) * 1e-5, 1e-10);  // the dry twin's floor
  EXPECT_NEAR(std::stod(h[10]), 0, 1e-12);                      // identical wet twin
  EXPECT_NEAR(std::stod(rows.at("cycle time|8 mm")[3]), 0.4, 1e-9);
  // Adhesion: three fines held by bridges in the wet run, none in the dry one (touching only).
  EXPECT_DOUBLE_EQ(std::stod(rows.at("held by wall bridges off the bed|all")[3]), 0);
  EXPECT_DOUBLE_EQ(std::stod(rows.at("held by wall bridges off the bed|all")[5]), 3);
  EXPECT_DOUBLE_EQ(std::stod(rows.at("on the pan off the bed|all")[3]), 3);
  // A run shorter than a revolution is refused, naming it.
  std::vector<ParticleFrame> short_run{empty_frame(0), empty_frame(0.5)};
  for (auto& f : short_run) add_tilt(f, 1, 1, 4e-3, {0, 0, 4e-3});
  write_run(dir + "/short", short_run);
  std::ofstream(dir + "/short/scene.cfg") << "[pan]\nrpm = 60\n";
  const std::string bad = "env -u DISPLAY " + kExe + " paper " + dir + "/short " + dir +
                          "/wet --snapshots 0 --out " + dir + "/res2 2>" + dir + "/err2.txt";
  const int status = std::system(bad.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  std::ifstream err(dir + "/err2.txt");
  const std::string msg((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(msg.find("less than one revolution"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/short"), std::string::npos) << msg;
  // A rise of 10 diameters (8 cm) is more than the 8 mm particle's 4 and 8 cm swings: no pass.
  const std::string strict = "env -u DISPLAY " + kExe + " paper " + dir + "/dry " + dir +
                             "/wet --snapshots 0 --pass-rise 10 --out " + dir + "/res3 2>/dev/null";
  ASSERT_EQ(std::system(strict.c_str()), 0);
  rows = csv_rows(dir + "/res3/measures.csv");
  ASSERT_EQ(rows.count("height per pass|8 mm"), 1u);
  EXPECT_EQ(rows.at("height per pass|8 mm")[3], "nan");  // dry
  EXPECT_EQ(rows.at("height per pass|8 mm")[5], "nan");  // wet
}
