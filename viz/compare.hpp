// Several runs side by side, for choosing operating conditions: which scene keys differ between
// the runs (read from each RUN_DIR/scene.cfg), and the paper's measures of each run with how
// far they can be trusted. `pelletizer-viz compare` writes it as a table, CSV and plots.
#pragma once
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "viz/analysis.hpp"

namespace pellet::viz {

// The keys of a run's effective scene (RUN_DIR/scene.cfg, which `pelletizer run` writes) as
// "section.key" -> value text; empty when the run has no such file. RUN_DIR may also be the
// particles .pvd inside it.
std::map<std::string, std::string> read_scene_keys(const std::string& run_dir);

// A per-frame measure over a run's frames (NaN frames left out):
//   mean   time mean
//   spread standard deviation over the frames (n - 1 in the denominator; NaN below 2 frames).
//          The frames are correlated in time, so spread / sqrt(frames) would understate the
//          error of the mean; the spread and the drift are reported instead.
//   drift  mean of the later half of the frames minus that of the earlier half (an odd middle
//          frame in neither): a drift as large as the spread says the run has not settled
//          into a steady state and its mean depends on where the run stopped.
struct SeriesStats {
  std::size_t frames = 0;
  double mean = 0, spread = 0, drift = 0;
};
SeriesStats series_stats(const std::vector<double>& per_frame);

// Mean of values and its standard error sd / sqrt(n) (n - 1 in sd; NaN below 2 values).
struct MeanError {
  std::size_t count = 0;
  double mean = 0, error = 0;
};
MeanError mean_and_error(const std::vector<double>& values);

struct RunSummary {
  std::string dir, label;
  std::map<std::string, std::string> conditions;  // the varied keys' values in this run
  std::size_t frames = 0;
  double t_min = 0;  // s
  std::string t_min_from;
  MeanError max_height;       // of the coarse particles (m): mean over particles, standard error
  double max_height_p90 = 0;  // m
  SeriesStats s_depth, s_downslope;
  std::map<double, double> max_cell_speed;  // diameter (m) -> largest cell mean speed (m/s)
  // From the run's log.csv over the same times (frames >= t_min): liquid bridges, particle
  // contacts and translational kinetic energy (J). frames == 0 without a readable log (see
  // Comparison::notes).
  SeriesStats bridges, contacts, kinetic;
};

struct Comparison {
  // Scene keys whose values differ between the runs, sorted; the keys that only say where and
  // how a run wrote or ran (output.dir, output.progress, output.checkpoint_every, run.threads)
  // are left out.
  std::vector<std::string> varied;
  std::vector<RunSummary> runs;
  AnalysisOptions options;
  std::vector<std::string> notes;  // e.g. a run without scene.cfg
};

// The runs of a `pelletizer sweep` folder that completed: DIR/<run> for each row of
// DIR/sweep.csv whose status is "done", in the sweep's order. Throws std::runtime_error naming
// the file when it is missing or malformed.
std::vector<std::string> completed_sweep_runs(const std::string& sweep_dir);

// Analyses each run (analyze_run). labels: one per run, or empty for the run folders' names.
// Throws naming the run on unreadable input, and std::invalid_argument for fewer than two runs
// or a label count that does not match.
Comparison compare_runs(const std::vector<std::string>& run_dirs,
                        const std::vector<std::string>& labels, const AnalysisOptions& opt = {},
                        int stride = 1);

// How the comparison's plots lay the runs out: against the varied key that is numeric in every
// run and takes the most values (x_key; the first such key in c.varied on a tie; empty: against
// the run's number), with one line per combination of the other varied keys' values. A sweep of
// water content x speed thus plots each measure against one key, a line per value of the other.
struct PlotLayout {
  std::string x_key;      // empty: x is the run's number, 1, 2, ...
  std::vector<double> x;  // per run (same order as c.runs)
  struct Line {
    std::string label;         // "key = value, ..." of the other varied keys ("" if none)
    std::vector<size_t> runs;  // indices into c.runs, by increasing x
  };
  std::vector<Line> lines;  // in the order of their first run in c.runs
};
PlotLayout plot_layout(const Comparison& c);

// Writes into out_dir (created): compare.csv (one row per run), compare.md and compare.html
// (the table, what the errors mean, the runs that have not settled), and compare_height.png,
// compare_s_depth.png, compare_s_downslope.png: each measure as plot_layout lays it out. PNGs are
// skipped, with a note, without gnuplot.
void write_comparison(const Comparison& c, const std::string& out_dir);

}  // namespace pellet::viz
