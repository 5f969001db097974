#!/usr/bin/env bash
# The laboratory's deposition (a small cylinder poured in two layers and
# tapped) killed with SIGKILL and resumed with --resume ends in the same
# deposited state, bit for bit, as an uninterrupted run; then a short
# oedometric path runs on it and writes its table and profiles.
set -u
PW="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/lab.toml" <<'TOML'
[laboratory]
width = 5.0
height = 4.0
layers = 2
taps = 1
preload = [1e5]
stresses = [1e5]
max_steps = 400000
TOML
t0=$(date +%s.%N)
"$PW" laboratory --config "$tmp/lab.toml" --output "$tmp/straight" --deposit-only > /dev/null 2>&1 || { echo "FAIL: uninterrupted deposition"; exit 1; }
T=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
fail=0
# Killed at about a third and two thirds of the uninterrupted run's time: a
# kill that came before the first checkpoint or after the end is tried again
# later or sooner (the machine's load varies), so that each resume starts
# from a checkpoint in the middle of the deposition.
for f in 0.35 0.7; do
  t=$(awk -v T="$T" -v f="$f" 'BEGIN { print T * f }')
  killed=0
  for try in 1 2 3 4 5 6; do
    rm -rf "$tmp/kill"
    timeout -s KILL "$t" "$PW" laboratory --config "$tmp/lab.toml" --output "$tmp/kill" --deposit-only > /dev/null 2>&1
    if [ -f "$tmp/kill/deposited.pwstate" ]; then
      t=$(awk -v t="$t" 'BEGIN { print t * 0.6 }')
    elif [ ! -f "$tmp/kill/checkpoint.pwstate" ]; then
      t=$(awk -v t="$t" 'BEGIN { print t * 1.5 }')
    else
      killed=1
      break
    fi
  done
  [ "$killed" = 1 ] || { echo "FAIL: no kill at fraction $f landed in the deposition"; fail=1; continue; }
  "$PW" laboratory --config "$tmp/lab.toml" --output "$tmp/kill" --deposit-only --resume > /dev/null 2>&1 || { echo "FAIL: resume after kill at $t s"; fail=1; }
  cmp -s "$tmp/straight/deposited.pwstate" "$tmp/kill/deposited.pwstate" && echo "ok: killed at $t s of $T, resumed bit for bit" || { echo "FAIL: deposited state after kill at $t s differs"; fail=1; }
done
"$PW" laboratory --config "$tmp/lab.toml" --output "$tmp/path" > "$tmp/path.log" 2>&1
rc=$?
[ "$rc" = 0 ] || { echo "FAIL: the path exited $rc"; cat "$tmp/path.log"; fail=1; }
for f in deposited.pwstate step_01.pwstate laboratory.csv profiles.csv summary.json; do
  [ -f "$tmp/path/$f" ] || { echo "FAIL: no $f"; fail=1; }
done
[ -f "$tmp/path/checkpoint.pwstate" ] && { echo "FAIL: checkpoint left after a finished run"; fail=1; }
# The piston carries its load at equilibrium (the criterion's stress tolerance, 1e-4).
awk -F, 'NR == 2 { r = ($6 - $3) / $3; if (r < 0) r = -r; if (r > 1e-4 || $4 != 1) { print "FAIL: step 1 top stress " $6 " for " $3 ", equilibrium " $4; exit 1 } }' "$tmp/path/laboratory.csv" || fail=1
# The plan's expected steps (summary.json's expected_steps, protocols/laboratory.hpp's
# expected_laboratory_steps: the deposition's times at their longest over its time step, the
# path's kOedometerSteps per stress) against the steps taken: 0.80-1.45 times them on the
# samples of docs/laboratory.md ("Interfaces"), 0.97 here; within a factor of 2.
/usr/bin/python3 - "$tmp/path" <<'PY' || fail=1
import csv, json, sys
d = sys.argv[1]
j = json.load(open(d + "/summary.json"))
taken = j["deposited"]["steps"] + sum(int(r["steps"]) for r in csv.DictReader(open(d + "/laboratory.csv")))
ratio = j["expected_steps"] / taken
if not 0.5 <= ratio <= 2.0:
    sys.exit(f"FAIL: expected_steps {j['expected_steps']} against {taken} taken ({ratio:.2f})")
print(f"ok: expected {j['expected_steps']} steps, {taken} taken ({ratio:.2f})")
PY
exit $fail
