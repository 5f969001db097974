#!/usr/bin/env bash
# Side-by-side throughput of packwave and LAMMPS on the same packing.
#
#   bash bench/side_by_side.sh [--state FILE | --data FILE | --lammps-packing] [--grains N]
#                              [--replicate K] [--steps S] [--repeats R] [--packwave BIN]
#
# --data FILE takes a LAMMPS data file (atom_style sphere) that both programs
# read as it is; --lammps-packing first makes one with LAMMPS
# (bench/lammps_packing.in: 4000 grains of 0.1 mm, about 6 min), the packing
# of issue 36. packwave renumbers such a packing along a Morton curve before it
# steps it (dynamics/grain_order.hpp); LAMMPS sorts its atoms in memory itself.
#
# One command: installs Debian's lammps package if `lmp` is missing, prepares a
# dense frictional packing with packwave (procedure D, mu = 0.3, at 10 kPa, N =
# 4000 by default; or takes --state; --replicate K repeats it K x K x K times,
# contacts and histories included), exports it as a LAMMPS data file, then
# runs S steps of the same Hertz-Mindlin law at the same time step and skin,
# fixed cell, in both programs, R times, the programs taking turns:
#   LAMMPS   pair_style granular, hertz/material + tangential mindlin_rescale
#            (K_T from E and nu, Coulomb mu, no tangential damping) + damping
#            tsuji (normal damping ~ sqrt(m* K_N), like packwave's),
#            fix nve/sphere, neighbor SKIN bin, neigh_modify every 1 delay 0 check yes;
#   packwave `packwave run --strain-rate 0` (the cell held), 1 thread, then 2.
# It prints particle-steps per second per core for each (median of R), the
# ratio, the 2-thread speed-up, and the peak memory (RSS) of both per grain.
# The timings are LAMMPS's "Loop time" and packwave's own wall time of the
# stepping loop, so reading and writing files is left out of both.
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
pw="$here/build/packwave"
state=""
data=""
make_lammps=0
grains=4000
steps=5000
repeats=3
replicate=1
while [ $# -gt 0 ]; do
  case "$1" in
    --state) state="$2"; shift 2 ;;
    --data) data="$2"; shift 2 ;;
    --lammps-packing) make_lammps=1; shift ;;
    --grains) grains="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --replicate) replicate="$2"; shift 2 ;;
    --packwave) pw="$2"; shift 2 ;;
    -h|--help) sed -n '2,27p' "$0"; exit 0 ;;
    *) echo "side_by_side.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -x "$pw" ] || { echo "side_by_side.sh: $pw not built (run scripts/bootstrap.sh first)" >&2; exit 2; }

if ! command -v lmp > /dev/null; then
  echo "installing Debian's lammps package (lmp not found)"
  if [ "$(id -u)" = 0 ]; then apt-get install -y lammps > /dev/null; else sudo apt-get install -y lammps > /dev/null; fi
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if [ "$make_lammps" = 1 ]; then
  echo "making a 4000-grain packing of 0.1 mm beads with LAMMPS (bench/lammps_packing.in)"
  (cd "$tmp" && lmp -in "$here/bench/lammps_packing.in" -log none -echo none > make.out 2>&1) ||
    { echo "side_by_side.sh: LAMMPS failed to make the packing:" >&2; tail -5 "$tmp/make.out" >&2; exit 1; }
  data="$tmp/packing.data"
fi
if [ -n "$data" ]; then
  [ "$replicate" = 1 ] || { echo "side_by_side.sh: --replicate takes a state (--state), not a data file" >&2; exit 2; }
  [ "$data" = "$tmp/packing.data" ] || cp "$data" "$tmp/packing.data"
  state="$tmp/packing.data"
elif [ -z "$state" ]; then
  echo "preparing a D packing of $grains grains at 10 kPa (packwave prepare)"
  "$pw" prepare --protocol D --grains "$grains" --seed 1 --output "$tmp/prep" > "$tmp/prep.log" 2>&1 ||
    { echo "side_by_side.sh: preparation failed, see below" >&2; tail -5 "$tmp/prep.log" >&2; exit 1; }
  state="$tmp/prep/state.pwstate"
fi
if [ "$replicate" != 1 ]; then
  "$pw" convert "$state" "$tmp/replicated.pwstate" --replicate "$replicate" > /dev/null
  state="$tmp/replicated.pwstate"
fi
[ -n "$data" ] || "$pw" convert "$state" "$tmp/packing.data" > /dev/null
info=$("$pw" info "$state" --json)
field() { /usr/bin/python3 -c "import json,sys; print(json.loads(sys.argv[1])['$1'])" "$info"; }
n=$(field grains)
dt=$(field time_step)
skin=$(field skin)
mu=$(field friction)
young=$(field young_modulus)
nu=$(field poisson_ratio)
echo "packing: $n grains, $(field contacts) contacts, $(field list_pairs) list pairs; dt $dt s, skin $skin m, mu $mu"

