#!/usr/bin/env bash
# The tree is formatted as .clang-format says: clang-format --dry-run --Werror
# on every tracked C++ source (scripts/bootstrap.sh installs clang-format).
# Reformat with: clang-format -i $(git ls-files '*.cpp' '*.hpp')
set -u
cd "$(dirname "$0")/../.."
command -v clang-format > /dev/null || { echo "clang-format not installed: skipped"; exit 77; }
if [ -d .git ] && command -v git > /dev/null; then
  files=$(git ls-files '*.cpp' '*.hpp')
else
  files=$(find src apps tests bench fuzz -name '*.cpp' -o -name '*.hpp')
fi
if clang-format --dry-run --Werror $files; then
  echo "format: $(echo "$files" | wc -w) files as .clang-format says"
else
  echo "format: the files above are not formatted (run clang-format -i on them)"
  exit 1
fi
