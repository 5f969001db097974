#!/usr/bin/env python3
"""Strain probes against the stiffness matrix over seeds and pressures
(issue 37, item 2; docs/physics.md, "Strain probes against the matrix"):
for each procedure and seed, `packwave prepare` at 10 kPa, `packwave
compress` to each further pressure, then `packwave moduli --probe --json` on
every state, one thread each; the ratios probe / matrix of B, G and the six
diagonal entries of C, with the matrix's status and modes and the probes'
verdict (linear, elastic, irreversibility).

    /usr/bin/python3 scripts/probe_matrix.py --packwave build/packwave \
        --protocols C,D --grains 1000 --seeds 1,2,3,4,5 --pressures 1e6 --output OUT

Writes OUT/PROTOCOL_sSEED/ (the states and each moduli JSON) and
OUT/probe_matrix.csv (one row per state); a state or JSON already made is
not made again, so an interrupted run resumes. The ratios are those of the
smallest amplitude tried (`B_measured`, `G_measured`, `C_measured`), whatever
the verdict: a modulus of the state only where `linear` is true; the last
two columns are that amplitude's one-sided B (every axis stretched, every
axis compressed) over the matrix's.
"""
import argparse
import csv
import glob
import json
import os
import subprocess


def run(cmd, log):
    print(" ".join(cmd), flush=True)
    with open(log, "w") as f:
        return subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, check=False).returncode


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--packwave", default="build/packwave")
    p.add_argument("--protocols", default="C,D")
    p.add_argument("--grains", type=int, default=1000)
    p.add_argument("--seeds", default="1,2,3,4,5")
    p.add_argument("--pressures", default="1e6", help="pressures after the 10 kPa state, comma-separated [Pa]")
    p.add_argument("--output", required=True)
    a = p.parse_args()
    pw = a.packwave
    rows = []
    for proto in a.protocols.split(","):
        for seed in a.seeds.split(","):
            d = os.path.join(a.output, f"{proto}_s{seed}")
            state = os.path.join(d, "state.pwstate")
            if not os.path.exists(state):
                os.makedirs(d, exist_ok=True)
                run([pw, "prepare", "--protocol", proto, "--grains", str(a.grains), "--seed", seed,
                     "--threads", "1", "--output", d], os.path.join(d, "prepare.log"))
            states = [state]
            if a.pressures:
                path = os.path.join(d, "path")
                if not os.path.exists(os.path.join(path, "path.csv")):
                    run([pw, "compress", state, "--pressures", a.pressures, "--no-moduli", "--threads", "1",
                         "--output", path], os.path.join(d, "compress.log"))
                states += sorted(glob.glob(os.path.join(path, "state_*.pwstate")))
            for s in states:
                if not os.path.exists(s):
                    continue
                out = s[:-len(".pwstate")] + ".moduli.json"
                if not os.path.exists(out):
                    with open(out + ".tmp", "w") as f:
                        subprocess.run([pw, "moduli", s, "--probe", "--json", "--threads", "1"], stdout=f,
                                       check=False)
                    os.replace(out + ".tmp", out)
                with open(out) as f:
                    j = json.load(f)
                pr = j["probe"]
                row = {"protocol": proto, "seed": seed, "pressure": j.get("pressure", float("nan")),
                       "status": j["status"], "floppy_modes": j["floppy_modes"],
                       "unstable_modes": j.get("unstable_modes", 0), "linear": pr["linear"],
                       "elastic": pr["elastic"], "nonlinearity": pr["nonlinearity"],
                       "irreversibility": pr["irreversibility"], "strain": pr["strain"],
                       "B_ratio": pr["B_measured"] / j["B"], "G_ratio": pr["G_measured"] / j["G"]}
                for k in range(6):
                    row[f"C{k + 1}{k + 1}_ratio"] = pr["C_measured"][k][k] / j["C"][k][k]
                row["probe_steps"] = pr["steps"]
                # Each side alone (docs/physics.md, "The tangential rescaling and
                # the B excess"); absent from the moduli of builds before 9977fa3.
                for side in ("extension", "compression"):
                    row[f"B_{side}_ratio"] = pr.get(f"B_{side}", float("nan")) / j["B"]
                rows.append(row)
    if rows:
        tmp = os.path.join(a.output, "probe_matrix.csv.tmp")
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        os.replace(tmp, os.path.join(a.output, "probe_matrix.csv"))


if __name__ == "__main__":
    main()
