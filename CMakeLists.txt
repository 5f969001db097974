cmake_minimum_required(VERSION 3.22)
project(packwave VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PACKWAVE_BUILD_TESTS "Build the test suite" ON)
option(PACKWAVE_BUILD_BENCH "Build the benchmarks" ON)
# The default build is for the machine that builds it (-march=native): the
# contact law then runs on the widest vector unit there is (contact/lanes.hpp),
# 1.3x-1.6x faster than the x86-64 baseline (docs/performance.md). Results do
# not depend on it (no contraction into FMAs, see below). OFF gives a binary
# that runs on any x86-64 (or whatever the compiler's baseline is).
option(PACKWAVE_NATIVE "Optimise for the build machine (-march=native)" ON)

# All dependencies come from Debian packages (see README.md, "Dependencies").
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
# SuiteSparse CHOLMOD (Debian's libsuitesparse-dev ships no CMake package for it).
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
add_library(SuiteSparse::CHOLMOD UNKNOWN IMPORTED)
set_target_properties(SuiteSparse::CHOLMOD PROPERTIES IMPORTED_LOCATION ${CHOLMOD_LIBRARY}
                      INTERFACE_INCLUDE_DIRECTORIES ${CHOLMOD_INCLUDE_DIR})

add_compile_options(-Wall -Wextra -Wpedantic -Wno-psabi)
# No contraction of a * b + c into one rounding (an FMA): the force pass evaluates
# a cross pair in one place and the others in another, and both must give the
# same bits (docs/performance.md); it is also what ISO C++ arithmetic means.
add_compile_options(-ffp-contract=off)
# std::sqrt of a negative number would set errno; nothing reads errno, and
# without this flag every square root carries a test and a library call.
add_compile_options(-fno-math-errno)
# GCC 12 warns about std::string copies at -O3 (-Wrestrict, GCC bug 105651), a
# false positive gone in GCC 13.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
if(PACKWAVE_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native PACKWAVE_HAS_MARCH_NATIVE)
  if(PACKWAVE_HAS_MARCH_NATIVE)
    add_compile_options(-march=native)
    # GCC 12 warns inside its own AVX-512 headers when Eigen's packet code is
    # inlined (_mm512_undefined_pd, GCC bug 105593), and about the 8-double
    # loads of a 6-vector on paths Eigen never takes (-Warray-bounds): false
    # positives of GCC 12, gone in GCC 13.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
      add_compile_options(-Wno-maybe-uninitialized -Wno-array-bounds)
    endif()
  else()
    message(STATUS "packwave: -march=native not supported by this compiler; portable build")
  endif()
endif()

option(PACKWAVE_FUZZ "build the libFuzzer targets in fuzz/ (clang; ASan + UBSan)" OFF)
if(PACKWAVE_FUZZ)
  # The whole library is instrumented for coverage and checked by the sanitizers.
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# The Python package (python/): pybind11 and the interpreter's headers, from
# Debian (pybind11-dev, python3-dev, python3-numpy: scripts/bootstrap.sh) for the
# build tree (PYTHONPATH=build/python), or from the build environment of
# `pip install .` (pyproject.toml, scikit-build-core). The static libraries are
# then compiled position-independent, to link into the extension module.
option(PACKWAVE_PYTHON "Build the Python package when pybind11 and Python are found" ON)
set(PACKWAVE_HAVE_PYTHON OFF)
if(PACKWAVE_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND NOT DEFINED SKBUILD AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)  # Debian's, with python3-numpy
  endif()
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module QUIET)
  if(Python_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    set(PACKWAVE_HAVE_PYTHON ON)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    message(STATUS "packwave: Python package for ${Python_EXECUTABLE} (pybind11 ${pybind11_VERSION})")
  elseif(DEFINED SKBUILD)
    message(FATAL_ERROR "packwave: pip install needs pybind11 and the Python headers")
  else()
    message(STATUS "packwave: no Python package (install pybind11-dev python3-dev python3-numpy)")
  endif()
endif()

# Before the subdirectories: python/ registers its tests too, and add_test()
# in a directory processed before enable_testing() registers nothing.
if(PACKWAVE_BUILD_TESTS)
  enable_testing()
endif()
add_subdirectory(src)
add_subdirectory(apps)
if(PACKWAVE_HAVE_PYTHON)
  add_subdirectory(python)
endif()
if(PACKWAVE_FUZZ)
  add_subdirectory(fuzz)
endif()

if(PACKWAVE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(PACKWAVE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
