#include "viz/analysis_io.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "viz/compare.hpp"
#include "viz/plot.hpp"
#include "viz/series_io.hpp"
#include "viz/text_out.hpp"

namespace fs = std::filesystem;

namespace pellet::viz {

namespace {

// Draws a plot, or records why not (gnuplot missing / failing must not lose the CSVs).
void try_plot(const PlotSpec& s, const fs::path& png, std::vector<std::string>& notes) {
  try {
    plot_to_png(s, png.string());
  } catch (const std::exception& e) {
    notes.push_back(e.what());
  }
}

void write_stats_row(std::ostream& o, const std::string& group, const HeightStats& s) {
  o << group << "," << s.count << "," << num(s.mean) << "," << num(s.min) << "," << num(s.max)
    << "," << num(s.p50) << "," << num(s.p90) << "," << num(s.p95) << "\n";
}

}  // namespace

double settle_time_of(const std::string& run_dir) {
  const auto keys = read_scene_keys(run_dir);
  const auto it = keys.find("particles.settle_time");
  if (it == keys.end()) return std::numeric_limits<double>::quiet_NaN();
  try {
    return std::stod(it->second);
  } catch (const std::exception&) {
    return std::numeric_limits<double>::quiet_NaN();
  }
}

RunAnalysis analyze_run(const std::string& run_dir, const AnalysisOptions& options, int stride) {
  const RunSeries run = open_run(run_dir);
  // The paper's measurements are of the spinning pan: by default the settling is left out.
  AnalysisOptions opt = options;
  std::string t_min_from = "--t-min";
  if (std::isnan(opt.t_min)) {
    opt.t_min = settle_time_of(run_dir);
    t_min_from = "scene.cfg settle_time";
    if (std::isnan(opt.t_min)) opt.t_min = 0, t_min_from = "default (no scene.cfg)";
  }
  RunAnalyzer a(opt);
  stride = std::max(1, stride);
  for (size_t k = 0; k < run.particles.size(); k += static_cast<size_t>(stride)) {
    if (run.particles[k].time < opt.t_min) continue;
    a.add(read_particle_frame(run.particles[k].file, run.particles[k].time));
  }
  RunAnalysis r = a.result();
  r.t_min = opt.t_min;
  r.t_min_from = t_min_from;
  if (r.frames_used == 0)
    throw std::runtime_error("run " + run_dir + ": no frame at or after t_min = " + num(opt.t_min) +
                             " s (" + t_min_from + ")");
  return r;
}

MaxHeightResult max_heights_of_run(const std::string& run_dir, const AnalysisOptions& opt,
                                   int stride) {
  return analyze_run(run_dir, opt, stride).heights;
}

void write_analysis(const RunAnalysis& a, const std::string& out_dir, const std::string& label) {
  const fs::path out(out_dir);
  fs::create_directories(out);
  std::vector<std::string> notes;
  std::map<int, double> diameters;
  for (const auto& m : a.velocity) diameters[m.size_class] = m.diameter;

  // Trajectories.
  {
    auto o = open_out(out / "trajectories.csv");
    o << "time_s,id,size_class,radius_m,x_tilt_m,y_tilt_m,z_tilt_m,height_m,vx_tilt_m_s,"
         "vy_tilt_m_s,vz_tilt_m_s\n";
    for (const auto& s : a.trajectories)
      o << num(s.time) << "," << s.id << "," << s.size_class << "," << num(s.radius) << ","
        << num(s.tilt.x) << "," << num(s.tilt.y) << "," << num(s.tilt.z) << "," << num(s.height)
        << "," << num(s.velocity.x) << "," << num(s.velocity.y) << "," << num(s.velocity.z) << "\n";
  }
  {
    PlotSpec p;
    p.title = label + ": coarse particle trajectories (pan plane, view along the axis)";
    p.xlabel = "x_tilt (m)";
    p.ylabel = "y_tilt (m), up-slope";
    p.equal_axes = true;
    std::map<std::int64_t, size_t> index;
    std::set<int> labelled;
    for (const auto& s : a.trajectories) {
      auto [it, fresh] = index.emplace(s.id, p.series.size());
      if (fresh) {
        PlotSeries ps;
        ps.style = "lines";
        if (labelled.insert(s.size_class).second) ps.label = class_name(2 * s.radius);
        p.series.push_back(ps);
      }
      p.series[it->second].x.push_back(s.tilt.x);
      p.series[it->second].y.push_back(s.tilt.y);
    }
    if (!p.series.empty()) try_plot(p, out / "trajectories.png", notes);
  }

  // Maximum heights.
  {
    auto o = open_out(out / "max_heights.csv");
    o << "id,size_class,radius_m,max_height_m,time_of_max_s,x_tilt_m,y_tilt_m,z_tilt_m\n";
    for (const auto& p : a.heights.particles)
      o << p.id << "," << p.size_class << "," << num(p.radius) << "," << num(p.max_height) << ","
        << num(p.time_of_max) << "," << num(p.tilt_at_max.x) << "," << num(p.tilt_at_max.y) << ","
        << num(p.tilt_at_max.z) << "\n";
    auto s = open_out(out / "max_height_stats.csv");
    s << "group,count,mean_m,min_m,max_m,p50_m,p90_m,p95_m\n";
    write_stats_row(s, "coarse", a.heights.all);
    for (const auto& [c, st] : a.heights.by_class)
      write_stats_row(s, "class_" + std::to_string(c), st);
  }
  {
    PlotSpec p;
    p.title = label + ": height of the coarse particles (world vertical, above the pan centre)";
    p.xlabel = "time (s)";
    p.ylabel = "height (m)";
    std::map<std::int64_t, size_t> index;
    std::set<int> labelled;
    for (const auto& s : a.trajectories) {
      auto [it, fresh] = index.emplace(s.id, p.series.size());
      if (fresh) {
        PlotSeries ps;
        ps.style = "lines";
        if (labelled.insert(s.size_class).second) ps.label = class_name(2 * s.radius);
        p.series.push_back(ps);
      }
      p.series[it->second].x.push_back(s.time);
      p.series[it->second].y.push_back(s.height);
    }
    if (!p.series.empty()) try_plot(p, out / "heights.png", notes);
  }

  // Velocity maps.
  for (const auto& m : a.velocity) {
    const std::string base = "velocity_class" + std::to_string(m.size_class);
    auto o = open_out(out / (base + ".csv"));
    o << "i,j,x_centre_m,y_centre_m,samples,mean_speed_m_s,normalised\n";
    for (int j = 0; j < m.ny; ++j)
      for (int i = 0; i < m.nx; ++i) {
        const size_t k = static_cast<size_t>(j) * m.nx + i;
        if (m.samples[k] == 0) continue;
        o << i << "," << j << "," << num(m.x0 + (i + 0.5) * m.cell) << ","
          << num(m.y0 + (j + 0.5) * m.cell) << "," << m.samples[k] << "," << num(m.mean_speed[k])
          << "," << num(m.normalised[k]) << "\n";
      }
    HeatMapSpec h;
    h.title = label + ": " + class_name(m.diameter) + " speed / max cell (max " +
              num(m.max_mean_speed) + " m/s)";
    h.xlabel = "x_tilt (m)";
    h.ylabel = "y_tilt (m), up-slope";
    h.cblabel = "mean speed / max";
    h.nx = m.nx;
    h.ny = m.ny;
    h.x0 = m.x0;
    h.y0 = m.y0;
    h.dx = h.dy = m.cell;
    h.values = m.normalised;
    h.zmin = 0;
    h.zmax = 1;
    try {
      heatmap_to_png(h, (out / (base + ".png")).string());
    } catch (const std::exception& e) {
      notes.push_back(e.what());
    }
  }

  // Segregation.
  {
    std::set<int> classes;
    for (const auto& s : a.segregation)
      for (const auto& c : s.classes) classes.insert(c.size_class);
    auto o = open_out(out / "segregation.csv");
    o << "time_s,S_depth,S_downslope_m,coarse_norm_depth,fine_norm_depth,coarse_downslope_m,fine_"
         "downslope_m";
    for (int c : classes) o << ",class" << c << "_downslope_m,class" << c << "_norm_depth";
    o << "\n";
    PlotSpec pd, ps;
    pd.title = label + ": mean normalised depth (0 = free surface, 1 = pan bottom)";
    pd.xlabel = ps.xlabel = "time (s)";
    pd.ylabel = "normalised depth / index";
    ps.title = label + ": mean down-slope position";
    ps.ylabel = "down-slope coordinate -y_tilt (m)";
    std::map<int, size_t> sd, ss;
    for (int c : classes) {
      const std::string name =
          diameters.count(c) ? class_name(diameters[c]) : "class " + std::to_string(c);
      sd[c] = pd.series.size();
      pd.series.push_back({name, {}, {}, "lines"});
      ss[c] = ps.series.size();
      ps.series.push_back({name, {}, {}, "lines"});
    }
    PlotSeries idx{"S_depth = <d>fine - <d>coarse", {}, {}, "lines lw 3"};
    for (const auto& s : a.segregation) {
      o << num(s.time) << "," << num(s.index_depth) << "," << num(s.index_downslope) << ","
        << num(s.coarse_norm_depth) << "," << num(s.fine_norm_depth) << ","
        << num(s.coarse_downslope) << "," << num(s.fine_downslope);
      std::map<int, const ClassSegregation*> by;
      for (const auto& c : s.classes) by[c.size_class] = &c;
      for (int c : classes) {
        if (by.count(c)) {
          o << "," << num(by[c]->mean_downslope) << "," << num(by[c]->mean_norm_depth);
          pd.series[sd[c]].x.push_back(s.time);
          pd.series[sd[c]].y.push_back(by[c]->mean_norm_depth);
          ps.series[ss[c]].x.push_back(s.time);
          ps.series[ss[c]].y.push_back(by[c]->mean_downslope);
        } else {
          o << ",nan,nan";
        }
      }
      o << "\n";
      if (!std::isnan(s.index_depth)) {
        idx.x.push_back(s.time);
        idx.y.push_back(s.index_depth);
      }
    }
    pd.series.push_back(idx);
    if (!a.segregation.empty()) {
      try_plot(pd, out / "segregation_depth.png", notes);
      try_plot(ps, out / "segregation_downslope.png", notes);
    }
  }

  // Summary.
  auto o = open_out(out / "summary.md");
  const auto& st = a.heights.all;
  const auto& sg = a.segregation_summary;
  o << "# " << label << "\n\n"
    << "frames analysed: " << a.frames_used << ", from t = " << num(a.t_min) << " s ("
    << a.t_min_from << "; --t-min to change)\n\n"
    << "| measure | value |\n| --- | --- |\n"
    << "| coarse particles tracked | " << st.count << " |\n"
    << "| max height, mean over coarse particles (m) | " << num(st.mean) << " |\n"
    << "| max height, highest (m) | " << num(st.max) << " |\n"
    << "| max height, p50 / p90 / p95 (m) | " << num(st.p50) << " / " << num(st.p90) << " / "
    << num(st.p95) << " |\n"
    << "| segregation index S_depth, time mean | " << num(sg.mean_index_depth) << " |\n"
    << "| segregation index S_depth, last frame | " << num(sg.final_index_depth) << " |\n"
    << "| down-slope separation S_downslope, time mean (m) | " << num(sg.mean_index_downslope)
    << " |\n";
  for (const auto& m : a.velocity)
    o << "| max cell mean speed, " << class_name(m.diameter) << " (m/s) | " << num(m.max_mean_speed)
      << " |\n";
  if (!notes.empty()) {
    o << "\nPlots not drawn:\n\n";
    for (const auto& n : notes) o << "- " << n << "\n";
    for (const auto& n : notes) std::cerr << "pelletizer-viz: warning: " << n << "\n";
  }
}

void write_report(const std::string& run_a, const std::string& run_b, const std::string& out_dir,
                  const std::string& label_a, const std::string& label_b,
                  const AnalysisOptions& opt, int stride) {
  const fs::path out(out_dir);
  fs::create_directories(out);
  const RunAnalysis a = analyze_run(run_a, opt, stride);
  const RunAnalysis b = analyze_run(run_b, opt, stride);
  write_analysis(a, (out / "run_a").string(), label_a);
  write_analysis(b, (out / "run_b").string(), label_b);

  struct Row {
    std::string name, va, vb;
  };
  std::vector<Row> rows = {
      {"source", run_a, run_b},
      {"frames analysed", std::to_string(a.frames_used), std::to_string(b.frames_used)},
      {"from t (s)", num(a.t_min) + " (" + a.t_min_from + ")",
       num(b.t_min) + " (" + b.t_min_from + ")"},
      {"coarse particles tracked", std::to_string(a.heights.all.count),
       std::to_string(b.heights.all.count)},
      {"max height: mean (m)", num(a.heights.all.mean), num(b.heights.all.mean)},
      {"max height: highest (m)", num(a.heights.all.max), num(b.heights.all.max)},
      {"max height: p90 (m)", num(a.heights.all.p90), num(b.heights.all.p90)},
      {"S_depth (time mean)", num(a.segregation_summary.mean_index_depth),
       num(b.segregation_summary.mean_index_depth)},
      {"S_depth (last frame)", num(a.segregation_summary.final_index_depth),
       num(b.segregation_summary.final_index_depth)},
      {"S_downslope (time mean, m)", num(a.segregation_summary.mean_index_downslope),
       num(b.segregation_summary.mean_index_downslope)},
  };
  // Figures present in either run, side by side.
  std::vector<std::pair<std::string, std::string>> figs = {
      {"Trajectories of the coarse particles (pan plane)", "trajectories.png"},
      {"Height of the coarse particles", "heights.png"}};
  std::set<int> classes;
  for (const auto* r : {&a, &b})
    for (const auto& m : r->velocity) classes.insert(m.size_class);
  for (int c : classes)
    figs.push_back({"Velocity distribution, size class " + std::to_string(c),
                    "velocity_class" + std::to_string(c) + ".png"});
  figs.push_back({"Segregation: normalised depth", "segregation_depth.png"});
  figs.push_back({"Segregation: down-slope position", "segregation_downslope.png"});

  auto md = open_out(out / "report.md");
  md << "# " << label_a << " vs " << label_b << "\n\n"
     << "Definitions: height = elevation of the sphere centre above the centre of the pan bottom "
        "(world vertical); S_depth = <d>_fine - <d>_coarse with d the normalised depth below the "
        "local free surface (> 0: coarse on top); S_downslope = <s>_coarse - <s>_fine (m), s = "
        "-y_tilt (> 0: coarse on the lower side). Coarse: radius >= "
     << num(opt.coarse_min_radius * 1e3) << " mm.\n\n";
  md << "| measure | " << label_a << " | " << label_b << " |\n| --- | --- | --- |\n";
  for (const auto& r : rows) md << "| " << r.name << " | " << r.va << " | " << r.vb << " |\n";
  for (const auto& [title, file] : figs) {
    md << "\n## " << title << "\n\n| " << label_a << " | " << label_b << " |\n| --- | --- |\n| ";
    md << (fs::exists(out / "run_a" / file) ? "![](run_a/" + file + ")" : "(none)") << " | ";
    md << (fs::exists(out / "run_b" / file) ? "![](run_b/" + file + ")" : "(none)") << " |\n";
  }

  const auto esc = html_escape;
  auto html = open_out(out / "report.html");
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << esc(label_a) << " vs "
       << esc(label_b) << "</title>\n<style>body{font-family:sans-serif;margin:2em}"
       << "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:4px 8px}"
       << "img{max-width:100%}.fig td{width:50%;vertical-align:top}</style></head><body>\n"
       << "<h1>" << esc(label_a) << " vs " << esc(label_b)
       << "</h1>\n<table><tr><th>measure</th><th>" << esc(label_a) << "</th><th>" << esc(label_b)
       << "</th></tr>\n";
  for (const auto& r : rows)
    html << "<tr><td>" << esc(r.name) << "</td><td>" << esc(r.va) << "</td><td>" << esc(r.vb)
         << "</td></tr>\n";
  html << "</table>\n<p>Height: elevation of the sphere centre above the centre of the pan bottom "
          "(world vertical). S_depth = &lt;d&gt;<sub>fine</sub> - &lt;d&gt;<sub>coarse</sub>, d = "
          "normalised depth below the local free surface (&gt; 0: coarse on top). S_downslope = "
          "&lt;s&gt;<sub>coarse</sub> - &lt;s&gt;<sub>fine</sub>, s = -y<sub>tilt</sub>.</p>\n";
  for (const auto& [title, file] : figs) {
    html << "<h2>" << esc(title) << "</h2>\n<table class=\"fig\"><tr><th>" << esc(label_a)
         << "</th><th>" << esc(label_b) << "</th></tr><tr>";
    for (const char* sub : {"run_a", "run_b"})
      html << "<td>"
           << (fs::exists(out / sub / file) ? "<img src=\"" + std::string(sub) + "/" + file + "\">"
                                            : "(none)")
           << "</td>";
    html << "</tr></table>\n";
  }
  html << "</body></html>\n";
}

}  // namespace pellet::viz
