// Scene files: INI-style sections [pan] [particles] [contact] [liquid] [run] [output] read with
// Boost.Program_options; any key can be overridden on the command line (--run.duration=3).
// Unknown keys, missing values, wrong types and physically meaningless values are errors
// (SceneError) naming the key and where it came from (file or command line).
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "scene/scene.hpp"

namespace pellet {

struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// particles.bed cannot start this scene: not found or unreadable, or its particles do not fit
// this scene's classes, counts or pan.
struct BedError : SceneError {
  using SceneError::SceneError;
};

// Reads `path` (may be empty: defaults only) and applies `overrides` ("--section.key=value"
// or "section.key=value"). Validates everything; throws SceneError.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides);

// Every key with its unit, default and meaning, for --help.
std::string scene_help();

// The scene as config text, one section per block (what load_scene would read back).
std::string scene_to_text(const Scene& s);

// The keys whose values differ between two effective scene texts (scene_to_text), one line each
// ("key: a -> b"; a key missing from one side shows as "(none)"), except those a resumed run may
// change: run.duration, run.threads, run.guards, run.force_dt, run.max_overlap, particles.bed
// and every output key.
std::vector<std::string> resume_differences(const std::string& checkpoint_text,
                                            const std::string& scene_text);

}  // namespace pellet
