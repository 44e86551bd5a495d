// pellet_bench: particle-steps per second of a pan scene, after settling.
//   pellet_bench SCENE.cfg [--section.key=value ...] [--steps N] [--threads 1,2] [--measure-dt DT]
//                [--measure-skin S1,S2] [--repeat R] [--state FILE | --bed FILE]
// --state FILE: load the settled, spun-up bed from FILE (a checkpoint) when it exists and was
// made from the same scene; otherwise prepare it and save it there.
// --bed FILE: place the particles of another scene's checkpoint (the same size classes and
// counts) in this one, without their contact history, e.g. the dry bed in the wet scene: the
// cost of the bridge law on the same contacts. It is the scene's particles.bed with
// particles.settle_time = 0 (scene/scene_build.cpp), timed from the first step.
// Builds the scene, settles the charge (particles.settle_time, pan at rest), spins the pan for
// run.duration (a warm-up), then times --steps steps for each thread count and prints
// particle-steps/s, ms/step, the stage breakdown and peak memory per particle.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/bridge_cohesion.hpp"
#include "core/stepper.hpp"
#include "heap_tracker.hpp"
#include "io/checkpoint.hpp"
#include "scene/diagnostics.hpp"
#include "scene/run.hpp"
#include "scene/scene_build.hpp"
#include "scene/scene_config.hpp"
#include "scene/scene_model.hpp"

using namespace pellet;

static double peak_rss_bytes() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) * 1024;
  return 0;
}

// CPU seconds of this process, all threads: on a shared machine a 1-thread figure from it is
// less disturbed by other load than the wall clock.
static double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// Heap bytes held by one System (capacities), by part.
struct SystemBytes {
  double particles = 0, pairs = 0, pair_scratch = 0, walls = 0, wall_history = 0, partner_data = 0;
  double total() const {
    return particles + pairs + pair_scratch + walls + wall_history + partner_data;
  }
};
template <class V>
static double cap_bytes(const V& v) {
  return double(v.capacity() * sizeof(v[0]));
}
static SystemBytes system_bytes(const System& s) {
  const ParticleStore& p = s.particles;
  SystemBytes b;
  b.particles = cap_bytes(p.x) + cap_bytes(p.v) + cap_bytes(p.w) + cap_bytes(p.f) + cap_bytes(p.t) +
                cap_bytes(p.radius) + cap_bytes(p.mass) + cap_bytes(p.inv_mass) +
                cap_bytes(p.inv_inertia) + cap_bytes(p.liquid) + cap_bytes(p.type) +
                cap_bytes(p.id);
  b.pairs = double(s.pairs.memory_bytes());
  b.pair_scratch = cap_bytes(s.partner_share);
  b.walls = double(s.walls.memory_bytes());
  b.wall_history = cap_bytes(s.wall_history.slots);
  b.partner_data = cap_bytes(s.partner_data);
  return b;
}

static SystemBytes g_last_bytes;  // of the last timed System, after its run

static std::vector<double>
    g_measure_dt;  // --measure-dt: time steps of the timed part (empty = the scene's)
static std::vector<double> g_measure_skin;  // --measure-skin: pair-list skins (m) to time
static std::string g_state;  // --state: checkpoint of the settled, spun-up bed (reused if present)
static std::string g_bed;    // --bed: another scene's bed to place in this one
static int g_repeat = 1;     // --repeat: timed runs per setting, the fastest is reported

