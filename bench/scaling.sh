#!/usr/bin/env bash
# Cost per particle-step against the number of grains, on the same physics:
#
#   bash bench/scaling.sh STATE [K ...]        (default K: 1 2 3 4 6 7)
#
# The packing STATE (an equilibrium state, e.g. a 4000-grain D packing of
# `packwave prepare`) is repeated K x K x K times (`packwave convert
# --replicate K`: every contact and its history copied, grains renumbered
# along a Morton curve), so every size has the same contacts per grain, the
# same forces and the same (small) motion, and is stepped at fixed cell
# (`packwave run --strain-rate 0`, one thread, pinned to the last CPU) for
# about 6.4e7 particle-steps. Prints, per size, the particle-steps per second,
# the engine's memory per grain (the simulation's arrays, `engine_bytes_per_grain`
# of `packwave run --json`) and the peak resident memory of the run per grain
# (reading and writing the state file, the binary and its libraries included).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
pw="$here/build/packwave"
[ $# -ge 1 ] || { sed -n '2,15p' "$0"; exit 2; }
state="$1"; shift
ks=("$@"); [ ${#ks[@]} -gt 0 ] || ks=(1 2 3 4 6 7)
[ -x "$pw" ] || { echo "scaling.sh: $pw not built (run scripts/bootstrap.sh first)" >&2; exit 2; }
pin=()
if command -v taskset > /dev/null; then pin=(taskset -c "$(($(nproc) - 1))"); fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '%10s %8s %10s %14s %14s %12s\n' grains steps wall_s p-steps/s engine_B/grain RSS_B/grain
for k in "${ks[@]}"; do
  "$pw" convert "$state" "$tmp/big.pwstate" --replicate "$k" > /dev/null
  n=$("$pw" info "$tmp/big.pwstate" --json | /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)['grains'])")
  steps=$(( 64000000 / n )); [ "$steps" -ge 20 ] || steps=20
  rss=$(/usr/bin/python3 - "$tmp/run.json" "${pin[@]}" "$pw" run "$tmp/big.pwstate" --steps "$steps" --strain-rate 0 \
          --threads 1 --output "$tmp/after.pwstate" --json <<'PY'
import resource, subprocess, sys
with open(sys.argv[1], "w") as out:
    rc = subprocess.call(sys.argv[2:], stdout=out)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
sys.exit(rc)
PY
)
  /usr/bin/python3 -c "
import json, sys
d = json.load(open('$tmp/run.json'))
n, s, rss = $n, $steps, $rss
print('%10d %8d %10.3f %14.4g %14.0f %12.0f' % (n, s, d['wall_seconds'], d['particle_steps_per_second'],
                                              d['engine_bytes_per_grain'], rss * 1024.0 / n))"
  rm -f "$tmp/big.pwstate" "$tmp/after.pwstate"
done
