# The GoogleTest suite, one executable per area (tests/<area>/*.cpp -> test_<area>).
# Run everything with `ctest --test-dir build`. Data the tests read lives in tests/data.
find_package(GTest REQUIRED)
include(GoogleTest)

set(PELLET_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")
set(PELLET_SOURCE_DIR "${PROJECT_SOURCE_DIR}")

foreach(area core geometry liquid io scene viz)
  file(GLOB area_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp")
  if(area_sources)
    add_executable(test_${area} ${area_sources})
    target_link_libraries(test_${area} PRIVATE pellet_cli pellet_core pellet_geometry pellet_viz Eigen3::Eigen GTest::gtest GTest::gtest_main)
    target_compile_definitions(test_${area} PRIVATE
      PELLET_TEST_DATA_DIR="${PELLET_TEST_DATA_DIR}"
      PELLET_SOURCE_DIR="${PELLET_SOURCE_DIR}"
      PELLET_BINARY_DIR="${PROJECT_BINARY_DIR}")
    # Passive OpenMP waiting: tests share the 2 cores with ctest -j and other jobs.
    gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60
      PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
  endif()
endforeach()
