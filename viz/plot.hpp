// Line and scatter plots to PNG through gnuplot (Debian package gnuplot-nox, pngcairo
// terminal: no display needed). Chosen over drawing our own axes because gnuplot gives
// labelled, log-scale-capable axes for free and is a stable, well-kept package.
#pragma once
#include <string>
#include <vector>

namespace pellet::viz {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  std::string style = "linespoints";  // gnuplot "with" style: lines, points, linespoints
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  bool logx = false, logy = false;
  int width = 900, height = 600;  // pixels
  std::vector<PlotSeries> series;
};

// True when a gnuplot executable is on PATH.
bool gnuplot_available();

// Writes `png_path` (and a data file + script next to it, `<png>.dat` / `<png>.gp`, removed
// on success). Throws std::runtime_error naming the file when gnuplot is missing or fails.
void plot_to_png(const PlotSpec& spec, const std::string& png_path);

}  // namespace pellet::viz