template <class C, class R>
static void measure(const Scene& sc, BuiltScene& b, Stepper<C, R>& st, uint64_t steps,
                    const std::vector<int>& threads) {
  System& s = b.system;
  const uint64_t settle = uint64_t(std::llround(b.settle_end / s.dt));
  const uint64_t warm = uint64_t(std::llround(sc.run.duration / s.dt));
  omp_set_num_threads(threads.back());
  const GuardLimits limits = guard_limits(sc, b);
  const auto t0 = std::chrono::steady_clock::now();
  set_pan_motion(b, true);
  if (!g_bed.empty()) {  // placed by build_scene (particles.bed)
    std::printf("scene: %zu particles, the bed of %s placed in it (no contact history)\n",
                s.particles.size(), g_bed.c_str());
  } else if (!g_state.empty() && std::ifstream(g_state).good()) {
    io::CheckpointMeta meta;
    io::load_checkpoint(g_state, s, meta);
    if (meta.scene_text != sc.effective_text)
      std::printf(
          "note: --state %s was made from a different scene text (an option added or "
          "changed since?); the checkpoint's own checks passed\n",
          g_state.c_str());
    std::printf("scene: %zu particles, state loaded from %s (t = %.3g s)\n", s.particles.size(),
                g_state.c_str(), s.time);
  } else {
    // As run.cpp does: in chunks, park what went over the rim and stop if a guard trips.
    // Progress on stderr every 30 s (a 500k bed takes over half an hour).
    const uint64_t total = settle + warm;
    uint64_t prepared = 0;
    double last_report = 0;
    auto advance = [&](uint64_t n) {
      for (uint64_t done = 0; done < n;) {
        const uint64_t chunk = std::min<uint64_t>(500, n - done);
        st.run(s, chunk);
        done += chunk;
        prepared += chunk;
        park_spilled(s, limits);
        const std::string bad = check_guards(s, limits);
        if (!bad.empty()) throw std::runtime_error("preparing the bed: " + bad);
        const double now =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (now - last_report >= 30 && prepared < total) {
          last_report = now;
          std::fprintf(
              stderr, "preparing the bed: step %llu of %llu, %.0f s so far, ~%.0f s left\n",
              static_cast<unsigned long long>(prepared), static_cast<unsigned long long>(total),
              now, now * double(total - prepared) / double(prepared));
        }
      }
    };
    set_pan_motion(b, false);
    advance(settle);
    set_pan_motion(b, true);
    advance(warm);
    const double prep =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("scene: %zu particles, dt = %.3g s, settled %.3g s + spun %.3g s in %.1f s wall\n",
                s.particles.size(), s.dt, b.settle_end, sc.run.duration, prep);
    if (!g_state.empty()) {
      io::CheckpointMeta meta;
      meta.scene_text = sc.effective_text;
      io::save_checkpoint(g_state, s, meta);
      std::printf("state saved to %s\n", g_state.c_str());
    }
  }
  {
    park_spilled(s, limits);  // a state saved by an older bench may hold unparked spills
    size_t parked = 0;
    double vmax = 0;
    for (size_t i = 0; i < s.particles.size(); ++i) {
      if (s.particles.parked(i))
        ++parked;
      else
        vmax = std::max(vmax, norm(s.particles.v[i]));
    }
    const std::string bad = check_guards(s, limits);
    std::printf(
        "bed: %zu particles in the pan, %zu parked (spilled over the rim), fastest %.3g m/s%s\n",
        s.particles.size() - parked, parked, vmax, bad.empty() ? "" : "; GUARD TRIPPED");
    if (!bad.empty()) throw std::runtime_error(bad);
  }
  std::vector<double> dts = g_measure_dt;
  if (dts.empty()) dts.push_back(s.dt);
  // Without --measure-skin: the scene's skin, or with run.skin = auto the auto skin of each dt.
  double r_min = INFINITY;
  for (double d : sc.particles.diameters) r_min = std::min(r_min, 0.5 * d);
  for (double dt : dts)
    for (double skin :
         g_measure_skin.empty()
             ? std::vector<double>{sc.run.skin > 0 ? sc.run.skin : auto_skin(r_min, dt)}
             : g_measure_skin)
      for (int nt : threads) {
        s.dt = dt;
        omp_set_num_threads(nt);
        // Best of --repeat runs, each from the same state: on a shared VM the wall clock of
        // identical runs spreads by 20 % or more; the fastest is the least disturbed.
        System copy;
        double wall = INFINITY, cpu = 0;
        size_t spilled = 0;         // over the rim during the timed runs (parked after them)
        std::string guard_failure;  // the first guard a timed run tripped
        std::vector<std::string> spill_notes;     // the first run's spilled particles, speeds
        size_t list_builds = 0, wall_builds = 0;  // in the fastest timed run
        // Heap of one trial System, the most over the runs: from its copy on (the first builds
        // of a fresh copy grow its buffers, as a resumed run's do) and in the timed steps alone
        // (buffers at the capacity a long run keeps); allocations during the timed steps.
        int64_t trial_peak = 0, steady_peak = 0;
        uint64_t step_allocations = 0;
        for (int rep = 0; rep < g_repeat; ++rep) {
          const int64_t heap0 = bench_heap::bytes_in_use();
          bench_heap::reset_peak();
          System trial = s;  // same state for every thread count
          // Two untimed steps, each after a forced list and candidate build, so the timed builds
          // find their buffers (both of the list's swapped pairs) at steady-state capacity: a
          // fresh copy's vectors have capacity = size, and its first builds allocate and fault
          // in memory a long run pays once.
          for (int warm_build = 0; warm_build < 2; ++warm_build) {
            trial.pairs.set_skin(skin);
            trial.walls.set_skin(trial.walls.skin());
            st.run(trial, 1);
          }
          trial_peak = std::max(trial_peak, bench_heap::peak_bytes() - heap0);
          bench_heap::reset_peak();
          trial.times = StageTimes{};
          trial.pairs.build_times = {};
          const size_t builds0 = trial.pairs.builds(), wb0 = trial.walls.builds();
          const double cpu0 = cpu_seconds();
          const auto a = std::chrono::steady_clock::now();
          const uint64_t allocs0 = bench_heap::allocations();
          st.run(trial, steps);
          const double w =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
          step_allocations = std::max(step_allocations, bench_heap::allocations() - allocs0);
          steady_peak = std::max(steady_peak, bench_heap::peak_bytes() - heap0);
          trial_peak = std::max(trial_peak, steady_peak);
          // Issue 8: no particle lost through the mesh or ejected in these runs.
          // Over the rim in the first run: how fast each was moving, to tell a spill from a
          // fling (a particle parked before moves at 0).
          std::vector<double> speed_before;
          if (rep == 0)
            for (size_t i = 0; i < trial.particles.size(); ++i)
              speed_before.push_back(norm(trial.particles.v[i]));
          spilled += park_spilled(trial, limits).size();
          for (size_t i = 0; i < speed_before.size(); ++i)
            if (trial.particles.parked(i) && speed_before[i] > 0)
              spill_notes.push_back("id " + std::to_string(trial.particles.id[i]) + " at " +
                                    std::to_string(speed_before[i]).substr(0, 5) + " m/s");
          if (guard_failure.empty()) guard_failure = check_guards(trial, limits);
          if (w < wall) {
            wall = w;
            cpu = cpu_seconds() - cpu0;
            list_builds = trial.pairs.builds() - builds0;
            wall_builds = trial.walls.builds() - wb0;
            copy = std::move(trial);
          }
        }
        g_last_bytes = system_bytes(copy);
        const StageTimes& t = copy.times;
        const double pss = double(steps) * copy.particles.size() / wall;
        std::printf(
            "dt = %.3g s, skin %.3g m, threads %d: %.3g particle-steps/s, %.3f ms/step; pair list "
            "rebuilt every %.0f steps, wall list every %.0f\n",
            copy.dt, copy.pairs.skin(), nt, pss, 1e3 * wall / steps,
            double(steps) / std::max<size_t>(1, list_builds),
            double(steps) / std::max<size_t>(1, wall_builds));
        std::printf(
            "  stages: neighbours %.1f%%  pair forces %.1f%%  wall forces %.1f%%  predict+correct "
            "%.1f%% (one pass)\n",
            100 * t.neighbors / t.total(), 100 * t.pair_forces / t.total(),
            100 * t.wall_forces / t.total(), 100 * (t.predict + t.correct) / t.total());
        std::string spill_list;
        for (const std::string& note : spill_notes)
          spill_list += (spill_list.empty() ? "" : ", ") + note;
        std::printf(
            "  after the %d timed runs: %zu particles spilled over the rim%s%s%s; guards: %s\n",
            g_repeat, spilled, spill_list.empty() ? "" : " (first run: ", spill_list.c_str(),
            spill_list.empty() ? "" : ")",
            guard_failure.empty() ? "none tripped" : guard_failure.c_str());
        const auto& bt = copy.pairs.build_times;
        const double bt_all = bt.keep + bt.grids + bt.search + bt.history + bt.transpose;
        if (list_builds == 0)
          std::printf("  list build: none in the timed steps\n");
        else
          std::printf(
              "  list build: %.2f ms each (keep history %.0f%%, grids %.0f%%, search %.0f%%, "
              "carry history %.0f%%, transpose+copy %.0f%%); scratch beyond the lent shares "
              "%.0f B per particle\n",
              1e3 * bt_all / list_builds, 100 * bt.keep / bt_all, 100 * bt.grids / bt_all,
              100 * bt.search / bt_all, 100 * bt.history / bt_all, 100 * bt.transpose / bt_all,
              double(copy.pairs.own_scratch_bytes()) / double(copy.particles.size()));
        std::printf(
            "  pairs listed: %zu (%.1f per particle); CPU time %.3f ms/step (all threads; "
            "%.3g particle-steps per CPU-second)\n",
            copy.pairs.num_pairs(), double(copy.pairs.num_pairs()) / copy.particles.size(),
            1e3 * cpu / steps, double(steps) * copy.particles.size() / cpu);
        size_t touching = 0;
        for (uint8_t st : copy.pairs.state) touching += (st & kTouching) != 0;
        std::printf("  pairs touching: %zu (%.0f %% of the listed)\n", touching,
                    100.0 * double(touching) / double(std::max<size_t>(1, copy.pairs.num_pairs())));
        const WallSet::Snapshot ws = copy.walls.snapshot();
        if (!ws.near.empty())
          std::printf("  wall candidates: %zu particles (%.0f %%), %.1f triangles each\n",
                      ws.near.size(), 100.0 * double(ws.near.size()) / copy.particles.size(),
                      double(ws.cand.size()) / double(ws.near.size()));
        std::printf(
            "  one System after the run: %.0f bytes per particle; its heap peaked at %.0f bytes "
            "per particle in the timed steps (list builds and every transient included), %.0f "
            "from its copy on; %llu allocations in the timed steps\n",
            g_last_bytes.total() / double(copy.particles.size()),
            double(steady_peak) / double(copy.particles.size()),
            double(trial_peak) / double(copy.particles.size()),
            static_cast<unsigned long long>(step_allocations));
      }
  const double rss = peak_rss_bytes();
  std::printf(
      "peak memory: %.1f MiB = %.0f bytes per particle (process total, incl. the copies above)\n",
      rss / 1048576, rss / s.particles.size());
  const SystemBytes mb = g_last_bytes;
  std::printf(
      "one System (the last setting): %.0f bytes per particle (particles %.0f, pair list + "
      "history %.0f, pair scratch %.0f, wall candidates %.0f, wall history %.0f, integrator "
      "scratch %.0f)\n",
      mb.total() / double(s.particles.size()), mb.particles / double(s.particles.size()),
      mb.pairs / double(s.particles.size()), mb.pair_scratch / double(s.particles.size()),
      mb.walls / double(s.particles.size()), mb.wall_history / double(s.particles.size()),
      mb.partner_data / double(s.particles.size()));
}

