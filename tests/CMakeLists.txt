# Test tiers (CTest labels), by cost: unit (fast, no physics validation; under
# a minute in all), cli (the program's commands end to end), physics (analytic
# validation), slow (procedures that prepare packings), lammps (cross-check with
# Debian's LAMMPS, skipped when lmp is not installed). Run one tier with
# `ctest --test-dir build -L unit` or `ctest --preset unit` (CMakePresets.json).
include(GoogleTest)

add_library(packwave_test_support STATIC support/packings.cpp support/walled.cpp)
target_include_directories(packwave_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(packwave_test_support PUBLIC packwave::packwave GTest::gtest GTest::gtest_main)
target_compile_definitions(packwave_test_support PUBLIC PACKWAVE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
# The tests' own code is set-up and checks; the numerical code they drive is
# the library's, built at -O3. What takes their compile time is GoogleTest's
# and Eigen's templates: generated at -O1, and parsed once, in the first
# tier's precompiled header, for all of them (an executable's, so that the
# flags match; docs/performance.md, "The first command").
# GCC 12 at -O1 raises two false warnings the library's -O3 does not: the
# self-initialised _mm512_undefined_pd of its avx512fintrin.h (Eigen's 8 x 8
# transposes, -march=native) taken for an uninitialised use, and a string
# built from a literal by operator+ taken for an overflow.
target_compile_options(packwave_test_support PUBLIC -O1 -Wno-uninitialized -Wno-stringop-overflow)

# The test files of a tier are one executable (packwave_<tier>_tests), a
# unity build of batches of six files: what GoogleTest's and Eigen's
# templates cost is then paid once per batch, not once per file (a batch of
# four unit test files compiles in 40 % of their separate times,
# docs/performance.md, "The tests' unity builds"). Each file keeps its names
# in a namespace of its own, packwave_<file> (checked here, at configure
# time, so that two files' helpers of one name never meet in a batch that a
# later file joins). `packwave_test(tier files...)`
# adds the files to their tier's executable; the executables are made at the
# end of this file.
function(packwave_test label)
  foreach(f ${ARGN})  # the program's own sources (the scheduler's, absolute paths) keep theirs
    get_filename_component(stem ${f} NAME_WE)
    if(NOT IS_ABSOLUTE ${f})
      file(STRINGS ${f} opens REGEX "^namespace packwave_${stem} {")
      if(NOT opens)
        message(FATAL_ERROR "tests/${f}: its names must be in `namespace packwave_${stem} {` (after the "
                            "includes): the tier's files are built together (tests/CMakeLists.txt)")
      endif()
    endif()
  endforeach()
  set_property(GLOBAL APPEND PROPERTY PACKWAVE_TEST_TIERS ${label})
  set_property(GLOBAL APPEND PROPERTY PACKWAVE_TEST_SOURCES_${label} ${ARGN})
endfunction()
function(packwave_test_executables)
  get_property(tiers GLOBAL PROPERTY PACKWAVE_TEST_TIERS)
  list(REMOVE_DUPLICATES tiers)
  set(pch_owner "")
  foreach(label ${tiers})
    set(name packwave_${label}_tests)
    get_property(sources GLOBAL PROPERTY PACKWAVE_TEST_SOURCES_${label})
    add_executable(${name} ${sources})
    target_link_libraries(${name} PRIVATE packwave_test_support)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
    if(pch_owner)
      target_precompile_headers(${name} REUSE_FROM ${pch_owner})
    else()
      target_precompile_headers(${name} PRIVATE <gtest/gtest.h> <Eigen/Dense> <cmath> <vector> <string>
                                "${CMAKE_CURRENT_SOURCE_DIR}/support/packings.hpp")
      set(pch_owner ${name})
    endif()
    gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
  endforeach()
endfunction()

packwave_test(unit unit/test_hertz_mindlin.cpp)
packwave_test(unit unit/test_liquid_bridge.cpp)
packwave_test(unit unit/test_capillary.cpp)
packwave_test(unit unit/test_neighbor_list.cpp)
packwave_test(unit unit/test_simulation.cpp)
packwave_test(unit unit/test_cell_law.cpp)
packwave_test(unit unit/test_christoffel.cpp)
packwave_test(unit unit/test_wave_signals.cpp)
packwave_test(unit unit/test_config.cpp)
packwave_test(unit unit/test_state_file.cpp)
packwave_test(unit unit/test_lammps_data.cpp)
packwave_test(unit unit/test_stiffness.cpp)
packwave_test(unit unit/test_replicate.cpp)
packwave_test(unit unit/test_grain_order.cpp)
packwave_test(unit unit/test_path_table.cpp)
packwave_test(unit unit/test_study.cpp)
packwave_test(unit unit/test_names.cpp)
# The study's child processes: the scheduler's source compiled in (it belongs
# to the program, not the library).
packwave_test(unit unit/test_study_scheduler.cpp
              ${PROJECT_SOURCE_DIR}/apps/packwave/commands/study_scheduler.cpp)
packwave_test(physics physics/test_hertz_impact.cpp)
packwave_test(physics physics/test_fcc_stress.cpp)
packwave_test(physics physics/test_energy.cpp)
packwave_test(physics physics/test_stress_control.cpp)
packwave_test(slow physics/test_procedures.cpp)
packwave_test(slow physics/test_minimiser.cpp)
packwave_test(physics physics/test_moduli.cpp)
packwave_test(physics physics/test_oedometric.cpp)
packwave_test(physics physics/test_walls.cpp)
packwave_test(physics physics/test_piston_pulse.cpp)
packwave_test(physics physics/test_piston_stiffness.cpp)
packwave_test(slow physics/test_laboratory.cpp)
packwave_test(slow physics/test_triaxial.cpp)

# Bad input (the case directory tests/bad_input): one clear error, a non-zero exit, no output changed.
add_test(NAME cli_bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input_cases.sh $<TARGET_FILE:packwave>)
set_tests_properties(cli_bad_input PROPERTIES LABELS cli)
# Cross-check of the virial pressure with LAMMPS (pair_style granular hertz/material).
add_test(NAME lammps_pressure COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lammps/check_pressure.sh $<TARGET_FILE:packwave>)
set_tests_properties(lammps_pressure PROPERTIES LABELS "physics;lammps" SKIP_RETURN_CODE 77)
add_test(NAME lammps_oedometric COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lammps/check_oedometric.sh $<TARGET_FILE:packwave>)
set_tests_properties(lammps_oedometric PROPERTIES LABELS "physics;lammps" SKIP_RETURN_CODE 77)
add_test(NAME example_frictional_small COMMAND $<TARGET_FILE:packwave> prepare --protocol D --config ${PROJECT_SOURCE_DIR}/examples/frictional_small.toml --output ${CMAKE_CURRENT_BINARY_DIR}/example_out)
set_tests_properties(example_frictional_small PROPERTIES LABELS cli)
# The laboratory's deposition killed and resumed ends bit for bit where an uninterrupted one does.
add_test(NAME cli_laboratory COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/laboratory_resume.sh $<TARGET_FILE:packwave>)
set_tests_properties(cli_laboratory PROPERTIES LABELS cli)
add_test(NAME cli_compress_domain COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/compress_domain.sh $<TARGET_FILE:packwave>)
set_tests_properties(cli_compress_domain PROPERTIES LABELS cli)
# A study with the laboratory's E2 beside a periodic procedure: its rows in table.csv and the report.
add_test(NAME cli_study_laboratory COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/study_laboratory.sh $<TARGET_FILE:packwave>)
set_tests_properties(cli_study_laboratory PROPERTIES LABELS cli)
# Interrupted and resumed preparations end bit for bit where uninterrupted ones do.
add_test(NAME cli_resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/resume.sh $<TARGET_FILE:packwave>)
set_tests_properties(cli_resume PROPERTIES LABELS cli)
# A version-3 state measured and run as the version-3 program did, bit for bit.
add_test(NAME cli_golden_v3 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/golden.sh $<TARGET_FILE:packwave>)
set_tests_properties(cli_golden_v3 PROPERTIES LABELS cli)
# The study runner at a tiny size (needs /usr/bin/python3 with matplotlib, from scripts/bootstrap.sh).
add_test(NAME cli_study COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/study.sh $<TARGET_FILE:packwave>)
set_tests_properties(cli_study PROPERTIES LABELS cli)

# The study over MPI ranks (label mpi; skipped without mpirun or MPI in the build).
add_test(NAME mpi_study COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/study_mpi.sh $<TARGET_FILE:packwave>)
set_tests_properties(mpi_study PROPERTIES LABELS mpi SKIP_RETURN_CODE 77)

add_subdirectory(tooling)
packwave_test(slow physics/test_pulse.cpp)
add_test(NAME cli_pulse COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/pulse.sh $<TARGET_FILE:packwave>)
set_tests_properties(cli_pulse PROPERTIES LABELS cli)
add_test(NAME cli_wet COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/wet.sh $<TARGET_FILE:packwave>)
set_tests_properties(cli_wet PROPERTIES LABELS cli)
add_test(NAME cli_grain_order COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/grain_order.sh $<TARGET_FILE:packwave> ${CMAKE_CURRENT_SOURCE_DIR}/data)
set_tests_properties(cli_grain_order PROPERTIES LABELS cli)

packwave_test_executables()
# The scheduler's source is the program's, compiled alone (not in a batch of
# test files) with the program's include directory.
target_include_directories(packwave_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/apps)
target_link_libraries(packwave_unit_tests PRIVATE fmt::fmt)
set_source_files_properties(${PROJECT_SOURCE_DIR}/apps/packwave/commands/study_scheduler.cpp PROPERTIES
                            SKIP_UNITY_BUILD_INCLUSION ON)
