#include "scene/run.hpp"

#include <omp.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>

#include "core/bridge_cohesion.hpp"
#include "core/stepper.hpp"
#include "geometry/wall_mesh.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/csv_log.hpp"
#include "io/frame_schema.hpp"
#include "io/output_series.hpp"
#include "scene/diagnostics.hpp"
#include "scene/scene_build.hpp"
#include "scene/scene_config.hpp"
#include "scene/scene_model.hpp"

namespace pellet {
namespace fs = std::filesystem;
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }

struct FrameArrays {
  std::vector<int32_t> size_class, coordination, bridges, wall;
};

// The particles a frame shows: all but those parked after going over the rim (massless, 100 m
// below the pan, diagnostics.cpp), which are out of the run. Left in, they would stretch a
// viewer's bounds to 100 m (the pan a dot, ParaView's reset camera or pelletizer-viz) and bias
// the analysis's means. `of(v)` gives v's entries of the shown particles, in order.
struct ShownParticles {
  std::vector<uint32_t> index;  // shown -> particle, empty when every particle is shown
  std::vector<int32_t> slot;    // particle -> shown, or -1 (only when some are left out)
  size_t parked = 0;

  explicit ShownParticles(const ParticleStore& p) {
    for (size_t i = 0; i < p.size(); ++i) parked += p.parked(i);
    if (parked == 0) return;
    slot.assign(p.size(), -1);
    for (size_t i = 0; i < p.size(); ++i)
      if (!p.parked(i)) {
        slot[i] = int32_t(index.size());
        index.push_back(uint32_t(i));
      }
  }
  template <class T>
  const T* of(const std::vector<T>& v, std::vector<T>& buffer) const {
    if (parked == 0) return v.data();
    buffer.resize(index.size());
    for (size_t k = 0; k < index.size(); ++k) buffer[k] = v[index[k]];
    return buffer.data();
  }
  size_t count(size_t n) const { return parked == 0 ? n : index.size(); }
};

// Writes one frame of every series and a log row.
void write_frame(const Scene& sc, BuiltScene& b, io::OutputSeries& out, io::CsvLog& log, bool wet,
                 double wall_elapsed, double steps_per_s) {
  System& s = b.system;
  const ParticleStore& p = s.particles;
  FrameArrays fa;
  fa.size_class.assign(p.type.begin(), p.type.end());
  const FrameStats st = frame_stats(s, &fa.coordination, &fa.bridges, &fa.wall);
  const PanPose pose = pan_pose_at(s.walls.meshes[0].motion, s.time);
  io::FieldData field;
  field.time = s.time;
  field.add(frame::kPanTilt, s.walls.meshes[0].motion.tilt);
  field.add(frame::kPanPhase,
            s.walls.meshes[0].motion.phase0 + s.walls.meshes[0].motion.omega * s.time);
  field.add(frame::kPanOrigin, s.walls.meshes[0].motion.origin);
  const ShownParticles shown(p);
  if (shown.parked) field.add(frame::kParked, double(shown.parked));  // left out of the frame
  std::vector<Vec3> x, v, w, force;
  std::vector<int64_t> id;
  std::vector<double> radius;
  std::vector<int32_t> size_class, coordination, bridges, wall;
  io::ParticleArrays f;
  f.n = shown.count(p.size());
  f.positions = shown.of(p.x, x);
  f.field = field;
  f.add(frame::kId, shown.of(p.id, id))
      .add(frame::kRadius, shown.of(p.radius, radius))
      .add(frame::kSizeClass, shown.of(fa.size_class, size_class));
  f.add(frame::kVelocity, shown.of(p.v, v))
      .add(frame::kAngularVelocity, shown.of(p.w, w))
      .add(frame::kForce, shown.of(p.f, force));
  f.add(frame::kCoordination, shown.of(fa.coordination, coordination))
      .add(frame::kBridges, shown.of(fa.bridges, bridges))
      .add(frame::kWall, shown.of(fa.wall, wall));
  out.write_particles(f);
  out.write_pan(pose.body_to_world, pose.origin, field);
  if (wet && out.bridges()) {
    std::vector<io::SegmentIndices> seg;
    std::vector<double> gap;
    // A particle parked since the last step may still list the bridges it had: left out.
    auto to_shown = [&](uint32_t i) { return shown.slot.empty() ? int64_t(i) : shown.slot[i]; };
    s.pairs.for_each_pair([&](uint32_t i, uint32_t j, uint32_t k) {
      if ((s.pairs.state[k] & kBridgeAlive) && to_shown(i) >= 0 && to_shown(j) >= 0) {
        seg.push_back({uint32_t(to_shown(i)), uint32_t(to_shown(j))});
        gap.push_back(norm(p.x[i] - p.x[j]) - p.radius[i] - p.radius[j]);
      }
    });
    out.write_bridges(io::Span<Vec3>{f.positions, f.n}, seg, {{frame::kGap, gap.data()}}, field);
  }
  log.row({s.time, st.kinetic, st.rotational, st.potential, st.elastic, double(st.contacts),
           double(st.bridges), double(st.wall_contacts), wall_elapsed, steps_per_s});
  (void)sc;
}

