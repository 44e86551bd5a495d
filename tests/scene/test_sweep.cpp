// `pelletizer sweep`: its plan (the --vary axes, their combinations and the runs' names), and
// a whole sweep of a tiny pan scene through the executable: one dry bed, every run from it,
// the index and the comparison; bad input stops it before it writes anything; --resume keeps
// what is done.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_helpers.hpp"
#include "io/pvd_series.hpp"
#include "io/vtu_reader.hpp"
#include "scene/scene_config.hpp"
#include "scene/sweep_plan.hpp"
#include "viz/display.hpp"

namespace pellet {
namespace {
namespace fs = std::filesystem;

std::string error_of_axis(const std::string& spec) {
  try {
    parse_sweep_axis(spec);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(SweepPlan, AxesParseWithCommasOrSemicolons) {
  const SweepAxis a = parse_sweep_axis("liquid.water_content=0,0.04,0.08");
  EXPECT_EQ(a.key, "liquid.water_content");
  EXPECT_EQ(a.values, (std::vector<std::string>{"0", "0.04", "0.08"}));
  // Values with commas in them: ';' separates.
  const SweepAxis c = parse_sweep_axis("--particles.counts=1,2;3,4");
  EXPECT_EQ(c.key, "particles.counts");
  EXPECT_EQ(c.values, (std::vector<std::string>{"1,2", "3,4"}));
  EXPECT_NE(error_of_axis("pan.rpm").find("no '='"), std::string::npos);
  EXPECT_NE(error_of_axis("rpm=1,2").find("section.key"), std::string::npos);
  EXPECT_NE(error_of_axis("pan.rpm=1,,2").find("empty value"), std::string::npos);
  EXPECT_NE(error_of_axis("pan.rpm=30,30").find("'30' is given twice"), std::string::npos);
}

TEST(SweepPlan, EveryCombinationFirstAxisSlowestWithNamesThatSayTheSettings) {
  const std::vector<SweepRun> runs = plan_sweep(
      {parse_sweep_axis("liquid.water_content=0,0.08"), parse_sweep_axis("pan.rpm=20,30,39")}, {});
  ASSERT_EQ(runs.size(), 6u);
  EXPECT_EQ(runs[0].name, "water_content-0_rpm-20");
  EXPECT_EQ(runs[2].name, "water_content-0_rpm-39");
  EXPECT_EQ(runs[3].name, "water_content-0.08_rpm-20");
  EXPECT_EQ(runs[5].overrides(),
            (std::vector<std::string>{"--liquid.water_content=0.08", "--pan.rpm=39"}));
  // Two keys with one last part: full names. A path: its stem. Odd characters: '_'.
  const std::vector<SweepRun> k =
      plan_sweep({parse_sweep_axis("pan.kn=1e3,2e3"), parse_sweep_axis("contact.kn=500")}, {});
  EXPECT_EQ(k[1].name, "pan-kn-2e3_contact-kn-500");
  const std::vector<SweepRun> m =
      plan_sweep({parse_sweep_axis("pan.mesh=/a/b/deep pan.stl;/c/flat.stl")}, {});
  EXPECT_EQ(m[0].name, "mesh-deep_pan");
  EXPECT_EQ(m[1].name, "mesh-flat");
  // Values that differ only where a name cannot: numbered, so no two runs share a folder.
  const std::vector<SweepRun> u = plan_sweep({parse_sweep_axis("run.note=a b,a_b")}, {});
  EXPECT_EQ(u[0].name, "note-a_b");
  EXPECT_EQ(u[1].name, "note-a_b-2");
}

TEST(SweepPlan, RefusesNoAxesTwiceTheKeyAndTheKeysItSets) {
  auto error_of = [](const std::vector<SweepAxis>& axes) {
    try {
      plan_sweep(axes, {"output.dir"});
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of({}).find("no --vary"), std::string::npos);
  EXPECT_NE(error_of({parse_sweep_axis("pan.rpm=1"), parse_sweep_axis("pan.rpm=2")})
                .find("pan.rpm: varied twice"),
            std::string::npos);
  EXPECT_NE(error_of({parse_sweep_axis("output.dir=a,b")}).find("sets this key"),
            std::string::npos);
}

const fs::path kDir = fs::temp_directory_path() / ("pellet_sweep_" + std::to_string(::getpid()));

std::string tiny_scene() { return test::tiny_scene_file(kDir, 0.05); }

using test::pelletizer_output;

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SweepEndToEnd, OneDryBedEveryRunFromItTheIndexAndTheComparison) {
  const std::string cfg = tiny_scene();
  const fs::path out = kDir / "sweep";
  int rc = 0;
  const std::string said = pelletizer_output(
      "sweep " + cfg + " --quiet --run.threads=1 --vary liquid.water_content=0,0.08 --out " +
          out.string(),
      &rc);
  ASSERT_EQ(rc, 0) << said;
  // The bed: the scene without water, settled, not spun.
  const Scene bed = load_scene((out / "bed" / "scene.cfg").string(), {});
  EXPECT_EQ(bed.liquid.water_content, 0);
  EXPECT_EQ(bed.run.duration, 0);
  EXPECT_EQ(bed.particles.settle_time, 0.05);
  EXPECT_EQ(bed.run.threads, 1);  // the common overrides reach the bed
  for (const char* w : {"0", "0.08"}) {
    const fs::path run = out / (std::string("water_content-") + w);
    const Scene s = load_scene((run / "scene.cfg").string(), {});
    EXPECT_EQ(s.liquid.water_content, std::stod(w)) << run;
    EXPECT_EQ(s.particles.settle_time, 0) << run;
    EXPECT_EQ(fs::path(s.particles.bed), out / "bed") << run;
    EXPECT_EQ(s.run.threads, 1) << run;
    // Frames every 1/40 s over 0.05 s: 0, 0.025, 0.05.
    const auto frames = io::PvdSeries::read(run / "particles.pvd");
    ASSERT_EQ(frames.size(), 3u) << run;
    EXPECT_EQ(io::read_vtu(run / frames.front().file).points.size(), 310u) << run;
  }
  // The index: a row per run with its setting, its status and a wall time.
  std::istringstream index(read_file(out / "sweep.csv"));
  std::vector<std::string> rows;
  for (std::string line; std::getline(index, line);) rows.push_back(line);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0], "run,liquid.water_content,status,wall_s");
  EXPECT_EQ(rows[1].rfind("water_content-0,0,done,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[2].rfind("water_content-0.08,0.08,done,", 0), 0u) << rows[2];
  EXPECT_GT(std::stod(rows[2].substr(rows[2].rfind(',') + 1)), 0) << rows[2];
  // The comparison names the varied key and holds both runs.
  const std::string compare = read_file(out / "compare" / "compare.csv");
  EXPECT_NE(compare.find("liquid.water_content"), std::string::npos) << compare;
  EXPECT_NE(compare.find("water_content-0.08"), std::string::npos) << compare;
  EXPECT_TRUE(fs::exists(out / "compare" / "compare.md"));
  // The overview: a card per run, with its last frame (frame 2) when a display can be had.
  const std::string html = read_file(out / "sweep.html");
  EXPECT_NE(html.find("liquid.water_content = 0.08"), std::string::npos) << html;
  EXPECT_NE(html.find("compare/compare.html"), std::string::npos) << html;
  // Each card has its run's headline measures from the comparison.
  const size_t first = html.find("coarse max height ");
  ASSERT_NE(first, std::string::npos) << html;
  EXPECT_NE(html.find("coarse max height ", first + 1), std::string::npos) << html;
  EXPECT_NE(html.find("S_depth "), std::string::npos) << html;
  if (viz::xvfb_available() || viz::display_usable())
    for (const char* run : {"water_content-0", "water_content-0.08"}) {
      const std::string png = std::string("snapshots/") + run + "/axis_000002.png";
      EXPECT_TRUE(fs::exists(out / png)) << png;
      EXPECT_NE(html.find("src=\"" + png + "\""), std::string::npos) << png;
    }

  // Again into the same folder: refused unless --resume, which keeps the finished runs.
  const std::string again = pelletizer_output(
      "sweep " + cfg + " --quiet --vary liquid.water_content=0,0.08 --out " + out.string(), &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(again.find("--resume"), std::string::npos) << again;
  const auto before = fs::last_write_time(out / "water_content-0" / "particles_000001.vtu");
  const std::string resumed = pelletizer_output(
      "sweep " + cfg +
          " --quiet --run.threads=1 --vary liquid.water_content=0,0.08 --resume --out " +
          out.string(),
      &rc);
  EXPECT_EQ(rc, 0) << resumed;
  // The bed, finished, is not asked again whether it settled (the first call said it had not).
  EXPECT_NE(said.find("still moving"), std::string::npos) << said;
  EXPECT_EQ(resumed.find("still moving"), std::string::npos) << resumed;
  EXPECT_EQ(fs::last_write_time(out / "water_content-0" / "particles_000001.vtu"), before);
  EXPECT_EQ(io::PvdSeries::read(out / "water_content-0" / "particles.pvd").size(), 3u);
  fs::remove_all(kDir);
}

// --bed none: every run fills and settles its own charge, so keys that change the charge may
// vary; a value with commas is quoted in the index.
TEST(SweepEndToEnd, WithoutASharedBedEachRunSettlesItsOwnCharge) {
  const fs::path out = kDir / "own_beds";
  int rc = 0;
  const std::string said =
      pelletizer_output("sweep " + tiny_scene() +
                            " --quiet --no-snapshots --run.duration=0.025 --bed none"
                            " --vary 'particles.counts=10,300;5,100' --out " +
                            out.string(),
                        &rc);
  ASSERT_EQ(rc, 0) << said;
  EXPECT_FALSE(fs::exists(out / "bed"));
  const Scene a = load_scene((out / "counts-10_300" / "scene.cfg").string(), {});
  const Scene b = load_scene((out / "counts-5_100" / "scene.cfg").string(), {});
  EXPECT_EQ(a.particles.counts, (std::vector<int64_t>{10, 300}));
  EXPECT_EQ(b.particles.counts, (std::vector<int64_t>{5, 100}));
  EXPECT_TRUE(b.particles.bed.empty());
  EXPECT_EQ(b.particles.settle_time, 0.05);  // the scene's own settling
  const auto frames = io::PvdSeries::read(out / "counts-5_100" / "particles.pvd");
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(io::read_vtu(out / "counts-5_100" / frames.front().file).points.size(), 105u);
  const std::string index = read_file(out / "sweep.csv");
  EXPECT_NE(index.find("counts-10_300,\"10,300\",done,"), std::string::npos) << index;
  EXPECT_FALSE(fs::exists(out / "snapshots"));
  fs::remove_all(kDir);
}

// The shared bed does not fit the second pan: that run fails with the way out, the first one
// stays done in the index.
TEST(SweepEndToEnd, ABedThatDoesNotFitARunsPanStopsItWithTheWayOut) {
  const fs::path out = kDir / "misfit";
  const std::string meshes = std::string(PELLET_SOURCE_DIR) + "/geometry/meshes/";
  int rc = 0;
  const std::string said = pelletizer_output(
      "sweep " + tiny_scene() + " --quiet --no-snapshots --run.duration=0.025 --vary 'pan.mesh=" +
          meshes + "pan_280x70_coarse.stl;" + meshes + "box_100_div4.stl' --out " + out.string(),
      &rc);
  EXPECT_EQ(rc, 2) << said;
  EXPECT_NE(said.find("sweep run mesh-box_100_div4: particles.bed"), std::string::npos) << said;
  EXPECT_NE(said.find("give --bed none"), std::string::npos) << said;
  const std::string index = read_file(out / "sweep.csv");
  EXPECT_NE(index.find("mesh-pan_280x70_coarse," + meshes + "pan_280x70_coarse.stl,done,"),
            std::string::npos)
      << index;
  EXPECT_NE(index.find("box_100_div4.stl,failed,"), std::string::npos) << index;
  EXPECT_FALSE(fs::exists(out / "mesh-box_100_div4" / "particles.pvd"));
  fs::remove_all(kDir);
}

TEST(SweepEndToEnd, PlanPrintsTheRunsAndWritesNothing) {
  const fs::path out = kDir / "plan";
  int rc = 0;
  const std::string said = pelletizer_output(
      "sweep " + tiny_scene() +
          " --vary pan.rpm=20,39 --vary liquid.water_content=0,0.04 --plan --out " + out.string(),
      &rc);
  EXPECT_EQ(rc, 0) << said;
  EXPECT_NE(said.find("bed: " + (out / "bed").string() + " (settled without water)"),
            std::string::npos)
      << said;
  EXPECT_NE(said.find((out / "rpm-20_water_content-0.04").string() +
                      ": --pan.rpm=20 --liquid.water_content=0.04"),
            std::string::npos)
      << said;
  EXPECT_NE(said.find("rpm-39_water_content-0:"), std::string::npos) << said;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(kDir);
}

TEST(SweepEndToEnd, BadInputStopsItBeforeItWritesAnything) {
  const std::string cfg = tiny_scene();
  const fs::path out = kDir / "refused";
  auto refused = [&](const std::string& args, const std::string& expect) {
    int rc = 0;
    const std::string msg =
        pelletizer_output("sweep " + cfg + " --quiet " + args + " --out " + out.string(), &rc);
    EXPECT_EQ(rc, 2) << args;
    EXPECT_NE(msg.find(expect), std::string::npos) << args << ": " << msg;
    EXPECT_FALSE(fs::exists(out)) << args;
  };
  // A bad value in the last run, an unknown key, a key the bed makes meaningless, a bad bed.
  refused("--vary liquid.water_content=0,abc", "'abc' is not a number");
  refused("--vary liquid.wetness=0,1", "unknown key 'liquid.wetness'");
  refused("--vary 'particles.counts=10,300;10,200'", "--bed none");
  refused("--vary pan.rpm=20,39 --bed " + (kDir / "no_such_run").string(), "not found");
  refused("--vary pan.rpm=20,39 --frobnicate", "unknown option '--frobnicate'");
  refused("--run.duration=0.05", "no --vary");
  fs::remove_all(kDir);
}

}  // namespace
}  // namespace pellet
