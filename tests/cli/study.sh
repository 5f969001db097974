#!/usr/bin/env bash
# The study runner at a tiny size: every file is written, the table holds what
# the states and the moduli say, a second run keeps the finished samples, and
# a bad overlay file is refused before anything runs.
set -euo pipefail
PW=$1
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
cat > "$TMP/tiny.toml" <<'TOML'
[preparation]
grains = 60
[study]
procedures = ["C", "D"]
samples = 1
pressures = [1e4, 1e5]
parallel = 2
lab_data = ["lab.csv"]
TOML
cat > "$TMP/lab.csv" <<'CSV'
# synthetic numbers for this test only, not measurements
source,sample,pressure,V_P,V_S
test,E1,1e5,500,300
test,E1,1e6,800,
CSV
"$PW" study "$TMP/tiny.toml" --output "$TMP/out" > "$TMP/log1.txt"
for f in table.csv summary.csv report.md report.html study.toml lab_data.csv failures.csv \
         figures/phi_zstar.png figures/velocities.png figures/moduli.png figures/contact_numbers.png \
         figures/phi_zstar.svg figures/velocities.svg figures/moduli.svg figures/contact_numbers.svg; do
  [ -s "$TMP/out/$f" ] || { echo "missing $f"; exit 1; }
done
# Every row against the state it names: packwave info and packwave moduli.
/usr/bin/python3 - "$PW" "$TMP/out" <<'PY'
import csv, json, subprocess, sys
pw, out = sys.argv[1], sys.argv[2]
rows = list(csv.DictReader(open(f"{out}/table.csv")))
assert len(rows) == 4, f"expected 4 rows (C, D x 2 pressures), got {len(rows)}"
assert {r["procedure"] for r in rows} == {"C", "D"}
for r in rows:
    assert r["equilibrium"] == "true" and r["moduli_status"] in ("ok", "shifted", "no-geometric"), r
    state = f"{out}/{r['state']}"
    info = json.loads(subprocess.run([pw, "info", state, "--json"], check=True, capture_output=True, text=True).stdout)
    mod = json.loads(subprocess.run([pw, "moduli", state, "--json"], check=True, capture_output=True, text=True).stdout)
    # The table prints 9 significant digits.
    for key, ref in (("phi", info["phi"]), ("z_star", info["z_star"]), ("x0", info["x0"]), ("B", mod["B"]),
                     ("G", mod["G"]), ("V_P", mod["V_P"]), ("V_S", mod["V_S"]), ("B_emt", mod["B_emt"])):
        assert abs(float(r[key]) - ref) <= 1e-8 * abs(ref), (key, r[key], ref)
    counts = [int(c) for c in r["contact_numbers"].split(";")]
    assert counts == [int(c) for c in info["contact_numbers"]], (counts, info["contact_numbers"])
summ = list(csv.DictReader(open(f"{out}/summary.csv")))
assert len(summ) == 4 and all(s["samples"] == "1" for s in summ)
lab = list(csv.DictReader(open(f"{out}/lab_data.csv")))
assert len(lab) == 2
print("study table checked:", len(rows), "rows")
PY
grep -q "Findings of the paper" "$TMP/out/report.md"
grep -q "data:image/png;base64" "$TMP/out/report.html"
# A second run does not redo finished samples (the tables only: the report is checked above).
"$PW" study "$TMP/tiny.toml" --output "$TMP/out" --no-report > "$TMP/log2.txt"
grep -q "C s1: finished before, kept" "$TMP/log2.txt"
if grep -q "started" "$TMP/log2.txt"; then echo "the second run restarted a sample"; exit 1; fi
# A bad overlay file: exit 2, the file and the columns named, nothing changed.
printf 'source,pressure,V_P\nx,1e5,300\n' > "$TMP/lab.csv"
before=$(md5sum "$TMP/out/table.csv")
set +e
"$PW" study "$TMP/tiny.toml" --output "$TMP/out" > "$TMP/log3.txt" 2>&1
rc=$?
set -e
[ $rc -eq 2 ] || { echo "bad overlay: exit $rc, expected 2"; cat "$TMP/log3.txt"; exit 1; }
grep -q "lab.csv: expected the columns source,sample,pressure,V_P,V_S" "$TMP/log3.txt"
[ "$before" = "$(md5sum "$TMP/out/table.csv")" ]
# One slot: the preparations first (C's once its A is ready), then the paths
# (plan.hpp, stage_tier), whatever the plan's sample order (A, C, D).
sed -e 's/^parallel = 2/parallel = 1/' -e 's/^pressures = .*/pressures = [1e4]/' -e '/^lab_data/d' \
  "$TMP/tiny.toml" > "$TMP/one.toml"
"$PW" study "$TMP/one.toml" --output "$TMP/one" --no-report > "$TMP/log4.txt"
grep -o "[ACD] s1: [a-z ]* started" "$TMP/log4.txt" > "$TMP/order.txt"
printf '%s\n' "A s1: preparation started" "C s1: preparation started" "D s1: preparation started" \
  "C s1: compression path started" "D s1: compression path started" | diff - "$TMP/order.txt" \
  || { echo "one slot: the stages did not start in tier order"; exit 1; }
# --no-report: the tables, exit 0, no report or figures (and the script that makes them later).
grep -q "(no report: --no-report)" "$TMP/log4.txt"
[ -s "$TMP/one/table.csv" ] || { echo "--no-report: no table.csv"; exit 1; }
[ -s "$TMP/one/study_report.py" ] || { echo "--no-report: no study_report.py"; exit 1; }
if [ -e "$TMP/one/report.md" ] || [ -e "$TMP/one/figures" ]; then echo "--no-report made a report"; exit 1; fi
echo "study: all checks passed"
