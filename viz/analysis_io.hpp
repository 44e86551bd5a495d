// Runs the analysis of analysis.hpp over a run directory and writes its results: CSV tables,
// gnuplot PNGs, and the two-run (wet vs dry) Markdown/HTML report.
#pragma once
#include <string>

#include "viz/analysis.hpp"

namespace pellet::viz {

// Streams the frames of `run_dir` (or a particles .pvd) through a RunAnalyzer; every `stride`-th
// frame is used. Throws naming the file on missing/invalid input.
RunAnalysis analyze_run(const std::string& run_dir, const AnalysisOptions& opt = {},
                        int stride = 1);

// particles.settle_time of the run's effective scene (RUN_DIR/scene.cfg, written by
// `pelletizer run`), or NaN when there is no such file or key.
double settle_time_of(const std::string& run_dir);

// The maximum heights of the coarse particles of a run (analysis.hpp for the definition), for
// comparing wet and dry runs: e.g. max_heights_of_run(dir).all.mean.
MaxHeightResult max_heights_of_run(const std::string& run_dir, const AnalysisOptions& opt = {},
                                   int stride = 1);

// Writes into out_dir (created):
//   trajectories.csv, trajectories.png       coarse particles in the pan plane (tilted frame)
//   max_heights.csv, max_height_stats.csv    per particle, and mean/min/max/percentiles
//   velocity_class<K>.csv / .png             normalised mean speed per 2 cm cell, per size class
//   segregation.csv, segregation_depth.png, segregation_downslope.png
//   summary.md                               the headline numbers
// `label` titles the plots. PNGs are skipped (with a note in summary.md) when gnuplot is missing.
void write_analysis(const RunAnalysis& a, const std::string& out_dir, const std::string& label);

// Analyses both runs, writes their outputs under out_dir/run_a and out_dir/run_b, and
// out_dir/report.md + report.html showing the three measures side by side.
void write_report(const std::string& run_a, const std::string& run_b, const std::string& out_dir,
                  const std::string& label_a, const std::string& label_b,
                  const AnalysisOptions& opt = {}, int stride = 1);

}  // namespace pellet::viz
