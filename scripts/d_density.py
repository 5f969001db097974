#!/usr/bin/env python3
"""What sets the density of procedure D (issue 37, item 1; docs/results.md,
"What sets D's density"): `packwave prepare --protocol D` for each candidate
change of the assembly, at each size and seed, one thread each, and the
solid fraction Phi and reduced coordination z* against each candidate.

    /usr/bin/python3 scripts/d_density.py --packwave build/packwave \
        --grains 1000 --seeds 1,2,3 --output OUT [--candidates base,zeta0.05,...]
    /usr/bin/python3 scripts/d_density.py --output OUT --figure-only   (OUT's runs, or OUT/d_density.csv alone)

Writes OUT/out_N/CANDIDATE_sSEED/ (the preparation's summary.json and
state), OUT/d_density.csv (one row per preparation: candidate, grains, seed,
phi, z_star, x0, sliding_fraction, fabric_anisotropy: <n_z n_z> less the mean
of the other two, steps, wall_seconds, equilibrium) and OUT/d_density.png
(Phi, z* and the fraction of contacts at the Coulomb bound per candidate,
the published pair as lines). A preparation
already made is not made again, so an interrupted scan resumes.
"""
import argparse
import csv
import json
import os
import subprocess
import sys

# Each candidate: the configuration it changes (TOML), and extra options of
# `packwave prepare`. "base" is D as the configuration's defaults make it.
CANDIDATES = {
    "base": ("", []),
    "I1e-2": ("[cell]\nmax_inertia_number = 0.01\n", []),
    "I1e-4": ("[cell]\nmax_inertia_number = 0.0001\n", []),
    "I1e-5": ("[cell]\nmax_inertia_number = 0.00001\n[preparation]\nmax_steps = 30000000\n", []),
    "phi0.30": ("[preparation]\ninitial_solid_fraction = 0.30\n", []),
    "phi0.52": ("[preparation]\ninitial_solid_fraction = 0.52\n", []),
    "phi0.55": ("[preparation]\ninitial_solid_fraction = 0.55\n", []),
    "zeta0.3": ("[contact]\ndamping_ratio = 0.3\n", []),
    "zeta0.05": ("[contact]\ndamping_ratio = 0.05\n", []),
    "nodamp": ("[integration]\nglobal_damping = 0.0\nfree_grain_damping = 0.0\n", []),
    "cellmass0.1": ("[cell]\nmass_factor = 0.1\n", []),
    "cellmass10": ("[cell]\nmass_factor = 10.0\n", []),
    "celldamp0.1": ("[cell]\ndamping_ratio = 0.1\n", []),
    "devdamp1": ("[cell]\nassembly_deviatoric_damping_ratio = 1.0\n", []),
    "aspect112": ("", ["--aspect", "1,1,2"]),
    "aspect114": ("", ["--aspect", "1,1,4"]),
    # The tangential law without its rescaling on unloading (a diagnostic,
    # contact/hertz_mindlin.hpp, step 2), during the whole preparation.
    "kept": ("[contact]\ntangential_unloading = \"kept\"\n", []),
}
PUBLISHED = {"phi": 0.593, "z_star": 4.5}  # Agnolin & Roux, Phys. Rev. E 76, 061302 (2007), abstract
FIELDS = ["candidate", "grains", "seed", "phi", "z_star", "x0", "sliding_fraction", "fabric_anisotropy", "steps",
          "wall_seconds", "equilibrium"]


def prepare(packwave, out, cand, grains, seed):
    d = os.path.join(out, f"out_{grains}", f"{cand}_s{seed}")
    summary = os.path.join(d, "summary.json")
    if not os.path.exists(summary):
        os.makedirs(d, exist_ok=True)
        toml, extra = CANDIDATES[cand]
        cfg = os.path.join(d, "cfg.toml")
        with open(cfg, "w") as f:
            f.write(toml)
        cmd = [packwave, "prepare", "--protocol", "D", "--grains", str(grains), "--seed", str(seed),
               "--threads", "1", "--config", cfg, "--output", d] + extra
        print(" ".join(cmd), flush=True)
        with open(os.path.join(d, "log"), "w") as log:
            subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, check=False)
    return summary


