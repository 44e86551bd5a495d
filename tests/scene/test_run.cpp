// End to end: a tiny pan scene through the `pelletizer` executable. A run killed at any moment
// leaves a series that opens; resumed from its checkpoint it ends bit-identical to an
// uninterrupted run.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "cli_helpers.hpp"
#include "core/bridge_cohesion.hpp"
#include "geometry/mesh_generators.hpp"
#include "geometry/stl.hpp"
#include "io/checkpoint.hpp"
#include "io/frame_schema.hpp"
#include "io/pvd_series.hpp"
#include "io/vtu_reader.hpp"
#include "scene/scene_build.hpp"
#include "scene/scene_config.hpp"
#include "scene/scene_model.hpp"

namespace pellet {
namespace {
namespace fs = std::filesystem;

const fs::path kDir = fs::temp_directory_path() / ("pellet_run_" + std::to_string(::getpid()));

std::string tiny_scene(double duration = 0.6) {
  return test::tiny_scene_file(kDir, duration, "checkpoint_every = 0.3\n");
}

int pelletizer(const std::string& args) {
  const std::string cmd =
      std::string(PELLET_BINARY_DIR) + "/src/pelletizer " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status)
                           : (WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1);
}

using test::pelletizer_output;

// Starts `pelletizer ARGS` in the background (output discarded) and returns its pid.
long pelletizer_in_background(const std::string& args) {
  const std::string cmd =
      std::string(PELLET_BINARY_DIR) + "/src/pelletizer " + args + " > /dev/null 2>&1 & echo $!";
  FILE* p = popen(cmd.c_str(), "r");
  long pid = 0;
  if (!p || fscanf(p, "%ld", &pid) != 1) pid = 0;
  if (p) pclose(p);
  return pid;
}

io::VtuContents last_frame(const fs::path& dir) {
  const auto entries = io::PvdSeries::read(dir / "particles.pvd");
  EXPECT_FALSE(entries.empty());
  return io::read_vtu(dir / entries.back().file);
}

// The run goes on for 0.9 s of simulated time after its first checkpoint (at 0.3 s), so the kill
// 50 ms of wall time after that checkpoint appears lands mid-run with margin as the code gets
// faster. (The test once failed because a kill during a frame write left its hidden temporary,
// which it then required to be absent; runs now remove those when they start.)
TEST(RunEndToEnd, KilledRunOpensAndResumesBitIdentical) {
  const std::string cfg = tiny_scene(1.2);
  const fs::path full = kDir / "full", cut = kDir / "cut";
  ASSERT_EQ(pelletizer("run " + cfg + " --quiet --output.dir=" + full.string()), 0);
  // Kill hard (SIGKILL: no chance to clean up) part way, once the first checkpoint exists: the
  // early one (output.first_checkpoint), as the periodic ones are too far apart here.
  const long pid = pelletizer_in_background(
      "run " + cfg +
      " --quiet --output.checkpoint_every=1e6 --output.first_checkpoint=0.2 --output.dir=" +
      cut.string());
  ASSERT_GT(pid, 0);
  for (int k = 0; k < 3000 && !fs::exists(cut / "checkpoint.bin"); ++k) usleep(10000);
  usleep(50000);  // into the next stretch of frames
  ASSERT_EQ(::kill(pid_t(pid), SIGKILL), 0) << "the run ended before it could be killed";
  usleep(100000);
  ASSERT_TRUE(fs::exists(cut / "checkpoint.bin"))
      << "the run was killed before its first checkpoint";
  EXPECT_LT(io::PvdSeries::read(cut / "particles.pvd").size(),
            io::PvdSeries::read(full / "particles.pvd").size())
      << "the kill came after the end";
  // The series of the killed run is complete as far as it goes: every listed frame reads.
  const auto entries = io::PvdSeries::read(cut / "particles.pvd");
  for (const auto& e : entries) EXPECT_NO_THROW(io::read_vtu(cut / e.file)) << e.file;
  // A kill mid-write leaves the frame's hidden temporary (never listed); the resume removes it.
  int resumed = -1;
  const std::string said =
      pelletizer_output("run " + cfg + " --quiet --resume --output.dir=" + cut.string(), &resumed);
  ASSERT_EQ(resumed, 0) << said;
  for (const auto& f : fs::directory_iterator(cut))
    EXPECT_EQ(f.path().filename().string().find(".tmp"), std::string::npos) << f.path();
  // Compare the final frame with the uninterrupted run.
  const io::VtuContents a = last_frame(full), b = last_frame(cut);
  ASSERT_EQ(a.points.size(), b.points.size());
  ASSERT_EQ(0, std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(Vec3)));
  EXPECT_EQ(io::PvdSeries::read(full / "particles.pvd").size(),
            io::PvdSeries::read(cut / "particles.pvd").size());
  const io::VtuArray* va = a.point_array("velocity");
  const io::VtuArray* vb = b.point_array("velocity");
  ASSERT_TRUE(va && vb);
  EXPECT_EQ(va->reals, vb->reals);
  for (const char* name :
       {"id", "radius", "size_class", "angular_velocity", "force", "coordination", "bridges"})
    EXPECT_NE(a.point_array(name), nullptr) << name;
  EXPECT_TRUE(fs::exists(full / "scene.cfg"));
  EXPECT_TRUE(fs::exists(full / "log.csv"));
  EXPECT_TRUE(fs::exists(full / "bridges.pvd"));
  fs::remove_all(kDir);
}

