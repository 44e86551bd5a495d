// pellet-mesh: generates the shipped wall meshes and inspects STL files (see geometry/README.md).
#include <iostream>

#include "geometry/mesh_tool.hpp"

int main(int argc, char** argv) {
  return pellet::pellet_mesh_main(std::vector<std::string>(argv + 1, argv + argc), std::cout,
                                  std::cerr);
}