def collect(out):
    rows = []
    for sub in sorted(os.listdir(out)):
        if not sub.startswith("out_"):
            continue
        for run in sorted(os.listdir(os.path.join(out, sub))):
            path = os.path.join(out, sub, run, "summary.json")
            if not os.path.exists(path):
                continue
            cand, seed = run.rsplit("_s", 1)
            with open(path) as f:
                j = json.load(f)
            f = j["fabric"]
            rows.append({"candidate": cand, "grains": j["grains"], "seed": int(seed), "phi": j["phi"],
                         "z_star": j["z_star"], "x0": j["x0"], "sliding_fraction": j["sliding_fraction"],
                         # <n_z n_z> against the mean of the other two: 0 when isotropic
                         "fabric_anisotropy": f[2][2] - 0.5 * (f[0][0] + f[1][1]), "steps": j["steps"],
                         "wall_seconds": j["wall_seconds"], "equilibrium": j["equilibrium"]})
    return rows


def figure(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    order = [c for c in CANDIDATES if any(r["candidate"] == c for r in rows)]
    sizes = sorted({r["grains"] for r in rows})
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for ax, key, label in ((axes[0], "phi", "Phi"), (axes[1], "z_star", "z*"),
                           (axes[2], "sliding_fraction", "sliding fraction")):
        for k, n in enumerate(sizes):
            xs, ys = [], []
            for i, c in enumerate(order):
                for r in rows:
                    if r["candidate"] == c and r["grains"] == n:
                        xs.append(i + (k - (len(sizes) - 1) / 2) * 0.25)
                        ys.append(r[key])
            ax.plot(xs, ys, "o", ms=4, label=f"N = {n}")
        if key in PUBLISHED:
            ax.axhline(PUBLISHED[key], color="k", ls="--", lw=1, label="Agnolin & Roux 2007")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper left")
    axes[2].set_xticks(range(len(order)))
    axes[2].set_xticklabels(order, rotation=35, ha="right", fontsize=8)
    axes[0].set_title("Procedure D (mu = 0.3, 10 kPa): one point per seed")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--packwave", default="build/packwave")
    p.add_argument("--grains", type=int, default=1000)
    p.add_argument("--seeds", default="1,2,3")
    p.add_argument("--candidates", default=",".join(CANDIDATES))
    p.add_argument("--output", required=True)
    p.add_argument("--figure-only", action="store_true")
    a = p.parse_args()
    if not a.figure_only:
        for cand in a.candidates.split(","):
            if cand not in CANDIDATES:
                sys.exit(f"d_density.py: --candidates: unknown '{cand}' (expects some of {', '.join(CANDIDATES)})")
            for seed in a.seeds.split(","):
                prepare(a.packwave, a.output, cand, a.grains, int(seed))
    rows = collect(a.output)
    csv_path = os.path.join(a.output, "d_density.csv")
    if a.figure_only and not rows and os.path.exists(csv_path):
        # The figure of a table kept without its runs (docs/results/d_density.csv).
        with open(csv_path) as f:
            kinds = {"candidate": str, "equilibrium": lambda v: v == "True", "grains": int, "seed": int,
                     "steps": int}
            rows = [{k: kinds.get(k, float)(v) for k, v in r.items()} for r in csv.DictReader(f)]
        figure(rows, os.path.join(a.output, "d_density.png"))
        return
    tmp = os.path.join(a.output, "d_density.csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, os.path.join(a.output, "d_density.csv"))
    if rows:
        figure(rows, os.path.join(a.output, "d_density.png"))


if __name__ == "__main__":
    main()
