#!/usr/bin/env bash
# A packing in another program's order (dynamics/grain_order.hpp): the
# 4000-grain D state exported as a LAMMPS data file with its atoms shuffled is
# renumbered by `run` (its --json says so, its output is not scattered, and a
# run of that output does not renumber again), the same bits with one and two
# threads; and a LAMMPS file at a stress far above preparation.pressure gets
# a time step sized for its own stress.
set -u
PW="$1"
DATA="$2"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
"$PW" convert "$DATA/D4000_long_z.pwstate" "$tmp/in.data" > /dev/null || { echo "FAIL: convert"; exit 1; }
# Shuffle the Atoms and Velocities sections alike (new IDs in a random order).
/usr/bin/python3 "$(dirname "$0")/../support/shuffle_lammps.py" "$tmp/in.data" "$tmp/shuffled.data" \
  || { echo "FAIL: shuffle"; exit 1; }
"$PW" info "$tmp/shuffled.data" --json > "$tmp/info.json" || { echo "FAIL: info"; exit 1; }
for t in 1 2; do
  "$PW" run "$tmp/shuffled.data" --steps 50 --strain-rate 0 --threads $t --output "$tmp/out$t.pwstate" --json \
    > "$tmp/run$t.json" || { echo "FAIL: run --threads $t"; fail=1; }
done
cmp -s "$tmp/out1.pwstate" "$tmp/out2.pwstate" || { echo "FAIL: 1 and 2 threads differ after the renumbering"; fail=1; }
"$PW" info "$tmp/out1.pwstate" --json > "$tmp/info_out.json" || { echo "FAIL: info of the output"; fail=1; }
"$PW" run "$tmp/out1.pwstate" --steps 10 --strain-rate 0 --output "$tmp/again.pwstate" --json > "$tmp/again.json" \
  || { echo "FAIL: run of the output"; fail=1; }
/usr/bin/python3 - "$tmp" <<'PY' || fail=1
import json, sys
t = sys.argv[1]
info = json.load(open(t + "/info.json"))
assert info["grain_order"]["scattered"], info["grain_order"]
assert info["grain_order"]["spread"] > 4 * info["grain_order"]["morton_spread"], info["grain_order"]
for k in (1, 2):
    assert json.load(open(f"{t}/run{k}.json"))["renumbered"] is True
out = json.load(open(t + "/info_out.json"))
assert not out["grain_order"]["scattered"], out["grain_order"]
assert out["grains"] == info["grains"] and abs(out["phi"] - info["phi"]) < 1e-3, (out["phi"], info["phi"])
assert json.load(open(t + "/again.json"))["renumbered"] is False
PY
# A stiffer material reads the same overlaps as a stress 100 times higher
# (Hertz: P ~ E eps^1.5 at fixed strains). The step is sized for the force at
# the packing's own stress, dt ~ sqrt(m / K_N(F)) with K_N ~ E^(2/3) F^(1/3)
# (dynamics/time_step.hpp), so 100 times E gives 100^(-1/3) 100^(-1/6) = 1/10 of
# the step; sized for preparation.pressure as before, it was 100^(-1/3) = 0.215
# of it, and at 100 MPa grains jumped by more than max_step_displacement.
printf '[material]\nyoung_modulus = 7e12\n' > "$tmp/stiff.toml"
"$PW" info "$tmp/in.data" --json > "$tmp/soft.json" && "$PW" info "$tmp/in.data" --config "$tmp/stiff.toml" --json \
  > "$tmp/stiff.json" || { echo "FAIL: info stiff"; fail=1; }
/usr/bin/python3 - "$tmp" <<'PY' || fail=1
import json, sys
t = sys.argv[1]
soft, stiff = (json.load(open(f"{t}/{n}.json")) for n in ("soft", "stiff"))
assert abs(stiff["pressure"] / soft["pressure"] / 100 - 1) < 1e-3, (soft["pressure"], stiff["pressure"])
# 1 %: the soft packing's 9999.7 Pa is below preparation.pressure (1e4), which sizes its step instead (1e-5 ^ 1/6).
ratio = stiff["time_step"] / soft["time_step"]
assert abs(ratio / 0.1 - 1) < 0.01, ratio
PY
[ "$fail" = 0 ] && echo "grain order: ok"
exit "$fail"
