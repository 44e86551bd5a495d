// Small helpers shared by the writers of tables and reports (analysis_io.cpp, compare.cpp,
// and the CLI's sweep index).
#pragma once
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
