#!/usr/bin/env bash
# Wall time of the quick study (the embedded examples/quick.toml) from an empty
# output directory: one process with 1 and 2 slots, then over 1, 2 and 4 MPI
# ranks (oversubscribed), one after the other; then checks that every table
# is the first one's apart from timings. Usage: bash bench/study_scaling.sh [packwave]
set -u
PW=$(realpath "${1:-build/packwave}")
HERE=$(cd "$(dirname "$0")" && pwd)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
cd "$TMP"
t() { local s=$(date +%s.%N); "$@" > $TMP/sc_last.log 2>&1; local rc=$?; local e=$(date +%s.%N); echo "$(echo "$e - $s" | bc) s rc=$rc : $*"; }
t $PW study --output $TMP/sc_p1 --parallel 1
t $PW study --output $TMP/sc_p2 --parallel 2
t mpirun --allow-run-as-root --oversubscribe -n 1 $PW study --output $TMP/sc_r1
t mpirun --allow-run-as-root --oversubscribe -n 2 $PW study --output $TMP/sc_r2
t mpirun --allow-run-as-root --oversubscribe -n 4 $PW study --output $TMP/sc_r4
for d in sc_p2 sc_r1 sc_r2 sc_r4; do /usr/bin/python3 "$HERE/../tests/mpi/same_table.py" $TMP/sc_p1/table.csv /tmp/$d/table.csv; done
