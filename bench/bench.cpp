// pellet_bench: particle-steps per second of a pan scene, after settling.
//   pellet_bench SCENE.cfg [--section.key=value ...] [--steps N] [--threads 1,2] [--measure-dt DT]
// Builds the scene, settles the charge (particles.settle_time, pan at rest), spins the pan for
// run.duration (a warm-up), then times --steps steps for each thread count and prints
// particle-steps/s, ms/step, the stage breakdown and peak memory per particle.
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/bridge_cohesion.hpp"
#include "core/stepper.hpp"
#include "scene/run.hpp"
#include "scene/scene_build.hpp"
#include "scene/scene_config.hpp"

using namespace pellet;

static double peak_rss_bytes() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) * 1024;
  return 0;
}

static std::vector<double>
    g_measure_dt;  // --measure-dt: time steps of the timed part (empty = the scene's)

template <class C>
static void measure(const Scene& sc, BuiltScene& b, Stepper<C>& st, uint64_t steps,
                    const std::vector<int>& threads) {
  System& s = b.system;
  const uint64_t settle = uint64_t(std::llround(b.settle_end / s.dt));
  const uint64_t warm = uint64_t(std::llround(sc.run.duration / s.dt));
  omp_set_num_threads(threads.back());
  const auto t0 = std::chrono::steady_clock::now();
  st.run(s, settle);
  set_pan_motion(b, true);
  st.run(s, warm);
  const double prep = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("scene: %zu particles, dt = %.3g s, settled %.3g s + spun %.3g s in %.1f s wall\n",
              s.particles.size(), s.dt, b.settle_end, sc.run.duration, prep);
  std::vector<double> dts = g_measure_dt;
  if (dts.empty()) dts.push_back(s.dt);
  for (double dt : dts)
    for (int nt : threads) {
      s.dt = dt;
      omp_set_num_threads(nt);
      System copy = s;  // same state for every thread count
      copy.times = StageTimes{};
      const size_t builds0 = copy.pairs.builds(), wb0 = copy.walls.builds();
      const auto a = std::chrono::steady_clock::now();
      st.run(copy, steps);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
      const StageTimes& t = copy.times;
      const double pss = double(steps) * copy.particles.size() / wall;
      std::printf(
          "dt = %.3g s, threads %d: %.3g particle-steps/s, %.3f ms/step; pair list rebuilt every "
          "%.0f steps, wall list every %.0f\n",
          copy.dt, nt, pss, 1e3 * wall / steps,
          double(steps) / std::max<size_t>(1, copy.pairs.builds() - builds0),
          double(steps) / std::max<size_t>(1, copy.walls.builds() - wb0));
      std::printf(
          "  stages: predict %.1f%%  neighbours %.1f%%  pair forces %.1f%%  wall forces %.1f%%  "
          "correct %.1f%%\n",
          100 * t.predict / t.total(), 100 * t.neighbors / t.total(),
          100 * t.pair_forces / t.total(), 100 * t.wall_forces / t.total(),
          100 * t.correct / t.total());
      std::printf("  pairs listed: %zu (%.1f per particle)\n", copy.pairs.num_pairs(),
                  double(copy.pairs.num_pairs()) / copy.particles.size());
    }
  const double rss = peak_rss_bytes();
  std::printf(
      "peak memory: %.1f MiB = %.0f bytes per particle (process total, incl. the copies above)\n",
      rss / 1048576, rss / s.particles.size());
}

int main(int argc, char** argv) {
  std::string file;
  std::vector<std::string> overrides;
  uint64_t steps = 1000;
  std::vector<int> threads{1, 2};
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--steps" && k + 1 < argc)
      steps = std::stoull(argv[++k]);
    else if (a == "--measure-dt" && k + 1 < argc) {
      std::stringstream ss(argv[++k]);
      std::string item;
      while (std::getline(ss, item, ',')) g_measure_dt.push_back(std::stod(item));
    } else if (a == "--threads" && k + 1 < argc) {
      threads.clear();
      std::stringstream ss(argv[++k]);
      std::string item;
      while (std::getline(ss, item, ',')) threads.push_back(std::stoi(item));
    } else if (a.rfind("--", 0) == 0)
      overrides.push_back(a);
    else
      file = a;
  }
  try {
    const Scene sc = load_scene(file, overrides);
    BuiltScene b = build_scene(sc, true);
    if (sc.liquid.wet()) {
      BridgeCohesion coh(bridge_setup(sc, b));
      b.system.pairs.configure(b.system.pairs.skin(), coh.pair_reach_table(), coh.n_types());
      b.system.walls.configure(b.system.walls.skin(), coh.wall_reach_table());
      if (sc.liquid.table) {
        Stepper<BridgeCohesion> st(std::move(coh));
        measure(sc, b, st, steps, threads);
      } else {
        Stepper<BridgeCohesionDirect> st(BridgeCohesionDirect(bridge_setup(sc, b)));
        measure(sc, b, st, steps, threads);
      }
    } else {
      Stepper<NoCohesion> st;
      measure(sc, b, st, steps, threads);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
