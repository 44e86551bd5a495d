#include "cli/sweep.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "scene/run.hpp"
#include "scene/scene_config.hpp"
#include "scene/sweep_plan.hpp"
#include "viz/compare.hpp"
#include "viz/display.hpp"
#include "viz/render_run.hpp"
#include "viz/text_out.hpp"

namespace pellet {
namespace fs = std::filesystem;
namespace {

const char* kSweepUsage =
    "usage: pelletizer sweep SCENE.cfg --vary section.key=v1,v2,... [--vary ...] [options]\n"
    "                        [--section.key=value ...]\n"
    "\n"
    "Settles the scene's charge once, without water (DIR/bed), then runs the scene from that bed\n"
    "for every combination of the --vary values (DIR/<key>-<value>_...), each for run.duration,\n"
    "and compares the completed runs (DIR/compare: compare.md, compare.html, compare.csv, plots);\n"
    "DIR/sweep.html shows each run's last frame with its settings.\n"
    "--section.key=value applies to the bed and every run; the varied keys to the runs only.\n"
    "\n"
    "options:\n"
    "  --vary section.key=v1,v2,...  a key and its values (';' separates them instead if given)\n"
    "  --out DIR        where the sweep writes (default out/sweep); must be new or empty unless\n"
    "                   --resume\n"
    "  --bed RUN|none   start every run from this run folder or checkpoint instead of settling\n"
    "                   one; none: every run fills and settles its own charge (needed when the\n"
    "                   varied keys change the charge or the pan it lies in)\n"
    "  --t-min T        compare the frames from T s on (default: the runs' settle time, 0 from\n"
    "                   a bed, so the spin-up is in the means)\n"
    "  --resume         continue an interrupted sweep in DIR: finished runs are kept, an\n"
    "                   interrupted one resumes from its checkpoint\n"
    "  --plan           print the runs the sweep would make (after checking every scene) and\n"
    "                   stop; nothing is written\n"
    "  --no-compare     leave out the comparison\n"
    "  --no-snapshots   leave out the runs' last frames in DIR/sweep.html (rendered on Xvfb\n"
    "                   when there is no display)\n"
    "  --quiet          no progress\n";

struct Options {
  std::string scene_file, out_dir = "out/sweep", bed;
  double t_min = NAN;  // s; NaN: compare's default (the runs' settle time)
  std::vector<std::string> overrides;
  std::vector<SweepAxis> axes;
  bool resume = false, quiet = false, compare = true, render = true, plan_only = false;
};

Options parse(int argc, char** argv) {
  Options o;
  // "--name=value" or "--name value".
  auto value = [&](int& k, const std::string& a, const std::string& name) {
    if (a.size() > name.size() && a[name.size()] == '=') return a.substr(name.size() + 1);
    if (k + 1 >= argc) throw SceneError(name + ": no value given");
    return std::string(argv[++k]);
  };
  auto is = [](const std::string& a, const std::string& name) {
    return a == name || a.rfind(name + "=", 0) == 0;
  };
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (is(a, "--vary"))
      o.axes.push_back(parse_sweep_axis(value(k, a, "--vary")));
    else if (is(a, "--out"))
      o.out_dir = value(k, a, "--out");
    else if (is(a, "--bed"))
      o.bed = value(k, a, "--bed");
    else if (is(a, "--t-min")) {
      const std::string v = value(k, a, "--t-min");
      size_t used = 0;
      try {
        o.t_min = std::stod(v, &used);
      } catch (const std::exception&) {
      }
      if (used != v.size() || !(o.t_min >= 0))
        throw SceneError("--t-min " + v + ": not a time >= 0 (s)");
    } else if (a == "--resume")
      o.resume = true;
    else if (a == "--quiet")
      o.quiet = true;
    else if (a == "--no-compare")
      o.compare = false;
    else if (a == "--plan")
      o.plan_only = true;
    else if (a == "--no-snapshots")
      o.render = false;
    else if (a.rfind("--", 0) == 0 && a.find('.') != std::string::npos && a.find('.') < a.find('='))
      o.overrides.push_back(a);
    else if (a.rfind("--", 0) == 0)
      throw SceneError("pelletizer sweep: unknown option '" + a +
                       "' (see pelletizer sweep --help)");
    else if (o.scene_file.empty())
      o.scene_file = a;
    else
      throw SceneError("pelletizer sweep: unexpected argument '" + a + "' (one scene file only)");
  }
  if (o.scene_file.empty())
    throw SceneError("pelletizer sweep: no scene file given (see pelletizer sweep --help)");
  if (o.out_dir.empty()) throw SceneError("--out: an empty folder name");
  return o;
}

std::vector<std::string> joined(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

struct RunRecord {
  // done | stopped by a guard | interrupted | failed | running (or killed) | not run
  std::string status = "not run";
  double wall_s = NAN;
};

void write_index(const fs::path& dir, const std::vector<SweepAxis>& axes,
                 const std::vector<SweepRun>& runs, const std::vector<RunRecord>& records) {
  std::ostringstream csv;
  csv << "run";
  for (const SweepAxis& a : axes) csv << "," << viz::csv_field(a.key);
  csv << ",status,wall_s\n";
  for (size_t k = 0; k < runs.size(); ++k) {
    csv << viz::csv_field(runs[k].name);
    for (const auto& s : runs[k].settings) csv << "," << viz::csv_field(s.second);
    csv << "," << records[k].status << ",";
    if (std::isfinite(records[k].wall_s)) csv << records[k].wall_s;
    csv << "\n";
  }
  io::write_text_atomically(dir / "sweep.csv", csv.str());
}

// DIR/sweep.html: a card per run (its last frame from the pan's axis, its settings, status,
// wall time and headline measures), with a link to the comparison (null: none).
void write_overview(const fs::path& dir, const std::vector<SweepAxis>& axes,
                    const std::vector<SweepRun>& runs, const std::vector<RunRecord>& records,
                    const std::vector<std::string>& snapshots, const std::string& bed_note,
                    const viz::Comparison* compared) {
  using viz::html_escape;
  std::ostringstream h;
  h << "<!doctype html><html><head><meta charset=\"utf-8\"><title>sweep</title><style>"
       "body{font-family:sans-serif}div.run{display:inline-block;vertical-align:top;margin:6px;"
       "padding:6px;border:1px solid #bbb}img{width:320px;height:320px}</style></head><body>\n"
       "<h1>Sweep of "
    << runs.size() << " runs</h1>\n<p>varied:";
  for (const SweepAxis& a : axes) {
    h << " <b>" << html_escape(a.key) << "</b> =";
    for (const std::string& v : a.values) h << " " << html_escape(v);
    h << ";";
  }
  h << " " << html_escape(bed_note) << ".";
  if (compared) h << " Measures with their errors: <a href=\"compare/compare.html\">compare</a>.";
  h << "</p>\n";
  for (size_t k = 0; k < runs.size(); ++k) {
    h << "<div class=\"run\">";
    if (!snapshots[k].empty())
      h << "<a href=\"" << html_escape(snapshots[k]) << "\"><img src=\""
        << html_escape(snapshots[k]) << "\" alt=\"last frame\"></a><br>";
    h << "<b>" << html_escape(runs[k].name) << "</b><br>";
    for (const auto& [key, v] : runs[k].settings)
      h << html_escape(key) << " = " << html_escape(v) << "<br>";
    h << html_escape(records[k].status);
    if (std::isfinite(records[k].wall_s)) h << ", " << human_time(records[k].wall_s);
    // The run's headline measures from the comparison (its table has them all, with notes).
    if (compared)
      for (const viz::RunSummary& m : compared->runs) {
        if (m.label != runs[k].name) continue;
        h << "<br>coarse max height " << viz::with_error(m.max_height.mean, m.max_height.error, 1e3)
          << " mm<br>S_depth " << viz::with_error(m.s_depth.mean, m.s_depth.spread, 1) << " (drift "
          << viz::rounded_like(m.s_depth.drift, m.s_depth.spread, 1) << ")";
      }
    h << "</div>\n";
  }
  h << "</body></html>\n";
  io::write_text_atomically(dir / "sweep.html", h.str());
}

}  // namespace

int sweep_main(int argc, char** argv) {
  for (int k = 1; k < argc; ++k)
    if (std::string(argv[k]) == "--help" || std::string(argv[k]) == "-h") {
      std::printf("%s", kSweepUsage);
      return 0;
    }
  const Options o = parse(argc, argv);
  const bool own_bed = o.bed.empty();
  const bool bed_each = o.bed == "none";
  if (!bed_each)  // the runs start from one bed, so these keys would change nothing or not fit
    for (const SweepAxis& a : o.axes)
      for (const char* k : {"particles.settle_time", "particles.counts", "particles.diameters",
                            "particles.seed", "particles.fill_height"})
        if (a.key == k)
          throw SceneError("--vary " + a.key +
                           ": the runs start from one settled bed, which this key would not "
                           "change or would not fit; give --bed none to fill and settle each run");
  const std::vector<std::string> reserved{"output.dir", "particles.bed"};
  const std::vector<SweepRun> runs = plan_sweep(o.axes, reserved);
  const fs::path dir = o.out_dir;
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw SceneError("--out " + o.out_dir + ": exists and is not a folder");
  if (!o.resume && !o.plan_only && fs::exists(dir) && !fs::is_empty(dir))
    throw SceneError("--out " + o.out_dir +
                     ": exists and is not empty; continue that sweep with --resume, or give "
                     "another --out");

  // Every scene is loaded before anything runs, so a bad key or value stops the sweep before it
  // writes anything. (The bed's fit in each run's pan is checked when that run builds.)
  const fs::path bed_dir = dir / "bed";
  const std::vector<std::string> bed_overrides{"--liquid.water_content=0", "--run.duration=0",
                                               "--output.dir=" + bed_dir.string()};
  auto run_overrides = [&](const SweepRun& r, bool with_bed) {
    std::vector<std::string> v = joined(o.overrides, r.overrides());
    if (!bed_each) {
      v.push_back("--particles.settle_time=0");
      // Absolute: a relative particles.bed is looked for beside the scene file first.
      if (with_bed)
        v.push_back("--particles.bed=" +
                    fs::absolute(own_bed ? bed_dir : fs::path(o.bed)).string());
    }
    v.push_back("--output.dir=" + (dir / r.name).string());
    return v;
  };
  if (own_bed) load_scene(o.scene_file, joined(o.overrides, bed_overrides));
  for (const SweepRun& r : runs) {
    try {
      load_scene(o.scene_file, run_overrides(r, /*with_bed=*/!own_bed));
    } catch (const SceneError& e) {
      throw SceneError("sweep run " + r.name + ": " + e.what());
    }
  }

  if (o.plan_only) {  // what the sweep would run; nothing is written
    std::printf("bed: %s\n", bed_each  ? "none (each run fills and settles its charge)"
                             : own_bed ? (bed_dir.string() + " (settled without water)").c_str()
                                       : o.bed.c_str());
    for (const SweepRun& r : runs) {
      std::printf("%s:", (dir / r.name).c_str());
      for (const auto& [key, v] : r.settings) std::printf(" --%s=%s", key.c_str(), v.c_str());
      std::printf("\n");
    }
    return 0;
  }
  fs::create_directories(dir);
  std::vector<RunRecord> records(runs.size());
  write_index(dir, o.axes, runs, records);
  const RunOptions quiet_or_not{false, o.quiet};
  auto resumable = [&](const fs::path& d) { return o.resume && fs::exists(d / "checkpoint.bin"); };
  if (own_bed) {
    if (!o.quiet)
      std::fprintf(stderr, "sweep: settling the charge without water in %s\n", bed_dir.c_str());
    RunOptions ro = quiet_or_not;
    ro.resume = resumable(bed_dir);
    const int rc = run_scene(load_scene(o.scene_file, joined(o.overrides, bed_overrides)), ro);
    if (rc != 0) {
      std::fprintf(stderr, "sweep: the bed run stopped (exit %d)%s\n", rc,
                   rc == 130 ? "; continue with --resume" : "");
      return rc;
    }
  }
  double timed_wall = 0;  // s, over timed_runs runs
  int timed_runs = 0;
  for (size_t k = 0; k < runs.size(); ++k) {
    const SweepRun& r = runs[k];
    const fs::path run_dir = dir / r.name;
    if (!o.quiet) {
      std::string what;
      for (const auto& [key, v] : r.settings) what += (what.empty() ? "" : ", ") + key + " = " + v;
      // The sweep's ETA: the mean wall time of the runs done so far in this call, times the
      // runs left (runs that a resume finds done take no time, so it errs low).
      std::string eta;
      if (timed_runs > 0)
        eta = ", sweep ETA " + human_time(timed_wall / timed_runs * double(runs.size() - k));
      std::fprintf(stderr, "\nsweep: run %zu/%zu %s (%s%s)\n", k + 1, runs.size(), r.name.c_str(),
                   what.c_str(), eta.c_str());
    }
    records[k].status = "running";  // what the index says if the process is killed
    write_index(dir, o.axes, runs, records);
    RunOptions ro = quiet_or_not;
    ro.resume = resumable(run_dir);
    const auto t0 = std::chrono::steady_clock::now();
    int rc = 0;
    try {
      rc = run_scene(load_scene(o.scene_file, run_overrides(r, true)), ro);
    } catch (const SceneError& e) {
      records[k].status = "failed";
      write_index(dir, o.axes, runs, records);
      // The shared bed does not fit this run's pan (or charge): say how to settle each run.
      const bool bed_misfit = !bed_each && dynamic_cast<const BedError*>(&e) != nullptr;
      throw SceneError(
          "sweep run " + r.name + ": " + e.what() +
          (bed_misfit ? " (give --bed none to fill and settle each run in its own pan)" : ""));
    }
    records[k].wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    timed_wall += records[k].wall_s;
    ++timed_runs;
    records[k].status = rc == 0     ? "done"
                        : rc == 3   ? "stopped by a guard"
                        : rc == 130 ? "interrupted"
                                    : "failed";
    write_index(dir, o.axes, runs, records);
    if (rc == 130) {
      std::fprintf(stderr,
                   "sweep: interrupted in run %s; continue with the same command and --resume\n",
                   r.name.c_str());
      return 130;
    }
    if (rc == 3) {
      std::fprintf(stderr, "sweep: a guard stopped run %s; it is left out of the comparison\n",
                   r.name.c_str());
    } else if (rc != 0) {
      std::fprintf(stderr, "sweep: run %s failed (exit %d)\n", r.name.c_str(), rc);
      return rc;
    }
    if (!o.quiet)
      std::fprintf(stderr, "sweep: run %s took %s\n", r.name.c_str(),
                   human_time(records[k].wall_s).c_str());
  }
  // From here on every run is done or was stopped by a guard.
  std::vector<std::string> done_dirs, done_names;
  bool guard_stopped = false;
  for (size_t k = 0; k < runs.size(); ++k) {
    guard_stopped |= records[k].status != "done";
    if (records[k].status != "done") continue;
    done_dirs.push_back((dir / runs[k].name).string());
    done_names.push_back(runs[k].name);
  }
  std::optional<viz::Comparison> compared;
  if (o.compare && done_dirs.size() >= 2) {
    viz::AnalysisOptions ao;
    ao.t_min = o.t_min;
    compared = viz::compare_runs(done_dirs, done_names, ao);
    viz::write_comparison(*compared, (dir / "compare").string());
  } else if (o.compare) {
    std::fprintf(stderr, "sweep: fewer than two runs completed; no comparison\n");
  }
  std::vector<std::string> snapshots(runs.size());  // per run, relative to dir; "" = none
  // Snapshots of every run: each ran to its end or to a guard (the state it stopped at).
  if (o.render) {
    try {
      const auto display = viz::ensure_display();  // our own Xvfb when there is no X server
      if (display) display->detach();              // VTK may talk to X until exit
      for (size_t k = 0; k < runs.size(); ++k) {
        viz::RenderRunOptions ro;
        ro.render.width = ro.render.height = 480;
        ro.out_dir = (dir / "snapshots" / runs[k].name).string();
        const std::vector<std::string> png = viz::render_run((dir / runs[k].name).string(), ro);
        if (!png.empty()) snapshots[k] = fs::relative(png.back(), dir).string();
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "sweep: no snapshots (%s)\n", e.what());
    }
  }
  const std::string bed_note = bed_each  ? "every run filled and settled its own charge"
                               : own_bed ? "every run started from the bed in bed/"
                                         : "every run started from the bed " + o.bed;
  write_overview(dir, o.axes, runs, records, snapshots, bed_note, compared ? &*compared : nullptr);
  std::printf("%s\n", (dir / "sweep.html").c_str());
  if (!o.quiet)
    std::fprintf(stderr, "sweep: %zu runs in %s (index: sweep.csv)\n", runs.size(), dir.c_str());
  return guard_stopped ? 3 : 0;
}

}  // namespace pellet
