// `pelletizer sweep`: one charge under several operating conditions. Settles the scene's charge
// once (without water), runs every combination of the --vary values from that bed, and compares
// the runs (pelletizer-viz compare's tables and plots). Layout of --out DIR:
//   bed/          the settled charge (a run of the scene with run.duration = 0, dry)
//   <run>/        one run per combination, named by its settings (scene/sweep_plan.hpp)
//   sweep.csv     one row per run: its settings, status and wall time (rewritten after each)
//   compare/      compare.md, compare.html, compare.csv and plots of the completed runs
//   snapshots/    the last frame of each run that completed or a guard stopped (480 x 480,
//                 from the pan's axis)
//   sweep.html    a card per run: its snapshot, settings, status and wall time
// Exit codes as `pelletizer run`: 0 done, 2 bad input (before any run, where it can be told),
// 3 a guard stopped a run (the others still ran), 130 interrupted (continue with --resume).
#pragma once

namespace pellet {

// argv[0] is "sweep".
int sweep_main(int argc, char** argv);

}  // namespace pellet
