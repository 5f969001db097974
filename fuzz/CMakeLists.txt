# libFuzzer targets (clang only): configure with
#   CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -DPACKWAVE_FUZZ=ON
# and run them with scripts/fuzz.sh (a bounded time each).
foreach(target config state lammps)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE packwave::packwave)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
