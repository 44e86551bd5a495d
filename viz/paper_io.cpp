#include "viz/paper_io.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "viz/analysis_io.hpp"
#include "viz/compare.hpp"
#include "viz/plot.hpp"
#include "viz/render.hpp"
#include "viz/series_io.hpp"
#include "viz/text_out.hpp"

namespace fs = std::filesystem;

namespace pellet::viz {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One time window of one run: revolution k ("rev1", ...) or every revolution after the first
// ("later").
struct Window {
  double t_min = 0, t_max = 0;  // s
  RunAnalysis analysis;
  std::vector<Pass> passes;  // complete passes that begin in the window
  std::map<int, PassStats> pass_stats;
  std::vector<AdhesionSample> adhesion;
};

struct RunWindows {
  std::string label, dir;
  double t0 = 0, t_last = 0, revolution = 0;
  int revolutions = 0;  // complete revolutions after t0
  std::map<std::string, Window> windows;
  std::vector<Pass> passes;  // over the whole run
  std::vector<AdhesionSample> adhesion;
  std::map<int, double> class_diameter;
};

// Reads every frame of the run once, feeding one analyzer per window.
RunWindows read_run(const std::string& dir, const std::string& label, double revolution,
                    const PaperOptions& opt) {
  RunWindows r;
  r.label = label;
  r.dir = dir;
  r.revolution = revolution;
  const RunSeries run = open_run(dir);
  if (run.particles.empty()) throw std::runtime_error(dir + ": particles.pvd lists no frames");
  r.t0 = opt.analysis.t_min;
  if (std::isnan(r.t0)) r.t0 = settle_time_of(dir);
  if (std::isnan(r.t0)) r.t0 = 0;
  r.t_last = run.particles.back().time;
  r.revolutions = static_cast<int>(std::floor((r.t_last - r.t0) / revolution + 1e-6));
  if (r.revolutions < 1)
    throw std::runtime_error(dir + ": " + num(r.t_last - r.t0) +
                             " s of spinning (t = " + num(r.t0) + " to " + num(r.t_last) +
                             " s) is less than one revolution (" + num(revolution) + " s)");
  const double eps = 1e-9;
  std::map<std::string, RunAnalyzer> an;
  auto add_window = [&](const std::string& name, double a, double b) {
    AnalysisOptions o = opt.analysis;
    o.t_min = a - eps;
    o.t_max = b + eps;
    an.emplace(name, RunAnalyzer(o));
    r.windows[name].t_min = a;
    r.windows[name].t_max = b;
  };
  for (int k = 0; k < r.revolutions; ++k)
    add_window("rev" + std::to_string(k + 1), r.t0 + k * revolution, r.t0 + (k + 1) * revolution);
  add_window("later", r.revolutions > 1 ? r.t0 + revolution : r.t0, r.t_last);
  AnalysisOptions whole_opt = opt.analysis;
  whole_opt.t_min = r.t0 - eps;
  RunAnalyzer whole(whole_opt);
  for (const SeriesEntry& e : run.particles) {
    if (e.time < r.t0 - eps) continue;
    const ParticleFrame f = read_particle_frame(e.file, e.time);
    for (auto& [name, a] : an) a.add(f);
    whole.add(f);
    if (!f.wall.empty()) r.adhesion.push_back(adhesion_of_frame(f, opt.adhesion));
  }
  const RunAnalysis all = whole.result();
  for (const auto& m : all.velocity) r.class_diameter[m.size_class] = m.diameter;
  r.passes = find_passes(all.trajectories, opt.pass_rise);
  for (auto& [name, w] : r.windows) {
    w.analysis = an.at(name).result();
    w.analysis.t_min = w.t_min;
    w.analysis.t_min_from = "window " + name;
    for (const Pass& p : r.passes)
      if (p.t_start >= w.t_min - eps && p.t_start < w.t_max - eps) w.passes.push_back(p);
    w.pass_stats = pass_stats(w.passes);
    for (const AdhesionSample& s : r.adhesion)
      if (s.time >= w.t_min - eps && s.time <= w.t_max + eps) w.adhesion.push_back(s);
  }
  return r;
}

// A measure of one window: value and its standard error (NaN when unknown).
struct Value {
  double v = kNaN, e = kNaN;
};
using Getter = std::function<Value(const Window&)>;

// The mean of x with its standard error, or with the spread (sd) of the values.
Value mean_sd(const std::vector<double>& x, bool standard_error) {
  const MeanSpread m = mean_and_spread(x);
  return {m.mean, standard_error ? m.se : m.sd};
}

const Window* window(const RunWindows* r, const std::string& name) {
  if (!r) return nullptr;
  const auto it = r->windows.find(name);
  return it == r->windows.end() ? nullptr : &it->second;
}

// The table's columns for one scalar measure.
struct Row {
  std::string measure, size;
  double scale = 1;
  std::string unit;
  Value dry, wet, diff, floor_dry, floor_wet, diff_rev1, steady_dry, steady_wet;
};

Value difference(const Value& a, const Value& b) {  // a - b, errors added in quadrature
  return {a.v - b.v, std::hypot(std::isnan(a.e) ? 0 : a.e, std::isnan(b.e) ? 0 : b.e)};
}

Row make_row(const std::string& measure, const std::string& size, double scale,
             const std::string& unit, const Getter& g, const RunWindows& dry, const RunWindows& wet,
             const RunWindows* dry_twin, const RunWindows* wet_twin) {
  Row row{measure, size, scale, unit, {}, {}, {}, {}, {}, {}, {}, {}};
  auto get = [&](const RunWindows* r, const std::string& w) {
    const Window* x = window(r, w);
    return x ? g(*x) : Value{};
  };
  auto gap = [](const Value& a, const Value& b) { return Value{std::fabs(a.v - b.v), kNaN}; };
  row.dry = get(&dry, "later");
  row.wet = get(&wet, "later");
  row.diff = difference(row.wet, row.dry);
  row.floor_dry = gap(get(&dry, "rev1"), get(dry_twin, "rev1"));
  row.floor_wet = gap(get(&wet, "rev1"), get(wet_twin, "rev1"));
  row.diff_rev1 = difference(get(&wet, "rev1"), get(&dry, "rev1"));
  row.steady_dry = difference(get(&dry, "rev3"), get(&dry, "rev2"));
  row.steady_wet = difference(get(&wet, "rev3"), get(&wet, "rev2"));
  return row;
}

std::string cell(const Value& x, double scale) {
  if (std::isnan(x.v)) return "-";
  return std::isnan(x.e) ? rounded_like(x.v, std::fabs(x.v) / 100, scale)
                         : with_error(x.v, x.e, scale);
}

const VelocityMap* map_of(const Window* w, int size_class) {
  if (!w) return nullptr;
  for (const auto& m : w->analysis.velocity)
    if (m.size_class == size_class) return &m;
  return nullptr;
}

double rms(const Window* a, const Window* b, int cls) {
  const VelocityMap *x = map_of(a, cls), *y = map_of(b, cls);
  return x && y ? map_rms_difference(*x, *y) : kNaN;
}

std::array<double, 2> fast_centre(const Window* w, int cls) {
  const VelocityMap* m = map_of(w, cls);
  return m ? map_fast_centre(*m) : std::array<double, 2>{kNaN, kNaN};
}

double shift(const std::array<double, 2>& a, const std::array<double, 2>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}

void try_plot(const std::function<void()>& draw, std::vector<std::string>& notes) {
  try {
    draw();
  } catch (const std::exception& e) {
    notes.push_back(e.what());
  }
}

void write_passes(const RunWindows& r, const fs::path& out) {
  auto o = open_out(out / ("passes_" + r.label + ".csv"));
  o << "id,size_class,radius_m,t_start_s,t_end_s,cycle_s,max_height_m,t_of_max_s\n";
  for (const Pass& p : r.passes)
    o << p.id << "," << p.size_class << "," << num(p.radius) << "," << num(p.t_start) << ","
      << num(p.t_end) << "," << num(p.cycle()) << "," << num(p.max_height) << "," << num(p.t_of_max)
      << "\n";
}

// Renders `count` frames spread over the run's last revolution (the last one at its end).
std::vector<std::string> render_snapshots(const RunWindows& r, int count, int size,
                                          const fs::path& dir) {
  const RunSeries run = open_run(r.dir);
  fs::create_directories(dir);
  std::vector<std::string> out;
  for (int k = 0; k < count; ++k) {
    const double t = r.t_last - r.revolution + r.revolution * (k + 1) / count;
    size_t best = 0;
    for (size_t i = 0; i < run.particles.size(); ++i)
      if (std::fabs(run.particles[i].time - t) < std::fabs(run.particles[best].time - t)) best = i;
    const ParticleFrame f = read_particle_frame(run.particles[best].file, run.particles[best].time);
    TriMesh pan;
    const SeriesEntry* pe = nullptr;
    if (!run.pan.empty()) {
      pe = run.pan.size() == run.particles.size() ? &run.pan[best] : &run.pan[0];
      for (const auto& e : run.pan)
        if (std::fabs(e.time - f.time) < std::fabs(pe->time - f.time)) pe = &e;
      pan = read_pan_mesh(pe->file);
    }
    RenderOptions o;
    o.width = o.height = size;
    o.caption = r.label;
    const std::string png = (dir / (r.label + "_" + std::to_string(k) + ".png")).string();
    render_frame(f, pe ? &pan : nullptr, nullptr, o, png);
    out.push_back(png);
  }
  return out;
}

}  // namespace

