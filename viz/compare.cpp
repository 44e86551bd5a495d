#include "viz/compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

#include "src/scene/scene_text.hpp"  // the scene-file reader the simulator uses
#include "viz/analysis_io.hpp"
#include "viz/plot.hpp"
#include "viz/run_log.hpp"
#include "viz/text_out.hpp"

namespace fs = std::filesystem;

namespace pellet::viz {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Keys that say where and how a run wrote its output or how many threads it used: they differ
// between runs without changing what is simulated (the results do not depend on the threads).
bool is_bookkeeping(const std::string& key) {
  return key == "output.dir" || key == "output.progress" || key == "output.checkpoint_every" ||
         key == "run.threads";
}

bool parse_number(const std::string& s, double& v) {
  try {
    size_t used = 0;
    v = std::stod(s, &used);
    return used == s.size() && std::isfinite(v);
  } catch (const std::exception&) {
    return false;
  }
}

double mean_of(const std::vector<double>& v, size_t a, size_t b) {
  double s = 0;
  for (size_t k = a; k < b; ++k) s += v[k];
  return b > a ? s / double(b - a) : kNaN;
}

double sd_of(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  const double m = mean_of(v, 0, v.size());
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size() - 1));
}

std::vector<double> finite(const std::vector<double>& v) {
  std::vector<double> out;
  for (double x : v)
    if (std::isfinite(x)) out.push_back(x);
  return out;
}

// A log measure's value, "nan" when the run had no log rows.
std::string log_num(const SeriesStats& st, double v) { return st.frames ? num(v) : "nan"; }

}  // namespace

std::map<std::string, std::string> read_scene_keys(const std::string& run_dir) {
  const fs::path dir =
      fs::is_directory(run_dir) ? fs::path(run_dir) : fs::path(run_dir).parent_path();
  std::ifstream in(dir / "scene.cfg");
  std::stringstream text;
  text << in.rdbuf();
  const std::map<std::string, std::string> keys = scene_text_values(text.str());
  return keys;
}

SeriesStats series_stats(const std::vector<double>& per_frame) {
  const std::vector<double> v = finite(per_frame);
  SeriesStats s;
  s.frames = v.size();
  s.mean = mean_of(v, 0, v.size());
  s.spread = sd_of(v);
  const size_t half = v.size() / 2;
  s.drift = half > 0 ? mean_of(v, v.size() - half, v.size()) - mean_of(v, 0, half) : kNaN;
  return s;
}

MeanError mean_and_error(const std::vector<double>& values) {
  const SeriesStats s = series_stats(values);  // the spread is the standard deviation
  MeanError m;
  m.count = s.frames;
  m.mean = s.mean;
  m.error = s.frames >= 2 ? s.spread / std::sqrt(double(s.frames)) : kNaN;
  return m;
}

