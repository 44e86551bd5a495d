# Pan pelletizer DEM: top-level build. One library per top-level folder, and src/io's own:
#   geometry/ -> pellet_geometry (vectors, STL meshes, CGAL wall queries)
#   src/io/   -> pellet_io (VTU/PVD files written and read back; links pellet_geometry)
#   src/      -> pellet_core (the DEM engine; links pellet_io), pellet_cli, `pelletizer`
#   viz/      -> pellet_viz (frames read through pellet_io, offscreen rendering, analysis, plots)
#                and `pelletizer-viz`
#   tests/    -> the GoogleTest suite (CTest); bench/ -> benchmarks
cmake_minimum_required(VERSION 3.18)
# C is enabled because Debian's VTK config looks for MPI_C.
project(pelletizer VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Release, Debug, RelWithDebInfo or Sanitize" FORCE)
endif()

# -march=native: the instruction set of the machine that builds (AVX2/AVX-512 where present),
# ~10 % faster on the paper bed (bench/README.md). Turn off for a binary that must run on
# other x86-64 machines.
option(PELLET_NATIVE "Compile for the building machine's instruction set (-march=native)" ON)
option(PELLET_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PELLET_BUILD_BENCH "Build the benchmarks" ON)
# libFuzzer targets (tests/fuzz) instead of the tools: needs clang (Debian: clang,
# libclang-rt-14-dev). Everything is built with ASan + UBSan and the fuzzer's coverage.
option(PELLET_FUZZ "Build only the libraries and the fuzz targets (clang, tests/fuzz)" OFF)

set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O3 -g -DNDEBUG")
# Sanitize: ASan + UBSan, the test suite must pass under it.
set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined")
set(CMAKE_C_FLAGS_SANITIZE "-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer")
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined")
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined")

add_compile_options(-Wall -Wextra)
# No contraction of a * b + c into FMA (GCC contracts by default in C++): a native build then
# computes the same numbers, bit for bit, as a portable one on the same machine.
add_compile_options(-ffp-contract=off)
if(PELLET_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 REQUIRED NO_MODULE)

if(PELLET_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PELLET_FUZZ needs clang: cmake -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-O1 -g -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(geometry)
  add_subdirectory(src)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(geometry)
add_subdirectory(viz)
add_subdirectory(src)

if(PELLET_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PELLET_BUILD_BENCH)
  add_subdirectory(bench)
endif()
