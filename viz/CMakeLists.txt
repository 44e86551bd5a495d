# pellet_viz: a run's series as in-memory frames (read through pellet_io), offscreen rendering,
# the paper's measurements, and plots.
# `pelletizer-viz`: the tool that renders frames and writes analysis reports.
file(GLOB viz_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(FILTER viz_sources EXCLUDE REGEX ".*/main\\.cpp$")
add_library(pellet_viz STATIC ${viz_sources})
target_include_directories(pellet_viz PUBLIC "${PROJECT_SOURCE_DIR}")
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOImage RenderingCore
  RenderingOpenGL2 RenderingFreeType InteractionStyle FiltersSources FiltersGeneral)
target_link_libraries(pellet_viz PUBLIC pellet_io pellet_geometry PRIVATE ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS pellet_viz MODULES ${VTK_LIBRARIES})
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/main.cpp")
  add_executable(pelletizer-viz main.cpp)
  target_link_libraries(pelletizer-viz PRIVATE pellet_viz)
endif()