// The derived quantities checked before anything is written: the contact time, dt, and the
// steps and frames the run would take, each with the keys that set it. A run of more than
// kMaxSteps steps (a year of wall time at 1e7 particle-steps/s for 1,000 particles) or
// kMaxFrames frames is refused as a mistake, not started.
constexpr double kMaxSteps = 1e13, kMaxFrames = 1e7;
void check_run_size(const Scene& sc, const BuiltScene& b) {
  const double tc = b.timestep.tc_min, dt = b.system.dt;
  char why[400];
  if (!(tc > 0 && std::isfinite(tc))) {
    std::snprintf(why, sizeof why,
                  "the shortest contact time t_c = %g s (%s) is not a finite time > 0: check "
                  "contact.kn, pan.kn, particles.density and particles.diameters",
                  tc, b.timestep.tc_min_pair.c_str());
    throw SceneError(why);
  }
  if (!(dt > 0 && std::isfinite(dt))) {
    std::snprintf(why, sizeof why, "the time step dt = %g s is not a finite time > 0", dt);
    throw SceneError(why);
  }
  const double steps = b.end_time / dt;
  if (steps > kMaxSteps) {
    std::snprintf(why, sizeof why,
                  "the run would take %.3g steps of dt = %.3g s for %g s (particles.settle_time + "
                  "run.duration; t_c = %.3g s): check run.duration, particles.settle_time, run.dt, "
                  "run.steps_per_contact and contact.kn",
                  steps, dt, b.end_time, tc);
    throw SceneError(why);
  }
  if (b.end_time > 0 && dt > b.end_time) {
    std::snprintf(why, sizeof why,
                  "the time step dt = %.3g s is longer than the run (%g s of settling and "
                  "spinning; t_c = %.3g s): check run.dt, particles.density and contact.kn",
                  dt, b.end_time, tc);
    throw SceneError(why);
  }
  const double frames = sc.output.fps * b.end_time;
  if (frames > kMaxFrames) {
    std::snprintf(why, sizeof why,
                  "output.fps = %g would write %.3g frames over %g s: at most %.0f", sc.output.fps,
                  frames, b.end_time, kMaxFrames);
    throw SceneError(why);
  }
}

// When the frames fall: frame k at frame_step(k), k = 0, 1, ... while that is <= end_step (the
// first and the last only when output.fps = 0), and one more at the end when that falls between
// two frames (by more than a step's rounding), so that a series always ends with the run's last
// state.
struct FrameClock {
  double every = 0;  // s between frames (infinite for output.fps = 0)
  double dt = 0;
  int64_t end_step = 0;
  uint64_t total = 2;      // frames a run writes in all
  bool end_frame = false;  // the last frame is the extra one at the end

