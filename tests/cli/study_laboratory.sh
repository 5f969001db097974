#!/usr/bin/env bash
# A study with a periodic procedure and the laboratory's E2 beside it: the E2
# sample is made by `packwave laboratory`, its rows join table.csv with the
# columns phi_core, K0, sigma_top, sigma_bottom, and the report shows them.
set -u
PW="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/study.toml" <<'TOML'
[preparation]
grains = 60
[study]
procedures = ["D", "E2"]
pressures = [1e5]
[laboratory]
width = 5.0
height = 4.0
layers = 1
core_margin = 1.0
preload = [1e5]
stresses = [1e5]
max_steps = 400000
TOML
"$PW" study "$tmp/study.toml" --output "$tmp/out" --parallel 2 > "$tmp/log" 2>&1 || { echo "FAIL: the study exited $?"; tail -20 "$tmp/log"; exit 1; }
fail=0
[ -f "$tmp/out/E2/s1/laboratory/summary.json" ] || { echo "FAIL: no E2 sample"; fail=1; }
/usr/bin/python3 - "$tmp/out" <<'PY' || fail=1
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/table.csv")))
e2 = [r for r in rows if r["procedure"] == "E2"]
d = [r for r in rows if r["procedure"] == "D"]
assert len(e2) == 1 and len(d) == 1, (len(e2), len(d))
r = e2[0]
for key in ("phi_core", "K0", "sigma_top", "sigma_bottom", "phi", "z_star"):
    assert r[key] and math.isfinite(float(r[key])), (key, r[key])
assert abs(float(r["sigma_top"]) - 1e5) < 1e5 * 1e-4, r["sigma_top"]
assert float(r["target_pressure"]) == 1e5 and r["equilibrium"] == "true"
assert d[0]["phi_core"] == "" and d[0]["V_P"] != ""
summary = list(csv.DictReader(open(sys.argv[1] + "/summary.csv")))
assert any(s["procedure"] == "E2" and s["phi_core_mean"] for s in summary)
print("ok: E2 beside D in table.csv and summary.csv")
PY
if [ -f "$tmp/out/report.md" ]; then
  grep -q "The laboratory's samples beside the periodic ones" "$tmp/out/report.md" && echo "ok: the report shows them" || { echo "FAIL: the report has no laboratory section"; fail=1; }
fi
exit $fail
