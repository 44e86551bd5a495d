// Scene files and overrides: every bad input names the key and where it came from; the
// effective scene round-trips; the CLI exits non-zero and leaves no output behind.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "scene/scene_config.hpp"

namespace pellet {
namespace {
namespace fs = std::filesystem;

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("pellet_scene_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::string write_cfg(const std::string& name, const std::string& text) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

std::string error_of(const std::string& path, const std::vector<std::string>& overrides = {}) {
  try {
    load_scene(path, overrides);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(SceneConfig, DefaultsAreThePapersTable1) {
  const Scene s = load_scene("", {});
  EXPECT_EQ(s.particles.counts, (std::vector<int64_t>{2, 43, 1466, 11868, 41823}));
  EXPECT_DOUBLE_EQ(s.contact.kn, 1000);
  EXPECT_DOUBLE_EQ(s.contact.restitution, 0.1);
  EXPECT_DOUBLE_EQ(s.contact.friction, 0.484);
  EXPECT_DOUBLE_EQ(s.pan.tilt_deg, 50);
  EXPECT_DOUBLE_EQ(s.pan.rpm, 39);
  EXPECT_DOUBLE_EQ(s.liquid.surface_tension, 0.0725);
}

TEST(SceneConfig, FileThenCommandLineOverrides) {
  const std::string f = write_cfg("a.cfg", "[run]\nduration = 2\n[liquid]\nwater_content = 0.08\n");
  const Scene s = load_scene(f, {"--run.duration=3", "liquid.water_content=0"});
  EXPECT_DOUBLE_EQ(s.run.duration, 3);
  EXPECT_FALSE(s.liquid.wet());
  // The effective text reads back to the same scene.
  const std::string g = write_cfg("b.cfg", s.effective_text);
  EXPECT_EQ(load_scene(g, {}).effective_text, s.effective_text);
}

TEST(SceneConfig, ErrorsNameTheKeyAndTheSource) {
  const std::string unknown = write_cfg("u.cfg", "[run]\ndurration = 2\n");
  EXPECT_NE(error_of(unknown).find("run.durration"), std::string::npos) << error_of(unknown);
  EXPECT_NE(error_of(unknown).find("u.cfg"), std::string::npos);
  const std::string type = write_cfg("t.cfg", "[contact]\nkn = soft\n");
  EXPECT_NE(error_of(type).find("contact.kn"), std::string::npos) << error_of(type);
  EXPECT_NE(error_of(type).find("soft"), std::string::npos);
  const std::string neg =
      write_cfg("n.cfg", "[particles]\ndiameters = 0.002,-0.001\ncounts = 1,1\n");
  EXPECT_NE(error_of(neg).find("particles.diameters"), std::string::npos) << error_of(neg);
  EXPECT_NE(error_of(neg).find("n.cfg"), std::string::npos);
  // The same bad value from the command line is blamed on the command line, not the file.
  const std::string neg_cli =
      error_of(write_cfg("ok.cfg", "[particles]\ndiameters = 0.002,0.001\ncounts = 1,1\n"),
               {"--particles.diameters=0.002,-0.001"});
  EXPECT_NE(neg_cli.find("command line: key 'particles.diameters'"), std::string::npos) << neg_cli;
  EXPECT_EQ(neg_cli.find("ok.cfg"), std::string::npos) << neg_cli;
  const std::string e = write_cfg("e.cfg", "[contact]\nrestitution = 1.5\n");
  EXPECT_NE(error_of(e).find("contact.restitution"), std::string::npos) << error_of(e);
  const std::string mu = write_cfg("m.cfg", "[contact]\nfriction = -0.1\n");
  EXPECT_NE(error_of(mu).find("contact.friction"), std::string::npos);
  for (const char* bad : {"--contact.rolling_friction=-0.1", "--contact.rolling_damping=1.5",
                          "--pan.rolling_friction=-2"}) {
    const std::string m = error_of("", {bad});
    const std::string key = std::string(bad).substr(2, std::string(bad).find('=') - 2);
    EXPECT_NE(m.find(key), std::string::npos) << bad << ": " << m;
  }
  const std::string stl = write_cfg("s.cfg", "[pan]\nmesh = no_such_pan.stl\n");
  EXPECT_NE(error_of(stl).find("no_such_pan.stl"), std::string::npos) << error_of(stl);
  EXPECT_NE(error_of(stl).find("pan.mesh"), std::string::npos);
  const std::string counts =
      write_cfg("c.cfg", "[particles]\ndiameters = 0.002,0.001\ncounts = 1\n");
  EXPECT_NE(error_of(counts).find("particles.counts"), std::string::npos);
  EXPECT_NE(error_of("", {"--run.dt"}).find("needs a value"), std::string::npos);
  EXPECT_NE(error_of("", {"--nosuch.key=1"}).find("command line"), std::string::npos);
  EXPECT_NE(error_of("/nonexistent/scene.cfg").find("/nonexistent/scene.cfg"), std::string::npos);
}

TEST(SceneConfig, HelpListsEveryKeyWithUnitAndDefault) {
  const std::string h = scene_help();
  for (const char* key : {"pan.mesh", "pan.gradient_angle", "particles.diameters", "contact.kn",
                          "liquid.water_content", "run.dt", "output.fps"})
    EXPECT_NE(h.find(key), std::string::npos) << key;
  EXPECT_NE(h.find("(N/m)"), std::string::npos);
  EXPECT_NE(h.find("[default: 1000]"), std::string::npos);
}

int run_cli(const std::string& args, std::string* out) {
  const std::string cmd = std::string(PELLET_BINARY_DIR) + "/src/pelletizer " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  out->clear();
  while (fgets(buf, sizeof buf, p)) *out += buf;
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(SceneCli, BadInputExitsNonZeroAndWritesNothing) {
  const fs::path out = temp_dir() / "never";
  const std::string bad =
      write_cfg("bad.cfg", "[contact]\nkn = -5\n[output]\ndir = " + out.string() + "\n");
  std::string text;
  EXPECT_EQ(run_cli("run " + bad, &text), 2);
  EXPECT_NE(text.find("contact.kn"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run_cli("run " + bad + " --output.fps=-1", &text), 2);
  EXPECT_EQ(run_cli("frobnicate", &text), 2);
  EXPECT_NE(text.find("unknown command"), std::string::npos);
  EXPECT_EQ(run_cli("run --help", &text), 0);
  EXPECT_NE(text.find("liquid.water_content"), std::string::npos);
  // An unstable dt is refused with the largest stable dt in the message.
  EXPECT_EQ(run_cli("run " + bad + " --contact.kn=1000 --run.dt=1e-3 --output.dir=" + out.string(),
                    &text),
            2);
  EXPECT_NE(text.find("stability limit"), std::string::npos) << text;
}

}  // namespace
}  // namespace pellet

namespace pellet {
namespace {
// A checkpoint from a build without the rolling keys resumes with them at their defaults (which
// reproduce that build's physics); any other missing key still counts as a change.
TEST(SceneConfig, ResumeTakesAnAbsentRollingKeyAsItsDefault) {
  auto without = [](const std::string& text, const std::string& key) {
    std::istringstream in(text);
    std::string out;
    for (std::string line; std::getline(in, line);)
      if (line.rfind(key + " = ", 0) != 0) out += line + "\n";
    return out;
  };
  const std::string now = load_scene("", {}).effective_text;
  std::string old = without(now, "rolling_friction");
  old = without(old, "rolling_damping");
  ASSERT_NE(old, now);
  EXPECT_TRUE(resume_differences(old, now).empty());
  const std::string rolling = load_scene("", {"--contact.rolling_friction=0.1"}).effective_text;
  const std::vector<std::string> d = resume_differences(old, rolling);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0], "contact.rolling_friction: 0 -> 0.1");
  EXPECT_FALSE(resume_differences(without(now, "discrete_damping"), now).empty());
}
}  // namespace
}  // namespace pellet
