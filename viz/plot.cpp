#include "viz/plot.hpp"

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

void plot_to_png(const PlotSpec& spec, const std::string& png_path) {
  if (!gnuplot_available())
    throw std::runtime_error("cannot draw " + png_path +
                             ": gnuplot is not installed (apt-get install gnuplot-nox)");
  const std::string data_path = png_path + ".dat", script_path = png_path + ".gp";
  {
    std::ofstream data(data_path);
    for (const auto& s : spec.series) {
      data << "# " << s.label << "\n";
      for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        char line[64];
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
     << "\nset ylabel " << quoted(spec.ylabel) << "\nset grid\nset key best\n";
  if (spec.logx) gp << "set logscale x\nset format x \"%g\"\n";
  if (spec.logy) gp << "set logscale y\nset format y \"%g\"\n";
  gp << "plot ";
  for (size_t k = 0; k < spec.series.size(); ++k) {
    if (k) gp << ", ";
    gp << quoted(data_path) << " index " << k << " using 1:2 with " << spec.series[k].style
       << " title " << quoted(spec.series[k].label);
  }
  gp << "\n";
  gp.close();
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

}  // namespace pellet::viz
