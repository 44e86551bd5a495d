#include "viz/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace pellet::viz {

bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

static std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// Runs the script, renames <png>.tmp to <png> and removes the helper files on success.
static void run_gnuplot(const std::string& png_path, const std::string& data_path,
                        const std::string& script_path) {
  const std::string cmd = "gnuplot " + quoted(script_path) + " 2>" + quoted(png_path + ".log");
  const int rc = std::system(cmd.c_str());
  std::error_code ec;
  if (rc != 0) {
    std::ifstream log(png_path + ".log");
    std::string msg((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
    std::filesystem::remove(png_path + ".tmp", ec);
    throw std::runtime_error("gnuplot failed drawing " + png_path + " (script " + script_path +
                             "): " + msg);
  }
  std::filesystem::rename(png_path + ".tmp", png_path);
  std::filesystem::remove(data_path, ec);
  std::filesystem::remove(script_path, ec);
  std::filesystem::remove(png_path + ".log", ec);
}

void plot_to_png(const PlotSpec& spec, const std::string& png_path) {
  if (!gnuplot_available())
    throw std::runtime_error("cannot draw " + png_path +
                             ": gnuplot is not installed (apt-get install gnuplot-nox)");
  const std::string data_path = png_path + ".dat", script_path = png_path + ".gp";
  {
    std::ofstream data(data_path);
    for (const auto& s : spec.series) {
      data << "# " << s.label << "\n";
      const bool bars = !s.yerr.empty();
      for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        char line[96];
        if (bars)
          std::snprintf(line, sizeof line, "%.10g %.10g %.10g\n", s.x[i], s.y[i],
                        i < s.yerr.size() && std::isfinite(s.yerr[i]) ? s.yerr[i] : 0.0);
        else
          std::snprintf(line, sizeof line, "%.10g %.10g\n", s.x[i], s.y[i]);
        data << line;
      }
      data << "\n\n";
    }
  }
  std::ofstream gp(script_path);
  gp << "set terminal pngcairo size " << spec.width << "," << spec.height << " noenhanced\n";
  gp << "set output " << quoted(png_path + ".tmp") << "\n";
  gp << "set title " << quoted(spec.title) << "\nset xlabel " << quoted(spec.xlabel)
     << "\nset ylabel " << quoted(spec.ylabel) << "\nset grid\nset key top right\n";
  if (spec.equal_axes) gp << "set size ratio -1\n";
  if (spec.logx) gp << "set logscale x\nset format x \"%g\"\n";
  if (!spec.xtic_labels.empty()) {
    gp << "set xtics (";
    for (size_t k = 0; k < spec.xtic_labels.size(); ++k)
      gp << (k ? ", " : "") << quoted(spec.xtic_labels[k].second) << " "
         << spec.xtic_labels[k].first;
    gp << ")\nset offsets 0.5, 0.5, graph 0.05, graph 0.05\n";
  } else if (std::any_of(spec.series.begin(), spec.series.end(),
                         [](const PlotSeries& s) { return !s.yerr.empty(); })) {
    gp << "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n";  // end bars in view
  }
  if (spec.logy) gp << "set logscale y\nset format y \"%g\"\n";
  for (double x : spec.x_marks)
    gp << "set arrow from " << x << ", graph 0 to " << x
       << ", graph 1 nohead dt 2 lc rgb \"gray40\"\n";
  gp << "plot ";
  for (size_t k = 0; k < spec.series.size(); ++k) {
    if (k) gp << ", ";
    gp << quoted(data_path) << " index " << k << " using "
       << (spec.series[k].yerr.empty() ? "1:2" : "1:2:3") << " with " << spec.series[k].style
       << " title " << quoted(spec.series[k].label);
  }
  gp << "\n";
  gp.close();
  run_gnuplot(png_path, data_path, script_path);
}

void heatmap_to_png(const HeatMapSpec& spec, const std::string& png_path) {
  if (spec.nx <= 0 || spec.ny <= 0 || spec.values.size() != static_cast<size_t>(spec.nx) * spec.ny)
    throw std::invalid_argument("heat map " + png_path + ": values must hold nx * ny cells");
  if (!gnuplot_available())
    throw std::runtime_error("cannot draw " + png_path +
                             ": gnuplot is not installed (apt-get install gnuplot-nox)");
  const std::string data_path = png_path + ".dat", script_path = png_path + ".gp";
  {
    std::ofstream data(data_path);
    for (int j = 0; j < spec.ny; ++j) {
      for (int i = 0; i < spec.nx; ++i) {
        const double v = spec.values[static_cast<size_t>(j) * spec.nx + i];
        char line[96];
        std::snprintf(line, sizeof line, "%.10g %.10g %s\n", spec.x0 + (i + 0.5) * spec.dx,
                      spec.y0 + (j + 0.5) * spec.dy,
                      std::isfinite(v) ? std::to_string(v).c_str() : "NaN");
        data << line;
      }
      data << "\n";
    }
  }
  std::ofstream gp(script_path);
  gp << "set terminal pngcairo size " << spec.width << "," << spec.height << " noenhanced\n";
  gp << "set output " << quoted(png_path + ".tmp") << "\n";
  gp << "set title " << quoted(spec.title) << "\nset xlabel " << quoted(spec.xlabel)
     << "\nset ylabel " << quoted(spec.ylabel) << "\nset cblabel " << quoted(spec.cblabel) << "\n";
  gp << "set palette defined (0 '#000090', 0.35 '#00d0ff', 0.65 '#ffff00', 1 '#d00000')\n";
  if (spec.equal_axes) gp << "set size ratio -1\n";
  gp << "set xrange [" << spec.x0 << ":" << spec.x0 + spec.nx * spec.dx << "]\n";
  gp << "set yrange [" << spec.y0 << ":" << spec.y0 + spec.ny * spec.dy << "]\n";
  if (std::isfinite(spec.zmin) && std::isfinite(spec.zmax))
    gp << "set cbrange [" << spec.zmin << ":" << spec.zmax << "]\n";
  gp << "plot " << quoted(data_path) << " using 1:2:3 with image notitle\n";
  gp.close();
  run_gnuplot(png_path, data_path, script_path);
}

}  // namespace pellet::viz