size_t line_count(const fs::path& file) {
  std::ifstream in(file);
  size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

// A checkpoint taken at a frame's step comes before that frame, which the next pass writes; a
// run killed just after it has the frame in its series and log already. (A clean-clone CI hit
// this: the resume then failed on writing the frame again.) Made here without a kill: the
// final checkpoint of a finished run, with its last frame (at the checkpoint's time) not
// counted. Resumed for longer, the run must write that frame again and end bit-identical to an
// uninterrupted run, with one log row per frame.
TEST(RunEndToEnd, ResumesFromACheckpointTakenAtAFrameStep) {
  const std::string cfg = tiny_scene(0.2);
  const fs::path full = kDir / "full_at_frame", cut = kDir / "cut_at_frame";
  const std::string dry = " --quiet --liquid.water_content=0";
  ASSERT_EQ(pelletizer("run " + cfg + dry + " --run.duration=0.3 --output.dir=" + full.string()),
            0);
  ASSERT_EQ(pelletizer("run " + cfg + dry + " --run.duration=0.2 --output.dir=" + cut.string()), 0);
  {
    const Scene sc = load_scene(cfg, {"--liquid.water_content=0", "--run.duration=0.2"});
    BuiltScene b = build_scene(sc, false);
    set_pan_motion(b, true);
    io::CheckpointMeta meta;
    const std::string ckpt = (cut / "checkpoint.bin").string();
    io::load_checkpoint(ckpt, b.system, meta);
    const auto entries = io::PvdSeries::read(cut / "particles.pvd");
    ASSERT_EQ(meta.frames_written, entries.size());
    ASSERT_EQ(entries.back().time, b.system.time) << "the run must end on a frame";
    meta.frames_written -= 1;
    io::save_checkpoint(ckpt, b.system, meta);
  }
  int rc = -1;
  const std::string said = pelletizer_output(
      "run " + cfg + dry + " --run.duration=0.3 --resume --output.dir=" + cut.string(), &rc);
  ASSERT_EQ(rc, 0) << said;
  const io::VtuContents a = last_frame(full), b = last_frame(cut);
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(0, std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(Vec3)));
  const auto fa = io::PvdSeries::read(full / "particles.pvd");
  const auto fb = io::PvdSeries::read(cut / "particles.pvd");
  ASSERT_EQ(fa.size(), fb.size());
  for (size_t k = 0; k < fa.size(); ++k) EXPECT_EQ(fa[k].time, fb[k].time) << k;
  EXPECT_EQ(line_count(full / "log.csv"), line_count(cut / "log.csv"));
  fs::remove_all(kDir);
}

// A dt past the integrator's stability limit is refused with the limit in the message; forced,
// the run is stopped by a guard with a diagnostic, and a last frame is left for inspection.
// Forced at 2 x the limit: at 1.2 x only the limiting 4 mm pairs are past theirs (walls and 4-8 mm
// pairs are stable to 1.41 x and 1.33 x), and their clamped normal force caps the growing
// oscillation (1.38 x per step, linear) when the contact opens: the bed rattles but ran the full
// 0.6 s. It blew up at 1.2 x (t = 0.32 s) while the tangential spring integrated the predicted
// velocity, whose limit was 0.57 x the normal one. Measured: guard at t = 0.47 s at 1.5 x,
// 0.25 s at 2 x, 0.075 s at 3 x.
TEST(RunEndToEnd, UnstableDtRefusedOrStoppedByGuards) {
  const std::string cfg = tiny_scene();
  const fs::path out = kDir / "unstable";
  int rc = 0;
  const std::string refused =
      pelletizer_output("run " + cfg + " --quiet --run.dt=1e-3 --output.dir=" + out.string(), &rc);
  EXPECT_EQ(rc, 2);
  const size_t at = refused.find("stability limit ");
  ASSERT_NE(at, std::string::npos) << refused;
  const double limit = std::stod(refused.substr(at + 16));
  ASSERT_GT(limit, 0);
  const std::string forced = pelletizer_output(
      "run " + cfg + " --quiet --run.force_dt=true --run.dt=" + std::to_string(2 * limit) +
          " --output.dir=" + out.string(),
      &rc);
  EXPECT_EQ(rc, 3) << forced;
  EXPECT_NE(forced.find("guard: "), std::string::npos) << forced;
  EXPECT_NE(forced.find("particle id"), std::string::npos) << forced;
  EXPECT_NE(forced.find("Likely cause"), std::string::npos) << forced;
  EXPECT_TRUE(fs::exists(out / "checkpoint.bin"));
  EXPECT_GE(io::PvdSeries::read(out / "particles.pvd").size(), 1u);
}

