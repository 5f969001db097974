"""scripts/fit_cost_model.py recovers a known cost law from study outputs.

A synthetic study directory whose samples took exactly scale (N/4000)^exponent
steps of the rate gives back that scale and exponent; the terms it does not
measure stay as the table has them. Independent of the engine: the numbers are
made here."""

import csv
import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "fit_cost_model.py")
TABLE = os.path.join(ROOT, "src", "study", "cost_model.csv")


def make_study(d, rate, law, grains, path_steps=1200.0, liquid=0.0, path_seconds=0.1):
    d.mkdir()
    (d / "cost.json").write_text(json.dumps({"rate": rate, "end_game": "minimise"}))
    if liquid > 0.0:
        (d / "study.toml").write_text(f"[capillary]\nliquid_content = {liquid}\n")
    scale, exponent = law
    for seed, n in enumerate(grains, start=1):
        sample = d / "D" / f"s{seed}"
        (sample / "prepare").mkdir(parents=True)
        steps = scale * (n / 4000.0) ** exponent
        summary = {"grains": n, "equilibrium": True, "wall_seconds": steps * n / rate}
        (sample / "prepare" / "summary.json").write_text(json.dumps(summary))
        (sample / "path").mkdir()
        with open(sample / "path" / "path.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["index", "equilibrium", "steps", "wall_seconds", "moduli_seconds"])
            w.writerow([0, "true", path_steps, path_seconds, "0.5"])
            w.writerow([1, "true", path_steps, path_seconds, "0.5"])


def terms(path):
    with open(path) as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    return {(r[0], r[1]): (float(r[2]), float(r[3])) for r in rows[1:]}


def test_the_fit_recovers_the_law_and_keeps_the_rest(tmp_path):
    make_study(tmp_path / "s", rate=2e7, law=(2.0e5, 0.3), grains=[500, 1000, 4000])
    out = tmp_path / "model.csv"
    subprocess.run([sys.executable, SCRIPT, str(tmp_path / "s"), "--output", str(out)], check=True,
                   capture_output=True)
    before, after = terms(TABLE), terms(out)
    scale, exponent = after[("preparation_steps", "D")]
    # printed to 3 significant figures
    assert scale == pytest.approx(2.0e5, rel=5e-3) and exponent == pytest.approx(0.3, rel=5e-3)
    assert after[("path_steps", "all")][0] == pytest.approx(1200.0 / 1.0, rel=5e-3)
    # moduli: 0.5 s at 2e7 particle-steps/s is 1.0 s at 1e7, at every N: exponent 0
    assert after[("moduli_seconds", "all")] == pytest.approx((1.0, 0.0), abs=5e-3)
    for key in before:
        if key[0] in ("pulse_steps", "pulse_rate") or key[1] in ("A", "A_minimised", "B", "C"):
            assert after[key] == before[key], key


def test_a_wet_study_fits_terms_of_its_own(tmp_path):
    # A wet study ([capillary] liquid_content > 0 in its study.toml) gives D_wet
    # (added to the table after D) and the wet path's wall time in steps of the
    # rate (0.1 s at 2e7 particle-steps/s of 1000 grains: 2000 steps); the dry
    # terms and the moduli stay as they are.
    make_study(tmp_path / "w", rate=2e7, law=(6.0e5, 0.2), grains=[1000, 4000], liquid=0.005)
    dry_table = tmp_path / "dry.csv"  # the table without its wet rows
    with open(TABLE) as f:
        dry_table.write_text("".join(line for line in f if "_wet," not in line and ",wet," not in line))
    out = tmp_path / "model.csv"
    subprocess.run([sys.executable, SCRIPT, str(tmp_path / "w"), "--table", str(dry_table), "--output", str(out)],
                   check=True, capture_output=True)
    before, after = terms(dry_table), terms(out)
    assert ("preparation_steps", "D_wet") not in before
    assert after[("preparation_steps", "D_wet")] == pytest.approx((6.0e5, 0.2), rel=5e-3)
    wet_path = after[("path_steps", "wet")]
    # 0.1 s per point at every N: 0.1 x 2e7 / N steps, exponent -1
    assert wet_path[0] == pytest.approx(0.1 * 2e7 / 4000, rel=5e-3) and wet_path[1] == pytest.approx(-1.0, abs=5e-3)
    for key in before:
        if not key[1].endswith("_wet") and key[1] != "wet":
            assert after[key] == before[key], key
    with open(out) as f:
        keys = [line.split(",")[1] for line in f if line.startswith("preparation_steps")]
    assert keys.index("D_wet") == keys.index("D") + 1


def test_a_directory_without_cost_json_is_refused(tmp_path):
    r = subprocess.run([sys.executable, SCRIPT, str(tmp_path), "--output", str(tmp_path / "m.csv")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "cost.json" in r.stderr
    assert not (tmp_path / "m.csv").exists()
