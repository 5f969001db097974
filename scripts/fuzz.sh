#!/usr/bin/env bash
# Build the libFuzzer targets with clang (ASan + UBSan) and run each for a
# bounded time on a seed corpus of valid inputs.
#   bash scripts/fuzz.sh [seconds per target, default 60]
# Crashes are written to build-fuzz/crash-* and make the script fail.
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-60}
for p in clang-14 libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="${missing:-} $p"
done
if [ -n "${missing:-}" ]; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get install -y -qq --no-install-recommends $missing > /dev/null
fi
[ -f build-fuzz/build.ninja ] || CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPACKWAVE_FUZZ=ON -DPACKWAVE_BUILD_TESTS=OFF -DPACKWAVE_BUILD_BENCH=OFF > /dev/null
cmake --build build-fuzz --parallel "$(nproc)" --target fuzz_config fuzz_state fuzz_lammps
[ -x build/packwave ] || bash scripts/bootstrap.sh > /dev/null

# Seed corpora: valid inputs of each reader.
corpus=build-fuzz/corpus
mkdir -p "$corpus"/{config,state,lammps}
cp examples/*.toml "$corpus/config/"
build/packwave config --defaults > "$corpus/config/defaults.toml"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
build/packwave prepare --protocol D --grains 12 --output "$tmp/p" > /dev/null 2>&1 || true
if [ -f "$tmp/p/state.pwstate" ]; then
  # The state target takes the payload (header and checksum stripped).
  python3 -c "import sys; b=open(sys.argv[1],'rb').read(); open(sys.argv[2],'wb').write(b[20:-8])" \
    "$tmp/p/state.pwstate" "$corpus/state/small.payload"
  build/packwave convert "$tmp/p/state.pwstate" "$corpus/lammps/small.data" > /dev/null
fi
status=0
for t in config state lammps; do
  echo "fuzz_$t: ${secs} s"
  (cd build-fuzz && ./fuzz/fuzz_$t -max_total_time="$secs" -max_len=65536 -rss_limit_mb=2048 -print_final_stats=1 \
      "corpus/$t" 2>&1 | grep -E "^#[0-9]+.*DONE|stat::number_of_executed_units|ERROR|SUMMARY|crash-" ) || status=1
done
ls build-fuzz/crash-* 2>/dev/null && status=1
exit $status