Comparison compare_runs(const std::vector<std::string>& run_dirs,
                        const std::vector<std::string>& labels, const AnalysisOptions& opt,
                        int stride) {
  if (run_dirs.size() < 2)
    throw std::invalid_argument("compare needs two runs or more, got " +
                                std::to_string(run_dirs.size()));
  if (!labels.empty() && labels.size() != run_dirs.size())
    throw std::invalid_argument(std::to_string(labels.size()) + " labels for " +
                                std::to_string(run_dirs.size()) + " runs");
  Comparison c;
  c.options = opt;
  std::vector<std::map<std::string, std::string>> keys;
  std::set<std::string> all;
  for (const std::string& d : run_dirs) {
    keys.push_back(read_scene_keys(d));
    if (keys.back().empty()) c.notes.push_back(d + " has no scene.cfg: its conditions are unknown");
    for (const auto& kv : keys.back()) all.insert(kv.first);
  }
  for (const std::string& k : all) {
    if (is_bookkeeping(k)) continue;
    std::set<std::string> values;
    for (const auto& m : keys) {
      if (m.empty()) continue;  // unknown, not different
      const auto it = m.find(k);
      values.insert(it == m.end() ? std::string("(unset)") : it->second);
    }
    if (values.size() > 1) c.varied.push_back(k);
  }
  for (size_t r = 0; r < run_dirs.size(); ++r) {
    const RunAnalysis a = analyze_run(run_dirs[r], opt, stride);
    RunSummary s;
    s.dir = run_dirs[r];
    s.label = labels.empty() ? fs::absolute(run_dirs[r]).lexically_normal().filename().string()
                             : labels[r];
    for (const std::string& k : c.varied) {
      const auto it = keys[r].find(k);
      s.conditions[k] = keys[r].empty() ? "?" : it == keys[r].end() ? "(unset)" : it->second;
    }
    s.frames = a.frames_used;
    s.t_min = a.t_min;
    s.t_min_from = a.t_min_from;
    std::vector<double> h;
    for (const auto& p : a.heights.particles) h.push_back(p.max_height);
    s.max_height = mean_and_error(h);
    s.max_height_p90 = a.heights.all.p90;
    std::vector<double> depth, down;
    for (const auto& f : a.segregation) {
      depth.push_back(f.index_depth);
      down.push_back(f.index_downslope);
    }
    s.s_depth = series_stats(depth);
    s.s_downslope = series_stats(down);
    // The log's rows over the analysed times.
    const fs::path dir =
        fs::is_directory(run_dirs[r]) ? fs::path(run_dirs[r]) : fs::path(run_dirs[r]).parent_path();
    if (fs::exists(dir / "log.csv")) {
      try {
        const RunLog log = read_run_log((dir / "log.csv").string());
        const std::vector<double> t = log.column("time");
        auto later = [&](const std::string& name) {
          const std::vector<double> v = log.column(name);
          std::vector<double> out;
          for (size_t k = 0; k < v.size() && k < t.size(); ++k)
            if (t[k] >= a.t_min) out.push_back(v[k]);
          return out;
        };
        s.bridges = series_stats(later("bridges"));
        s.contacts = series_stats(later("contacts"));
        s.kinetic = series_stats(later("kinetic"));
      } catch (const std::exception& e) {
        c.notes.push_back(std::string(e.what()) + ": the log's measures of " + s.label +
                          " are left out");
      }
    } else {
      c.notes.push_back(s.label + " has no log.csv: its bridges, contacts and energy are left out");
    }
    // By diameter to 0.1 um: a class's mean diameter may differ in its last bit between runs.
    for (const auto& m : a.velocity)
      s.max_cell_speed[std::round(m.diameter * 1e7) / 1e7] = m.max_mean_speed;
    c.runs.push_back(std::move(s));
  }
  return c;
}

namespace {
// The fields of one CSV line: quoted fields may hold commas and doubled quotes.
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> f(1);
  bool quoted = false;
  for (size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted && c == '"' && k + 1 < line.size() && line[k + 1] == '"')
      f.back() += '"', ++k;
    else if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted)
      f.emplace_back();
    else if (c != '\r')
      f.back() += c;
  }
  return f;
}
}  // namespace

std::vector<std::string> completed_sweep_runs(const std::string& sweep_dir) {
  const fs::path index = fs::path(sweep_dir) / "sweep.csv";
  std::ifstream in(index);
  if (!in) throw std::runtime_error(index.string() + ": no sweep index (not a sweep folder?)");
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> head = csv_fields(line);
  if (head.size() < 3 || head.front() != "run" || head[head.size() - 2] != "status")
    throw std::runtime_error(index.string() + ": header is not run,...,status,wall_s");
  std::vector<std::string> runs;
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    const std::vector<std::string> f = csv_fields(line);
    if (f.size() != head.size())
      throw std::runtime_error(index.string() + ":" + std::to_string(row) + ": " +
                               std::to_string(f.size()) + " fields, the header has " +
                               std::to_string(head.size()));
    if (f[f.size() - 2] == "done") runs.push_back((fs::path(sweep_dir) / f[0]).string());
  }
  return runs;
}

