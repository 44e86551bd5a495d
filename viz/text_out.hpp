// Small helpers shared by the writers of tables and reports (analysis_io.cpp, compare.cpp,
// and the CLI's sweep index).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace pellet::viz {

// A number as the tables print it: 6 significant digits, "nan" for NaN.
inline std::string num(double v) {
  if (std::isnan(v)) return "nan";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

inline std::ofstream open_out(const std::filesystem::path& p) {
  std::ofstream o(p);
  if (!o) throw std::runtime_error("cannot write " + p.string());
  return o;
}

// A size class by its diameter (m), e.g. "16 mm".
inline std::string class_name(double diameter) {
  char b[32];
  std::snprintf(b, sizeof b, "%g mm", std::round(diameter * 1e4) / 10);
  return b;
}

// Decimals that show an error e to two significant digits (-1: e is not a usable error).
inline int decimals_for(double e) {
  if (!(std::isfinite(e) && e > 0)) return -1;
  return std::max(0, 1 - int(std::floor(std::log10(e))));
}

// v times scale, rounded to the decimals of the error e times scale.
inline std::string rounded_like(double v, double e, double scale) {
  const int d = decimals_for(e * scale);
  if (d < 0 || !std::isfinite(v)) return num(v * scale);
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", d, v * scale);
  return b;
}

// "mean ± e" (both times scale), the mean rounded to the error's second significant digit.
inline std::string with_error(double mean, double e, double scale) {
  if (decimals_for(e * scale) < 0) return num(mean * scale);
  return rounded_like(mean, e, scale) + " ± " + rounded_like(e, e, scale);
}

// A CSV field: quoted (with quotes doubled) when it holds a comma, a quote or a newline.
inline std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

// Text for HTML element content.
inline std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s)
    o += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  return o;
}

}  // namespace pellet::viz
