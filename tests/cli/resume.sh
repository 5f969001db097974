#!/usr/bin/env bash
# A preparation interrupted (out of step budget, or killed with SIGKILL) and
# resumed with --resume ends in the same state, bit for bit, as an
# uninterrupted run with the same seed and thread count.
set -u
PW="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/base.toml" <<'TOML'
[preparation]
grains = 80
seed = 5
[run]
checkpoint_interval = 4000
TOML
cat > "$tmp/short.toml" <<'TOML'
[preparation]
grains = 80
seed = 5
max_steps = 30000
[run]
checkpoint_interval = 4000
TOML

"$PW" prepare --protocol D --config "$tmp/base.toml" --output "$tmp/straight" > /dev/null 2>&1 || { echo "FAIL: uninterrupted run"; exit 1; }
fail=0

# 1. Out of budget: exit 1, checkpoint kept, then resumed.
"$PW" prepare --protocol D --config "$tmp/short.toml" --output "$tmp/budget" > /dev/null 2>&1
rc=$?
[ "$rc" = 1 ] || { echo "FAIL: short run exited $rc, expected 1"; fail=1; }
[ -f "$tmp/budget/checkpoint.pwstate" ] || { echo "FAIL: no checkpoint left"; fail=1; }
"$PW" prepare --protocol D --config "$tmp/base.toml" --output "$tmp/budget" --resume > /dev/null 2>&1 || { echo "FAIL: resume"; fail=1; }
cmp -s "$tmp/straight/state.pwstate" "$tmp/budget/state.pwstate" && echo "ok: budget-interrupted run resumed bit for bit" || { echo "FAIL: resumed state differs"; fail=1; }

# 2. SIGKILL at several moments, each followed by --resume.
for t in 0.5 1.5; do
  rm -rf "$tmp/kill"
  timeout -s KILL "$t" "$PW" prepare --protocol D --config "$tmp/base.toml" --output "$tmp/kill" > /dev/null 2>&1
  "$PW" prepare --protocol D --config "$tmp/base.toml" --output "$tmp/kill" --resume > /dev/null 2>&1 || { echo "FAIL: resume after kill at $t s"; fail=1; }
  cmp -s "$tmp/straight/state.pwstate" "$tmp/kill/state.pwstate" && echo "ok: killed at $t s, resumed bit for bit" || { echo "FAIL: state after kill at $t s differs"; fail=1; }
done
# 3. Killed again and again: each resume is itself killed, four times, then
#    left to finish.
rm -rf "$tmp/chain"
timeout -s KILL 0.7 "$PW" prepare --protocol D --config "$tmp/base.toml" --output "$tmp/chain" > /dev/null 2>&1
kills=1
for k in 1 2 3; do
  [ -f "$tmp/chain/state.pwstate" ] && break
  timeout -s KILL 0.7 "$PW" prepare --protocol D --config "$tmp/base.toml" --output "$tmp/chain" --resume > /dev/null 2>&1
  kills=$((kills + 1))
done
"$PW" prepare --protocol D --config "$tmp/base.toml" --output "$tmp/chain" --resume > /dev/null 2>&1 || { echo "FAIL: resume after $kills kills"; fail=1; }
cmp -s "$tmp/straight/state.pwstate" "$tmp/chain/state.pwstate" && echo "ok: killed $kills times in a row, resumed bit for bit" || { echo "FAIL: state after $kills kills differs"; fail=1; }

# 3b. Procedure A with the minimising end game (protocols/enthalpy_minimiser.hpp),
#     handing over once the gas is within 2 % of P0 (not the default, from the
#     gas), out of budget before the hand-over and resumed: the resumed run hands
#     over at the same check and ends in the same state.
cat > "$tmp/amin.toml" <<'TOML'
[preparation]
grains = 80
seed = 5
end_game = "minimise"
[minimiser]
handover_stress = 0.02
[run]
checkpoint_interval = 4000
TOML
sed 's/^seed = 5$/seed = 5\nmax_steps = 60000/' "$tmp/amin.toml" > "$tmp/amin_short.toml"
"$PW" prepare --protocol A --config "$tmp/amin.toml" --output "$tmp/amin_straight" > /dev/null 2>&1 || { echo "FAIL: A, minimising end game"; fail=1; }
"$PW" prepare --protocol A --config "$tmp/amin_short.toml" --output "$tmp/amin" > /dev/null 2>&1
"$PW" prepare --protocol A --config "$tmp/amin.toml" --output "$tmp/amin" --resume > /dev/null 2>&1 || { echo "FAIL: A resume"; fail=1; }
if cmp -s "$tmp/amin_straight/state.pwstate" "$tmp/amin/state.pwstate" &&
   grep -q '"minimiser"' "$tmp/amin/summary.json"; then
  echo "ok: A with the minimiser, out of budget and resumed, bit for bit"
else
  echo "FAIL: A with the minimiser resumed differs"; fail=1
fi