  FrameClock(double fps, double dt_, int64_t end)
      : every(fps > 0 ? 1.0 / fps : std::numeric_limits<double>::infinity()),
        dt(dt_),
        end_step(end) {
    if (!std::isfinite(every)) return;
    for (total = 0; step(total) <= end_step;) ++total;
    end_frame = end_step - step(total - 1) > 1;
    total += end_frame;
  }
  int64_t step(uint64_t k) const {
    return std::isfinite(every) ? std::llround(k * every / dt) : (k == 0 ? 0 : end_step);
  }
};

const std::vector<std::string> kLogColumns = {
    "time",     "kinetic", "rotational",    "potential",  "elastic",
    "contacts", "bridges", "wall_contacts", "wall_clock", "steps_per_s"};

// The run's folder opened for its frames and log: a fresh run replaces an earlier one there, a
// resume loads the checkpoint (the pan in the motion of its step) and keeps what came before it.
struct RunOutput {
  std::optional<io::OutputSeries> series;
  std::optional<io::CsvLog> log;
  io::CheckpointMeta meta;
  uint64_t next_frame = 0;
};
RunOutput open_run_output(const Scene& sc, BuiltScene& b, const RunOptions& opt,
                          const FrameClock& frames, int64_t settle_step, bool wet) {
  System& s = b.system;
  const fs::path dir = sc.output.dir, ckpt = dir / "checkpoint.bin";
  RunOutput o;
  if (fs::is_directory(dir)) {  // a killed run's half-written files (never listed in a series)
    const size_t stale = io::remove_stale_temporaries(dir);
    if (stale && !opt.quiet)
      std::fprintf(stderr, "removed %zu temporary file(s) left by an interrupted run in %s\n",
                   stale, dir.c_str());
  }
  if (opt.resume) {
    // The checkpoint holds the pan's motion at its step: at rest (settling) or spinning; the
    // scene's pan must be in the same motion for it to load.
    set_pan_motion(b, int64_t(io::checkpoint_step(ckpt.string())) >= settle_step);
    io::load_checkpoint(ckpt.string(), s, o.meta);
    if (o.meta.scene_text != sc.effective_text && !opt.quiet)
      std::fprintf(stderr, "note: the scene differs from the one the checkpoint was made with\n");
    set_pan_motion(b, int64_t(s.step) >= settle_step);
    o.next_frame = o.meta.frames_written;
    // A checkpoint taken at a frame's step comes before that frame (written at the top of the
    // next pass), so a run killed after it has written the frame at the checkpoint's own time.
    // The resumed run writes it again: the series and the log then keep only what came before.
    const bool frame_due = frames.step(o.next_frame) <= int64_t(s.step);
    const double keep_until = frame_due ? std::nextafter(s.time, -INFINITY) : s.time;
    o.series.emplace(io::OutputSeries::resume(dir, wet && sc.output.bridges, keep_until));
    o.log.emplace(io::CsvLog::resume(dir / "log.csv", kLogColumns, keep_until));
    if (!opt.quiet)
      std::fprintf(stderr, "resumed at t = %.6g s (step %llu)\n", s.time,
                   (unsigned long long)s.step);
  } else {
    fs::create_directories(dir);
    // A fresh run replaces an earlier one in its folder: frames (OutputSeries), log and the
    // checkpoint, which --resume would otherwise take up under this run's frames.
    const bool had_checkpoint = fs::remove(ckpt);
    o.series.emplace(dir, wet && sc.output.bridges);
    o.log.emplace(dir / "log.csv", kLogColumns);
    if (!opt.quiet && (had_checkpoint || o.series->stale_files_removed() > 0))
      std::fprintf(stderr,
                   "note: %s held an earlier run; this run replaces it (%zu files of its series%s "
                   "removed)\n",
                   dir.c_str(), o.series->stale_files_removed(),
                   had_checkpoint ? " and its checkpoint" : "");
  }
  const TriangleMesh& m = b.mesh->mesh();
  o.series->set_pan_mesh(m.vertices, m.triangles);
  return o;
}

// The run's progress on stderr: on a terminal one line rewritten at most every 0.5 s; into a log
// file a line per frame and at least one a minute; nothing with --quiet or output.progress off.
class Progress {
 public:
  Progress(const Scene& sc, const BuiltScene& b, const RunOptions& opt, int64_t settle_step,
           int64_t end_step)
      : b_(b),
        on_(sc.output.progress && !opt.quiet),
        tty_(isatty(2)),
        settle_step_(settle_step),
        end_step_(end_step),
        step0_(b.system.step),
        t_start_(std::chrono::steady_clock::now()) {}