// A dt between the packed-bed limits warns of the one it is beyond (core/timestep.hpp): with the
// dashpots uncapped, at t_c / 11 the spins' (t_c / 13.1 at e = 0.1) but not the normal modes'
// (t_c / 10.1), at t_c / 8 both; capped, both at t_c / 3.5 (the limits are at t_c / 4.1); dt =
// auto neither.
TEST(RunEndToEnd, DtBeyondAPackedBedLimitIsWarned) {
  const std::string cfg = tiny_scene(0.005);
  const double tc = build_scene(load_scene(cfg, {}), false).timestep.tc_min;
  const fs::path out = kDir / "packed_warnings";
  const char* spins = "beyond the packed-bed limit of the spins";
  const char* normal = "the fastest modes of a densely packed bed";
  // Capped dashpots (the default): both limits at t_c / 4.1; uncapped: the spins' at t_c / 13.1,
  // the normal modes' at t_c / 10.1.
  struct Case {
    bool cap;
    double spc;  // 0: dt = auto
    bool spin_warned, normal_warned;
  };
  for (const Case& c : {Case{true, 0.0, false, false}, Case{true, 3.5, true, true},
                        Case{false, 11.0, true, false}, Case{false, 8.0, true, true}}) {
    int rc = -1;
    std::string args = "run " + cfg + " --liquid.water_content=0 --output.dir=" + out.string() +
                       " --run.dashpot_cap=" + (c.cap ? "true" : "false");
    if (c.spc > 0) args += " --run.dt=" + std::to_string(tc / c.spc);
    const std::string text = pelletizer_output(args, &rc);
    ASSERT_EQ(rc, 0) << text;
    EXPECT_EQ(text.find(spins) != std::string::npos, c.spin_warned) << c.spc << "\n" << text;
    EXPECT_EQ(text.find(normal) != std::string::npos, c.normal_warned) << c.spc << "\n" << text;
  }
}

// --resume goes on with the checkpoint's state, so it refuses a scene whose physics differs from
// the one the checkpoint was made with (each differing key named, scene.cfg left as it was), and
// a checkpoint from another scene dropped into the folder; run.duration and the output keys may
// change.
TEST(RunEndToEnd, ResumeRefusesAChangedScene) {
  const std::string cfg = tiny_scene(0.02);
  const fs::path out = kDir / "resume_changed";
  fs::remove_all(out);
  int rc = -1;
  std::string text = pelletizer_output(
      "run " + cfg + " --liquid.water_content=0 --output.dir=" + out.string(), &rc);
  ASSERT_EQ(rc, 0) << text;
  auto read = [](const fs::path& f) {
    std::ifstream in(f);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::string saved = read(out / "scene.cfg");
  text = pelletizer_output("run " + cfg +
                               " --liquid.water_content=0 --particles.counts=11,300 --resume "
                               "--output.dir=" +
                               out.string(),
                           &rc);
  EXPECT_EQ(rc, 2) << text;
  EXPECT_NE(text.find("particles.counts: 10,300 -> 11,300"), std::string::npos) << text;
  EXPECT_EQ(read(out / "scene.cfg"), saved) << "a refused resume rewrote scene.cfg";
  // Another scene's checkpoint dropped into the folder.
  const fs::path other = kDir / "resume_other";
  fs::remove_all(other);
  text = pelletizer_output("run " + cfg + " --liquid.water_content=0 --contact.friction=0.3 " +
                               "--output.dir=" + other.string(),
                           &rc);
  ASSERT_EQ(rc, 0) << text;
  fs::copy_file(other / "checkpoint.bin", out / "checkpoint.bin",
                fs::copy_options::overwrite_existing);
  text = pelletizer_output(
      "run " + cfg + " --liquid.water_content=0 --resume --output.dir=" + out.string(), &rc);
  EXPECT_EQ(rc, 2) << text;
  EXPECT_NE(text.find("contact.friction: 0.3 -> 0.484"), std::string::npos) << text;
  // The same scene, run longer and with more frames, resumes.
  text = pelletizer_output(
      "run " + cfg + " --liquid.water_content=0 --contact.friction=0.3 " +
          "--run.duration=0.03 --output.fps=80 --resume --output.dir=" + other.string(),
      &rc);
  EXPECT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("resumed at t = "), std::string::npos) << text;
}

