#!/usr/bin/env bash
# Install the Debian packages packwave needs (when missing) and build it in
# ./build (Release). Safe to run again: installs and builds only what changed.
#   bash scripts/bootstrap.sh           the packwave command (what the main job needs)
#   bash scripts/bootstrap.sh --tests   everything: the tests, benchmarks and Python package too
set -euo pipefail
cd "$(dirname "$0")/.."
target=(--target packwave)
case "${1:-}" in
  --tests) target=() ;;
  "") ;;
  *) echo "bootstrap.sh: unknown argument '$1' (expected nothing, or --tests)" >&2; exit 2 ;;
esac

# What the packwave command and its main job need (the library, the CLI, MPI
# for studies over ranks, matplotlib for the study's figures, pybind11 and the
# Python headers so that the library is compiled once, position-independent,
# for both the command and the Python package of --tests).
packages=(
  build-essential cmake ninja-build pkg-config  # toolchain
  libeigen3-dev                                 # small dense algebra (Vec3, Mat3)
  libsuitesparse-dev                            # CHOLMOD: the sparse Cholesky of the stiffness matrix
  libopenblas0-openmp                           # fast BLAS for CHOLMOD's dense kernels (else the reference BLAS)
  libtomlplusplus-dev                           # TOML configuration
  libcli11-dev                                  # command line
  libfmt-dev                                    # formatting
  nlohmann-json3-dev                            # JSON (summary files, --json)
  libopenmpi-dev openmpi-bin                    # packwave study over MPI ranks (mpirun)
  python3-matplotlib                            # figures of the study report (/usr/bin/python3)
  pybind11-dev python3-dev python3-numpy        # the Python package (build/python/packwave)
)
# What only the tests, the benchmarks and the Python package's checks need.
test_packages=(
  libgtest-dev libgmock-dev                     # tests
  libbenchmark-dev                              # benchmarks
  clang-format                                  # the format check of the tests
  lammps                                        # cross-check test (lmp)
  python3-pytest python3-mypy                   # the Python package's tests (mypy --strict on a use of it)
)
[ ${#target[@]} -eq 0 ] && packages+=("${test_packages[@]}")
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "bootstrap: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
fi

jobs=$(nproc 2>/dev/null || echo 2)
# The first command configures without the tests and benchmarks (their
# packages are not installed yet); --tests turns them on in the same build
# directory, whose library and command are then already built.
if [ ${#target[@]} -eq 0 ]; then with=ON; else with=OFF; fi
if [ ! -f build/build.ninja ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DPACKWAVE_BUILD_TESTS=$with -DPACKWAVE_BUILD_BENCH=$with > /dev/null
elif [ "$with" = ON ]; then
  grep -q '^PACKWAVE_BUILD_TESTS:BOOL=ON' build/CMakeCache.txt &&
    grep -q '^PACKWAVE_BUILD_BENCH:BOOL=ON' build/CMakeCache.txt ||
    cmake -S . -B build -DPACKWAVE_BUILD_TESTS=ON -DPACKWAVE_BUILD_BENCH=ON > /dev/null
fi
cmake --build build --parallel "$jobs" "${target[@]}"