PlotLayout plot_layout(const Comparison& c) {
  const size_t n = c.runs.size();
  PlotLayout l;
  l.x.resize(n);
  std::iota(l.x.begin(), l.x.end(), 1.0);
  size_t most = 0;
  for (const std::string& k : c.varied) {
    std::vector<double> v(n);
    bool numeric = true;
    for (size_t r = 0; r < n && numeric; ++r) {
      const auto it = c.runs[r].conditions.find(k);
      numeric = it != c.runs[r].conditions.end() && parse_number(it->second, v[r]);
    }
    const size_t distinct = std::set<double>(v.begin(), v.end()).size();
    if (numeric && distinct > most) l.x_key = k, l.x = v, most = distinct;
  }
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return l.x[a] < l.x[b]; });
  std::vector<std::string> label_of(n);
  for (size_t r = 0; r < n; ++r)
    if (!l.x_key.empty())
      for (const std::string& k : c.varied) {
        if (k == l.x_key) continue;
        const auto it = c.runs[r].conditions.find(k);
        label_of[r] += (label_of[r].empty() ? "" : ", ") + k + " = " +
                       (it == c.runs[r].conditions.end() ? std::string("?") : it->second);
      }
  for (size_t r = 0; r < n; ++r) {  // lines in the order of their first run
    const bool seen =
        std::any_of(l.lines.begin(), l.lines.end(),
                    [&](const PlotLayout::Line& line) { return line.label == label_of[r]; });
    if (!seen) l.lines.push_back({label_of[r], {}});
  }
  for (size_t r : order)
    for (PlotLayout::Line& line : l.lines)
      if (line.label == label_of[r]) line.runs.push_back(r);
  return l;
}

