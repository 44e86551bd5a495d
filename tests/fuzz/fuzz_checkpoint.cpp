// libFuzzer target: the checkpoint reader (header, sections, checksum, particle arrays), as
// particles.bed and --resume read it. A std::runtime_error naming the file is the expected
// answer to bad input; anything else is a bug.
#include <cstdint>
#include <stdexcept>

#include "fuzz_input.hpp"
#include "io/checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = pellet::fuzz::input_file(data, size, ".bin");
  try {
    pellet::io::load_checkpoint_bed(path);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
