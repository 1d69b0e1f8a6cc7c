# Talus: granular flows in fluids (DEM coupled to CFD), driven by LAMMPS/LIGGGHTS-style scripts.
cmake_minimum_required(VERSION 3.20)
project(talus VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TALUS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TALUS_FUZZ "Build the libFuzzer harness (needs clang)" OFF)

# Dependencies: all from Debian's packages (tools/install-deps.sh); nothing is downloaded.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_library(FFTW3_THREADS_LIBRARY NAMES fftw3_threads REQUIRED)
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)

add_compile_options(-Wall -Wextra -Wpedantic)
# errno from sqrt and friends is never read: let the compiler use the bare instructions.
add_compile_options(-fno-math-errno)
# Floating-point exception flags are never read either: the compiler may then evaluate both
# sides of a selection and turn it into a blend (branch-free, and vectorisable). This changes
# no result: operations and their order stay as written (no FMA, no reassociation).
add_compile_options(-fno-trapping-math)

add_subdirectory(src)

if(TALUS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
