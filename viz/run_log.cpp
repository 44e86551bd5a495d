#include "viz/run_log.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "viz/plot.hpp"

namespace fs = std::filesystem;

namespace pellet::viz {

std::vector<double> RunLog::column(const std::string& name) const {
  std::vector<double> v;
  for (size_t c = 0; c < columns.size(); ++c) {
    if (columns[c] != name) continue;
    for (const auto& r : rows) v.push_back(r[c]);
  }
  return v;
}

RunLog read_run_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  RunLog log;
  size_t line_no = 0, at = 0;
  while (at < text.size()) {
    const size_t end = text.find('\n', at);
    if (end == std::string::npos) break;  // an unfinished last line
    std::string line = text.substr(at, end - at);
    at = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    if (line_no == 1) {
      if (fields.empty()) throw std::runtime_error(path + ": line 1: no column names");
      log.columns = fields;
      continue;
    }
    if (fields.size() != log.columns.size())
      throw std::runtime_error(path + ": line " + std::to_string(line_no) + ": " +
                               std::to_string(fields.size()) + " fields, the header names " +
                               std::to_string(log.columns.size()));
    std::vector<double> row;
    for (size_t c = 0; c < fields.size(); ++c) {
      size_t used = 0;
      double v = 0;
      try {
        v = std::stod(fields[c], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != fields[c].size())
        throw std::runtime_error(path + ": line " + std::to_string(line_no) + ": column '" +
                                 log.columns[c] + "' is not a number: '" + fields[c] + "'");
      row.push_back(v);
    }
    log.rows.push_back(std::move(row));
  }
  if (log.columns.empty()) throw std::runtime_error(path + ": empty (no header line)");
  return log;
}

std::vector<std::string> write_log_plots(const std::string& run_dir, const std::string& out_dir,
                                         const std::string& label, double settle_time) {
  const fs::path dir =
      fs::is_directory(run_dir) ? fs::path(run_dir) : fs::path(run_dir).parent_path();
  const fs::path file = dir / "log.csv";
  if (!fs::exists(file))
    return {"no " + file.string() + ": the energy and contact plots are left out"};
  std::vector<std::string> notes;
  RunLog log;
  try {
    log = read_run_log(file.string());
  } catch (const std::exception& e) {
    return {std::string(e.what()) + ": the energy and contact plots are left out"};
  }
  const std::vector<double> t = log.column("time");
  if (t.empty()) return {file.string() + " has no rows with a time: nothing to plot"};
  auto plot = [&](const std::string& png, const std::string& title, const std::string& ylabel,
                  bool logy, const std::vector<std::pair<std::string, std::string>>& cols) {
    PlotSpec p;
    p.title = label + ": " + title;
    p.xlabel = "time (s)";
    p.ylabel = ylabel;
    p.logy = logy;
    if (std::isfinite(settle_time) && settle_time > 0) p.x_marks.push_back(settle_time);
    for (const auto& [name, legend] : cols) {
      const std::vector<double> y = log.column(name);
      if (y.empty()) continue;
      PlotSeries s{legend, {}, {}, "lines"};
      for (size_t k = 0; k < y.size(); ++k)
        if (!logy || y[k] > 0) s.x.push_back(t[k]), s.y.push_back(y[k]);
      if (!s.x.empty()) p.series.push_back(std::move(s));
    }
    if (p.series.empty()) {
      notes.push_back(file.string() + " has none of the columns of " + png);
      return;
    }
    try {
      plot_to_png(p, (fs::path(out_dir) / png).string());
    } catch (const std::exception& e) {
      notes.push_back(e.what());
    }
  };
  const std::string mark =
      std::isfinite(settle_time) && settle_time > 0 ? " (dashed: the pan starts to spin)" : "";
  plot("log_energy.png", "energy of the charge" + mark, "energy (J)", true,
       {{"kinetic", "translational kinetic"},
        {"rotational", "rotational kinetic"},
        {"elastic", "elastic (contact springs)"}});
  plot("log_contacts.png", "contacts and liquid bridges" + mark, "count", false,
       {{"contacts", "particle contacts"},
        {"bridges", "liquid bridges"},
        {"wall_contacts", "wall contacts"}});
  return notes;
}

}  // namespace pellet::viz