  bool tty() const { return tty_; }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start_).count();
  }
  uint64_t first_step() const { return step0_; }
  // Steps per second since this run (or resume) began, and the wall time left at that rate (s).
  std::pair<double, double> rate_and_eta() const {
    const System& s = b_.system;
    const double rate = (s.step - step0_) / std::max(elapsed(), 1e-9);
    return {rate, std::max<int64_t>(end_step_ - int64_t(s.step), 0) / std::max(rate, 1e-9)};
  }
  // After frame `frame` of `total` was written.
  void frame_written(uint64_t frame, uint64_t total) {
    if (tty_ || !on_) return;
    const System& s = b_.system;
    const auto [rate, eta] = rate_and_eta();
    last_line_ = elapsed();
    std::fprintf(stderr, "frame %llu/%llu  t = %.4f / %.4f s  %.3g particle-steps/s  ETA %s\n",
                 (unsigned long long)frame, (unsigned long long)total - 1, s.time, b_.end_time,
                 rate * s.particles.size(), s.step == step0_ ? "?" : human_time(eta).c_str());
  }
  // Between frames, after each stretch of steps.
  void tick() {
    if (!on_) return;
    const System& s = b_.system;
    const double now = elapsed();
    const char* phase = int64_t(s.step) < settle_step_ ? "settling" : "spinning";
    if (!tty_ && now - last_line_ > 60) {  // frames far apart: a line at least every minute
      last_line_ = now;
      const auto [rate, eta] = rate_and_eta();
      std::fprintf(stderr, "  t = %.4f / %.4f s  %s  %.3g particle-steps/s  ETA %s\n", s.time,
                   b_.end_time, phase, rate * s.particles.size(), human_time(eta).c_str());
    }
    if (tty_ && now - last_redraw_ > 0.5) {
      last_redraw_ = now;
      const auto [rate, eta] = rate_and_eta();
      std::fprintf(
          stderr, "\r  t = %.4f / %.4f s  %s  %.0f steps/s  %.3g particle-steps/s  ETA %s   ",
          s.time, b_.end_time, phase, rate, rate * s.particles.size(), human_time(eta).c_str());
    }
  }

 private:
  const BuiltScene& b_;
  bool on_, tty_;
  int64_t settle_step_, end_step_;
  uint64_t step0_;
  std::chrono::steady_clock::time_point t_start_;
  double last_line_ = 0, last_redraw_ = -1;
};

// The closing report: steps, rate, the stages' shares, spills and where the output is.
void report_done(const Scene& sc, const System& s, const Progress& progress, int spilled) {
  const double wall = progress.elapsed();
  const StageTimes& t = s.times;
  const uint64_t steps = s.step - progress.first_step();
  std::fprintf(stderr,
               "\ndone: %llu steps in %s, %.3g particle-steps/s; stages: neighbours %.0f%%, "
               "pairs %.0f%%, walls %.0f%%, predict+correct %.0f%%\n",
               (unsigned long long)steps, human_time(wall).c_str(),
               steps * double(s.particles.size()) / std::max(wall, 1e-9),
               100 * t.neighbors / t.total(), 100 * t.pair_forces / t.total(),
               100 * t.wall_forces / t.total(), 100 * (t.predict + t.correct) / t.total());
  if (spilled)
    std::fprintf(stderr,
                 "%d particle(s) spilled over the rim and were taken out of the run (see above)\n",
                 spilled);
  std::fprintf(stderr, "output: %s (open particles.pvd and pan.pvd in ParaView)\n",
               sc.output.dir.c_str());
}

