// Line and scatter plots to PNG through gnuplot (Debian package gnuplot-nox, pngcairo
// terminal: no display needed). Chosen over drawing our own axes because gnuplot gives
// labelled, log-scale-capable axes for free and is a stable, well-kept package.
#pragma once
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace pellet::viz {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  std::string style = "linespoints";  // gnuplot "with" style: lines, points, linespoints
  // Error bars (same length as y), drawn with a style that takes them, e.g. "yerrorlines".
  std::vector<double> yerr = {};
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  bool logx = false, logy = false;
  int width = 900, height = 600;  // pixels
  std::vector<PlotSeries> series;
  bool equal_axes = false;  // same scale on x and y (pan-plane trajectories)
  std::vector<std::pair<double, std::string>> xtic_labels;  // named x positions, if any
  std::vector<double> x_marks;  // x positions marked by dashed vertical lines
};

// Heat map of a regular grid of cells (gnuplot `with image`). Cell (i, j) spans
// [x0 + i dx, x0 + (i+1) dx) x [y0 + j dy, y0 + (j+1) dy); `values` is row-major, index j * nx + i;
// NaN cells are drawn white (empty). Colour range [zmin, zmax], automatic where NaN.
struct HeatMapSpec {
  std::string title, xlabel, ylabel, cblabel;
  int nx = 0, ny = 0;
  double x0 = 0, y0 = 0, dx = 1, dy = 1;
  std::vector<double> values;
  double zmin = std::numeric_limits<double>::quiet_NaN();
  double zmax = std::numeric_limits<double>::quiet_NaN();
  bool equal_axes = true;         // same scale on x and y
  int width = 700, height = 600;  // pixels
};

// True when a gnuplot executable is on PATH.
bool gnuplot_available();

// Writes `png_path` (and a data file + script next to it, `<png>.dat` / `<png>.gp`, removed
// on success). Throws std::runtime_error naming the file when gnuplot is missing or fails.
void plot_to_png(const PlotSpec& spec, const std::string& png_path);

// Same contract as plot_to_png. Throws std::invalid_argument when values.size() != nx * ny.
void heatmap_to_png(const HeatMapSpec& spec, const std::string& png_path);

}  // namespace pellet::viz