// Run into a log file (stderr not a terminal): one line per frame, numbered against the
// frames the run writes in all, with the end time and the ETA; the last frame has none left;
// and the settling check at the spin start.
TEST(RunEndToEnd, LogLinesCountFramesAndGiveTheEta) {
  const fs::path out = kDir / "progress";
  int rc = -1;
  const std::string text = pelletizer_output(
      "run " + tiny_scene(0.1) + " --liquid.water_content=0 --output.dir=" + out.string(), &rc);
  ASSERT_EQ(rc, 0) << text;
  int frames = 0, total = -1;
  std::string last_eta;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) {
    int k = -1, of = -1;
    double t = -1, t_end = -1;
    if (std::sscanf(l.c_str(), "frame %d/%d  t = %lf / %lf s", &k, &of, &t, &t_end) != 4) continue;
    EXPECT_EQ(k, frames) << l;
    if (total < 0) total = of;
    EXPECT_EQ(of, total) << l;
    EXPECT_DOUBLE_EQ(t_end, 0.15) << l;  // settle_time 0.05 s + duration 0.1 s
    EXPECT_LE(t, 0.15) << l;
    const size_t eta = l.rfind(" ETA ");
    ASSERT_NE(eta, std::string::npos) << l;
    last_eta = l.substr(eta + 5);
    ++frames;
  }
  // fps = 40: frames at 0, 0.025, ..., 0.15 s
  EXPECT_EQ(frames, 7) << text;
  EXPECT_EQ(total, 6) << text;
  EXPECT_EQ(last_eta, "0s") << text;
  EXPECT_EQ(io::PvdSeries::read(out / "particles.pvd").size(), size_t(frames));
  // 0.05 s after the fill the charge is still falling: the spin start says so.
  EXPECT_NE(text.find("warning: the charge is still moving when the pan starts to spin at t = "
                      "0.05 s"),
            std::string::npos)
      << text;
  // A pan that never spins (pan.rpm = 0) has no spin start: nothing is said of one.
  const std::string resting = pelletizer_output("run " + tiny_scene(0.05) +
                                                    " --liquid.water_content=0 --pan.rpm=0 "
                                                    "--output.dir=" +
                                                    (kDir / "resting").string(),
                                                &rc);
  ASSERT_EQ(rc, 0) << resting;
  EXPECT_EQ(resting.find("starts to spin"), std::string::npos) << resting;
}

// The run's end falls between two frames (0.16 s at 40 frames/s): the series still ends with
// the last state, one step's rounding from the end time, and the log's last line says so.
TEST(RunEndToEnd, SeriesEndsWithTheLastState) {
  const fs::path out = kDir / "end_frame";
  int rc = -1;
  const std::string text = pelletizer_output(
      "run " + tiny_scene(0.11) + " --liquid.water_content=0 --output.dir=" + out.string(), &rc);
  ASSERT_EQ(rc, 0) << text;
  const auto series = io::PvdSeries::read(out / "particles.pvd");
  ASSERT_EQ(series.size(), 8u);  // 0, 0.025, ..., 0.15 and the end
  EXPECT_NEAR(series[6].time, 0.15, 1e-4);
  EXPECT_NEAR(series.back().time, 0.16, 1e-4);
  EXPECT_NE(text.find("frame 7/7  t = 0.1600 / 0.1600 s"), std::string::npos) << text;
  // Resuming the finished run writes no frame again.
  ASSERT_EQ(pelletizer("run " + tiny_scene(0.11) +
                       " --liquid.water_content=0 --quiet --resume --output.dir=" + out.string()),
            0);
  EXPECT_EQ(io::PvdSeries::read(out / "particles.pvd").size(), 8u);
}

// A fresh run into a folder that holds an earlier, longer and wet run replaces it: none of the
// earlier frames, its bridges or its checkpoint are left to mix with this run's.
TEST(RunEndToEnd, AFreshRunReplacesAnEarlierOneInItsFolder) {
  const fs::path out = kDir / "replaced";
  ASSERT_EQ(pelletizer("run " + tiny_scene(0.05) + " --quiet --output.dir=" + out.string()), 0);
  ASSERT_TRUE(fs::exists(out / "bridges.pvd"));
  ASSERT_TRUE(fs::exists(out / "particles_000004.vtu"));  // 0, 0.025, ..., 0.1
  std::ofstream(out / "notes.txt") << "the user's own";
  int rc = -1;
  const std::string text =
      pelletizer_output("run " + tiny_scene(0.0) +
                            " --liquid.water_content=0 --particles.settle_time=0.025 "
                            "--output.dir=" +
                            out.string(),
                        &rc);
  ASSERT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("held an earlier run; this run replaces it"), std::string::npos) << text;
  // Removed at the start: the run saves its own checkpoint only at its end (or every
  // output.checkpoint_every), and one killed before that would resume the earlier run's.
  EXPECT_NE(text.find("and its checkpoint removed"), std::string::npos) << text;
  EXPECT_EQ(io::PvdSeries::read(out / "particles.pvd").size(), 2u);  // t = 0 and 0.025
  EXPECT_TRUE(fs::exists(out / "particles_000001.vtu"));
  EXPECT_FALSE(fs::exists(out / "particles_000002.vtu"));
  EXPECT_FALSE(fs::exists(out / "pan_000004.vtu"));
  EXPECT_FALSE(fs::exists(out / "bridges.pvd"));
  EXPECT_FALSE(fs::exists(out / "bridges_000000.vtu"));
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
  // Its checkpoint, at its end: resuming it ends at once and writes no frame again.
  ASSERT_EQ(pelletizer("run " + tiny_scene(0.0) +
                       " --liquid.water_content=0 --particles.settle_time=0.025 --quiet --resume "
                       "--output.dir=" +
                       out.string()),
            0);
  EXPECT_EQ(io::PvdSeries::read(out / "particles.pvd").size(), 2u);
  fs::remove_all(out);
}

