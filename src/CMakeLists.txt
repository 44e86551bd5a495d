# pellet_io (io/CMakeLists.txt): output files, VTU/PVD written and read back, shared with
# pellet_viz. pellet_core: the DEM engine (particles, contact laws, neighbour search,
# integration, liquid bridges, scenes, the run loop) and its checkpoints (io/checkpoint.cpp);
# links pellet_io. pellet_cli: the commands built on it (the accuracy report, the sweep, the
# bridge probe), which also draw plots through pellet_viz. `pelletizer`: the command-line tool.
add_subdirectory(io)
file(GLOB_RECURSE core_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(FILTER core_sources EXCLUDE REGEX ".*/(cli|io)/.*")
list(APPEND core_sources "${CMAKE_CURRENT_SOURCE_DIR}/io/checkpoint.cpp")  # needs core/system.hpp
add_library(pellet_core STATIC ${core_sources})
target_include_directories(pellet_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
find_package(Boost REQUIRED COMPONENTS program_options)
target_link_libraries(pellet_core PUBLIC pellet_io pellet_geometry OpenMP::OpenMP_CXX Boost::program_options)

if(PELLET_FUZZ)  # the tools need pellet_viz, which a fuzz build leaves out
  return()
endif()
file(GLOB cli_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp")
list(FILTER cli_sources EXCLUDE REGEX ".*/main\\.cpp$")
add_library(pellet_cli STATIC ${cli_sources})
target_link_libraries(pellet_cli PUBLIC pellet_core pellet_viz)
add_executable(pelletizer cli/main.cpp)
target_link_libraries(pelletizer PRIVATE pellet_cli)
