# libFuzzer targets (configure with -DPELLET_FUZZ=ON, CMAKE_CXX_COMPILER=clang++; see README.md).
foreach(target stl scene checkpoint)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
target_link_libraries(fuzz_stl PRIVATE pellet_geometry)
target_link_libraries(fuzz_scene PRIVATE pellet_core)
target_link_libraries(fuzz_checkpoint PRIVATE pellet_core)
