#include "scene/sweep_plan.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>

#include "scene/scene_config.hpp"

namespace pellet {
namespace {

std::string leaf(const std::string& key) {
  const size_t dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

// A value as a folder-name part: a path by its file stem, other characters than [A-Za-z0-9.+-]
// as '_'.
std::string name_part(const std::string& value) {
  std::string v = value;
  if (v.find('/') != std::string::npos) v = std::filesystem::path(v).stem().string();
  for (char& c : v)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '+' || c == '-')) c = '_';
  return v.empty() ? "_" : v;
}

}  // namespace

SweepAxis parse_sweep_axis(const std::string& spec) {
  auto fail = [&](const std::string& why) {
    throw SceneError("--vary " + spec + ": " + why + " (expected section.key=v1,v2,...)");
  };
  const size_t eq = spec.find('=');
  if (eq == std::string::npos) fail("no '='");
  SweepAxis a;
  a.key = spec.substr(0, eq);
  if (a.key.rfind("--", 0) == 0) a.key = a.key.substr(2);
  if (a.key.empty() || a.key.find('.') == std::string::npos) fail("no section.key before '='");
  const std::string list = spec.substr(eq + 1);
  const char sep = list.find(';') != std::string::npos ? ';' : ',';
  for (size_t b = 0;;) {
    const size_t e = list.find(sep, b);
    const std::string v = list.substr(b, e == std::string::npos ? std::string::npos : e - b);
    if (v.empty()) fail("an empty value");
    if (std::find(a.values.begin(), a.values.end(), v) != a.values.end())
      fail("the value '" + v + "' is given twice");
    a.values.push_back(v);
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return a;
}

std::vector<std::string> SweepRun::overrides() const {
  std::vector<std::string> o;
  for (const auto& [k, v] : settings) o.push_back("--" + k + "=" + v);
  return o;
}

std::vector<SweepRun> plan_sweep(const std::vector<SweepAxis>& axes,
                                 const std::vector<std::string>& reserved) {
  if (axes.empty()) throw SceneError("pelletizer sweep: no --vary section.key=v1,v2,... given");
  std::set<std::string> keys;
  std::vector<std::string> labels;
  for (const SweepAxis& a : axes) {
    if (!keys.insert(a.key).second) throw SceneError("--vary " + a.key + ": varied twice");
    if (std::find(reserved.begin(), reserved.end(), a.key) != reserved.end())
      throw SceneError("--vary " + a.key + ": the sweep sets this key for its runs");
  }
  for (const SweepAxis& a : axes) {
    const bool shared = std::count_if(axes.begin(), axes.end(), [&](const SweepAxis& b) {
                          return leaf(b.key) == leaf(a.key);
                        }) > 1;
    std::string l = shared ? a.key : leaf(a.key);
    std::replace(l.begin(), l.end(), '.', '-');
    labels.push_back(l);
  }
  std::vector<SweepRun> runs(1);
  for (size_t k = 0; k < axes.size(); ++k) {
    std::vector<SweepRun> next;
    for (const SweepRun& r : runs)
      for (const std::string& v : axes[k].values) {
        SweepRun n = r;
        n.settings.emplace_back(axes[k].key, v);
        n.name += (k ? "_" : "") + labels[k] + "-" + name_part(v);
        next.push_back(std::move(n));
      }
    runs = std::move(next);
  }
  // Values that differ only in characters a name cannot hold: numbered.
  std::set<std::string> taken;
  for (SweepRun& r : runs) {
    std::string n = r.name;
    for (int k = 2; !taken.insert(n).second; ++k) n = r.name + "-" + std::to_string(k);
    r.name = n;
  }
  return runs;
}

}  // namespace pellet