// A pan spun at 300 rpm flings particles over its rim; each is parked 100 m below the pan and
// must leave the frames (particles and bridges), which count it in their field data instead.
TEST(RunEndToEnd, ParticlesOverTheRimLeaveTheFrames) {
  const fs::path out = kDir / "spill";
  int rc = -1;
  const std::string text = pelletizer_output(
      "run " + tiny_scene(0.3) + " --pan.rpm=300 --output.dir=" + out.string(), &rc);
  ASSERT_EQ(rc, 0) << text;
  const io::VtuContents f = last_frame(out);
  const io::VtuArray* time = f.field_array("TIME");
  ASSERT_NE(time, nullptr);
  ASSERT_FALSE(time->reals.empty());
  // The notes "... spilled over the rim at t = T s" of the spills up to the last frame.
  size_t spilled = 0;
  const std::string note = "spilled over the rim at t = ";
  for (size_t at = text.find(note); at != std::string::npos; at = text.find(note, at + 1))
    if (std::stod(text.substr(at + note.size())) <= time->reals[0]) ++spilled;
  ASSERT_GT(spilled, 0u) << "the scene no longer spills; the test needs another one\n" << text;
  EXPECT_EQ(f.points.size(), 310 - spilled);  // tiny_scene: 10 + 300 particles
  const io::VtuArray* parked = f.field_array("parked");
  ASSERT_NE(parked, nullptr);
  ASSERT_FALSE(parked->reals.empty());
  EXPECT_EQ(parked->reals[0], double(spilled));
  for (const Vec3& x : f.points) EXPECT_LT(norm(x), 1.0) << "a parked particle left in the frame";
  const io::VtuArray* id = f.point_array("id");
  ASSERT_NE(id, nullptr);
  EXPECT_EQ(id->integers.size(), f.points.size());
  // The bridges' points are the frame's particles, and every segment joins two of them.
  const auto series = io::PvdSeries::read(out / "bridges.pvd");
  ASSERT_FALSE(series.empty());
  const io::VtuContents b = io::read_vtu(out / series.back().file);
  EXPECT_EQ(b.points.size(), f.points.size());
  for (int64_t c : b.connectivity) EXPECT_LT(c, int64_t(b.points.size()));
}

// A pan is open at the top. Its rim's open edges are the mouth and get a note; a hole in the
// bottom is a real boundary and keeps read_stl's warning.
TEST(SceneBuild, APansMouthIsANoteAHoleAWarning) {
  fs::create_directories(kDir);
  TriangleMesh pan = make_pan(0.28, 0.07, 64, 4);
  const std::string whole = (kDir / "whole.stl").string(), holed = (kDir / "holed.stl").string();
  write_stl_binary(pan, whole);
  pan.triangles.erase(pan.triangles.begin());  // a triangle of the bottom
  write_stl_binary(pan, holed);
  auto mentions = [](const std::vector<std::string>& lines, const std::string& what) {
    for (const auto& l : lines)
      if (l.find(what) != std::string::npos) return true;
    return false;
  };
  const BuiltScene a = build_scene(load_scene("", {"--pan.mesh=" + whole}), false);
  EXPECT_FALSE(mentions(a.warnings, "open edge")) << a.warnings.front();
  EXPECT_TRUE(mentions(a.notes, "64 open edges form one planar loop at the top"));
  const BuiltScene b = build_scene(load_scene("", {"--pan.mesh=" + holed}), false);
  EXPECT_TRUE(mentions(b.warnings, "open edge(s)"));
  EXPECT_FALSE(mentions(b.notes, "the mouth"));
}

// The pan rests while the charge settles and spins from particles.settle_time on. Its pose
// must not jump at the switch: the faceted wall would move under the particles resting against
// it in one step (at 39 rpm after 0.5 s of settling the pan had turned by 117 degrees at once).
TEST(SceneBuild, ThePansPoseIsContinuousWhereItStartsToSpin) {
  for (const double settle : {0.0, 0.3, 0.5}) {
    BuiltScene b = build_scene(
        load_scene("", {"--particles.settle_time=" + std::to_string(settle), "--pan.rpm=39"}),
        false);
    set_pan_motion(b, false);
    const PanPose rest = pan_pose_at(b.system.walls.meshes[0].motion, b.settle_end);
    const PanPose rest_early = pan_pose_at(b.system.walls.meshes[0].motion, 0.0);
    set_pan_motion(b, true);
    const PanPose spin = pan_pose_at(b.system.walls.meshes[0].motion, b.settle_end);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(rest.body_to_world.m[r][c], spin.body_to_world.m[r][c], 1e-12)
            << "settle " << settle << " s, entry " << r << c;
        EXPECT_EQ(rest.body_to_world.m[r][c], rest_early.body_to_world.m[r][c]);  // at rest
      }
    EXPECT_EQ(norm(rest.omega_world), 0.0);
    EXPECT_NEAR(norm(spin.omega_world), 39 * 2 * 3.14159265358979323846 / 60, 1e-12);
  }
}

