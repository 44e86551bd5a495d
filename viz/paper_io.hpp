// `pelletizer-viz paper`: a dry and a wet run of the paper's scene set side by side, each measure
// with its error, against the chaos floor of twin runs and revolution by revolution (cases/paper).
// Reads every frame of each run once; writes CSV, PNG and summary.md (viz/README.md, "paper").
#pragma once
#include <limits>
#include <string>

#include "viz/analysis.hpp"
#include "viz/paper.hpp"

namespace pellet::viz {

struct PaperOptions {
  AnalysisOptions analysis;  // t_min NaN: each run's particles.settle_time
  AdhesionOptions adhesion;
  // s: one revolution; NaN = 60 / pan.rpm of the dry run's scene.cfg.
  double revolution = std::numeric_limits<double>::quiet_NaN();
  double pass_rise = 1.0;  // particle diameters a peak or trough must stand out by (paper.hpp)
  int snapshots = 4;       // frames of the last revolution rendered, wet and dry (0 = none)
  int image_size = 600;    // pixels, each snapshot
};

struct PaperRuns {
  std::string dry, wet;            // run folders (required)
  std::string dry_twin, wet_twin;  // the same runs perturbed (optional: no chaos floor without)
};

// Writes into out_dir: summary.md, measures.csv, passes_<run>.csv, pass_heights.png,
// adhesion.csv, adhesion.png, velocity_diff_class<K>.csv/.png, dry/ and wet/ (the analysis of
// the revolutions after the first: trajectories, maps, segregation), snapshots.png. Returns the
// path of summary.md. Throws naming the file on missing or invalid input.
std::string write_paper_comparison(const PaperRuns& runs, const std::string& out_dir,
                                   const PaperOptions& opt = {});

}  // namespace pellet::viz
