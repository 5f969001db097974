#!/usr/bin/env bash
# clang-tidy with the project's .clang-tidy on every source of src/ and apps/
# (the compile commands of build/, made by scripts/bootstrap.sh). Prints the
# warnings; exits 1 when there are any. Slow (a few seconds a file).
set -u
cd "$(dirname "$0")/.."
command -v clang-tidy > /dev/null || { echo "lint: clang-tidy is not installed (apt-get install clang-tidy)"; exit 2; }
[ -f build/compile_commands.json ] || { echo "lint: run scripts/bootstrap.sh first (build/compile_commands.json)"; exit 2; }
files=$(git ls-files 'src/*.cpp' 'apps/*.cpp')
out=$(printf '%s\n' $files | xargs -P "$(nproc)" -n 4 clang-tidy -p build --quiet 2> /dev/null | grep -E "warning:|error:")
if [ -n "$out" ]; then echo "$out"; echo "lint: $(echo "$out" | wc -l) warnings"; exit 1; fi
echo "lint: $(echo $files | wc -w) files, no warning"
