// `pelletizer accuracy`: the error-against-run-time report (issue 7). Runs a scene (default
// cases/quick.cfg, shortened to 0.1 s of settling + 0.2 s of spinning) over a ladder of settings
// and writes DIR/accuracy.csv, DIR/*.png (error against wall-clock time or cost per call, log
// axes, one curve per knob) and DIR/accuracy.md (table, observed convergence order,
// recommended steps per contact).
//
// Knobs:
//  - time step: dt = t_c / {5, 10, 14, 20, 40, 80}, the finest the reference; errors of the bed's
//    centre of mass (m), the mean over the coarse particles of their maximum height during the
//    spin (m) and the total energy (J) at the end, and of the cell-speed field (model.md sec. 6,
//    scene/cell_speed.hpp: mean speed per 2 cm pan-plane cell over the spin, relative L2 over
//    the cells occupied in both runs); the chaos floor is the same errors between two runs at
//    the default dt that differ only in round-off (particle reordering on/off); the same ladder
//    with the dashpots uncapped (run.dashpot_cap = false), side by side;
//  - analytic join: head-on restitution of two of the scene's smallest spheres with the scene's
//    normal law (clamped or not, its damping rule) against that law's exact restitution, for
//    e = 0.1, 0.5 and the scene's e, against dt;
//  - liquid-bridge closure: force error relative to the contact force of the table (n = 8, 16,
//    32, 96 nodes per axis), gorge and Willett against the direct toroidal solve, and of every
//    closure against the exact Young-Laplace bridge, against the cost per call (ns);
//  - mesh: coarse against fine pan STL at the default dt.
#pragma once
#include <string>
#include <vector>

namespace pellet {

struct AccuracyOptions {
  std::string scene_file;  // "" = cases/quick.cfg (found from cwd or the binary)
  std::string out_dir = "out/accuracy";
  std::vector<std::string> overrides;  // --section.key=value, applied after the shortening
  std::vector<double> steps_per_contact{5, 10, 14, 20, 40, 80};  // time-step ladder (finest = ref)
  bool mesh = true;                                              // run the coarse/fine mesh knob
  bool chaos_floor = true;  // run the round-off perturbation at the default dt
  bool bridges = true;      // liquid-bridge closure knob
  // The ladder again with the dashpots uncapped (run.dashpot_cap = false, the scheme before the
  // cap), against the same reference.
  bool old_scheme = true;
  bool quiet = false;
};

// Runs the ladder and writes the report; returns the process exit code (0 on success).
int run_accuracy(const AccuracyOptions& options);

// CLI front end: argv[0] is "accuracy".
int accuracy_main(int argc, char** argv);

}  // namespace pellet
