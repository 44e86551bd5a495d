// Reads a .vtu file back (any file vtkXMLUnstructuredGridReader accepts) into plain arrays:
// used to resume a run from its last particle frame, and by the tests to check what was written.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "geometry/vec3.hpp"

namespace pellet::io {

// VTK cell type codes (VtuContents::cell_types) of the cells the frames use.
namespace cell {
inline constexpr int kVertex = 1, kLine = 3, kTriangle = 5, kPolygon = 7, kQuad = 9;
}

// One data array. Integer VTK types land in `integers`, floating ones in `reals`; values are
// stored tuple by tuple (components interleaved), exactly as in the file.
struct VtuArray {
  std::string name;
  std::string type;  // VTK XML type name: "Float64", "Int32", "Int64", ...
  int components = 1;
  std::size_t tuples = 0;
  std::vector<double> reals;
  std::vector<int64_t> integers;

  bool is_integer() const { return type.rfind("Float", 0) != 0; }
  double value(std::size_t tuple, int component = 0) const {
    const std::size_t k = tuple * components + component;
    return is_integer() ? static_cast<double>(integers[k]) : reals[k];
  }
};

struct VtuContents {
  std::vector<Vec3> points;      // as doubles, whatever the stored type
  std::string points_type;       // "Float64" or "Float32"
  std::vector<int> cell_types;   // VTK cell type per cell (cell::kVertex, ...)
  std::vector<int64_t> offsets;  // cell c uses connectivity[offsets[c] .. offsets[c+1])
  std::vector<int64_t> connectivity;
  std::vector<VtuArray> point_data, cell_data, field_data;

  // The array of that name, or nullptr.
  const VtuArray* point_array(const std::string& name) const;
  const VtuArray* cell_array(const std::string& name) const;
  const VtuArray* field_array(const std::string& name) const;
};

// Throws std::runtime_error "cannot read '<path>': ..." when the file is missing, empty, a
// directory, or not a VTU file VTK can read (with the VTK reader's messages, which are then not
// printed; VTK's XML parser and pipeline still print theirs).
VtuContents read_vtu(const std::filesystem::path& path);

}  // namespace pellet::io