std::string write_paper_comparison(const PaperRuns& runs, const std::string& out_dir,
                                   const PaperOptions& opt) {
  double rev = opt.revolution;
  if (std::isnan(rev)) {
    const auto keys = read_scene_keys(runs.dry);
    const auto it = keys.find("pan.rpm");
    double rpm = kNaN;
    if (it != keys.end()) try {
        rpm = std::stod(it->second);
      } catch (const std::exception&) {
      }
    if (!(rpm > 0))
      throw std::runtime_error(runs.dry +
                               ": no pan.rpm > 0 in its scene.cfg to take the revolution from; "
                               "give --revolution S");
    rev = 60 / rpm;
  }
  if (!(rev > 0)) throw std::invalid_argument("revolution must be > 0 s");
  const RunWindows dry = read_run(runs.dry, "dry", rev, opt);
  const RunWindows wet = read_run(runs.wet, "wet", rev, opt);
  std::optional<RunWindows> dry_twin, wet_twin;
  if (!runs.dry_twin.empty()) dry_twin = read_run(runs.dry_twin, "dry_twin", rev, opt);
  if (!runs.wet_twin.empty()) wet_twin = read_run(runs.wet_twin, "wet_twin", rev, opt);
  const RunWindows* dt = dry_twin ? &*dry_twin : nullptr;
  const RunWindows* wt = wet_twin ? &*wet_twin : nullptr;

  const fs::path out(out_dir);
  fs::create_directories(out);
  std::vector<std::string> notes;

  // The analysis of the later revolutions of each run (trajectories, maps, segregation).
  write_analysis(dry.windows.at("later").analysis, (out / "dry").string(), "dry");
  write_analysis(wet.windows.at("later").analysis, (out / "wet").string(), "wet");
  write_passes(dry, out);
  write_passes(wet, out);

  std::set<int> coarse;
  for (const RunWindows* r : {&dry, &wet})
    for (const Pass& p : r->passes) coarse.insert(p.size_class);
  for (const RunWindows* r : {&dry, &wet})
    for (const auto& m : r->windows.at("later").analysis.heights.particles)
      coarse.insert(m.size_class);
  auto diameter = [&](int c) {
    const auto it = dry.class_diameter.find(c);
    return it == dry.class_diameter.end() ? kNaN : it->second;
  };
  auto size_name = [&](int c) { return class_name(diameter(c)); };

  // ---- Scalar measures ----
  std::vector<Row> rows;
  // The passes' height and cycle time (mean, standard error) of class c.
  auto from_passes = [](int c, bool height) {
    return [c, height](const Window& w) {
      const auto it = w.pass_stats.find(c);
      if (it == w.pass_stats.end()) return Value{};
      const PassStats& s = it->second;
      return height ? Value{s.mean_height, s.se_height} : Value{s.mean_cycle, s.se_cycle};
    };
  };
  for (int c : coarse)
    rows.push_back(make_row("height per pass", size_name(c), 1e3, "mm", from_passes(c, true), dry,
                            wet, dt, wt));
  for (int c : coarse)
    rows.push_back(
        make_row("cycle time", size_name(c), 1, "s", from_passes(c, false), dry, wet, dt, wt));
  for (int c : coarse) {
    rows.push_back(make_row(
        "highest point in the window", size_name(c), 1e3, "mm",
        [c](const Window& w) {
          std::vector<double> h;
          for (const auto& p : w.analysis.heights.particles)
            if (p.size_class == c) h.push_back(p.max_height);
          return mean_sd(h, true);
        },
        dry, wet, dt, wt));
  }
  std::set<int> classes;
  for (const auto& [c, d] : dry.class_diameter) classes.insert(c);
  const bool has_wall = !dry.adhesion.empty() && !wet.adhesion.empty();
  if (has_wall) {
    auto adh = [](std::function<double(const AdhesionSample&)> f) {
      return [f](const Window& w) {
        std::vector<double> x;
        for (const auto& s : w.adhesion) x.push_back(f(s));
        return mean_sd(x, false);  // spread over the frames: they are correlated in time
      };
    };
    rows.push_back(make_row("held by wall bridges off the bed", "all", 1, "particles",
                            adh([](const AdhesionSample& s) { return double(s.held_total); }), dry,
                            wet, dt, wt));
    for (int c : classes)
      rows.push_back(make_row("held by wall bridges off the bed", size_name(c), 1, "particles",
                              adh([c](const AdhesionSample& s) {
                                const auto it = s.held.find(c);
                                return it == s.held.end() ? 0.0 : double(it->second);
                              }),
                              dry, wet, dt, wt));
    rows.push_back(
        make_row("on the pan off the bed", "all", 1, "particles",
                 adh([](const AdhesionSample& s) { return double(s.on_wall_off_bed_total); }), dry,
                 wet, dt, wt));
    rows.push_back(make_row(
        "more than " + num(opt.adhesion.upslope * 100) + " cm up-slope of the centre", "all", 1,
        "particles", adh([](const AdhesionSample& s) { return double(s.upslope_total); }), dry, wet,
        dt, wt));
  } else {
    notes.push_back(
        "a run's frames lack the 'wall' array (written by pelletizer run since "
        "it has one): no adhesion measures");
  }
  rows.push_back(make_row(
      "S_depth (coarse nearer the surface > 0)", "all", 1, "",
      [](const Window& w) {
        std::vector<double> x;
        for (const auto& s : w.analysis.segregation)
          if (!std::isnan(s.index_depth)) x.push_back(s.index_depth);
        return mean_sd(x, false);
      },
      dry, wet, dt, wt));

  // ---- Velocity maps ----
  struct MapRow {
    std::string size;
    int cls;
    double rms_later, rms_rev1, floor_dry, floor_wet, steady_dry, steady_wet;
    std::array<double, 2> centre_dry, centre_wet;
    double shift_wet_dry, shift_floor_dry, shift_floor_wet;
  };
  std::vector<MapRow> maps;
  for (int c : coarse) {
    MapRow m;
    m.size = size_name(c);
    m.cls = c;
    const Window *dl = window(&dry, "later"), *wl = window(&wet, "later");
    m.rms_later = rms(wl, dl, c);
    m.rms_rev1 = rms(window(&wet, "rev1"), window(&dry, "rev1"), c);
    m.floor_dry = rms(window(&dry, "rev1"), window(dt, "rev1"), c);
    m.floor_wet = rms(window(&wet, "rev1"), window(wt, "rev1"), c);
    m.steady_dry = rms(window(&dry, "rev2"), window(&dry, "rev3"), c);
    m.steady_wet = rms(window(&wet, "rev2"), window(&wet, "rev3"), c);
    m.centre_dry = fast_centre(dl, c);
    m.centre_wet = fast_centre(wl, c);
    m.shift_wet_dry = shift(m.centre_wet, m.centre_dry);
    m.shift_floor_dry =
        shift(fast_centre(window(&dry, "rev1"), c), fast_centre(window(dt, "rev1"), c));
    m.shift_floor_wet =
        shift(fast_centre(window(&wet, "rev1"), c), fast_centre(window(wt, "rev1"), c));
    maps.push_back(m);
    // The map of wet minus dry.
    const VelocityMap *a = map_of(wl, c), *b = map_of(dl, c);
    if (a && b) {
      HeatMapSpec h;
      h.title = size_name(c) + ": wet - dry, mean speed / max cell (revolutions 2 on)";
      h.xlabel = "x_tilt (m)";
      h.ylabel = "y_tilt (m), up-slope";
      h.cblabel = "wet - dry";
      h.nx = a->nx, h.ny = a->ny, h.x0 = a->x0, h.y0 = a->y0, h.dx = h.dy = a->cell;
      h.values.resize(a->normalised.size());
      auto o = open_out(out / ("velocity_diff_class" + std::to_string(c) + ".csv"));
      o << "i,j,x_centre_m,y_centre_m,dry,wet,wet_minus_dry\n";
      for (int j = 0; j < a->ny; ++j)
        for (int i = 0; i < a->nx; ++i) {
          const size_t k = static_cast<size_t>(j) * a->nx + i;
          h.values[k] = a->normalised[k] - b->normalised[k];
          if (std::isnan(a->normalised[k]) && std::isnan(b->normalised[k])) continue;
          o << i << "," << j << "," << num(a->x0 + (i + 0.5) * a->cell) << ","
            << num(a->y0 + (j + 0.5) * a->cell) << "," << num(b->normalised[k]) << ","
            << num(a->normalised[k]) << "," << num(h.values[k]) << "\n";
        }
      h.zmin = -1, h.zmax = 1;
      try_plot(
          [&] {
            heatmap_to_png(h,
                           (out / ("velocity_diff_class" + std::to_string(c) + ".png")).string());
          },
          notes);
    }
  }

  // ---- measures.csv ----
  {
    auto o = open_out(out / "measures.csv");
    o << "measure,size,unit,dry,dry_err,wet,wet_err,wet_minus_dry,wet_minus_dry_err,floor_dry,"
         "floor_wet,wet_minus_dry_rev1,wet_minus_dry_rev1_err,rev3_minus_rev2_dry,"
         "rev3_minus_rev2_wet\n";
    for (const Row& r : rows)
      o << csv_field(r.measure) << "," << r.size << "," << r.unit << "," << num(r.dry.v) << ","
        << num(r.dry.e) << "," << num(r.wet.v) << "," << num(r.wet.e) << "," << num(r.diff.v) << ","
        << num(r.diff.e) << "," << num(r.floor_dry.v) << "," << num(r.floor_wet.v) << ","
        << num(r.diff_rev1.v) << "," << num(r.diff_rev1.e) << "," << num(r.steady_dry.v) << ","
        << num(r.steady_wet.v) << "\n";
    auto m = open_out(out / "velocity_maps.csv");
    m << "size,rms_wet_dry,rms_wet_dry_rev1,floor_dry,floor_wet,rms_rev2_rev3_dry,"
         "rms_rev2_rev3_wet,fast_x_dry_m,fast_y_dry_m,fast_x_wet_m,fast_y_wet_m,shift_m,"
         "shift_floor_dry_m,shift_floor_wet_m\n";
    for (const MapRow& r : maps)
      m << r.size << "," << num(r.rms_later) << "," << num(r.rms_rev1) << "," << num(r.floor_dry)
        << "," << num(r.floor_wet) << "," << num(r.steady_dry) << "," << num(r.steady_wet) << ","
        << num(r.centre_dry[0]) << "," << num(r.centre_dry[1]) << "," << num(r.centre_wet[0]) << ","
        << num(r.centre_wet[1]) << "," << num(r.shift_wet_dry) << "," << num(r.shift_floor_dry)
        << "," << num(r.shift_floor_wet) << "\n";
  }

  // ---- Plots: pass heights, adhesion over time ----
  {
    PlotSpec p;
    p.title = "coarse particles: highest point of each pass (revolutions 2 on)";
    p.xlabel = "height above the pan centre (mm)";
    p.ylabel = "passes";
    for (const RunWindows* r : {&dry, &wet})
      for (int c : coarse) {
        std::vector<double> h;
        for (const Pass& q : r->windows.at("later").passes)
          if (q.size_class == c) h.push_back(q.max_height * 1e3);
        if (h.empty()) continue;
        const double bin = 5;  // mm
        std::map<long, int> count;
        for (double x : h) ++count[static_cast<long>(std::floor(x / bin))];
        PlotSeries s;
        s.label = r->label + " " + size_name(c);
        s.style = "histeps";
        for (long b = count.begin()->first - 1; b <= count.rbegin()->first + 1; ++b) {
          s.x.push_back((b + 0.5) * bin);
          s.y.push_back(count.count(b) ? count[b] : 0);
        }
        p.series.push_back(s);
      }
    if (!p.series.empty())
      try_plot([&] { plot_to_png(p, (out / "pass_heights.png").string()); }, notes);
  }
  if (has_wall) {
    auto o = open_out(out / "adhesion.csv");
    o << "run,time_s,held_off_bed,on_pan_off_bed,upslope";
    for (int c : classes) o << ",held_class" << c;
    o << "\n";
    PlotSpec p;
    p.title = "particles held on the pan off the bed, and up-slope of the centre";
    p.xlabel = "t (s)";
    p.ylabel = "particles";
    for (const RunWindows* r : {&dry, &wet}) {
      PlotSeries held, up;
      held.label = r->label + ": held by wall bridges off the bed";
      up.label = r->label + ": more than " + num(opt.adhesion.upslope * 100) + " cm up-slope";
      held.style = up.style = "lines";
      for (const auto& s : r->adhesion) {
        o << r->label << "," << num(s.time) << "," << s.held_total << "," << s.on_wall_off_bed_total
          << "," << s.upslope_total;
        for (int c : classes) o << "," << (s.held.count(c) ? s.held.at(c) : 0);
        o << "\n";
        held.x.push_back(s.time), held.y.push_back(double(s.held_total));
        up.x.push_back(s.time), up.y.push_back(double(s.upslope_total));
      }
      p.series.push_back(held);
      p.series.push_back(up);
    }
    try_plot([&] { plot_to_png(p, (out / "adhesion.png").string()); }, notes);
  }

  // ---- Snapshots ----
  std::string snapshots;
  if (opt.snapshots > 0) {
    try {
      const auto d = render_snapshots(dry, opt.snapshots, opt.image_size, out / "snapshots");
      const auto w = render_snapshots(wet, opt.snapshots, opt.image_size, out / "snapshots");
      tile_pngs({d, w}, (out / "snapshots.png").string());
      snapshots = "snapshots.png";
    } catch (const std::exception& e) {
      notes.push_back(std::string("snapshots: ") + e.what());
    }
  }

  // ---- summary.md ----
  std::ostringstream md;
  md << "# Wet against dry\n\n";
  for (const RunWindows* r : {&dry, &wet, dt, wt}) {
    if (!r) continue;
    md << "- " << r->label << ": `" << r->dir << "`, t = " << num(r->t0) << " to " << num(r->t_last)
       << " s, " << r->revolutions << " complete revolution(s) of " << num(rev) << " s, "
       << r->passes.size() << " complete coarse passes\n";
  }
  md << "\nColumns: each run over its revolutions after the first (\"later\"); wet - dry with the "
        "errors added in quadrature; the chaos floor, |run - twin| over revolution 1, where the "
        "twin differs only by a perturbation of the start; wet - dry over revolution 1 (to set "
        "against the floor); revolution 3 - revolution 2 of each run (steadiness). Errors: "
        "standard errors over passes or particles; for counts and S_depth the spread (sd) over "
        "frames, which are correlated in time.\n\n";
  md << "| measure | size | dry | wet | wet - dry | floor dry | floor wet | wet - dry, rev 1 | "
        "dry rev 3 - 2 | wet rev 3 - 2 |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows)
    md << "| " << r.measure << (r.unit.empty() ? "" : " (" + r.unit + ")") << " | " << r.size
       << " | " << cell(r.dry, r.scale) << " | " << cell(r.wet, r.scale) << " | "
       << cell(r.diff, r.scale) << " | " << cell(r.floor_dry, r.scale) << " | "
       << cell(r.floor_wet, r.scale) << " | " << cell(r.diff_rev1, r.scale) << " | "
       << cell(r.steady_dry, r.scale) << " | " << cell(r.steady_wet, r.scale) << " |\n";
  md << "\n## Velocity maps (mean speed per " << num(opt.analysis.cell * 100)
     << " cm cell / the largest cell mean)\n\nrms: root mean square of the difference of two "
        "normalised maps over the cells filled in both. Fast region: the centre of the cells at "
        ">= 0.8 of the largest, weighted.\n\n";
  md << "| size | rms wet-dry | rms wet-dry, rev 1 | floor dry | floor wet | dry rev 2-3 | wet rev "
        "2-3 | fast region dry (mm) | fast region wet (mm) | shift (mm) | shift floor dry / wet "
        "(mm) |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  auto xy = [](const std::array<double, 2>& p) {
    return "(" + rounded_like(p[0], 1e-3, 1e3) + ", " + rounded_like(p[1], 1e-3, 1e3) + ")";
  };
  for (const MapRow& m : maps)
    md << "| " << m.size << " | " << num(m.rms_later) << " | " << num(m.rms_rev1) << " | "
       << num(m.floor_dry) << " | " << num(m.floor_wet) << " | " << num(m.steady_dry) << " | "
       << num(m.steady_wet) << " | " << xy(m.centre_dry) << " | " << xy(m.centre_wet) << " | "
       << rounded_like(m.shift_wet_dry, 1e-3, 1e3) << " | "
       << rounded_like(m.shift_floor_dry, 1e-3, 1e3) << " / "
       << rounded_like(m.shift_floor_wet, 1e-3, 1e3) << " |\n";
  md << "\nFiles: measures.csv, velocity_maps.csv, passes_dry.csv, passes_wet.csv, "
        "pass_heights.png, velocity_diff_class<K>.csv/.png, "
     << (has_wall ? "adhesion.csv, adhesion.png, " : "")
     << (snapshots.empty() ? "" : "snapshots.png, ")
     << "dry/ and wet/ (trajectories, maps, segregation of the later revolutions).\n";
  for (const auto& n : notes) md << "\n- note: " << n << "\n";
  const fs::path summary = out / "summary.md";
  auto o = open_out(summary);
  o << md.str();
  return summary.string();
}

}  // namespace pellet::viz
