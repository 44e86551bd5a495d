// `pelletizer bridge`: parses options, prints the CSV, draws the optional plot.
#include "cli/bridge_probe.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "cli/probe.hpp"
#include "viz/plot.hpp"

int bridge_probe_main(int argc, char** argv) {
  using namespace pellet::liquid;
  BridgeProbeOptions o;
  std::string csv;
  std::vector<BridgeProbeRow> rows;
  try {
    o = parse_bridge_probe_args(argc, argv);
    if (o.help) {
      std::fputs(bridge_probe_help().c_str(), stdout);
      return 0;
    }
    if (!o.plot_path.empty() && !pellet::viz::gnuplot_available()) {
      std::fprintf(stderr,
                   "pelletizer bridge: error: --plot needs gnuplot on PATH (Debian: apt install "
                   "gnuplot-nox); nothing written\n");
      return 2;
    }
    rows = bridge_probe_rows(o, o.gaps);
    csv = bridge_probe_csv(rows);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pelletizer bridge: error: %s\n(see pelletizer bridge --help)\n",
                 e.what());
    return 2;
  }
  std::fputs(csv.c_str(), stdout);
  const std::string warn = validity_warning(rows.front().vstar, o.params);
  if (!warn.empty()) std::fprintf(stderr, "pelletizer bridge: warning: %s\n", warn.c_str());

  if (!o.plot_path.empty()) {
    try {
      // dense curve from 0 to 1.25 S_c (or the largest requested gap), plus the requested points
      const double s_c = rows.front().rupture_gap;
      double top = 1.25 * s_c;
      for (double g : o.gaps) top = std::max(top, g);
      std::vector<double> dense;
      for (int i = 0; i <= 400; ++i) dense.push_back(top * i / 400);
      pellet::viz::PlotSpec spec;
      spec.title = "liquid-bridge force, r_eff = " + std::to_string(rows.front().r_eff) +
                   " m, V* = " + std::to_string(rows.front().vstar);
      spec.xlabel = "surface gap [m]";
      spec.ylabel = "force [N]";
      pellet::viz::PlotSeries curve{"force", {}, {}, "lines"};
      for (const BridgeProbeRow& r : bridge_probe_rows(o, dense)) {
        curve.x.push_back(r.gap);
        curve.y.push_back(r.force);
      }
      pellet::viz::PlotSeries pts{"requested gaps", {}, {}, "points"};
      for (const BridgeProbeRow& r : rows) {
        pts.x.push_back(r.gap);
        pts.y.push_back(r.force);
      }
      spec.series = {curve, pts};
      pellet::viz::plot_to_png(spec, o.plot_path);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "pelletizer bridge: error: plot failed: %s\n", e.what());
      return 1;
    }
  }
  return 0;
}
