// pelletizer-viz: renders snapshots of a run and writes the paper's measurements (viz/README.md).
//   pelletizer-viz render  RUN [--frame N | --range A:B | --all] [--size WxH] [--camera
//   axis|oblique]
//                               [--out DIR] [--movie out.mp4|out.gif] [--fps F] [--sphere-res N]
//   pelletizer-viz analyze RUN [--out DIR] [analysis options]
//   pelletizer-viz report  RUN_A RUN_B --out DIR [--label-a L] [--label-b L] [analysis options]
//   pelletizer-viz compare RUN RUN [RUN...] --out DIR [--labels L1,L2,...] [analysis options]
// analysis options: --cell M --coarse-radius M --extent M --bed-cell M --t-min S --stride K
//                   --min-samples N
// Exit status: 0 ok, 1 error (message names the file / array), 2 bad command line.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "viz/analysis_io.hpp"
#include "viz/compare.hpp"
#include "viz/display.hpp"
#include "viz/paper_io.hpp"
#include "viz/render_run.hpp"
#include "viz/run_log.hpp"

namespace fs = std::filesystem;
using namespace pellet::viz;

namespace {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const char* kUsage =
    "usage:\n"
    "  pelletizer-viz render  RUN_DIR|particles.pvd [--frame N | --range A:B | --all]\n"
    "                         [--size WxH] [--camera axis|oblique] [--out DIR]\n"
    "                         [--movie out.mp4|out.gif] [--fps F] [--sphere-res N]\n"
    "  pelletizer-viz analyze RUN_DIR [--out DIR] [options]\n"
    "  pelletizer-viz report  RUN_A RUN_B --out DIR [--label-a NAME] [--label-b NAME] [options]\n"
    "  pelletizer-viz compare RUN RUN [RUN...] --out DIR [--labels A,B,...] [options]\n"
    "                         (the scene keys that differ, each run's measures with their errors)\n"
    "  pelletizer-viz compare SWEEP_DIR --out DIR [options]   (the completed runs of a sweep)\n"
    "  pelletizer-viz paper   DRY_RUN WET_RUN --out DIR [--twins DRY_TWIN,WET_TWIN]\n"
    "                         [--revolution S] [--snapshots N] [--image-size PX]\n"
    "                         [--bed-min-height M] [--upslope M] [--pass-rise D] [options]\n"
    "                         (wet against dry per revolution, against the twins' chaos floor)\n"
    "options: --cell M (2 cm velocity cells: 0.02)  --coarse-radius M (0.0035)\n"
    "         --extent M (half width of the velocity map: 0.16)  --bed-cell M (0.02)\n"
    "         --t-min S (skip frames before; default: the run's particles.settle_time)\n"
    "         --stride K (every K-th frame)  --min-samples N\n";

double to_double(const std::string& opt, const std::string& v) {
  try {
    size_t used = 0;
    const double d = std::stod(v, &used);
    if (used == v.size()) return d;
  } catch (const std::exception&) {
  }
  throw UsageError(opt + ": not a number: '" + v + "'");
}

long to_long(const std::string& opt, const std::string& v) {
  try {
    size_t used = 0;
    const long d = std::stol(v, &used);
    if (used == v.size()) return d;
  } catch (const std::exception&) {
  }
  throw UsageError(opt + ": not an integer: '" + v + "'");
}

struct Args {
  std::vector<std::string> positional;
  std::vector<std::pair<std::string, std::string>> options;  // --name value, flags have ""
};

Args parse(int argc, char** argv, const std::vector<std::string>& flags) {
  Args a;
  for (int i = 2; i < argc; ++i) {
    const std::string s = argv[i];
    if (s.rfind("--", 0) == 0) {
      bool flag = false;
      for (const auto& f : flags) flag = flag || f == s;
      if (flag) {
        a.options.push_back({s, ""});
      } else {
        if (i + 1 >= argc) throw UsageError(s + " needs a value");
        a.options.push_back({s, argv[++i]});
      }
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

bool analysis_option(const std::string& k, const std::string& v, AnalysisOptions& o, int& stride) {
  if (k == "--cell")
    o.cell = to_double(k, v);
  else if (k == "--coarse-radius")
    o.coarse_min_radius = to_double(k, v);
  else if (k == "--extent")
    o.half_extent = to_double(k, v);
  else if (k == "--bed-cell")
    o.bed_cell = to_double(k, v);
  else if (k == "--t-min")
    o.t_min = to_double(k, v);
  else if (k == "--stride")
    stride = static_cast<int>(to_long(k, v));
  else if (k == "--min-samples")
    o.min_samples = static_cast<int>(to_long(k, v));
  else
    return false;
  if (!(o.cell > 0) || !(o.half_extent > 0) || !(o.bed_cell > 0) || stride < 1)
    throw UsageError(k + ": must be positive");
  return true;
}

int cmd_render(int argc, char** argv) {
  const Args a = parse(argc, argv, {"--all"});
  if (a.positional.size() != 1) throw UsageError("render takes one RUN_DIR or particles.pvd");
  RenderRunOptions o;
  std::string movie;
  double fps = 10;
  o.out_dir = "";
  for (const auto& [k, v] : a.options) {
    if (k == "--frame")
      o.frames = {FrameSelection::One, to_long(k, v), 0};
    else if (k == "--all")
      o.frames.kind = FrameSelection::All;
    else if (k == "--range") {
      const auto colon = v.find(':');
      if (colon == std::string::npos) throw UsageError("--range wants A:B, got '" + v + "'");
      o.frames = {FrameSelection::Range, to_long(k, v.substr(0, colon)),
                  to_long(k, v.substr(colon + 1))};
    } else if (k == "--size") {
      const auto x = v.find('x');
      if (x == std::string::npos) throw UsageError("--size wants WxH, got '" + v + "'");
      o.render.width = static_cast<int>(to_long(k, v.substr(0, x)));
      o.render.height = static_cast<int>(to_long(k, v.substr(x + 1)));
      if (o.render.width < 16 || o.render.height < 16 || o.render.width > 8192 ||
          o.render.height > 8192)
        throw UsageError("--size: width and height must be 16..8192");
    } else if (k == "--camera") {
      if (v == "axis")
        o.render.camera = CameraKind::Axis;
      else if (v == "oblique")
        o.render.camera = CameraKind::Oblique;
      else
        throw UsageError("--camera is axis or oblique, got '" + v + "'");
    } else if (k == "--out")
      o.out_dir = v;
    else if (k == "--movie")
      movie = v;
    else if (k == "--fps")
      fps = to_double(k, v);
    else if (k == "--sphere-res")
      o.render.sphere_resolution = static_cast<int>(to_long(k, v));
    else
      throw UsageError("render: unknown option " + k);
  }
  if (o.out_dir.empty()) {
    const fs::path p(a.positional[0]);
    o.out_dir = ((fs::is_directory(p) ? p : p.parent_path()) / "frames").string();
  }
  const auto display = ensure_display();  // our own Xvfb when there is no X server
  if (display) {
    std::cerr << "pelletizer-viz: no X display, rendering on Xvfb " << display->display() << "\n";
    display->detach();  // VTK may talk to X until exit; Xvfb stops when we exit
  }
  const auto pngs = render_run(a.positional[0], o);
  for (const auto& p : pngs) std::cout << p << "\n";
  if (!movie.empty()) {
    if (!ffmpeg_available()) {
      std::cerr << "pelletizer-viz: ffmpeg is not installed (Debian: apt-get install ffmpeg); "
                   "skipping the movie "
                << movie << "\n";
    } else {
      make_movie(pngs, movie, fps);
      std::cout << movie << "\n";
    }
  }
  return 0;
}

int cmd_analyze(int argc, char** argv) {
  const Args a = parse(argc, argv, {});
  if (a.positional.size() != 1) throw UsageError("analyze takes one RUN_DIR");
  AnalysisOptions o;
  int stride = 1;
  std::string out;
  for (const auto& [k, v] : a.options) {
    if (k == "--out")
      out = v;
    else if (!analysis_option(k, v, o, stride))
      throw UsageError("analyze: unknown option " + k);
  }
  const fs::path run(a.positional[0]);
  if (out.empty()) out = ((fs::is_directory(run) ? run : run.parent_path()) / "analysis").string();
  const RunAnalysis r = analyze_run(run.string(), o, stride);
  const std::string label = fs::absolute(run).lexically_normal().filename().string();
  write_analysis(r, out, label);
  // The run's own log over the whole run, settling included: has the charge come to rest?
  const std::vector<std::string> notes =
      write_log_plots(run.string(), out, label, settle_time_of(run.string()));
  std::ofstream summary(fs::path(out) / "summary.md", std::ios::app);
  if (notes.empty())
    summary << "\nEnergy and contacts over the whole run (log.csv): log_energy.png, "
               "log_contacts.png\n";
  for (const auto& n : notes) {
    summary << "\n- " << n << "\n";
    std::cerr << "pelletizer-viz: note: " << n << "\n";
  }
  std::cout << out << "\n";
  return 0;
}

int cmd_report(int argc, char** argv) {
  const Args a = parse(argc, argv, {});
  if (a.positional.size() != 2) throw UsageError("report takes two run directories RUN_A RUN_B");
  AnalysisOptions o;
  int stride = 1;
  std::string out, la, lb;
  for (const auto& [k, v] : a.options) {
    if (k == "--out")
      out = v;
    else if (k == "--label-a")
      la = v;
    else if (k == "--label-b")
      lb = v;
    else if (!analysis_option(k, v, o, stride))
      throw UsageError("report: unknown option " + k);
  }
  if (out.empty()) throw UsageError("report needs --out DIR");
  auto name = [](const std::string& p) {
    return fs::absolute(p).lexically_normal().filename().string();
  };
  if (la.empty()) la = name(a.positional[0]);
  if (lb.empty()) lb = name(a.positional[1]);
  write_report(a.positional[0], a.positional[1], out, la, lb, o, stride);
  std::cout << (fs::path(out) / "report.html").string() << "\n";
  return 0;
}

int cmd_compare(int argc, char** argv) {
  Args a = parse(argc, argv, {});
  // A sweep's folder: its completed runs.
  if (a.positional.size() == 1 && fs::exists(fs::path(a.positional[0]) / "sweep.csv"))
    a.positional = completed_sweep_runs(a.positional[0]);
  if (a.positional.size() < 2)
    throw UsageError(
        "compare takes two run directories or more (or a sweep folder with two "
        "completed runs)");
  AnalysisOptions o;
  int stride = 1;
  std::string out;
  std::vector<std::string> labels;
  for (const auto& [k, v] : a.options) {
    if (k == "--out") {
      out = v;
    } else if (k == "--labels") {
      labels.clear();
      for (size_t b = 0;;) {
        const size_t e = v.find(',', b);
        labels.push_back(v.substr(b, e == std::string::npos ? std::string::npos : e - b));
        if (e == std::string::npos) break;
        b = e + 1;
      }
      if (labels.size() != a.positional.size())
        throw UsageError("--labels: " + std::to_string(labels.size()) + " labels for " +
                         std::to_string(a.positional.size()) + " runs");
    } else if (!analysis_option(k, v, o, stride)) {
      throw UsageError("compare: unknown option " + k);
    }
  }
  if (out.empty()) throw UsageError("compare needs --out DIR");
  const Comparison c = compare_runs(a.positional, labels, o, stride);
  write_comparison(c, out);
  std::cout << (fs::path(out) / "compare.html").string() << "\n";
  return 0;
}

int cmd_paper(int argc, char** argv) {
  const Args a = parse(argc, argv, {});
  if (a.positional.size() != 2) throw UsageError("paper takes two run directories DRY WET");
  PaperOptions o;
  o.analysis.min_samples = 10;  // a cell's mean speed from fewer samples is noise
  int stride = 1;
  std::string out;
  PaperRuns runs{a.positional[0], a.positional[1], "", ""};
  for (const auto& [k, v] : a.options) {
    if (k == "--out") {
      out = v;
    } else if (k == "--twins") {
      const auto comma = v.find(',');
      if (comma == std::string::npos) throw UsageError("--twins wants DRY_TWIN,WET_TWIN");
      runs.dry_twin = v.substr(0, comma);
      runs.wet_twin = v.substr(comma + 1);
    } else if (k == "--revolution") {
      o.revolution = to_double(k, v);
      if (!(o.revolution > 0)) throw UsageError("--revolution: must be > 0 s");
    } else if (k == "--snapshots") {
      o.snapshots = static_cast<int>(to_long(k, v));
      if (o.snapshots < 0 || o.snapshots > 16) throw UsageError("--snapshots: 0..16");
    } else if (k == "--image-size") {
      o.image_size = static_cast<int>(to_long(k, v));
      if (o.image_size < 64 || o.image_size > 4096) throw UsageError("--image-size: 64..4096");
    } else if (k == "--bed-min-height") {
      o.adhesion.bed_min_height = to_double(k, v);
      if (!(o.adhesion.bed_min_height > 0)) throw UsageError("--bed-min-height: must be > 0");
    } else if (k == "--pass-rise") {
      o.pass_rise = to_double(k, v);
      if (!(o.pass_rise > 0)) throw UsageError("--pass-rise: must be > 0 particle diameters");
    } else if (k == "--upslope") {
      o.adhesion.upslope = to_double(k, v);
    } else if (!analysis_option(k, v, o.analysis, stride) || k == "--stride") {
      throw UsageError("paper: unknown option " + k);
    }
  }
  o.adhesion.bed_cell = o.analysis.bed_cell;
  if (out.empty()) throw UsageError("paper needs --out DIR");
  std::unique_ptr<VirtualDisplay> display;
  if (o.snapshots > 0) {
    try {
      display = ensure_display();
      if (display) display->detach();
    } catch (const std::exception& e) {  // the measures do not need a display
      std::cerr << "pelletizer-viz: no snapshots: " << e.what() << "\n";
      o.snapshots = 0;
    }
  }
  std::cout << write_paper_comparison(runs, out, o) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help") {
    std::cout << kUsage;
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "render") return cmd_render(argc, argv);
    if (cmd == "analyze") return cmd_analyze(argc, argv);
    if (cmd == "report") return cmd_report(argc, argv);
    if (cmd == "compare") return cmd_compare(argc, argv);
    if (cmd == "paper") return cmd_paper(argc, argv);
    throw UsageError("unknown command '" + cmd + "'");
  } catch (const UsageError& e) {
    std::cerr << "pelletizer-viz: " << e.what() << "\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pelletizer-viz: error: " << e.what() << "\n";
    return 1;
  }
}
