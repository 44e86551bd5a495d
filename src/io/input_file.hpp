// Checks shared by the readers (read_vtu, PvdSeries::read) before they open a file, so that
// each failure says what is wrong with it.
#pragma once
#include <filesystem>

namespace pellet::io {

// Throws std::runtime_error "cannot read '<path>': no such file" (or "is a directory, not a
// file", "file is empty") unless `path` is a non-empty file.
void check_input_file(const std::filesystem::path& path);

}  // namespace pellet::io
