# pellet_geometry: vectors, STL meshes (read, validate, generate) and wall queries through CGAL AABB trees.
# CGAL stays inside the .cpp files (pimpl), so its headers never reach the engine.
file(GLOB geometry_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(pellet_geometry STATIC ${geometry_sources})
target_include_directories(pellet_geometry PUBLIC "${PROJECT_SOURCE_DIR}")
find_package(CGAL REQUIRED)
target_link_libraries(pellet_geometry PRIVATE CGAL::CGAL PUBLIC OpenMP::OpenMP_CXX)

# pellet-mesh: generates geometry/meshes/*.stl and prints a mesh's report (geometry/README.md).
add_executable(pellet-mesh tools/pellet_mesh.cpp)
target_link_libraries(pellet-mesh PRIVATE pellet_geometry)
