// The paper's main finding measured by this tool: in a reduced pan scene run by `pelletizer`,
// the wet run's coarse particles reach a higher maximum on the bed than the dry run's
// (viz::max_heights_of_run, the same measure `pelletizer-viz analyze` reports).
#include <gtest/gtest.h>
#include <sys/wait.h>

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

TEST(SlowWetDry, WetCoarseParticlesRiseHigherThanDry) {
  const fs::path dir = fs::temp_directory_path() / ("pellet_wetdry_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path cfg = dir / "reduced.cfg";
  // Coarse 8 mm spheres in a bed of 4 mm ones, the paper's pan, 50 deg, 39 rpm.
  std::ofstream(cfg)
      << "[pan]\nmesh = " << PELLET_SOURCE_DIR << "/geometry/meshes/pan_280x70_coarse.stl\n"
      << "[particles]\ndiameters = 0.008,0.004\ncounts = 20,500\nsettle_time = 0.15\n"
      << "[run]\nduration = 0.45\n[output]\nfps = 40\n";
  ASSERT_EQ(pelletizer("run " + cfg.string() +
                       " --quiet --liquid.water_content=0 --output.dir=" + (dir / "dry").string()),
            0);
  ASSERT_EQ(
      pelletizer("run " + cfg.string() +
                 " --quiet --liquid.water_content=0.08 --output.dir=" + (dir / "wet").string()),
      0);
  pellet::viz::AnalysisOptions opt;
  opt.t_min = 0.2;  // after settling and spin-up
  const auto dry = pellet::viz::max_heights_of_run((dir / "dry").string(), opt);
  const auto wet = pellet::viz::max_heights_of_run((dir / "wet").string(), opt);
  ASSERT_GE(dry.all.count, 20u);
  ASSERT_GE(wet.all.count, 20u);
  // Means over the 20 coarse particles of their highest point; 1 cm is well above the
  // frame-sampling noise (1/40 s at < 0.3 m/s moves a particle < 8 mm).
  EXPECT_GT(wet.all.mean, dry.all.mean + 0.01)
      << "wet " << wet.all.mean << " m, dry " << dry.all.mean << " m";
  fs::remove_all(dir);
}

}  // namespace
