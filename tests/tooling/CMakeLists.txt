# Every public header compiles on its own (ArborX's headers_self_contained):
# one translation unit per header under src/, built with the library, so a
# header that forgets an include breaks the build.
file(GLOB_RECURSE PACKWAVE_HEADERS RELATIVE ${PROJECT_SOURCE_DIR}/src CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.hpp)
set(HEADER_SOURCES)
foreach(h ${PACKWAVE_HEADERS})
  string(MAKE_C_IDENTIFIER ${h} id)
  set(cpp ${CMAKE_CURRENT_BINARY_DIR}/headers/${id}.cpp)
  file(CONFIGURE OUTPUT ${cpp} CONTENT "#include \"${h}\"  // must compile alone\n")
  list(APPEND HEADER_SOURCES ${cpp})
endforeach()
add_library(packwave_headers_self_contained OBJECT ${HEADER_SOURCES})
target_link_libraries(packwave_headers_self_contained PRIVATE packwave::packwave)

add_test(NAME format_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh)
set_tests_properties(format_check PROPERTIES LABELS unit SKIP_RETURN_CODE 77)

# The module graph: includes against link dependencies, no cycle, and
# ARCHITECTURE.md's table true to both (tests/tooling/module_graph.py).
add_test(NAME module_graph COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/module_graph.py)
set_tests_properties(module_graph PROPERTIES LABELS unit)