// The run itself: settle in the resting pan until settle_step, spin to end_step; a frame at each
// of the clock's steps, the guards and spills checked and progress shown every 200 steps or
// sooner, checkpoints on the wall clock, and on SIGINT/SIGTERM a checkpoint and exit 130.
template <class Cohesion, class Rolling>
int run_loop(const Scene& sc, BuiltScene& b, Stepper<Cohesion, Rolling>& stepper,
             const RunOptions& opt) {
  System& s = b.system;
  const bool wet = Cohesion::enabled;
  const fs::path ckpt = fs::path(sc.output.dir) / "checkpoint.bin";
  const int64_t settle_step = std::llround(b.settle_end / s.dt);
  const int64_t end_step = std::llround(b.end_time / s.dt);
  const FrameClock frames(sc.output.fps, s.dt, end_step);
  RunOutput out = open_run_output(sc, b, opt, frames, settle_step, wet);
  Progress progress(sc, b, opt, settle_step, end_step);
  double next_ckpt = std::min(sc.output.first_checkpoint, sc.output.checkpoint_every);
  auto emit_frame = [&] {
    write_frame(sc, b, *out.series, *out.log, wet, progress.elapsed(),
                progress.rate_and_eta().first);
    progress.frame_written(out.next_frame++, frames.total);
  };
  auto save = [&] {
    out.meta.scene_text = sc.effective_text;
    out.meta.frames_written = out.next_frame;
    io::save_checkpoint(ckpt.string(), s, out.meta);
  };
  const GuardLimits limits = guard_limits(sc, b);
  int spilled = 0;
  if (!s.primed) stepper.prime(s);
  for (;;) {
    const int64_t step = int64_t(s.step);
    if (step == settle_step) {
      set_pan_motion(b, true);
      // Did the charge come to rest? (A run started from a bed with no settling is not asked,
      // nor one whose pan never spins: pan.rpm = 0 has no spin start to settle for.)
      // (Nor a finished run resumed: it said so when it ran.)
      const bool finished_before = opt.resume && int64_t(progress.first_step()) >= end_step;
      if (settle_step > 0 && b.spinning.omega != 0 && !finished_before) {
        const SettleCheck c = settle_check(s, limits, b.spinning.omega);
        if (!c.settled() || !opt.quiet)
          std::fprintf(stderr, "%s%s\n", progress.tty() ? "\n" : "",
                       settle_report(c, s.time).c_str());
      }
    }
    if (frames.step(out.next_frame) <= step) emit_frame();
    if (step >= end_step) {
      // The end, when it falls between two frames.
      if (frames.end_frame && out.next_frame + 1 == frames.total) emit_frame();
      break;
    }
    if (g_stop) {
      save();
      std::fprintf(
          stderr, "\ninterrupted at t = %.6g s: checkpoint written to %s; continue with --resume\n",
          s.time, ckpt.c_str());
      return 130;
    }
    // Advance to the next event: frame, spin-up, end, or a guard/progress check (<= 200 steps).
    int64_t target = std::min<int64_t>(end_step, frames.step(out.next_frame));
    if (step < settle_step) target = std::min(target, settle_step);
    target = std::min<int64_t>(target, step + 200);
    stepper.run(s, uint64_t(std::max<int64_t>(1, target - step)));
    for (const std::string& r : park_spilled(s, limits)) {
      std::fprintf(stderr, "\nnote: %s\n", r.c_str());
      ++spilled;
    }
    if (sc.run.guards) {
      const std::string why = check_guards(s, limits);
      if (!why.empty()) {
        std::fprintf(stderr, "\n%s\n", why.c_str());
        try {
          write_frame(sc, b, *out.series, *out.log, wet, progress.elapsed(),
                      progress.rate_and_eta().first);
          ++out.next_frame;
          save();
          std::fprintf(stderr, "last frame and checkpoint written to %s for inspection\n",
                       sc.output.dir.c_str());
        } catch (const std::exception& e) {
          std::fprintf(stderr, "could not write the last frame: %s\n", e.what());
        }
        return 3;
      }
    }
    if (progress.elapsed() >= next_ckpt) {
      save();
      next_ckpt = progress.elapsed() + sc.output.checkpoint_every;
    }
    progress.tick();
  }
  save();
  if (!opt.quiet) report_done(sc, s, progress, spilled);
  return 0;
}

}  // namespace

