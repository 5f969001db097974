#!/usr/bin/env bash
# A wet packing's step against a dry one's (issue 36, item 5; docs/performance.md,
# "Liquid bridges").
#
#   bash bench/wet_dry.sh [--state FILE] [--liquid W] [--replicate K] [--steps S]
#                         [--repeats R] [--threads T] [--packwave BIN]
#
# The dry state (default tests/data/D4000_long_z.pwstate: procedure D, 4000
# grains, mu = 0.3, 10 kPa) is wetted with liquid content W (default 0.005,
# the paper's 0.5 %) and dilated so that some bridges stand apart: 20 000 steps
# at 10 kPa wet, 10 000 at an isotropic strain rate of +20/s (about 3.6 %, a
# gap of 0.01-0.04 diameters where the bridges' rupture distance is 0.1), then
# 180 000 at 10 kPa again. --replicate K then repeats both states K x K x K
# times (`packwave convert --replicate`: contacts, histories and bridges
# included; K = 2 gives 32 000 grains). Then both are stepped S times (default
# 5000) with the cell held (`packwave run --strain-rate 0`), T threads
# (default 1), R times (default 3), taking turns, and it prints each run's
# particle-steps per second per thread, the medians and wet over dry. The
# timings are packwave's own wall time of the stepping loop.
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
pw="$here/build/packwave"
state="$here/tests/data/D4000_long_z.pwstate"
liquid=0.005
replicate=1
steps=5000
repeats=3
threads=1
while [ $# -gt 0 ]; do
  case "$1" in
    --state) state="$2"; shift 2 ;;
    --liquid) liquid="$2"; shift 2 ;;
    --replicate) replicate="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --packwave) pw="$2"; shift 2 ;;
    -h|--help) sed -n '2,19p' "$0"; exit 0 ;;
    *) echo "wet_dry.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -x "$pw" ] || { echo "wet_dry.sh: $pw not built (run scripts/bootstrap.sh first)" >&2; exit 2; }
[ -f "$state" ] || { echo "wet_dry.sh: --state: no file $state" >&2; exit 2; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '[capillary]\nliquid_content = %s\n[preparation]\nend_game = "dynamics"  # the minimiser has no bridge energy\n' "$liquid" > "$tmp/wet.toml"
run() { "$pw" run "$@" --json > /dev/null; }
echo "wetting $(basename "$state") (liquid content $liquid) and dilating it"
run "$state" --config "$tmp/wet.toml" --steps 20000 --pressure 1e4 --threads 1 --output "$tmp/w0.pwstate"
run "$tmp/w0.pwstate" --steps 10000 --strain-rate 20 --threads 1 --output "$tmp/w1.pwstate"
run "$tmp/w1.pwstate" --steps 180000 --pressure 1e4 --threads 1 --output "$tmp/wet.pwstate"
cp "$state" "$tmp/dry.pwstate"
if [ "$replicate" -gt 1 ]; then
  for k in dry wet; do
    "$pw" convert "$tmp/$k.pwstate" "$tmp/${k}_r.pwstate" --replicate "$replicate" > /dev/null
    mv "$tmp/${k}_r.pwstate" "$tmp/$k.pwstate"
  done
fi
"$pw" info "$tmp/wet.pwstate" --json | /usr/bin/python3 -c '
import json, sys
d = json.load(sys.stdin)
c, n = d["capillary"], d["grains"]
apart = c["separated_bridges"] / max(c["bridges"], 1)
print("wet state: %d grains, z %.2f, %.2f bridges per grain, %.2f of them apart" % (n, d["z"], c["bridges"] / n, apart))'
rate() {
  "$pw" run "$tmp/$1.pwstate" --steps "$steps" --strain-rate 0 --threads "$threads" --output "$tmp/out.pwstate" \
    --json | /usr/bin/python3 -c 'import json, sys; print(json.load(sys.stdin)["particle_steps_per_second_per_thread"])'
}
dry=()
wet=()
for r in $(seq "$repeats"); do
  dry+=("$(rate dry)")
  wet+=("$(rate wet)")
  printf 'round %d: dry %.3e, wet %.3e particle-steps/s per thread\n' "$r" "${dry[-1]}" "${wet[-1]}"
done
/usr/bin/python3 - "${#dry[@]}" "${dry[@]}" "${wet[@]}" <<'EOF'
import statistics, sys
n = int(sys.argv[1])
dry = [float(x) for x in sys.argv[2:2 + n]]
wet = [float(x) for x in sys.argv[2 + n:]]
d, w = statistics.median(dry), statistics.median(wet)
print(f"median: dry {d:.3e}, wet {w:.3e} particle-steps/s per thread; wet step / dry step {d / w:.2f}")
EOF
