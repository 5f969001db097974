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
# that stops opening with its header gives the header its unit again. The unity-built modules' sources are not units of their own (a
# batch's earlier sources come first), so their headers all keep a unit.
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
  if(unity OR NOT source IN_LIST sources)
    return()
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${source})
  file(STRINGS ${PROJECT_SOURCE_DIR}/src/${source} first REGEX "^[ \t]*#" LIMIT_COUNT 1)
  if(first STREQUAL "#include \"${header}\"")
    set(${result} TRUE PARENT_SCOPE)
  endif()
endfunction()
set(HEADER_SOURCES)
foreach(h ${PACKWAVE_HEADERS})
  packwave_header_checked_by_source(${h} checked)
  if(checked)
    continue()
  endif()
  string(MAKE_C_IDENTIFIER ${h} id)
  set(cpp ${CMAKE_CURRENT_BINARY_DIR}/headers/${id}.cpp)
  file(CONFIGURE OUTPUT ${cpp} CONTENT "#include \"${h}\"  // must compile alone\n")
  list(APPEND HEADER_SOURCES ${cpp})
endforeach()
add_library(packwave_headers_self_contained OBJECT ${HEADER_SOURCES})
target_link_libraries(packwave_headers_self_contained PRIVATE packwave::packwave)
# What these units check is the includes, so they are compiled without
# optimisation and for the baseline instruction set: Eigen's AVX-512 packet
# code is then not parsed (a fifth of their compile time, docs/performance.md,
# "The second command's build and tests"). The branches of a header under
# __AVX512F__ (contact/lanes.hpp, dynamics/pair_inputs.hpp) are compiled, with
# -march=native, by the library's own sources that include them.
get_target_property(header_check_options packwave_headers_self_contained COMPILE_OPTIONS)
list(REMOVE_ITEM header_check_options -march=native)
set_target_properties(packwave_headers_self_contained PROPERTIES COMPILE_OPTIONS "${header_check_options};-O0")

add_test(NAME format_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh)
set_tests_properties(format_check PROPERTIES LABELS unit SKIP_RETURN_CODE 77)

# The module graph: includes against link dependencies, no cycle, and
# ARCHITECTURE.md's table true to both (tests/tooling/module_graph.py).
add_test(NAME module_graph COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/module_graph.py)
set_tests_properties(module_graph PROPERTIES LABELS unit)
