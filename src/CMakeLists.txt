# One static library per module; the link lines state the (acyclic) dependencies:
#   core <- {geometry, contact} <- dynamics <- {analysis, protocols, io} <- elasticity <- wave
#   <- {config, report} <- study
function(packwave_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
  add_library(packwave_${name} STATIC ${M_SOURCES})
  target_include_directories(packwave_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(packwave_${name} PUBLIC ${M_DEPS})
  add_library(packwave::${name} ALIAS packwave_${name})
endfunction()

add_library(packwave_core INTERFACE)
target_include_directories(packwave_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(packwave_core INTERFACE Eigen3::Eigen)
add_library(packwave::core ALIAS packwave_core)

packwave_module(geometry SOURCES geometry/periodic_cell.cpp geometry/neighbor_list.cpp geometry/space_filling.cpp
                DEPS packwave::core OpenMP::OpenMP_CXX)
packwave_module(contact SOURCES contact/hertz_mindlin.cpp contact/liquid_bridge.cpp DEPS packwave::core fmt::fmt)
packwave_module(dynamics SOURCES dynamics/grains.cpp dynamics/cell_control.cpp dynamics/contact_table.cpp
                dynamics/contact_view.cpp dynamics/force_pass.cpp dynamics/force_pass_region.cpp dynamics/force_partition.cpp
                dynamics/simulation.cpp dynamics/time_step.cpp dynamics/walls.cpp
                dynamics/reference_forces.cpp dynamics/equilibrium.cpp dynamics/replicate.cpp dynamics/grain_order.cpp
                dynamics/capillary.cpp
                DEPS packwave::geometry packwave::contact fmt::fmt OpenMP::OpenMP_CXX)
packwave_module(analysis SOURCES analysis/packing_stats.cpp analysis/laboratory_measures.cpp DEPS packwave::dynamics)
packwave_module(protocols SOURCES protocols/granular_gas.cpp protocols/compression.cpp protocols/mixing.cpp protocols/preparation.cpp protocols/pressure_path.cpp
                        protocols/enthalpy_minimiser.cpp protocols/laboratory.cpp protocols/laboratory_pour.cpp protocols/oedometer.cpp
                DEPS packwave::dynamics packwave::analysis)
packwave_module(elasticity SOURCES elasticity/stiffness.cpp elasticity/stiffness_system.cpp elasticity/piston_stiffness.cpp elasticity/isotropic_moduli.cpp elasticity/strain_probe.cpp elasticity/christoffel.cpp
                DEPS packwave::analysis SuiteSparse::CHOLMOD fmt::fmt OpenMP::OpenMP_CXX)
packwave_module(wave SOURCES wave/source_signal.cpp wave/signal_analysis.cpp wave/pulse.cpp wave/pulse_analysis.cpp wave/piston_pulse.cpp
                DEPS packwave::elasticity fmt::fmt)
find_package(nlohmann_json 3.10 REQUIRED)
packwave_module(io SOURCES io/atomic_file.cpp io/state_file.cpp io/state_entries.cpp io/state_walls.cpp io/state_bridges.cpp io/state_validation.cpp io/lammps_data.cpp io/vtk_writer.cpp
                io/packing_file.cpp io/path_table.cpp io/directory_lock.cpp io/checkpoint.cpp io/json.cpp
                DEPS packwave::dynamics fmt::fmt nlohmann_json::nlohmann_json)
packwave_module(config SOURCES config/config.cpp config/domain.cpp
                DEPS packwave::protocols packwave::elasticity packwave::wave packwave::io PkgConfig::TOMLPP fmt::fmt)

packwave_module(report SOURCES report/reports.cpp report/laboratory_report.cpp report/piston_pulse_report.cpp DEPS packwave::protocols packwave::elasticity packwave::wave packwave::io)
# The use cases, once for both front doors (apps/packwave and python/).
packwave_module(session SOURCES session/setup.cpp session/resources.cpp session/prepare.cpp session/run.cpp
                session/compress.cpp session/moduli.cpp session/pulse.cpp session/laboratory_pulses.cpp session/laboratory.cpp
                DEPS packwave::config packwave::report packwave::io fmt::fmt)
# The study's cost model, a table that scripts/fit_cost_model.py regenerates, embedded.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/study/cost_model.csv PACKWAVE_COST_MODEL)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/study/cost_model.csv)
configure_file(study/cost_model_table.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/study/cost_model_table.hpp @ONLY)
packwave_module(study SOURCES study/plan.cpp study/tables.cpp study/cost_model.cpp
                DEPS packwave::session packwave::io fmt::fmt)
target_include_directories(packwave_study PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_library(packwave_all INTERFACE)
target_link_libraries(packwave_all INTERFACE packwave::study packwave::session packwave::report packwave::config packwave::io
                      packwave::protocols packwave::wave
                      packwave::elasticity packwave::analysis)
add_library(packwave::packwave ALIAS packwave_all)
# The use cases, their documents and the file formats each parse nlohmann-json,
# fmt and the configuration's headers: compiled in batches of three sources (a
# unity build) they parse them once per batch, half the build time of these four
# libraries (docs/performance.md, "The first command"). The other modules keep
# one unit per source (names in anonymous namespaces repeat across their files).
set_target_properties(packwave_session packwave_report packwave_study packwave_io PROPERTIES UNITY_BUILD ON
                      UNITY_BUILD_BATCH_SIZE 3)
