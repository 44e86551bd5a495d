# Benchmarks: `pellet_bench` prints particle-steps per second, ms per step, stage times and peak memory.
file(GLOB bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
if(bench_sources)
  add_executable(pellet_bench ${bench_sources})
  target_link_libraries(pellet_bench PRIVATE pellet_core pellet_geometry)
endif()

# liggghts_export: a checkpoint's bed as a LIGGGHTS case (bench/liggghts/README.md).
add_executable(liggghts_export liggghts/liggghts_export.cpp)
target_link_libraries(liggghts_export PRIVATE pellet_core pellet_geometry)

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

# liggghts_export on a short dry run of the quick scene: a data file with every particle of the
# pan and a deck (LIGGGHTS itself is not needed).
if(PELLET_BUILD_TESTS)
  add_test(NAME liggghts_export_writes_a_case
           COMMAND sh -c "rm -rf \"$3\" && \"$0\" run \"$2\" --quiet --liquid.water_content=0 --particles.settle_time=0.01 --run.duration=0.005 --output.dir=\"$3/run\" && \"$1\" \"$2\" --bed \"$3/run/checkpoint.bin\" --out \"$3/export\" --liquid.water_content=0 && grep -q \"^1945 atoms\" \"$3/export/data.lmp\" && test -s \"$3/export/in.bench\" && test -s \"$3/export/pan.stl\" && test -s \"$3/export/coeffs.in\" && echo export-ok"
                   "$<TARGET_FILE:pelletizer>" "$<TARGET_FILE:liggghts_export>"
                   "${PROJECT_SOURCE_DIR}/cases/quick.cfg" "${CMAKE_CURRENT_BINARY_DIR}/liggghts_export_test")
  set_tests_properties(liggghts_export_writes_a_case PROPERTIES
                       PASS_REGULAR_EXPRESSION "export-ok")
endif()
