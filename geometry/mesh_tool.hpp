// The `pellet-mesh` command line (geometry/tools/pellet_mesh.cpp is a thin main around it, so
// the tests can run it in-process). Usage: see kPelletMeshUsage or `pellet-mesh --help`.
#pragma once
#include <ostream>
#include <string>
#include <vector>

namespace pellet {

extern const char* const kPelletMeshUsage;

// args excludes the program name. Returns the exit status: 0 ok, 1 bad mesh or I/O error,
// 2 bad command line. Messages go to `err`, results (info, written files) to `out`.
int pellet_mesh_main(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace pellet
