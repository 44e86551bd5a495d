#include "io/pvd_series.hpp"

#include <cctype>
#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "io/atomic_file.hpp"
#include "io/input_file.hpp"

namespace pellet::io {

namespace fs = std::filesystem;

std::string format_double(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

namespace {

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string xml_unescape(const std::string& s) {
  static const std::pair<const char*, char> entities[] = {
      {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    bool matched = false;
    if (s[i] == '&') {
      for (const auto& [text, c] : entities) {
        if (s.compare(i, std::char_traits<char>::length(text), text) == 0) {
          out += c;
          i += std::char_traits<char>::length(text);
          matched = true;
          break;
        }
      }
    }
    if (!matched) out += s[i++];
  }
  return out;
}

// Value of attribute `key` inside one tag's text, e.g. key="file" in `<DataSet file="a.vtu"/>`.
bool attribute(const std::string& tag, const std::string& key, std::string& value) {
  for (std::size_t pos = 0; (pos = tag.find(key, pos)) != std::string::npos; pos += key.size()) {
    const bool starts_word = pos > 0 && std::isspace(static_cast<unsigned char>(tag[pos - 1]));
    std::size_t i = pos + key.size();
    while (i < tag.size() && std::isspace(static_cast<unsigned char>(tag[i]))) ++i;
    if (!starts_word || i >= tag.size() || tag[i] != '=') continue;
    ++i;
    while (i < tag.size() && std::isspace(static_cast<unsigned char>(tag[i]))) ++i;
    if (i >= tag.size() || (tag[i] != '"' && tag[i] != '\'')) return false;
    const std::size_t end = tag.find(tag[i], i + 1);
    if (end == std::string::npos) return false;
    value = xml_unescape(tag.substr(i + 1, end - i - 1));
    return true;
  }
  return false;
}

}  // namespace

PvdSeries::PvdSeries(fs::path dir, std::string name)
    : dir_(std::move(dir)), name_(std::move(name)) {
  rewrite();
}

fs::path PvdSeries::path() const { return dir_ / (name_ + ".pvd"); }

std::vector<PvdSeries::Entry> PvdSeries::read(const fs::path& pvd_path) {
  check_input_file(pvd_path);
  std::ifstream in(pvd_path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + pvd_path.string() + "': cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const auto fail = [&](const std::string& why) {
    return std::runtime_error("cannot read '" + pvd_path.string() + "': " + why);
  };
  if (text.find("<VTKFile") == std::string::npos || text.find("Collection") == std::string::npos)
    throw fail("not a VTK Collection (.pvd) file");
  if (text.find("</VTKFile>") == std::string::npos)
    throw fail("not valid XML (truncated: no </VTKFile>)");

  std::vector<Entry> entries;
  for (std::size_t pos = 0; (pos = text.find("<DataSet", pos)) != std::string::npos;) {
    const std::size_t end = text.find('>', pos);
    if (end == std::string::npos) throw fail("not valid XML (unterminated DataSet tag)");
    const std::string tag = text.substr(pos, end - pos);
    std::string t, file;
    if (!attribute(tag, "timestep", t) || !attribute(tag, "file", file))
      throw fail("DataSet without timestep or file: " + tag);
    Entry e{0, file};
    const auto r = std::from_chars(t.data(), t.data() + t.size(), e.time);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size()) throw fail("bad timestep '" + t + "'");
    entries.push_back(std::move(e));
    pos = end;
  }
  return entries;
}

PvdSeries PvdSeries::resume(fs::path dir, std::string name, double t_resume) {
  PvdSeries s;
  s.dir_ = std::move(dir);
  s.name_ = std::move(name);
  for (auto& e : read(s.path()))
    if (e.time <= t_resume) s.entries_.push_back(std::move(e));
  s.rewrite();
  return s;
}

void PvdSeries::add(double time, const std::string& vtu_file) {
  if (!entries_.empty() && !(time > entries_.back().time))
    throw std::invalid_argument("PvdSeries '" + path().string() + "': time " + format_double(time) +
                                " does not follow " + format_double(entries_.back().time));
  fs::path f(vtu_file);
  if (f.is_absolute())
    f = f.lexically_normal().lexically_relative(fs::absolute(dir_).lexically_normal());
  entries_.push_back({time, f.generic_string()});
  try {
    rewrite();
  } catch (...) {
    entries_.pop_back();
    throw;
  }
}

void PvdSeries::rewrite() const {
  std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const auto& e : entries_) {
    xml += "    <DataSet timestep=\"" + format_double(e.time) + "\" group=\"\" part=\"0\" file=\"" +
           xml_escape(e.file) + "\"/>\n";
  }
  xml += "  </Collection>\n</VTKFile>\n";
  write_text_atomically(path(), xml);
}

}  // namespace pellet::io