cat > "$tmp/in.bench" <<LMP
units si
atom_style sphere
boundary p p p
comm_modify vel yes
newton on
read_data packing.data
pair_style granular
pair_coeff * * hertz/material $young 0.01 $nu tangential mindlin_rescale NULL 0.0 $mu damping tsuji
neighbor $skin bin
neigh_modify every 1 delay 0 check yes
fix 1 all nve/sphere
timestep $dt
thermo $steps
run $steps
LMP

# Peak resident memory of a command [KiB], and its output in $tmp/out.
peak_rss() {
  /usr/bin/python3 - "$@" <<'PY'
import resource, subprocess, sys
with open(sys.argv[1], "w") as out:
    rc = subprocess.call(sys.argv[2:], stdout=out, stderr=subprocess.STDOUT)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
sys.exit(rc)
PY
}

# One-core runs are pinned to the last CPU (taskset, from util-linux): on a
# shared virtual machine an unpinned process moves between CPUs and its timing
# scatters by 30 % or more.
pin=()
if command -v taskset > /dev/null; then pin=(taskset -c "$(($(nproc) - 1))"); fi

median() { sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'; }

# The programs take turns within each repeat (LAMMPS, packwave on one thread,
# packwave on two), so that a change of the machine's speed during the
# benchmark (common on shared machines) falls on all three alike; the ratios
# are medians of the per-repeat ratios.
lmp_rates=()
pw_rates=()
pw2_rates=()
ratios=()
speedups=()
for r in $(seq "$repeats"); do
  rss_lmp=$(cd "$tmp" && peak_rss "$tmp/lmp.out" "${pin[@]}" lmp -in in.bench -log none -echo none)
  loop=$(awk '/^Loop time of/ {print $4}' "$tmp/lmp.out")
  [ -n "$loop" ] || { echo "side_by_side.sh: LAMMPS failed:" >&2; tail -5 "$tmp/lmp.out" >&2; exit 1; }
  lmp_rate=$(awk -v n="$n" -v s="$steps" -v t="$loop" 'BEGIN {printf "%.6g", n * s / t}')
  lmp_rates+=("$lmp_rate")
  for t in 1 2; do
    if [ "$t" = 1 ]; then how=("${pin[@]}"); else how=(); fi
    rss=$(peak_rss "$tmp/pw.out" "${how[@]}" "$pw" run "$state" --steps "$steps" --strain-rate 0 --threads "$t" \
      --output "$tmp/after.pwstate" --json)
    rate=$(/usr/bin/python3 -c "import json; print(json.load(open('$tmp/pw.out'))['particle_steps_per_second'])")
    if [ "$t" = 1 ]; then one_rate=$rate; rss_pw=$rss; else two_rate=$rate; fi
  done
  pw_rates+=("$one_rate")
  pw2_rates+=("$two_rate")
  ratios+=("$(awk -v a="$one_rate" -v b="$lmp_rate" 'BEGIN {printf "%.6g", a / b}')")
  speedups+=("$(awk -v a="$two_rate" -v b="$one_rate" 'BEGIN {printf "%.6g", a / b}')")
  echo "  repeat $r: LAMMPS $lmp_rate, packwave $one_rate (1 thread), $two_rate (2 threads, total)"
done
lmp=$(printf '%s\n' "${lmp_rates[@]}" | median)
one=$(printf '%s\n' "${pw_rates[@]}" | median)
two=$(printf '%s\n' "${pw2_rates[@]}" | median)
ratio=$(printf '%s\n' "${ratios[@]}" | median)
speedup=$(printf '%s\n' "${speedups[@]}" | median)
awk -v n="$n" -v s="$steps" -v r="$repeats" -v lmp="$lmp" -v one="$one" -v two="$two" \
    -v ratio="$ratio" -v speedup="$speedup" -v rl="$rss_lmp" -v rp="$rss_pw" 'BEGIN {
  printf "\n%d grains, %d steps, median of %d runs (particle-steps per second per core)\n", n, s, r
  printf "  LAMMPS   1 core     %10.4g\n", lmp
  printf "  packwave 1 thread   %10.4g   %.2fx LAMMPS (median of the per-repeat ratios)\n", one, ratio
  printf "  packwave 2 threads  %10.4g   (total %.4g: %.2fx the 1-thread rate, median of the per-repeat ratios)\n", two / 2, two, speedup
  printf "  peak RSS: LAMMPS %.0f KiB (%.0f B/grain), packwave %.0f KiB (%.0f B/grain, binary and libraries included)\n",
         rl, rl * 1024 / n, rp, rp * 1024 / n
}'