void request_stop() { g_stop = true; }

std::string human_time(double s) {
  char buf[64];
  if (!std::isfinite(s)) return "?";
  if (s < 60)
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600)
    std::snprintf(buf, sizeof buf, "%dm%02ds", int(s / 60), int(s) % 60);
  else
    std::snprintf(buf, sizeof buf, "%dh%02dm", int(s / 3600), int(s / 60) % 60);
  return buf;
}

int run_scene(const Scene& sc, const RunOptions& opt) {
  if (sc.run.threads > 0) omp_set_num_threads(sc.run.threads);
  const fs::path dir = sc.output.dir;
  if (opt.resume && !fs::exists(dir / "checkpoint.bin"))
    throw SceneError("--resume: no checkpoint at " + (dir / "checkpoint.bin").string());
  // A resume goes on with the checkpoint's state: the scene's physics must be the one it was
  // made with, or the run would mix two scenes (and scene.cfg would name the wrong one).
  if (opt.resume) {
    const std::string ckpt = (dir / "checkpoint.bin").string();
    std::string made_with;
    try {
      made_with = io::checkpoint_scene_text(ckpt);
    } catch (const std::runtime_error& e) {
      throw SceneError(std::string("--resume: ") + e.what());
    }
    const std::vector<std::string> diff = resume_differences(made_with, sc.effective_text);
    if (!diff.empty()) {
      std::string list;
      for (const std::string& d : diff) list += "\n  " + d;
      throw SceneError("--resume: the scene differs from the one " + ckpt +
                       " was made with (checkpoint -> now):" + list +
                       "\nOnly run.duration, run.threads, run.guards and the output keys may "
                       "change on a resume; start a fresh run (without --resume) for the others");
    }
  }
  BuiltScene b = build_scene(sc, !opt.resume);
  System& s = b.system;
  // Time step: report, warn, refuse.
  const TimestepReport& ts = b.timestep;
  if (!opt.quiet) {
    std::fprintf(stderr, "pelletizer run %s\n", sc.source.c_str());
    for (const auto& n : b.notes) std::fprintf(stderr, "  %s\n", n.c_str());
    std::fprintf(stderr, "  particles: %zu in %zu size classes; threads: %d\n", s.particles.size(),
                 b.type_radius.size(), omp_get_max_threads());
    std::fprintf(stderr,
                 "  contact time: smallest t_c = %.3e s (%s); dt = %.3e s = t_c / %.1f; stability "
                 "limit %.3e s (packed bed %.3e s = t_c / %.1f, its spins %.3e s = t_c / %.1f, "
                 "tangential spring %.3e s)\n",
                 ts.tc_min, ts.tc_min_pair.c_str(), s.dt, ts.tc_min / s.dt, ts.dt_stable,
                 ts.dt_packed, ts.tc_min / ts.dt_packed, ts.dt_packed_spin,
                 ts.tc_min / ts.dt_packed_spin, ts.dt_tangential);
    std::fprintf(stderr, "  normal dashpot velocity: %s\n", sc.run.dashpot_velocity.c_str());
    if (std::isfinite(ts.dt_rolling))
      std::fprintf(
          stderr,
          "  rolling resistance: EPSD, mu_r = %g (wall %g), eta_r = %g; the rolling "
          "spring's stability limit %.3e s (%s)\n",
          sc.contact.rolling_friction,
          sc.pan.rolling_friction >= 0 ? sc.pan.rolling_friction : sc.contact.rolling_friction,
          sc.contact.rolling_damping, ts.dt_rolling, ts.rolling_pair.c_str());
    for (const DiscreteDampingLine& l : b.discrete_damping)
      if (l.derived && l.name == ts.tc_min_pair)
        std::fprintf(stderr,
                     "  damping for the discrete scheme (%s, w0 dt = %.3f): c = %.4f instead of "
                     "the law's %.4f, restitution %.4f (%.4f-%.4f over where in a step a contact "
                     "begins; the law's %.4f)\n",
                     l.name.c_str(), l.h, l.cn, l.cn_law, l.e.mean, l.e.lo, l.e.hi, l.target);
  }
  for (const auto& w : b.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (sc.contact.clamp_attractive && sc.contact.restitution < 1 && !opt.quiet) {
    if (contact_damping(sc) == law::Damping::exact_clamped)
      std::fprintf(stderr,
                   "note: contact.damping = exact_clamped: the damping (ratio %.4g) is chosen so "
                   "that the clamped law's restitution is exactly contact.restitution = %g\n",
                   law::clamped_damping_ratio(sc.contact.restitution), sc.contact.restitution);
    else
      std::fprintf(stderr,
                   "note: contact.clamp_attractive = true: the damping is derived from "
                   "contact.restitution = %g for the unclamped law (model.md), so the clamped "
                   "law's restitution is %.3g; use --contact.damping=exact_clamped (or "
                   "--contact.clamp_attractive=false) for exactly %g\n",
                   sc.contact.restitution, clamped_restitution(sc.contact.restitution),
                   sc.contact.restitution);
  }
  check_run_size(sc, b);
  if (s.dt > ts.dt_stable) {
    if (!sc.run.force_dt)
      throw SceneError("run.dt = " + std::to_string(s.dt) +
                       " s is beyond the integrator's stability limit " +
                       std::to_string(ts.dt_stable) + " s (" + ts.stable_pair +
                       "); use run.dt <= that or run.dt=auto, or run.force_dt=true to run anyway");
    std::fprintf(
        stderr,
        "warning: run.dt beyond the stability limit (forced): expect the guards to stop the run\n");
  } else if (s.dt > ts.tc_min / kMinStepsPerContact) {
    std::fprintf(
        stderr,
        "warning: dt = %.3e s resolves the shortest contact with only %.1f steps (< %.0f): "
        "restitution and friction will be inaccurate; see `pelletizer accuracy`\n",
        s.dt, ts.tc_min / s.dt, kMinStepsPerContact);
  }
  // Beyond a packed-bed limit (core/timestep.hpp): one contact is stable, a mode that several
  // contacts share is not. of: what the limit is of ("" for the normal modes); modes: which.
  auto warn_packed = [&](double limit, const std::string& pair, const char* of, const char* modes) {
    if (s.dt <= ts.dt_stable && s.dt > limit)
      std::fprintf(stderr,
                   "warning: dt = %.3e s is beyond the packed-bed limit%s %.3e s (%s): one contact "
                   "is stable, but %s, shared by about %g contacts, grow; a packed bed of these "
                   "spheres will rattle and may boil. Use run.steps_per_contact >= %.0f (dt <= "
                   "t_c / %.1f)\n",
                   s.dt, of, limit, pair.c_str(), modes, kPackedModeContacts,
                   std::ceil(ts.tc_min / limit), ts.tc_min / limit);
  };
  warn_packed(ts.dt_packed, ts.packed_pair, "", "the fastest modes of a densely packed bed");
  warn_packed(ts.dt_packed_spin, ts.packed_spin_pair, " of the spins",
              "the spins of the spheres, held by sticking contacts");
  if (s.dt <= ts.dt_stable && s.dt > ts.dt_tangential)
    std::fprintf(stderr,
                 "warning: dt = %.3e s is beyond the sticking tangential spring's stability limit "
                 "%.3e s (%s): expect spurious slip and spin (Coulomb slip bounds it)\n",
                 s.dt, ts.dt_tangential, ts.tangential_pair.c_str());
  fs::create_directories(dir);
  io::write_text_atomically(dir / "scene.cfg", sc.effective_text);
  if (!opt.quiet)
    std::fprintf(stderr, "  effective scene saved to %s\n", (dir / "scene.cfg").c_str());

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  SceneModelReport model;
  return with_scene_stepper(
      sc, b,
      [&](auto& st) {
        for (const auto& w : model.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
        if (!opt.quiet && !model.bridges.empty())
          std::fprintf(stderr, "  %s\n", model.bridges.c_str());
        return run_loop(sc, b, st, opt);
      },
      &model);
}

}  // namespace pellet