void write_comparison(const Comparison& c, const std::string& out_dir) {
  const fs::path out(out_dir);
  fs::create_directories(out);
  const size_t n = c.runs.size();
  const PlotLayout layout = plot_layout(c);
  const bool numeric = !layout.x_key.empty();

  std::set<double> diameters;
  for (const auto& r : c.runs)
    for (const auto& kv : r.max_cell_speed) diameters.insert(kv.first);

  {
    auto o = open_out(out / "compare.csv");
    o << "run,label,dir";
    for (const auto& k : c.varied) o << "," << csv_field(k);
    o << ",frames,t_min_s,coarse_particles,max_height_mean_m,max_height_error_m,max_height_p90_m,"
         "S_depth_mean,S_depth_spread,S_depth_drift,S_downslope_mean_m,S_downslope_spread_m,"
         "S_downslope_drift_m,bridges_mean,bridges_spread,contacts_mean,contacts_spread,"
         "kinetic_mean_J,kinetic_spread_J";
    for (double d : diameters) o << ",max_cell_speed_" << num(d * 1e3) << "mm_m_s";
    o << "\n";
    for (size_t r = 0; r < n; ++r) {
      const RunSummary& s = c.runs[r];
      o << r + 1 << "," << csv_field(s.label) << "," << csv_field(s.dir);
      for (const auto& k : c.varied) o << "," << csv_field(s.conditions.at(k));
      o << "," << s.frames << "," << num(s.t_min) << "," << s.max_height.count << ","
        << num(s.max_height.mean) << "," << num(s.max_height.error) << "," << num(s.max_height_p90)
        << "," << num(s.s_depth.mean) << "," << num(s.s_depth.spread) << "," << num(s.s_depth.drift)
        << "," << num(s.s_downslope.mean) << "," << num(s.s_downslope.spread) << ","
        << num(s.s_downslope.drift) << "," << log_num(s.bridges, s.bridges.mean) << ","
        << log_num(s.bridges, s.bridges.spread) << "," << log_num(s.contacts, s.contacts.mean)
        << "," << log_num(s.contacts, s.contacts.spread) << ","
        << log_num(s.kinetic, s.kinetic.mean) << "," << log_num(s.kinetic, s.kinetic.spread);
      for (double d : diameters) {
        const auto it = s.max_cell_speed.find(d);
        o << "," << num(it == s.max_cell_speed.end() ? kNaN : it->second);
      }
      o << "\n";
    }
  }

  // Plots: each measure against x, with its error bar.
  std::vector<std::string> notes = c.notes;
  struct Figure {
    std::string file, title, ylabel;
    std::vector<double> y, e;  // per run
  };
  std::vector<Figure> figs = {
      {"compare_height.png",
       "Coarse particles' highest point: mean over particles +- standard error",
       "max height above the pan-bottom centre (mm)",
       {},
       {}},
      {"compare_s_depth.png",
       "Segregation by depth S_depth: time mean +- spread over frames (> 0: coarse on top)",
       "S_depth",
       {},
       {}},
      {"compare_s_downslope.png",
       "Down-slope separation S_downslope: time mean +- spread (> 0: coarse lower)",
       "S_downslope (mm)",
       {},
       {}}};
  for (const RunSummary& s : c.runs) {
    figs[0].y.push_back(1e3 * s.max_height.mean), figs[0].e.push_back(1e3 * s.max_height.error);
    figs[1].y.push_back(s.s_depth.mean), figs[1].e.push_back(s.s_depth.spread);
    figs[2].y.push_back(1e3 * s.s_downslope.mean), figs[2].e.push_back(1e3 * s.s_downslope.spread);
  }
  const std::string xlabel = numeric ? layout.x_key : "run";
  std::vector<std::string> drawn;
  for (const Figure& f : figs) {
    PlotSpec p;
    p.title = f.title;
    p.xlabel = xlabel;
    p.ylabel = f.ylabel;
    for (const PlotLayout::Line& line : layout.lines) {
      PlotSeries ser{line.label, {}, {}, numeric ? "yerrorlines pt 7" : "yerrorbars pt 7"};
      for (size_t r : line.runs) {
        ser.x.push_back(layout.x[r]);
        ser.y.push_back(f.y[r]);
        ser.yerr.push_back(f.e[r]);
        if (!numeric) p.xtic_labels.push_back({layout.x[r], c.runs[r].label});
      }
      p.series.push_back(ser);
    }
    try {
      plot_to_png(p, (out / f.file).string());
      drawn.push_back(f.file);
    } catch (const std::exception& e) {
      notes.push_back(e.what());
    }
  }

  // Runs whose measures still drift: their means depend on where the run stopped.
  std::vector<std::string> unsteady;
  for (const RunSummary& s : c.runs) {
    struct Measure {
      const char* name;
      const SeriesStats* st;
      double scale;
      const char* unit;
    };
    for (const auto& [name, st, scale, unit] : {Measure{"S_depth", &s.s_depth, 1.0, ""},
                                                Measure{"S_downslope", &s.s_downslope, 1e3, " mm"}})
      if (std::fabs(st->drift) > st->spread)
        unsteady.push_back(
            s.label + ": " + name + " changed by " + rounded_like(st->drift, st->spread, scale) +
            unit + " from the first to the second half of its " + std::to_string(st->frames) +
            " frames (spread " + rounded_like(st->spread, st->spread, scale) + unit + ")");
  }

  struct Column {
    std::string head;
    std::vector<std::string> cells;
  };
  std::vector<Column> cols;
  cols.push_back({"run", {}});
  for (const auto& k : c.varied) cols.push_back({k, {}});
  for (const char* h :
       {"frames (from t, s)", "coarse max height, mean ± s.e. (mm)", "coarse max height, p90 (mm)",
        "S_depth, mean ± spread (drift)", "S_downslope, mean ± spread (drift) (mm)",
        "liquid bridges, mean ± spread", "kinetic energy, mean ± spread (mJ)"})
    cols.push_back({h, {}});
  for (size_t r = 0; r < n; ++r) {
    const RunSummary& s = c.runs[r];
    size_t k = 0;
    cols[k++].cells.push_back(std::to_string(r + 1) + " " + s.label);
    for (const auto& key : c.varied) {
      const std::string& v = s.conditions.at(key);
      cols[k++].cells.push_back(v.empty() ? "(none)" : v);
    }
    cols[k++].cells.push_back(std::to_string(s.frames) + " (" + num(s.t_min) + ")");
    cols[k++].cells.push_back(with_error(s.max_height.mean, s.max_height.error, 1e3));
    cols[k++].cells.push_back(rounded_like(s.max_height_p90, s.max_height.error, 1e3));
    cols[k++].cells.push_back(with_error(s.s_depth.mean, s.s_depth.spread, 1) + " (" +
                              rounded_like(s.s_depth.drift, s.s_depth.spread, 1) + ")");
    cols[k++].cells.push_back(with_error(s.s_downslope.mean, s.s_downslope.spread, 1e3) + " (" +
                              rounded_like(s.s_downslope.drift, s.s_downslope.spread, 1e3) + ")");
    cols[k++].cells.push_back(s.bridges.frames ? with_error(s.bridges.mean, s.bridges.spread, 1)
                                               : std::string("(no log)"));
    cols[k++].cells.push_back(s.kinetic.frames ? with_error(s.kinetic.mean, s.kinetic.spread, 1e3)
                                               : std::string("(no log)"));
  }
  const std::string varied_text =
      c.varied.empty() ? std::string("no scene key differs between the runs") : [&] {
        std::string t = "the scene keys that differ: ";
        for (size_t k = 0; k < c.varied.size(); ++k) t += (k ? ", " : "") + c.varied[k];
        return t;
      }();
  const std::string errors_text =
      "Max height: the highest elevation each coarse particle (radius >= " +
      num(c.options.coarse_min_radius * 1e3) +
      " mm) reached above the pan-bottom centre, averaged over the particles; s.e. = standard "
      "deviation over the particles / sqrt(count). S_depth = <d>_fine - <d>_coarse (d: "
      "normalised depth below the local free surface) and S_downslope = <s>_coarse - <s>_fine "
      "are averaged over the frames; the frames are correlated in time, so the spread (standard "
      "deviation over the frames) is shown instead of a standard error, and the drift is the "
      "second half's mean minus the first half's. A drift larger than the spread means the run "
      "has not reached a steady state. Liquid bridges (between particles; a contact holds one "
      "too) and the translational kinetic energy come from the run's log.csv over the same "
      "times.";

  auto md = open_out(out / "compare.md");
  md << "# Comparison of " << n << " runs\n\n" << varied_text << ".\n\n";
  for (const auto& col : cols) md << "| " << col.head << " ";
  md << "|\n";
  for (size_t k = 0; k < cols.size(); ++k) md << "| --- ";
  md << "|\n";
  for (size_t r = 0; r < n; ++r) {
    for (const auto& col : cols) md << "| " << col.cells[r] << " ";
    md << "|\n";
  }
  md << "\n" << errors_text << "\n";
  if (!unsteady.empty()) {
    md << "\nNot steady (run longer, or skip more of the start with --t-min):\n\n";
    for (const auto& u : unsteady) md << "- " << u << "\n";
  }
  for (const auto& f : drawn) md << "\n![](" << f << ")\n";
  if (!notes.empty()) {
    md << "\nNotes:\n\n";
    for (const auto& t : notes) md << "- " << t << "\n";
  }

  auto html = open_out(out / "compare.html");
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Comparison of " << n
       << " runs</title>\n<style>body{font-family:sans-serif;margin:2em}"
       << "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:4px 8px}"
       << "img{max-width:100%}</style></head><body>\n<h1>Comparison of " << n << " runs</h1>\n<p>"
       << html_escape(varied_text) << ".</p>\n<table><tr>";
  for (const auto& col : cols) html << "<th>" << html_escape(col.head) << "</th>";
  html << "</tr>\n";
  for (size_t r = 0; r < n; ++r) {
    html << "<tr>";
    for (const auto& col : cols) html << "<td>" << html_escape(col.cells[r]) << "</td>";
    html << "</tr>\n";
  }
  html << "</table>\n<p>" << html_escape(errors_text) << "</p>\n";
  if (!unsteady.empty()) {
    html << "<p>Not steady (run longer, or skip more of the start with --t-min):</p><ul>\n";
    for (const auto& u : unsteady) html << "<li>" << html_escape(u) << "</li>\n";
    html << "</ul>\n";
  }
  for (const auto& f : drawn) html << "<p><img src=\"" << f << "\"></p>\n";
  if (!notes.empty()) {
    html << "<p>Notes:</p><ul>\n";
    for (const auto& t : notes) html << "<li>" << html_escape(t) << "</li>\n";
    html << "</ul>\n";
  }
  html << "</body></html>\n";
  for (const auto& t : notes) std::fprintf(stderr, "pelletizer-viz: note: %s\n", t.c_str());
}

}  // namespace pellet::viz
