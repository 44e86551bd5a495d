# Benchmarks: `pellet_bench` prints particle-steps per second, ms per step, stage times and peak memory.
file(GLOB bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
if(bench_sources)
  add_executable(pellet_bench ${bench_sources})
  target_link_libraries(pellet_bench PRIVATE pellet_core pellet_geometry)
endif()
