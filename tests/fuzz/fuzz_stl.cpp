// libFuzzer target: the STL reader (ASCII and binary, validation). A MeshError is the expected
// answer to bad input; anything else (another exception, a sanitizer report, a hang) is a bug.
#include <cstdint>

#include "fuzz_input.hpp"
#include "geometry/stl.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = pellet::fuzz::input_file(data, size, ".stl");
  try {
    pellet::MeshReport report;
    pellet::read_stl(path, 0.001, &report);
  } catch (const pellet::MeshError&) {
  }
  return 0;
}
