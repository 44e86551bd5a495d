// The per-frame log a run writes (RUN_DIR/log.csv: time, energies, contact counts; see
// src/scene/run.cpp) read back, and plotted over time for `pelletizer-viz analyze`: whether the
// charge has settled, and how the contacts and bridges develop.
#pragma once
#include <string>
#include <vector>

namespace pellet::viz {

struct RunLog {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  // one per logged frame, columns.size() values each
  // The values of one column, or empty when the log has no such column.
  std::vector<double> column(const std::string& name) const;
};

// Reads a log.csv. A last line without its newline (a run killed while writing it) is left out.
// Throws std::runtime_error naming the file and line for a missing file, an empty header, a
// line with another number of fields or a field that is not a number.
RunLog read_run_log(const std::string& path);

// Writes into out_dir log_energy.png (kinetic, rotational and elastic energy against time, log
// scale) and log_contacts.png (particle contacts, liquid bridges, wall contacts) from
// RUN_DIR/log.csv, with the end of the settling (settle_time, s; NaN: none) marked. Returns
// why a plot was not drawn (no log, a broken log, no gnuplot), empty when both were.
std::vector<std::string> write_log_plots(const std::string& run_dir, const std::string& out_dir,
                                         const std::string& label, double settle_time);

}  // namespace pellet::viz
