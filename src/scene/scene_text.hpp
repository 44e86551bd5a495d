// The "section.key" -> value pairs of a scene file's text as the runs write it (scene.cfg, the
// effective scene, and the copy in a checkpoint): "[section]" lines and "key = value" lines;
// blank lines and lines starting with '#' or ';' are skipped, spaces around names and values
// trimmed. Header-only, with no dependency: scene_config.cpp (resume's comparison) and
// pelletizer-viz (viz/compare.cpp, the keys that differ between runs) read scene texts with it.
#pragma once
#include <map>
#include <sstream>
#include <string>

namespace pellet {

inline std::map<std::string, std::string> scene_text_values(const std::string& text) {
  auto trim = [](const std::string& s) {
    const size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  };
  std::map<std::string, std::string> values;
  std::istringstream in(text);
  std::string section;
  for (std::string line; std::getline(in, line);) {
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#' || t[0] == ';') continue;
    if (t[0] == '[') {
      section = trim(t.substr(1, t.find(']') - 1));
      continue;
    }
    const size_t eq = t.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = trim(t.substr(0, eq));
    values[section.empty() ? key : section + "." + key] = trim(t.substr(eq + 1));
  }
  return values;
}

}  // namespace pellet
