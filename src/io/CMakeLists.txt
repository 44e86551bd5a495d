# pellet_io: the simulator's output files, written and read back: VTU frames (particles, pan
# mesh, bridges), PVD series, the frames' schema, the CSV log, atomic file writes. Shared by the
# engine (pellet_core) and the viz tools (pellet_viz). Needs only pellet_geometry (Vec3, Mat3);
# VTK stays private, inside the .cpp files. checkpoint.cpp depends on the engine's System and
# is part of pellet_core (src/CMakeLists.txt).
file(GLOB io_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(FILTER io_sources EXCLUDE REGEX ".*/checkpoint\\.cpp$")
add_library(pellet_io STATIC ${io_sources})
target_include_directories(pellet_io PUBLIC "${PROJECT_SOURCE_DIR}/src")  # "io/..."
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel CommonMisc CommonExecutionModel
  IOCore IOXML)
target_link_libraries(pellet_io PUBLIC pellet_geometry PRIVATE ${VTK_LIBRARIES})
