# Benchmarks (not tests): Google Benchmark for the kernels, and a timed
# throughput run that prints particle-steps per second per core and memory.
add_library(packwave_bench_support STATIC dense_packing.cpp)
target_include_directories(packwave_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(packwave_bench_support PUBLIC packwave::packwave)

add_executable(bench_engine bench_engine.cpp)
target_link_libraries(bench_engine PRIVATE packwave_bench_support benchmark::benchmark)

add_executable(bench_throughput bench_throughput.cpp)
target_link_libraries(bench_throughput PRIVATE packwave_bench_support fmt::fmt)

add_executable(bench_preparation bench_preparation.cpp)
target_link_libraries(bench_preparation PRIVATE packwave::packwave fmt::fmt)

add_executable(bench_moduli bench_moduli.cpp)
target_link_libraries(bench_moduli PRIVATE packwave_bench_support fmt::fmt)

add_executable(bench_partition bench_partition.cpp)
target_link_libraries(bench_partition PRIVATE packwave::packwave fmt::fmt)