# 3c. Procedure A with the default end game (the minimiser from the gas at a
#     preload of 10 P0, then the unloading to P0), 1000 grains: killed as soon
#     as the checkpoint taken at the start of the unloading (stage 5) appears
#     (the unloading and settling take about a second more here), then
#     resumed: it unloads from the checkpoint and ends in the state of an
#     uninterrupted run.
cat > "$tmp/apre.toml" <<'TOML'
[preparation]
grains = 1000
seed = 5
[run]
checkpoint_interval = 4000
TOML
"$PW" prepare --protocol A --config "$tmp/apre.toml" --output "$tmp/apre_straight" > /dev/null 2>&1 || { echo "FAIL: A, default end game"; fail=1; }
"$PW" prepare --protocol A --config "$tmp/apre.toml" --output "$tmp/apre" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 20000); do
  [ -f "$tmp/apre/checkpoint.pwstate" ] && break
  kill -0 "$pid" 2> /dev/null || break
  sleep 0.005
done
kill -KILL "$pid" 2> /dev/null
wait "$pid" 2> /dev/null
if [ -f "$tmp/apre/state.pwstate" ]; then
  echo "FAIL: A finished before it could be killed at the start of its unloading"; fail=1
else
  "$PW" prepare --protocol A --config "$tmp/apre.toml" --output "$tmp/apre" --resume > "$tmp/apre_resume.log" 2>&1 || { echo "FAIL: A resume at the unloading"; fail=1; }
  if grep -q 'resuming procedure A at step .* (unloading)' "$tmp/apre_resume.log" &&
     cmp -s "$tmp/apre_straight/state.pwstate" "$tmp/apre/state.pwstate" &&
     grep -q '"preload"' "$tmp/apre_straight/summary.json"; then
    echo "ok: A killed at the start of its unloading, resumed bit for bit"
  else
    echo "FAIL: A resumed at the unloading differs ($(head -1 "$tmp/apre_resume.log"))"; fail=1
  fi
fi

# 4. A compression path killed during a step and resumed: the same final state.
P=1e4,3.16e4,1e5,3.16e5,1e6,3.16e6,1e7,3.16e7,1e8
"$PW" compress "$tmp/straight/state.pwstate" --pressures $P --output "$tmp/path_straight" > /dev/null 2>&1 || { echo "FAIL: path"; fail=1; }
for t in 0.4 0.7; do
  rm -rf "$tmp/path_kill"
  timeout -s KILL "$t" "$PW" compress "$tmp/straight/state.pwstate" --pressures $P --output "$tmp/path_kill" > /dev/null 2>&1
  done_steps=$(($(wc -l < "$tmp/path_kill/path.csv" 2>/dev/null || echo 1) - 1))
  "$PW" compress "$tmp/straight/state.pwstate" --pressures $P --output "$tmp/path_kill" --resume > /dev/null 2>&1 || { echo "FAIL: path resume"; fail=1; }
  last=$(ls "$tmp/path_straight" | grep "^state_08")
  cmp -s "$tmp/path_straight/$last" "$tmp/path_kill/$last" && echo "ok: path killed at $t s (after $done_steps steps), resumed bit for bit" || { echo "FAIL: path state after kill at $t s differs"; fail=1; }
done
# 4b. A triaxial test killed and resumed: the strains are counted from the
#     consolidated state of step 0 (in each state's metadata), so the resumed
#     test ends in the same state and the same table row.
T="--path triaxial --pressures 3e4 --axial-strain 0.02 --strain-steps 6"
"$PW" compress "$tmp/straight/state.pwstate" $T --no-moduli --output "$tmp/tx_straight" > /dev/null 2>&1 || { echo "FAIL: triaxial"; fail=1; }
rm -rf "$tmp/tx_kill"
( timeout -s KILL 0.6 "$PW" compress "$tmp/straight/state.pwstate" $T --no-moduli --output "$tmp/tx_kill" > /dev/null 2>&1 ) 2> /dev/null
done_steps=$(($(wc -l < "$tmp/tx_kill/path.csv" 2>/dev/null || echo 1) - 1))
"$PW" compress "$tmp/straight/state.pwstate" $T --no-moduli --output "$tmp/tx_kill" --resume > /dev/null 2>&1 || { echo "FAIL: triaxial resume"; fail=1; }
last=$(ls "$tmp/tx_straight" | grep "^state_06")
if cmp -s "$tmp/tx_straight/$last" "$tmp/tx_kill/$last" &&
   [ "$(tail -1 "$tmp/tx_straight/path.csv" | cut -d, -f1-15,17-)" = "$(tail -1 "$tmp/tx_kill/path.csv" | cut -d, -f1-15,17-)" ]; then
  echo "ok: triaxial test killed after $done_steps steps, resumed bit for bit"
else
  echo "FAIL: triaxial state or row after the kill differs"; fail=1
fi
# 5. Two runs on one directory: the second is refused (exit 3) while the first works.
rm -rf "$tmp/lock"
"$PW" prepare --protocol D --config "$tmp/base.toml" --output "$tmp/lock" > /dev/null 2>&1 &
first=$!
sleep 0.3
msg=$("$PW" prepare --protocol D --config "$tmp/base.toml" --output "$tmp/lock" --resume 2>&1)
rc=$?
wait $first
if [ "$rc" = 3 ] && grep -q "in use by another packwave process" <<< "$msg"; then
  echo "ok: a second run on a directory in use is refused"
else
  echo "FAIL: second run on a locked directory: exit $rc: $msg"; fail=1
fi
cmp -s "$tmp/straight/state.pwstate" "$tmp/lock/state.pwstate" || { echo "FAIL: the first run's state differs"; fail=1; }
exit $fail