// particles.bed: a run starts from another run's particles, as they lay in its pan, in a pan at
// another gradient angle and with water; they keep their ids and their body-frame positions.
// A bed of other size classes or counts, a missing one, or one that does not fit this pan is
// refused, naming the key and the mismatch, before any output is written.
TEST(RunEndToEnd, StartsFromAnotherRunsBed) {
  const std::string quick = std::string(PELLET_SOURCE_DIR) + "/cases/quick.cfg --quiet";
  const std::string small = " --particles.counts=2,10,30,60 --run.threads=1";
  const fs::path a = kDir / "bed_a", bdir = kDir / "bed_b";
  ASSERT_EQ(pelletizer("run " + quick + small +
                       " --liquid.water_content=0 --particles.settle_time=0.05 --run.duration=0.05 "
                       "--output.dir=" +
                       a.string()),
            0);
  const io::CheckpointBed bed = io::load_checkpoint_bed((a / "checkpoint.bin").string());
  ASSERT_FALSE(bed.meshes.empty());
  const PanPose from = pan_pose_at(bed.meshes[0].motion, bed.time);
  EXPECT_GT(std::fabs(bed.meshes[0].motion.omega), 0);  // it ended spinning, at some phase
  int rc = 0;
  const std::string out =
      pelletizer_output("run " + quick + small + " --particles.bed=" + a.string() +
                            " --particles.settle_time=0 --pan.gradient_angle=40 --pan.rpm=20 "
                            "--run.duration=0.002 --output.dir=" +
                            bdir.string(),
                        &rc);
  ASSERT_EQ(rc, 0) << out;
  const io::CheckpointBed after = io::load_checkpoint_bed((bdir / "checkpoint.bin").string());
  EXPECT_DOUBLE_EQ(after.meshes[0].motion.tilt, 40 * 3.14159265358979323846 / 180);
  const PanPose to = pan_pose_at(after.meshes[0].motion, 0);
  const auto series = io::PvdSeries::read(bdir / "particles.pvd");
  ASSERT_FALSE(series.empty());
  EXPECT_EQ(series.front().time, 0.0);
  const io::VtuContents f = io::read_vtu(bdir / series.front().file);
  const io::VtuArray* id = f.point_array("id");
  ASSERT_NE(id, nullptr);
  const io::VtuArray* vel = f.point_array("velocity");
  ASSERT_NE(vel, nullptr);
  ASSERT_EQ(vel->reals.size(), 3 * f.points.size());
  // The bed's body-frame positions and velocities relative to its pan (which spun at 39 rpm;
  // this one spins at 20 from t = 0), by id.
  std::map<int64_t, std::pair<Vec3, Vec3>> body;
  const ParticleStore& q = bed.particles;
  for (size_t k = 0; k < q.size(); ++k)
    if (q.mass[k] > 0)
      body[q.id[k]] = {from.to_body(q.x[k]), from.dir_to_body(q.v[k] - from.wall_velocity(q.x[k]))};
  ASSERT_EQ(f.points.size(), body.size());
  double fastest = 0;
  for (size_t k = 0; k < f.points.size(); ++k) {
    const auto it = body.find(id->integers[k]);
    ASSERT_NE(it, body.end()) << "id " << id->integers[k];
    EXPECT_LT(norm(to.to_body(f.points[k]) - it->second.first), 1e-12) << "id " << id->integers[k];
    const Vec3 v{vel->reals[3 * k], vel->reals[3 * k + 1], vel->reals[3 * k + 2]};
    EXPECT_LT(norm(to.dir_to_body(v - to.wall_velocity(f.points[k])) - it->second.second), 1e-12)
        << "id " << id->integers[k];
    fastest = std::max(fastest, norm(it->second.second));
  }
  EXPECT_GT(fastest, 1e-3);  // the bed moved relative to its pan: the velocities were compared
  // Refused: other counts, a missing bed, a pan it does not fit (a smaller generated one).
  const fs::path c = kDir / "bed_c";
  auto refused = [&](const std::string& args, const std::string& expect) {
    int code = 0;
    const std::string msg = pelletizer_output(
        "run " + quick + small + " --particles.settle_time=0 --run.duration=0.001 " + args +
            " --output.dir=" + c.string(),
        &code);
    EXPECT_NE(code, 0) << args;
    EXPECT_NE(msg.find("particles.bed"), std::string::npos) << msg;
    EXPECT_NE(msg.find(expect), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(c / "particles.pvd")) << args;
  };
  refused("--particles.bed=" + a.string() + " --particles.counts=2,10,30,61", "61");
  refused("--particles.bed=" + (kDir / "no_such_run").string(), "not found");
  refused("--particles.bed=" + a.string() + " --pan.mesh= --pan.diameter=0.12",
          "outside this scene's pan");
}

// The shipped cases parse, build and run (shortened here; the full runs are the examples).
TEST(RunEndToEnd, ShippedCasesRunShortened) {
  for (const char* name : {"quick.cfg", "flared_pan.cfg"}) {
    const fs::path out = kDir / name;
    EXPECT_EQ(pelletizer(std::string("run ") + PELLET_SOURCE_DIR + "/cases/" + name +
                         " --quiet --particles.settle_time=0.01 --run.duration=0.01 --output.dir=" +
                         out.string()),
              0)
        << name;
    EXPECT_GE(io::PvdSeries::read(out / "particles.pvd").size(), 1u) << name;
    EXPECT_GE(io::PvdSeries::read(out / "pan.pvd").size(), 1u) << name;
  }
}

