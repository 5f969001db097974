# Every public header compiles on its own (ArborX's headers_self_contained):
# one translation unit per header under src/, built with the library, so a
# header that forgets an include breaks the build.
#
# A header whose own source (module/name.cpp for module/name.hpp) is compiled
# as a unit of its own and opens with it (its first preprocessor line is
# that include, LLVM's and Google's rule for the main header) is already
# compiled alone, first, by that source: it gets no unit here, which saves
# 38 of the 86 units (docs/performance.md, "The headers their own sources
# compile first"). The sources read are configure dependencies, so a source
# that stops opening with its header gives the header its unit again. In the
# unity-built modules only the first source of each batch opens its unit
# (the batch's other sources come after it), so only its header is checked
# by it: 10 of their headers (docs/performance.md, "The tests' unity
# builds"). Which source is first is CMake's batching, the module's sources
# in order, UNITY_BUILD_BATCH_SIZE at a time; the test unity_first_sources
# reads the generated batches and fails if a header so skipped is not the
# first include of one.
file(GLOB_RECURSE PACKWAVE_HEADERS RELATIVE ${PROJECT_SOURCE_DIR}/src CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.hpp)
function(packwave_header_checked_by_source header result)
  set(${result} FALSE PARENT_SCOPE)
  string(REGEX REPLACE "\\.hpp$" ".cpp" source ${header})
  string(REGEX MATCH "^[^/]+" module ${header})
  if(NOT EXISTS ${PROJECT_SOURCE_DIR}/src/${source} OR NOT TARGET packwave_${module})
    return()
  endif()
  get_target_property(unity packwave_${module} UNITY_BUILD)
  get_target_property(sources packwave_${module} SOURCES)
  if(NOT source IN_LIST sources)
    return()
  endif()
  if(unity)
    list(FILTER sources INCLUDE REGEX "\\.cpp$")
    list(FIND sources ${source} position)
    get_target_property(batch packwave_${module} UNITY_BUILD_BATCH_SIZE)
    get_source_file_property(skipped ${PROJECT_SOURCE_DIR}/src/${source} TARGET_DIRECTORY packwave_${module}
                             SKIP_UNITY_BUILD_INCLUSION)
    math(EXPR rest "${position} % ${batch}")
    if(skipped OR NOT rest EQUAL 0)
      return()
    endif()
    set_property(GLOBAL APPEND PROPERTY PACKWAVE_HEADERS_FIRST_IN_BATCH "${module}=${source}")
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${source})
  file(STRINGS ${PROJECT_SOURCE_DIR}/src/${source} first REGEX "^[ \t]*#" LIMIT_COUNT 1)
  if(first STREQUAL "#include \"${header}\"")
    set(${result} TRUE PARENT_SCOPE)
  endif()
