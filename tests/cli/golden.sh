#!/usr/bin/env bash
# The measurements and moduli of a version-3 state, and a run from it, are
# those the version-3 program gave, bit for bit. tests/data/v3_D60.* were
# written by packwave of December 2026 (before the redesign of issue 14):
#   packwave prepare --protocol D --config (grains = 60, seed = 2) --output fixD
#   packwave moduli fixD/state.pwstate --json > v3_D60.moduli.json
#   packwave info fixD/state.pwstate --json > v3_D60.info.json
#   packwave run fixD/state.pwstate --steps 400 --pressure 1e4 --output v3_D60_run400.pwstate
# They are frozen: a later program must reproduce them, not regenerate them.
set -u
PW=$(realpath "$1")
DATA=$(dirname "$0")/../data
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail=0
"$PW" moduli "$DATA/v3_D60.pwstate" --json > "$TMP/moduli.json" || { echo "FAIL: moduli"; fail=1; }
"$PW" info "$DATA/v3_D60.pwstate" --json > "$TMP/info.json" || { echo "FAIL: info"; fail=1; }
/usr/bin/python3 - "$DATA" "$TMP" <<'PY' || fail=1
import json, sys
data, tmp = sys.argv[1], sys.argv[2]
bad = 0
for name in ("moduli", "info"):
    old = json.load(open(f"{data}/v3_D60.{name}.json"))
    new = json.load(open(f"{tmp}/{name}.json"))
    for key, value in old.items():
        if key.endswith("seconds") or key == "file":
            continue  # timings and the path differ by nature
        if new.get(key) != value:  # exact: the same doubles, printed to round-trip
            print(f"FAIL: {name} {key}: {value} before, {new.get(key)} now")
            bad = 1
    print(f"{name}: {len(old)} fields compared" + (", all equal" if not bad else ""))
sys.exit(bad)
PY
"$PW" run "$DATA/v3_D60.pwstate" --steps 400 --pressure 1e4 --output "$TMP/run.pwstate" > /dev/null || { echo "FAIL: run"; fail=1; }
# The old file is version 3, the new one version 4: compare them as the same
# program writes them.
"$PW" convert "$DATA/v3_D60_run400.pwstate" "$TMP/old.pwstate" > /dev/null
"$PW" convert "$TMP/run.pwstate" "$TMP/new.pwstate" > /dev/null
if cmp -s "$TMP/old.pwstate" "$TMP/new.pwstate"; then echo "run: the same state bit for bit"; else echo "FAIL: the run differs"; fail=1; fi
exit $fail
