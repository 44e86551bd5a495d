// libFuzzer target: the scene file parser and its checks (every key, value and range). A
// SceneError is the expected answer to bad input; anything else is a bug.
#include <cstdint>

#include "fuzz_input.hpp"
#include "scene/scene_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = pellet::fuzz::input_file(data, size, ".cfg");
  try {
    pellet::load_scene(path, {});
  } catch (const pellet::SceneError&) {
  }
  return 0;
}