// particles.perturbation moves the start by at most its size in each coordinate and changes
// nothing else; the frames carry the wall bits: a wet bed at rest on the pan touches it and is
// held by wall bridges there (bits 1 and 2), a particle off the pan has neither.
TEST(RunEndToEnd, PerturbedTwinAndTheWallBitsOfAFrame) {
  const fs::path a = kDir / "twin_a", b = kDir / "twin_b";
  const std::string scene = tiny_scene(0.05);
  ASSERT_EQ(pelletizer("run " + scene +
                       " --quiet --particles.settle_time=0.12 --output.dir=" + a.string()),
            0);
  ASSERT_EQ(pelletizer("run " + scene +
                       " --quiet --particles.settle_time=0.12 "
                       "--particles.perturbation=1e-9 --output.dir=" +
                       b.string()),
            0);
  const auto ea = io::PvdSeries::read(a / "particles.pvd");
  const auto eb = io::PvdSeries::read(b / "particles.pvd");
  ASSERT_EQ(ea.size(), eb.size());
  const io::VtuContents fa = io::read_vtu(a / ea.front().file),
                        fb = io::read_vtu(b / eb.front().file);
  ASSERT_EQ(fa.points.size(), fb.points.size());
  double largest = 0;
  for (size_t i = 0; i < fa.points.size(); ++i) {
    const Vec3 d = fa.points[i] - fb.points[i];
    largest = std::max({largest, std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
  }
  EXPECT_GT(largest, 1e-10);              // moved
  EXPECT_LE(largest, 1e-9 * (1 + 1e-9));  // by no more than the size
  // The last frame of the settled wet bed.
  const io::VtuContents last = last_frame(a);
  const io::VtuArray* wall = last.point_array("wall");
  ASSERT_NE(wall, nullptr);
  const io::VtuArray* coord = last.point_array("coordination");
  ASSERT_NE(coord, nullptr);
  size_t touching = 0, bridged = 0;
  for (size_t i = 0; i < last.points.size(); ++i) {
    const int w = static_cast<int>(wall->value(i));
    EXPECT_GE(w, 0);
    EXPECT_LE(w, 3);
    touching += (w & 1) != 0;
    bridged += (w & 2) != 0;
    if (w & 1) {
      EXPECT_GE(coord->value(i), 1);  // a wall contact counts in the coordination
    }
  }
  EXPECT_GT(touching, 10u);                 // the bottom layer of 310 spheres
  EXPECT_GE(bridged, touching);             // each wet one touching the pan has its wall bridge
  EXPECT_LT(touching, last.points.size());  // not the ones on top
  // The perturbation is physics: a resume refuses a changed one.
  EXPECT_NE(pelletizer("run " + scene +
                       " --quiet --particles.settle_time=0.12 "
                       "--particles.perturbation=2e-9 --resume --output.dir=" +
                       b.string()),
            0);
}
// A wet run holds its bridges while they stretch: every pair within its rupture gap is in the
// neighbour list of the run's last checkpoint, and bridges stretched beyond the list's skin are
// alive there. A skin far below the rupture gaps makes the list's reach (scene_model.hpp) the
// only thing that keeps those pairs listed.
TEST(RunEndToEnd, AWetRunKeepsItsStretchedBridgesListed) {
  const fs::path out = kDir / "wet_reach";
  const double skin = 5e-5;  // m
  ASSERT_EQ(pelletizer("run " + tiny_scene(0.25) + " --quiet --run.skin=" + std::to_string(skin) +
                       " --output.dir=" + out.string()),
            0);
  const Scene sc = load_scene((out / "scene.cfg").string(), {});
  BuiltScene b = build_scene(sc, false);
  const BridgeCohesion coh(bridge_setup(sc, b));
  const std::vector<double> reach = coh.pair_reach_table();  // per type pair (m)
  const size_t nt = b.type_radius.size();
  ASSERT_EQ(reach.size(), nt * nt);
  for (double r : reach) ASSERT_GT(r, 4 * skin) << "the test needs gaps beyond the skin";
  System& s = b.system;
  set_pan_motion(b, true);  // the checkpoint is of the spinning pan
  io::CheckpointMeta meta;
  with_scene_stepper(
      sc, b, [&](auto&) { io::load_checkpoint((out / "checkpoint.bin").string(), s, meta); });
  const ParticleStore& p = s.particles;
  size_t within = 0, stretched = 0;
  for (uint32_t i = 0; i < p.size(); ++i)
    for (uint32_t j = i + 1; j < p.size(); ++j) {
      if (p.parked(i) || p.parked(j)) continue;
      const double gap = norm(p.x[i] - p.x[j]) - p.radius[i] - p.radius[j];
      if (gap > reach[p.type[i] * nt + p.type[j]]) continue;
      ++within;
      const int64_t k = s.pairs.find(i, j);
      EXPECT_GE(k, 0) << "pair " << i << "-" << j << " at a gap of " << gap << " m not listed";
      if (k >= 0 && (s.pairs.state[size_t(k)] & kBridgeAlive) && gap > skin) ++stretched;
    }
  EXPECT_GT(within, 300u);
  EXPECT_GT(stretched, 5u) << "no bridge stretched beyond the skin";
}

// Rolling resistance through the production path: the run reports its law and limit, and a dry
// bed settling in the resting pan comes to rest, spins included (kinetic plus rotational energy
// below 1e-15 J after 1.5 s; 3e-22 J when measured). Twisting about a contact normal is not
// resisted, but this bed holds no particle that twists.
TEST(RunEndToEnd, RollingResistanceBringsASettlingBedToRest) {
  const fs::path out = kDir / "rolling";
  int rc = -1;
  const std::string text =
      pelletizer_output("run " + tiny_scene(0.001) +
                            " --liquid.water_content=0 --particles.settle_time=1.5 --output.fps=10 "
                            "--contact.rolling_friction=0.1 --output.dir=" +
                            out.string(),
                        &rc);
  EXPECT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("rolling resistance: EPSD, mu_r = 0.1"), std::string::npos) << text;
  std::ifstream log(out / "log.csv");
  std::string header;
  std::getline(log, header);
  ASSERT_EQ(header.rfind("time,kinetic,rotational,", 0), 0u) << header;
  double kinetic = -1, rotational = -1;
  for (std::string row; std::getline(log, row);) {
    double t = 0, k = 0, r = 0;
    if (std::sscanf(row.c_str(), "%lf,%lf,%lf", &t, &k, &r) == 3 && t < 1.5)
      kinetic = k, rotational = r;  // the last frame before the pan spins
  }
  ASSERT_GE(kinetic, 0) << "no frame before the spin";
  EXPECT_LT(kinetic + rotational, 1e-15);
}

// The frames hold exactly the arrays of io/frame_schema.hpp, with its components and types, and
// README.md's output table names each of them.
TEST(RunEndToEnd, FramesHoldTheSchemasArrays) {
  const fs::path out = kDir / "schema";
  ASSERT_EQ(pelletizer("run " + tiny_scene(0.02) + " --quiet --output.dir=" + out.string()), 0);
  auto check = [](const std::vector<io::VtuArray>& got, const auto& schema, const char* what,
                  bool all_required) {
    std::set<std::string> names;
    for (const io::VtuArray& a : got) {
      names.insert(a.name);
      bool known = false;
      for (const frame::ArraySpec& spec : schema)
        if (a.name == spec.name) {
          known = true;
          EXPECT_EQ(a.components, spec.components) << what << " " << a.name;
          EXPECT_EQ(a.type, spec.type) << what << " " << a.name;
        }
      EXPECT_TRUE(known) << what << " array '" << a.name << "' is not in the schema";
    }
    if (!all_required) return;
    for (const frame::ArraySpec& spec : schema) {
      EXPECT_TRUE(names.count(spec.name)) << what << " lacks '" << spec.name << "'";
    }
  };
  const io::VtuContents last = last_frame(out);
  check(last.point_data, frame::kParticleArrays, "particle frame", true);
  check(last.field_data, frame::kFieldData, "field data", false);  // parked: only once one is
  for (const char* name : {frame::kTime, frame::kPanTilt, frame::kPanPhase, frame::kPanOrigin})
    EXPECT_NE(last.field_array(name), nullptr) << name;
  const auto bridges = io::PvdSeries::read(out / "bridges.pvd");
  ASSERT_FALSE(bridges.empty());
  const io::VtuContents b = io::read_vtu(out / bridges.back().file);
  check(b.cell_data, frame::kBridgeArrays, "bridge frame", true);
  std::ifstream readme(std::string(PELLET_SOURCE_DIR) + "/README.md");
  const std::string text((std::istreambuf_iterator<char>(readme)), {});
  auto named = [&](const auto& schema) {
    for (const frame::ArraySpec& spec : schema)
      EXPECT_NE(text.find("| `" + std::string(spec.name) + "` |"), std::string::npos)
          << "README.md's output table does not name " << spec.name;
  };
  named(frame::kParticleArrays);
  named(frame::kFieldData);
  named(frame::kBridgeArrays);
}

// SIGTERM while the run is still setting up (placing 300,000 spheres and checking each against
// the pan takes seconds) ends it at once: killed before anything is written, or, if set-up was
// over, stopped with its checkpoint.
TEST(RunEndToEnd, SigtermDuringSetUpEndsTheRunAtOnce) {
  const fs::path out = kDir / "setup_sigterm";
  const long pid =
      pelletizer_in_background("run " + tiny_scene(10.0) +
                               " --quiet --particles.diameters=0.001 --particles.counts=300000"
                               " --liquid.water_content=0 --output.dir=" +
                               out.string());
  ASSERT_GT(pid, 0);
  usleep(500000);
  ASSERT_EQ(::kill(pid_t(pid), SIGTERM), 0) << "the run ended before the signal";
  // Ended: gone, or a zombie that its adoptive parent has not reaped yet.
  auto alive = [&] {
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string pid_field, name, state;
    return stat >> pid_field >> name >> state && state != "Z";
  };
  bool ended = false;
  for (int k = 0; k < 300 && !ended; ++k) {  // 3 s
    ended = !alive();
    if (!ended) usleep(10000);
  }
  if (!ended) ::kill(pid_t(pid), SIGKILL);
  EXPECT_TRUE(ended) << "SIGTERM was not honoured within 3 s";
  EXPECT_TRUE(!fs::exists(out / "scene.cfg") || fs::exists(out / "checkpoint.bin"));
}
}  // namespace
}  // namespace pellet
