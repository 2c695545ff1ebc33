cmake_minimum_required(VERSION 3.20)
project(nmc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(NMC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(NMC_BUILD_BENCH "Build the Google Benchmark programs" ON)
# The Python module (python/): pybind11 bindings over the libraries, which
# then must be position-independent to link into a shared object.
option(NMC_BUILD_PYTHON "Build the nmc Python module (pybind11)" OFF)
# libFuzzer targets (fuzz/; needs clang: the fuzz preset, scripts/fuzz.sh).
option(NMC_BUILD_FUZZ "Build the libFuzzer targets" OFF)
if(NMC_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

find_package(embree 3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)  # gzip sidecars of per-episode data (core/gzip.h)
# LibTorch for every neural network (src/nmc/nn, src/nmc/train); found here so
# that its imported targets are visible to the apps too.
find_package(Torch REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# `cmake --install build/release [--prefix DIR]` installs bin/nmc,
# share/nmc/models and (with NMC_BUILD_PYTHON) the Python package under
# NMC_PYTHON_INSTALL_DIR.
include(GNUInstallDirs)

if(NMC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(src/nmc)
add_subdirectory(apps/nmc)

if(NMC_BUILD_PYTHON AND EXISTS ${PROJECT_SOURCE_DIR}/python/CMakeLists.txt)
  add_subdirectory(python)
endif()

if(NMC_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

if(NMC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
