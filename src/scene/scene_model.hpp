// A built scene's contact model, ready to step: with_scene_stepper is the one place that picks the
// Stepper for a scene and sets up what its model needs, so the run, the accuracy report, the
// benchmarks and the tests never wire a model themselves.
//  - dry: Stepper<NoCohesion> (no bridge code is instantiated);
//  - rolling friction (contact.rolling_friction or pan.rolling_friction > 0): EpsdRolling, else
//    NoRolling (no rolling code, no rolling history);
//  - wet: the liquid bridges as a table (BridgeCohesion) or, with liquid.table = false, the direct
//    law (BridgeCohesionDirect); the neighbour list and the wall candidates first get the
//    bridges' reach (their rupture gaps per type pair), so a stretched bridge stays listed until
//    it breaks.
#pragma once
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "core/bridge_cohesion.hpp"
#include "core/rolling_resistance.hpp"
#include "core/stepper.hpp"
#include "scene/scene.hpp"
#include "scene/scene_build.hpp"

namespace pellet {

// The six Steppers a scene can run are compiled once, in scene_model.cpp; a file that steps a
// scene through with_scene_stepper compiles only its own code.
extern template class Stepper<NoCohesion, NoRolling>;
extern template class Stepper<NoCohesion, EpsdRolling>;
extern template class Stepper<BridgeCohesion, NoRolling>;
extern template class Stepper<BridgeCohesion, EpsdRolling>;
extern template class Stepper<BridgeCohesionDirect, NoRolling>;
extern template class Stepper<BridgeCohesionDirect, EpsdRolling>;

// The liquid-bridge setup of a wet scene (closure parameters, per-class radius and liquid).
BridgeSetup bridge_setup(const Scene& scene, const BuiltScene& built);

// What setting up the model found: its warnings (bridges beyond their closures' validity) and,
// for a wet scene, a line on the bridges (closure, largest rupture gaps, table error).
struct SceneModelReport {
  std::vector<std::string> warnings;
  std::string bridges;
};

template <class Rolling, class Run>
decltype(auto) with_scene_cohesion(const Scene& sc, BuiltScene& b, Rolling rolling, Run&& run,
                                   SceneModelReport* report) {
  if (!sc.liquid.wet()) {
    Stepper<NoCohesion, Rolling> st({}, std::move(rolling));
    return run(st);
  }
  BridgeCohesion coh(bridge_setup(sc, b));
  System& s = b.system;
  s.pairs.configure(s.pairs.skin(), coh.pair_reach_table(), coh.n_types());
  s.walls.configure(s.walls.skin(), coh.wall_reach_table());
  if (report) {
    report->warnings = coh.warnings();
    char line[200];
    std::snprintf(line, sizeof line,
                  "liquid bridges: %s closure, largest rupture gap %.3e m (pairs), %.3e m (wall); "
                  "table error %.2e",
                  sc.liquid.closure.c_str(), coh.pair_reach(), coh.wall_reach(), coh.table_error());
    report->bridges = line;
  }
  if (sc.liquid.table) {
    Stepper<BridgeCohesion, Rolling> st(std::move(coh), std::move(rolling));
    return run(st);
  }
  Stepper<BridgeCohesionDirect, Rolling> st(BridgeCohesionDirect(bridge_setup(sc, b)),
                                            std::move(rolling));
  return run(st);
}

// Calls run(stepper) with the scene's Stepper, its reach set in b.system; returns what run
// returns.
template <class Run>
decltype(auto) with_scene_stepper(const Scene& sc, BuiltScene& b, Run&& run,
                                  SceneModelReport* report = nullptr) {
  if (scene_has_rolling(sc))
    return with_scene_cohesion(sc, b, scene_rolling(sc, b), std::forward<Run>(run), report);
  return with_scene_cohesion(sc, b, NoRolling{}, std::forward<Run>(run), report);
}

}  // namespace pellet
