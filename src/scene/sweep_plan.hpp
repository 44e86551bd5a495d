// The plan of `pelletizer sweep` (cli/sweep.cpp): the scene keys it varies, and the runs that
// their combinations make, each with a folder name that says its settings.
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace pellet {

// One varied key and its values, from "--vary section.key=v1,v2,..." (';' separates the values
// instead when the spec holds one, for values with commas in them).
struct SweepAxis {
  std::string key;  // "section.key"
  std::vector<std::string> values;
};

// Parses "section.key=v1,v2,..."; throws SceneError naming the spec when the key or a value is
// missing, or a value repeats. The key itself is checked when the runs' scenes are loaded.
SweepAxis parse_sweep_axis(const std::string& spec);

struct SweepRun {
  std::string name;                                           // folder name, unique in the sweep
  std::vector<std::pair<std::string, std::string>> settings;  // key, value: one per axis
  // The settings as scene overrides ("--section.key=value").
  std::vector<std::string> overrides() const;
};

// Every combination of the axes' values, the first axis varying slowest. A run's name joins
// "<key>-<value>" per axis with '_': the key's last part (its full name with '.' as '-' when two
// axes share a last part), the value with characters other than [A-Za-z0-9.+-] as '_' (a path:
// its file stem). Throws SceneError for no axes, a key varied twice, or a key the sweep sets for
// its runs (`reserved`, e.g. output.dir).
std::vector<SweepRun> plan_sweep(const std::vector<SweepAxis>& axes,
                                 const std::vector<std::string>& reserved);

}  // namespace pellet
