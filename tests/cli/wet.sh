#!/usr/bin/env bash
# A wet packing end to end (docs/capillary.md): prepared with [capillary],
# its info's bridges, a compression path whose table has the bridges'
# columns, a path resumed with the same bits, a run held in tension (refused
# for the same state dry), and the liquid kept in every state.
set -u
PW="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
printf '[capillary]\nliquid_content = 0.005\n[preparation]\nend_game = "dynamics"\n' > "$tmp/wet.toml"
"$PW" prepare --protocol D --grains 100 --seed 3 --config "$tmp/wet.toml" --output "$tmp/d" > "$tmp/prep.log" 2>&1 \
  || { echo "FAIL: wet prepare"; cat "$tmp/prep.log"; exit 1; }
"$PW" info "$tmp/d/state.pwstate" --json > "$tmp/info.json" || { echo "FAIL: info"; exit 1; }
/usr/bin/python3 - "$tmp/info.json" <<'PY' || fail=1
import json, sys
d = json.load(open(sys.argv[1]))
c = d.get("capillary")
assert c, "info has no capillary entry"
assert c["bridges"] > 0 and c["lost_at_rebuild"] == 0, c
assert abs(c["liquid_in_bridges"] + c["liquid_on_grains"] - c["liquid"]) <= 1e-12 * c["liquid"], c
assert c["capillary_pressure"] < 0, c
PY
"$PW" compress "$tmp/d/state.pwstate" --pressures 3e4,1e5 --output "$tmp/path" > /dev/null 2>&1 \
  || { echo "FAIL: wet compress"; fail=1; }
/usr/bin/python3 - "$tmp/path/path.csv" <<'PY' || fail=1
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 2, rows
for r in rows:
    assert int(r["bridges"]) > 0 and float(r["capillary_pressure"]) < 0 and float(r["mean_bridge_force"]) > 0, r
    # the bridges' share falls as the pressure grows (their pull is fixed)
assert abs(float(rows[1]["capillary_pressure"]) / float(rows[1]["pressure"])) < \
       abs(float(rows[0]["capillary_pressure"]) / float(rows[0]["pressure"])), rows
PY
# Resume: the second step again from the first one's state gives the same table row.
mkdir -p "$tmp/again"
head -2 "$tmp/path/path.csv" > "$tmp/again/path.csv"
cp "$tmp/path/"state_00_* "$tmp/again/"
"$PW" compress "$tmp/d/state.pwstate" --pressures 3e4,1e5 --output "$tmp/again" --resume > /dev/null 2>&1 \
  || { echo "FAIL: wet compress --resume"; fail=1; }
cmp -s "$tmp/path/state_01_1e+05Pa.pwstate" "$tmp/again/state_01_1e+05Pa.pwstate" \
  || { echo "FAIL: the resumed wet path is not the same bits"; fail=1; }
# Tension: held by the liquid (50 Pa), refused dry.
"$PW" run "$tmp/d/state.pwstate" --steps 2000 --pressure -50 --output "$tmp/t.pwstate" > /dev/null 2>&1 \
  || { echo "FAIL: a wet packing refused a tension within its cohesion"; fail=1; }
"$PW" prepare --protocol D --grains 60 --seed 3 --output "$tmp/dry" > /dev/null 2>&1
"$PW" run "$tmp/dry/state.pwstate" --steps 10 --pressure -50 --output "$tmp/td.pwstate" > "$tmp/td.log" 2>&1
rc=$?
[ "$rc" = 2 ] && grep -q "dry packing has no cohesion" "$tmp/td.log" || { echo "FAIL: dry tension not refused ($rc)"; fail=1; }
# The wet state with its own [capillary] given again runs; the state keeps its
# liquid, so a configuration that asks for another is refused (the bad-input
# case capillary_wet_state_other_liquid: drying it with liquid_content = 0).
"$PW" run "$tmp/d/state.pwstate" --config "$tmp/wet.toml" --steps 10 --output "$tmp/same.pwstate" > /dev/null 2>&1 \
  || { echo "FAIL: the wet state refused its own [capillary]"; fail=1; }
printf '[capillary]\nsurface_tension = 0.05\n' > "$tmp/gamma.toml"
"$PW" run "$tmp/d/state.pwstate" --config "$tmp/gamma.toml" --steps 10 --output "$tmp/g.pwstate" > "$tmp/g.log" 2>&1
rc=$?
[ "$rc" = 2 ] && grep -q "surface_tension = 0.05 is not its 0.032 N/m" "$tmp/g.log" && [ ! -e "$tmp/g.pwstate" ] \
  || { echo "FAIL: another surface tension for the wet state not refused ($rc)"; cat "$tmp/g.log"; fail=1; }
[ "$fail" = 0 ] && echo "wet packing: prepare, info, compress, resume, tension, its liquid kept: ok"
exit $fail
