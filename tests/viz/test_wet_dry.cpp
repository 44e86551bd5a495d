// The paper's main finding measured by this tool: in a reduced pan scene run by `pelletizer`,
// the wet run's coarse particles reach a higher maximum on the bed than the dry run's
// (viz::max_heights_of_run, the same measure `pelletizer-viz analyze` reports).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "viz/analysis_io.hpp"

namespace {
namespace fs = std::filesystem;

int pelletizer(const std::string& args) {
  const std::string cmd =
      std::string(PELLET_BINARY_DIR) + "/src/pelletizer " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// One pair of runs is one chaotic trajectory each: round-off-level changes to the force code
// move the wet-dry difference of the coarse mean maximum height by several mm (seeds 1-6 of
// this scene, measured with an earlier build: 8.7, 11.4, 13.0, 21.1, 22.4, 11.3 mm; mean 14.7,
// sd 5.7). Three
// seeds pooled (sd of their mean ~3.3 mm) against a 5 mm margin keep the claim and not the
// trajectory: about 3 sd below the mean difference.
TEST(SlowWetDry, WetCoarseParticlesRiseHigherThanDry) {
  const fs::path dir = fs::temp_directory_path() / ("pellet_wetdry_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path cfg = dir / "reduced.cfg";
  // Coarse 8 mm spheres in a bed of 4 mm ones, the paper's pan, 50 deg, 39 rpm.
  std::ofstream(cfg)
      << "[pan]\nmesh = " << PELLET_SOURCE_DIR << "/geometry/meshes/pan_280x70_coarse.stl\n"
      << "[particles]\ndiameters = 0.008,0.004\ncounts = 20,500\nsettle_time = 0.15\n"
      << "[run]\nduration = 0.45\n[output]\nfps = 40\n";
  pellet::viz::AnalysisOptions opt;
  opt.t_min = 0.2;  // after settling and spin-up
  double dry_sum = 0, wet_sum = 0;
  const int seeds = 3;
  for (int seed = 1; seed <= seeds; ++seed) {
    double mean[2];
    for (int wet = 0; wet < 2; ++wet) {
      const std::string out = (dir / ((wet ? "wet" : "dry") + std::to_string(seed))).string();
      ASSERT_EQ(
          pelletizer("run " + cfg.string() + " --quiet --particles.seed=" + std::to_string(seed) +
                     " --liquid.water_content=" + (wet ? "0.08" : "0") + " --output.dir=" + out),
          0)
          << out;
      const auto heights = pellet::viz::max_heights_of_run(out, opt);
      ASSERT_GE(heights.all.count, 20u) << out;  // the 20 coarse particles
      mean[wet] = heights.all.mean;
    }
    std::printf("[ wet-dry ] seed %d: coarse mean max height dry %.4f m, wet %.4f m\n", seed,
                mean[0], mean[1]);
    dry_sum += mean[0];
    wet_sum += mean[1];
  }
  EXPECT_GT(wet_sum / seeds, dry_sum / seeds + 0.005)
      << "wet " << wet_sum / seeds << " m, dry " << dry_sum / seeds << " m";
  fs::remove_all(dir);
}

}  // namespace
