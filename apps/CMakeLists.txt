# The embedded default study and report script: the binary carries them, so
# `packwave study` works from any directory (README's first command).
file(READ ${PROJECT_SOURCE_DIR}/examples/quick.toml PACKWAVE_QUICK_STUDY)
file(READ ${PROJECT_SOURCE_DIR}/scripts/study_report.py PACKWAVE_REPORT_SCRIPT)
file(READ ${PROJECT_SOURCE_DIR}/scripts/pulse_figures.py PACKWAVE_PULSE_SCRIPT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/examples/quick.toml ${PROJECT_SOURCE_DIR}/scripts/study_report.py
             ${PROJECT_SOURCE_DIR}/scripts/pulse_figures.py)
configure_file(packwave/embedded.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/packwave/embedded.hpp @ONLY)

add_executable(packwave packwave/main.cpp packwave/command.cpp packwave/progress.cpp
               packwave/commands/config.cpp packwave/commands/info.cpp packwave/commands/run.cpp
               packwave/commands/prepare.cpp packwave/commands/compress.cpp packwave/commands/moduli.cpp
               packwave/commands/study.cpp packwave/commands/study_scheduler.cpp packwave/commands/study_mpi.cpp
               packwave/commands/convert.cpp packwave/commands/pulse.cpp
               packwave/commands/laboratory.cpp)
target_compile_definitions(packwave PRIVATE PACKWAVE_VERSION="${PROJECT_VERSION}")
target_link_libraries(packwave PRIVATE packwave::packwave CLI11::CLI11 fmt::fmt)
set_target_properties(packwave PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_include_directories(packwave PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)

# MPI (Debian's OpenMPI, libopenmpi-dev): `packwave study` over ranks when
# launched by mpirun or srun; without it the study runs as one process.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  target_link_libraries(packwave PRIVATE MPI::MPI_CXX)
  target_compile_definitions(packwave PRIVATE PACKWAVE_HAVE_MPI)
  message(STATUS "packwave: MPI found: packwave study runs over ranks under mpirun or srun")
else()
  message(STATUS "packwave: no MPI (install libopenmpi-dev): packwave study runs as one process")
endif()
# The CLI's translation units are glue around the library (the command line,
# printing, the study's scheduler): what takes their compile time is CLI11,
# nlohmann-json and fmt, header-only, parsed and optimised in each. One
# precompiled header and -O1 halve it (the first command's build,
# docs/performance.md, "The first command"); the numerical code is the
# library's, built at -O3.
target_precompile_headers(packwave PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <fmt/format.h> <Eigen/Dense>
                          <Eigen/Sparse> "${PROJECT_SOURCE_DIR}/apps/packwave/command.hpp")
target_compile_options(packwave PRIVATE -O1)
# Those headers' inline functions are still generated in every unit that
# uses them: compiled four sources at a time (a unity build), once per batch
# (docs/performance.md, "The first command"). The names in the commands'
# anonymous namespaces must stay distinct, as a unity build needs.
set_target_properties(packwave PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
