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
exit $fail
