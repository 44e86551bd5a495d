#include "io/input_file.hpp"

#include <stdexcept>
#include <string>

namespace pellet::io {

namespace fs = std::filesystem;

void check_input_file(const fs::path& path) {
  const auto fail = [&](const char* why) {
    return std::runtime_error("cannot read '" + path.string() + "': " + why);
  };
  std::error_code ec;
  if (!fs::exists(path, ec)) throw fail("no such file");
  if (fs::is_directory(path, ec)) throw fail("is a directory, not a file");
  if (fs::file_size(path, ec) == 0 && !ec) throw fail("file is empty");
}

}  // namespace pellet::io
