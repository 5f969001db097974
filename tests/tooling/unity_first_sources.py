"""The headers the header checks leave to a unity batch are compiled first in one.

tests/tooling/CMakeLists.txt gives no unit of its own to the header of a
unity-built module's source that it predicts to open a batch (the module's
sources in order, UNITY_BUILD_BATCH_SIZE at a time) and that opens with its
header. This reads the batches CMake generated (build/src/CMakeFiles/
packwave_<module>.dir/Unity/unity_<k>_cxx.cxx) and fails, naming the header,
if one of those sources is not the first include of a batch, or does not open
with its header: the header would then be compiled alone nowhere.
Arguments: the build's src directory, the source tree's src directory, and
module=module/name.cpp for each such source.
"""

import glob
import os
import re
import sys


def first_include(path):
    with open(path) as f:
        for line in f:
            if line.lstrip().startswith("#"):
                m = re.match(r'\s*#\s*include\s*"([^"]+)"', line)
                return m.group(1) if m else None
    return None


def main():
    build_src, src, entries = sys.argv[1], sys.argv[2], sys.argv[3:]
    failures = 0
    for entry in entries:
        module, source = entry.split("=", 1)
        header = source[: -len(".cpp")] + ".hpp"
        unity = os.path.join(build_src, "CMakeFiles", f"packwave_{module}.dir", "Unity")
        batches = glob.glob(os.path.join(unity, "unity_*_cxx.cxx"))
        firsts = {os.path.realpath(p) for p in (first_include(b) for b in batches) if p}
        if os.path.realpath(os.path.join(src, source)) not in firsts:
            print(f"FAIL {header}: {source} opens none of the {len(batches)} batches of packwave_{module}")
            failures += 1
        elif first_include(os.path.join(src, source)) != header:
            print(f"FAIL {header}: {source} does not open with it")
            failures += 1
        else:
            print(f"ok   {header}: compiled first in a batch of packwave_{module}, by {source}")
    print(f"{len(entries)} headers checked by their unity batches")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
