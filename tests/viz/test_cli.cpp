// The pelletizer-viz executable end to end: render without DISPLAY (own Xvfb), analyze, report,
// errors with non-zero exit. Skipped when the executable has not been built.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "synthetic.hpp"
#include "viz/display.hpp"
#include "viz/render.hpp"
#include "viz/series_io.hpp"

using namespace pellet;
using namespace pellet::viz;
using namespace pellet::viz::test;
namespace fs = std::filesystem;

namespace {
const std::string kExe = std::string(PELLET_BINARY_DIR) + "/viz/pelletizer-viz";

struct Result {
  int rc;
  std::string err;
};

Result run(const std::string& args, const std::string& dir) {
  const std::string err = dir + "/stderr.txt";
  // In sanitizer builds the tool leaks a few bytes inside Mesa's unloaded GL driver at exit
  // (see lsan_mesa.cpp); leak checking of the child is off, ASan/UBSan stay on.
  const std::string cmd = "env -u DISPLAY ASAN_OPTIONS=detect_leaks=0 " + kExe + " " + args + " >" +
                          dir + "/stdout.txt 2>" + err;
  const int status = std::system(cmd.c_str());
  std::ifstream in(err);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1,
          std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>())};
}

std::string make_run(const std::string& dir) {
  std::vector<ParticleFrame> frames;
  for (int k = 0; k < 3; ++k) {
    ParticleFrame f = empty_frame(0.1 * k);
    add_tilt(f, 1, 0, 8e-3, {0.05, -0.05 + 0.02 * k, 8e-3}, {0, 0.2, 0});
    add_tilt(f, 2, 1, 4e-3, {-0.05, 0.02, 4e-3}, {0.1, 0, 0});
    add_tilt(f, 3, 3, 1e-3, {0.0, -0.1, 1e-3}, {0.01, 0, 0});
    frames.push_back(f);
  }
  write_run(dir + "/run", frames, {pan_mesh(kBeta, 0, kOrigin)});
  return dir + "/run";
}
}  // namespace

TEST(Cli, RenderWithoutDisplayAnalyzeReport) {
  if (!fs::exists(kExe)) GTEST_SKIP() << kExe << " not built";
  const std::string dir = scratch_dir("cli");
  const std::string rundir = make_run(dir);
  if (xvfb_available()) {
    const Result r =
        run("render " + rundir + " --range 1:2 --size 200x150 --out " + dir + "/frames", dir);
    ASSERT_EQ(r.rc, 0) << r.err;
    for (const char* f : {"axis_000001.png", "axis_000002.png"}) {
      const RgbImage img = read_png(dir + "/frames/" + f);
      EXPECT_EQ(img.width, 200);
      EXPECT_EQ(img.height, 150);
    }
    EXPECT_FALSE(fs::exists(dir + "/frames/axis_000000.png"));
    const Result o = run("render " + rundir + " --camera oblique --out " + dir +
                             "/frames --movie " + dir + "/m.gif --size 64x64",
                         dir);
    ASSERT_EQ(o.rc, 0) << o.err;
    EXPECT_TRUE(fs::exists(dir + "/frames/oblique_000002.png"));
    if (std::system("command -v ffmpeg >/dev/null 2>&1") == 0)
      EXPECT_TRUE(fs::exists(dir + "/m.gif"));
    else
      EXPECT_NE(o.err.find("ffmpeg is not installed"), std::string::npos) << o.err;
  }
  Result a = run("analyze " + rundir + " --out " + dir + "/an --cell 0.03", dir);
  ASSERT_EQ(a.rc, 0) << a.err;
  EXPECT_TRUE(fs::exists(dir + "/an/segregation.csv"));
  a = run("report " + rundir + " " + rundir + " --out " + dir + "/rep --label-a wet --label-b dry",
          dir);
  ASSERT_EQ(a.rc, 0) << a.err;
  EXPECT_TRUE(fs::exists(dir + "/rep/report.html"));
  a = run("compare " + rundir + " " + rundir + " --labels one,two --out " + dir + "/cmp", dir);
  ASSERT_EQ(a.rc, 0) << a.err;
  EXPECT_TRUE(fs::exists(dir + "/cmp/compare.csv"));
  a = run("compare " + rundir + " --out " + dir + "/cmp1", dir);
  EXPECT_EQ(a.rc, 2);
  EXPECT_NE(a.err.find("compare takes two run directories or more"), std::string::npos) << a.err;
  a = run("compare " + rundir + " " + rundir + " --labels x --out " + dir + "/cmp2", dir);
  EXPECT_EQ(a.rc, 2);
  EXPECT_NE(a.err.find("--labels: 1 labels for 2 runs"), std::string::npos) << a.err;
  a = run("compare " + rundir + " " + dir + "/nowhere --out " + dir + "/cmp3", dir);
  EXPECT_EQ(a.rc, 1);
  EXPECT_NE(a.err.find("nowhere"), std::string::npos) << a.err;
}

TEST(Cli, ErrorsExitNonZeroAndNameTheProblem) {
  if (!fs::exists(kExe)) GTEST_SKIP() << kExe << " not built";
  const std::string dir = scratch_dir("cli_err");
  Result r = run("analyze " + dir + "/missing_run", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("missing_run"), std::string::npos) << r.err;
  const std::string rundir = make_run(dir);
  ParticleFrame f = empty_frame(0);
  add_tilt(f, 1, 0, 8e-3, {0, 0, 8e-3});
  f.radius.clear();
  write_particle_vtu(f, rundir + "/particles_000001.vtu");
  r = run("render " + rundir + " --frame 1 --out " + dir + "/fr", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("particles_000001.vtu: missing point array 'radius'"), std::string::npos)
      << r.err;
  r = run("render " + rundir + " --frame 7", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("outside the 3 frames"), std::string::npos) << r.err;
  r = run("render " + rundir + " --size big", dir);
  EXPECT_EQ(r.rc, 2);
  r = run("frobnicate", dir);
  EXPECT_EQ(r.rc, 2);
}