// One number of a command-line option, or an error naming the option and the text.
template <class T, class Convert>
static T parse_number(const std::string& option, const std::string& text, Convert convert) {
  size_t used = 0;
  try {
    const T v = convert(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  throw std::runtime_error(option + ": '" + text + "' is not a number");
}
static double parse_double(const std::string& option, const std::string& text) {
  return parse_number<double>(option, text,
                              [](const std::string& t, size_t* u) { return std::stod(t, u); });
}
// A time step or a length (s, m): finite and > 0.
static double parse_positive(const std::string& option, const std::string& text) {
  const double v = parse_double(option, text);
  if (!(v > 0 && std::isfinite(v)))
    throw std::runtime_error(option + ": " + text + " is not a positive number");
  return v;
}
static long long parse_integer(const std::string& option, const std::string& text) {
  return parse_number<long long>(option, text,
                                 [](const std::string& t, size_t* u) { return std::stoll(t, u); });
}
// A comma-separated list of numbers (--measure-dt, --measure-skin, --threads).
template <class Parse>
static auto parse_list(const std::string& option, const std::string& text, Parse parse) {
  std::vector<decltype(parse(option, text))> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(parse(option, item));
  return out;
}

int main(int argc, char** argv) {
  std::string file;
  std::vector<std::string> overrides;
  uint64_t steps = 1000;
  std::vector<int> threads{1, 2};
  try {
    for (int k = 1; k < argc; ++k) {
      const std::string a = argv[k];
      if (a == "--steps" && k + 1 < argc) {
        const long long v = parse_integer(a, argv[++k]);
        if (v < 1) throw std::runtime_error("--steps: " + std::to_string(v) + " is not >= 1");
        steps = uint64_t(v);
      } else if (a == "--state" && k + 1 < argc)
        g_state = argv[++k];
      else if (a == "--bed" && k + 1 < argc) {
        g_bed = argv[++k];
        overrides.push_back("--particles.bed=" + g_bed);
        overrides.push_back("--particles.settle_time=0");
      } else if (a == "--repeat" && k + 1 < argc)
        g_repeat = int(std::max(1LL, parse_integer(a, argv[++k])));
      else if (a == "--measure-skin" && k + 1 < argc)
        g_measure_skin = parse_list(a, argv[++k], parse_positive);
      else if (a == "--measure-dt" && k + 1 < argc)
        g_measure_dt = parse_list(a, argv[++k], parse_positive);
      else if (a == "--threads" && k + 1 < argc) {
        threads.clear();
        for (long long t : parse_list(a, argv[++k], parse_integer)) {
          if (t < 1) throw std::runtime_error("--threads: " + std::to_string(t) + " is not >= 1");
          threads.push_back(int(t));
        }
      } else if (a.rfind("--", 0) == 0)
        overrides.push_back(a);
      else
        file = a;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  try {
    if (!g_bed.empty() && !g_state.empty())
      throw std::runtime_error("--bed and --state exclude each other (--bed " + g_bed +
                               ", --state " + g_state + ")");
    const Scene sc = load_scene(file, overrides);
    BuiltScene b = build_scene(sc, true);
    with_scene_stepper(sc, b, [&](auto& st) { measure(sc, b, st, steps, threads); });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
