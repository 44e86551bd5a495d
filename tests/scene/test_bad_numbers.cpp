// Numbers that used to hang a run, end it after 0 steps with exit 0, or be taken silently as a
// default: each is refused before anything is written, with exit 2 and the key named.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_helpers.hpp"
#include "scene/scene_config.hpp"

namespace pellet {
namespace {
namespace fs = std::filesystem;

const fs::path kDir = fs::temp_directory_path() / ("pellet_bad_" + std::to_string(::getpid()));

struct BadCase {
  std::string args;    // overrides on the tiny scene
  std::string phrase;  // what the error must say (the key, or the derived quantity)
};

// Each case on the tiny scene: exit 2, the phrase in the message, no output folder. The
// first group hung before the first step (frame-count loop), the second ended with "done: 0
// steps" and exit 0, the third was taken silently as a default or passed as inf.
TEST(BadNumbers, RefusedWithTheKeyAndNothingWritten) {
  const std::string cfg = test::tiny_scene_file(kDir, 0.05);
  const std::vector<BadCase> cases = {
      {"--output.fps=inf", "output.fps"},
      {"--output.fps=1e300", "output.fps"},
      {"--particles.density=1e300", "longer than the run"},
      {"--run.steps_per_contact=inf", "run.steps_per_contact"},
      {"--run.duration=inf", "run.duration"},
      {"--run.duration=1e300", "steps"},
      {"--particles.settle_time=inf", "particles.settle_time"},
      {"--contact.kn=1e300", "steps"},
      {"--pan.kn=1e300", "steps"},
      {"--run.steps_per_contact=1e300", "steps"},
      {"--run.gravity=inf", "run.gravity"},
      {"--particles.density=inf", "particles.density"},
      {"--liquid.water_content=inf", "liquid.water_content"},
      {"--liquid.density=inf", "liquid.density"},
      {"--contact.kt=-1e300", "contact.kt"},
      {"--run.dt=0", "run.dt"},
      {"--run.dt=-1e-6", "run.dt"},
      {"--contact.restitution=nan", "contact.restitution"},
  };
  for (const BadCase& c : cases) {
    const fs::path out = kDir / "never";
    fs::remove_all(out);
    int rc = -1;
    const std::string text =
        test::pelletizer_output("run " + cfg + " " + c.args + " --output.dir=" + out.string(), &rc);
    EXPECT_EQ(rc, 2) << c.args << "\n" << text;
    EXPECT_NE(text.find(c.phrase), std::string::npos) << c.args << "\n" << text;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

// A directory or an empty file as the scene, a directory as the mesh.
TEST(BadNumbers, DirectoryOrEmptySceneAndDirectoryMeshRefused) {
  fs::create_directories(kDir / "adir");
  const fs::path empty = kDir / "empty.cfg";
  std::ofstream(empty) << "# nothing here\n";
  const std::string cfg = test::tiny_scene_file(kDir, 0.05);
  const bool out_before = fs::exists("out");
  const struct {
    std::string args, phrase;
  } cases[] = {
      {(kDir / "adir").string(), "is a directory"},
      {empty.string(), "sets no keys"},
      {cfg + " --pan.mesh=" + (kDir / "adir").string(), "pan.mesh"},
  };
  for (const auto& c : cases) {
    const fs::path out = kDir / "never";
    fs::remove_all(out);
    int rc = -1;
    const std::string text =
        test::pelletizer_output("run " + c.args + " --output.dir=" + out.string(), &rc);
    EXPECT_EQ(rc, 2) << c.args << "\n" << text;
    EXPECT_NE(text.find(c.phrase), std::string::npos) << c.args << "\n" << text;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  if (!out_before) {
    EXPECT_FALSE(fs::exists("out")) << "a directory scene wrote to ./out";
  }
}

// In process: a non-finite number is named as such with its key and source.
TEST(BadNumbers, NonFiniteValuesNameTheKey) {
  for (const char* v : {"inf", "-inf", "nan", "1e999"}) {
    try {
      load_scene("", {std::string("--contact.friction=") + v});
      ADD_FAILURE() << v << " accepted";
    } catch (const SceneError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("contact.friction"), std::string::npos) << m;
      EXPECT_NE(m.find("command line"), std::string::npos) << m;
    }
  }
}

}  // namespace
}  // namespace pellet