endfunction()
# The units that remain parse, most of them, the same two libraries: Eigen
# (through core/types.hpp) and nlohmann-json (through io/json.hpp), 1.2 and
# 1.7 s of each unit's 0.4-4 s (docs/performance.md, "The tests' unity
# builds"). A header that reaches core/types.hpp through its
# includes (itself excepted) is compiled after a precompiled <Eigen/Dense>, one
# that reaches io/json.hpp after <Eigen/Dense> and <nlohmann/json.hpp>: what
# they get from the precompiled header they would get from those includes
# anyway. core/types.hpp, which includes Eigen, and the headers that reach
# neither are compiled alone; io/json.hpp, which includes nlohmann-json,
# after Eigen only. The includes are read here, at configure time, and every
# header is a configure dependency, so a changed include moves its header to
# the right group (an edited header re-runs the configure, a few seconds).
function(packwave_header_reaches header)  # sets packwave_reach_<id> to the project headers it includes, recursively
  string(MAKE_C_IDENTIFIER ${header} id)
  get_property(done GLOBAL PROPERTY packwave_reach_${id} SET)
  if(done)
    return()
  endif()
  set_property(GLOBAL PROPERTY packwave_reach_${id} "")  # a cycle stops here
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${header})
  file(STRINGS ${PROJECT_SOURCE_DIR}/src/${header} lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
  set(reach)
  foreach(line ${lines})
    string(REGEX REPLACE "^[^\"]*\"([^\"]+)\".*$" "\\1" inc "${line}")
    if(EXISTS ${PROJECT_SOURCE_DIR}/src/${inc})
      packwave_header_reaches(${inc})
      string(MAKE_C_IDENTIFIER ${inc} inc_id)
      get_property(below GLOBAL PROPERTY packwave_reach_${inc_id})
      list(APPEND reach ${inc} ${below})
    endif()
  endforeach()
  list(REMOVE_DUPLICATES reach)
  set_property(GLOBAL PROPERTY packwave_reach_${id} "${reach}")
endfunction()
set(HEADERS_ALONE)
set(HEADERS_EIGEN)
set(HEADERS_JSON)
foreach(h ${PACKWAVE_HEADERS})
  packwave_header_checked_by_source(${h} checked)
  if(checked)
    continue()
  endif()
  string(MAKE_C_IDENTIFIER ${h} id)
  set(cpp ${CMAKE_CURRENT_BINARY_DIR}/headers/${id}.cpp)
  file(CONFIGURE OUTPUT ${cpp} CONTENT "#include \"${h}\"  // must compile alone\n")
  packwave_header_reaches(${h})
  get_property(reach GLOBAL PROPERTY packwave_reach_${id})
  if("io/json.hpp" IN_LIST reach)
    list(APPEND HEADERS_JSON ${cpp})
  elseif("core/types.hpp" IN_LIST reach)
    list(APPEND HEADERS_EIGEN ${cpp})
  else()
    list(APPEND HEADERS_ALONE ${cpp})
  endif()
endforeach()
# What these units check is the includes, so they are compiled without
# optimisation and for the baseline instruction set: Eigen's AVX-512 packet
# code is then not parsed (a fifth of their compile time, docs/performance.md,
# "The second command's build and tests"). The branches of a header under
# __AVX512F__ (contact/lanes.hpp, dynamics/pair_inputs.hpp) are compiled, with
# -march=native, by the library's own sources that include them.
function(packwave_header_units name sources)
  add_library(${name} OBJECT ${sources})
  target_link_libraries(${name} PRIVATE packwave::packwave)
  get_target_property(options ${name} COMPILE_OPTIONS)
  list(REMOVE_ITEM options -march=native)
  set_target_properties(${name} PROPERTIES COMPILE_OPTIONS "${options};-O0")
  if(ARGN)
    target_precompile_headers(${name} PRIVATE ${ARGN})
  endif()
endfunction()
packwave_header_units(packwave_headers_self_contained "${HEADERS_ALONE}")
if(HEADERS_EIGEN)
  packwave_header_units(packwave_headers_after_eigen "${HEADERS_EIGEN}" <Eigen/Dense>)
endif()
if(HEADERS_JSON)
  packwave_header_units(packwave_headers_after_json "${HEADERS_JSON}" <Eigen/Dense> <nlohmann/json.hpp>)
endif()

# The unity batches' first sources, as the build generated them.
get_property(first_in_batch GLOBAL PROPERTY PACKWAVE_HEADERS_FIRST_IN_BATCH)
add_test(NAME unity_first_sources COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/unity_first_sources.py
                                          ${PROJECT_BINARY_DIR}/src ${PROJECT_SOURCE_DIR}/src ${first_in_batch})
set_tests_properties(unity_first_sources PROPERTIES LABELS unit)

add_test(NAME format_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh)
set_tests_properties(format_check PROPERTIES LABELS unit SKIP_RETURN_CODE 77)

# The module graph: includes against link dependencies, no cycle, and
# ARCHITECTURE.md's table true to both (tests/tooling/module_graph.py).
add_test(NAME module_graph COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/module_graph.py)
set_tests_properties(module_graph PROPERTIES LABELS unit)
