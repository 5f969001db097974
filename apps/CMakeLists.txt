add_executable(packwave packwave/main.cpp packwave/progress.cpp)
target_link_libraries(packwave PRIVATE packwave::packwave CLI11::CLI11 fmt::fmt)
set_target_properties(packwave PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_include_directories(packwave PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
