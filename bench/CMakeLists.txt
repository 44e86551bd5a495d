# Benchmarks: `pellet_bench` prints particle-steps per second, ms per step, stage times and peak memory.
file(GLOB bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
if(bench_sources)
  add_executable(pellet_bench ${bench_sources})
  target_link_libraries(pellet_bench PRIVATE pellet_core pellet_geometry)
endif()

# The bench's own options: a bad value is named and exits with 2 before any work.
if(PELLET_BUILD_TESTS AND bench_sources)
  foreach(case "measure-dt|auto|--measure-dt: 'auto' is not a number"
                "measure-dt|-1e-6|--measure-dt: -1e-6 is not a positive number"
                "threads|0|--threads: 0 is not >= 1"
                "steps|10x|--steps: '10x' is not a number")
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 option)
    list(GET parts 1 value)
    list(GET parts 2 message)
    add_test(NAME bench_rejects_${option}_${value}
             COMMAND sh -c "\"$<TARGET_FILE:pellet_bench>\" \"$0\" --${option} ${value} 2>&1; echo \"exit=$?\""
                     "${PROJECT_SOURCE_DIR}/cases/quick.cfg")
    set_tests_properties(bench_rejects_${option}_${value} PROPERTIES
                         PASS_REGULAR_EXPRESSION "error: ${message}\nexit=2")
  endforeach()
endif()
