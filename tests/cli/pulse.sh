#!/usr/bin/env bash
# `packwave pulse` end to end on a small D packing: every file is written, the
# JSON names what the issue asks for, the signals table has the receivers'
# distances in its header and one row per sample, and the speeds in the JSON
# are the ones its own arrival times give (an independent least-squares fit
# in Python over the times the JSON lists).
set -euo pipefail
PW=$1
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
# The study's pulses (study.pulse): every state of the first sample's path gets
# a P and an S pulse; table.csv carries the speeds of their pulse.json, the
# report its figure; a second run finds them done. The pulses' path is short
# (pulse.min_path 20 diameters: 11 copies instead of the default 20): this
# checks where the speeds go, not what they are (tests/physics/test_pulse.cpp).
cat > "$TMP/study.toml" <<'TOML'
[preparation]
grains = 100
[study]
procedures = ["D"]
pressures = [1e4, 1e5]
pulse = true
[pulse]
wavelength = 10
receivers = 8
min_path = 20
TOML
"$PW" study "$TMP/study.toml" --output "$TMP/s" > "$TMP/s.log" 2>&1
[ -s "$TMP/s/figures/time_of_flight.png" ] || { echo "no time_of_flight figure"; cat "$TMP/s.log"; exit 1; }
grep -q "Time of flight against the stiffness matrix" "$TMP/s/report.md"
/usr/bin/python3 - "$TMP/s" <<'PY'
import csv, json, os, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/table.csv")))
assert len(rows) == 2
for r in rows:
    stem = os.path.splitext(os.path.basename(r["state"]))[0]
    for w in "PS":
        j = json.load(open(f"{d}/D/s1/pulse/{stem}_{w}/pulse.json"))
        assert abs(float(r[f"V_{w}_tof"]) - j["velocity_xcorr"]) < 1e-8 * j["velocity_xcorr"], (w, r[f"V_{w}_tof"])
        assert j["axis"] == "z" and j["wave"] == w
print("study pulses: table.csv holds the pulses' speeds")
PY
"$PW" study "$TMP/study.toml" --output "$TMP/s" --no-report > "$TMP/s2.log" 2>&1
if grep -q "pulses started" "$TMP/s2.log"; then echo "the second study run sent the pulses again"; exit 1; fi
# The pulse command on the study's prepared state, the output of `packwave
# prepare --protocol D --grains 100` (seed 1): a second preparation of its own
# would cost more than the pulses.
STATE="$TMP/s/D/s1/prepare/state.pwstate"
"$PW" pulse "$STATE" --axis x --wave P --copies 12 --wavelength 10 --receivers 8 \
  --output "$TMP/p" --threads 1 > "$TMP/log.txt"
for f in pulse.json signals.csv stresses.csv pulse_figures.py figures/seismogram.png figures/seismogram.svg \
         figures/dispersion.png figures/dispersion.svg; do
  [ -s "$TMP/p/$f" ] || { echo "missing $f"; cat "$TMP/log.txt"; exit 1; }
done
grep -q "cross-correlation" "$TMP/log.txt"
/usr/bin/python3 - "$TMP/p" <<'PY'
import csv, json, sys
d = sys.argv[1]
j = json.load(open(d + "/pulse.json"))
for key in ["axis", "wave", "grains", "length", "frequency", "wavelength_over_diameter", "receivers",
            "velocity_first_arrival", "velocity_peak", "velocity_xcorr", "velocity_stiffness", "dispersion",
            "attenuation", "steps", "wall_seconds", "band_gap", "energy", "warnings"]:
    assert key in j, key
assert j["axis"] == "x" and j["wave"] == "P" and j["copies"] == 12 and len(j["receivers"]) == 8
rows = list(csv.reader(open(d + "/signals.csv")))
assert rows[0][0] == "time"
assert all(abs(float(x) - r) < 1e-8 * r for x, r in zip(rows[0][1:], j["receivers"]))
every = round(j["sample_interval"] / j["time_step"])
per_run = j["steps"] // (2 if j["inverted_pair"] else 1)
assert len(rows) - 1 == per_run // every + 1, (len(rows), per_run, every)
for name, key in [("first_arrival", "velocity_first_arrival"), ("envelope_peak", "velocity_peak"),
                  ("cross_correlation", "velocity_xcorr")]:
    t = j["arrivals"][name]["times"]
    xs = [x for x, ti in zip(j["receivers"], t) if ti is not None]
    ts = [ti for ti in t if ti is not None]
    mx, mt = sum(xs) / len(xs), sum(ts) / len(ts)
    slope = sum((x - mx) * (ti - mt) for x, ti in zip(xs, ts)) / sum((x - mx) ** 2 for x in xs)
    assert abs(1 / slope - j[key]) < 1e-9 * j[key], (name, 1 / slope, j[key])
for p in j["dispersion"]:
    assert j["band"]["low"] <= p["frequency"] <= j["band"]["high"]
    assert abs(p["phase_velocity"] - 2 * 3.141592653589793 * p["frequency"] / p["wavenumber"]) < 1e-9 * p["phase_velocity"]
print("pulse.json consistent:", j["velocity_xcorr"], "m/s by cross-correlation,", j["velocity_stiffness"], "stiffness")
PY
# The same pulse twice gives the same bits (a seed and a thread count fix a run).
"$PW" pulse "$STATE" --axis x --wave P --copies 12 --wavelength 10 --receivers 8 \
  --output "$TMP/q" --threads 1 --no-figures > /dev/null
cmp "$TMP/p/signals.csv" "$TMP/q/signals.csv"
echo "pulse: ok"
