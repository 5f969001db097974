#!/usr/bin/env python3
"""Wet against dry: two studies of the same procedures, seeds and pressures,
one with a liquid (examples/wet.toml) and its dry twin
(examples/wet_dry_twin.toml), compared step by step (docs/capillary.md).

    /usr/bin/python3 scripts/wet_dry.py WET_DIR DRY_DIR --output OUT

Writes OUT/wet_dry.md (a table per procedure: Phi, z*, V_P, V_S wet and dry
and their ratios, the bridges per grain, the capillary pressure over the
pressure) and OUT/wet_dry.png (Phi, z*, V_P and V_S against the pressure,
wet and dry, with the capillary pressure's share). Reads each study's
table.csv; only steps in equilibrium in both are compared.
"""
import argparse
import csv
import math
import os
import sys


def read_table(directory):
    path = os.path.join(directory, "table.csv")
    if not os.path.exists(path):
        sys.exit(f"wet_dry.py: {path} does not exist (run the study first)")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for column in ("procedure", "seed", "index", "target_pressure", "phi", "z_star", "V_P", "V_S"):
        if rows and column not in rows[0]:
            sys.exit(f"wet_dry.py: {path} has no column '{column}'")
    return rows


def number(row, key):
    value = row.get(key, "")
    return float(value) if value not in ("", None) else math.nan


def pairs(wet, dry):
    """(procedure, pressure, wet row, dry row) for the steps in equilibrium in both."""
    dry_at = {(r["procedure"], r["seed"], r["index"], r.get("branch", "")): r for r in dry}
    out = []
    for w in wet:
        d = dry_at.get((w["procedure"], w["seed"], w["index"], w.get("branch", "")))
        if d is None or w.get("equilibrium") != "true" or d.get("equilibrium") != "true":
            continue
        out.append((w["procedure"], number(w, "target_pressure"), w, d))
    return out


def grains_of(directory, procedure, seed):
    """The grain count of a sample, from its summary.json (for bridges per grain)."""
    import json

    path = os.path.join(directory, procedure, f"s{seed}", "prepare", "summary.json")
    try:
        with open(path) as f:
            return int(json.load(f)["grains"])
    except (OSError, KeyError, ValueError):
        return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("wet")
    parser.add_argument("dry")
    parser.add_argument("--output", required=True)
    args = parser.parse_args()
    wet, dry = read_table(args.wet), read_table(args.dry)
    rows = pairs(wet, dry)
    if not rows:
        sys.exit("wet_dry.py: no step is in equilibrium in both studies")
    os.makedirs(args.output, exist_ok=True)
    lines = ["# Wet against dry", "",
             f"Wet: `{args.wet}`, dry: `{args.dry}` (scripts/wet_dry.py). Ratios wet / dry; "
             "N_b / N: bridges per grain, those between separated grains in brackets (a grain touches twice that many bridges); P_cap / P: the bridges' share of the "
             "mean stress (negative: tension).", ""]
    by_procedure = {}
    for procedure, pressure, w, d in rows:
        by_procedure.setdefault(procedure, []).append((pressure, w, d))
    for procedure, items in sorted(by_procedure.items()):
        seed = items[0][1]["seed"]
        n = grains_of(args.wet, procedure, seed)
        lines += [f"## {procedure} (seed {seed}, {n} grains)", "",
                  "| P [Pa] | Phi wet / dry | z* wet / dry | V_P wet / dry [m/s] (ratio) | "
                  "V_S wet / dry [m/s] (ratio) | N_b / N | P_cap / P |",
                  "|---|---|---|---|---|---|---|"]
        def speed(w, d, key):
            # A state whose stiffness matrix gave no moduli says so (its status).
            for row, what in ((w, "wet"), (d, "dry")):
                if row.get("moduli_status") in ("skipped", "singular", "ill-conditioned", "no-network"):
                    return f"{what}: {row.get('moduli_status')}"
            return f"{number(w, key):.1f} / {number(d, key):.1f} ({number(w, key) / number(d, key):.3f})"

        for pressure, w, d in sorted(items, key=lambda t: t[0]):
            nb = number(w, "bridges") / n if n else math.nan
            sep = number(w, "separated_bridges") / n if n else math.nan
            cap = number(w, "capillary_pressure") / number(w, "pressure")
            lines.append(
                f"| {pressure:.3g} | {number(w, 'phi'):.4f} / {number(d, 'phi'):.4f} | "
                f"{number(w, 'z_star'):.3f} / {number(d, 'z_star'):.3f} | "
                f"{speed(w, d, 'V_P')} | {speed(w, d, 'V_S')} | "
                f"{nb:.2f} ({sep:.2f}) | {cap:.4f} |")
        lines.append("")
    with open(os.path.join(args.output, "wet_dry.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("wet_dry.py: no matplotlib, table only", file=sys.stderr)
        return
    fig, axes = plt.subplots(2, 2, figsize=(10, 8))
    panels = [("phi", "Phi"), ("z_star", "z*"), ("V_P", "V_P [m/s]"), ("V_S", "V_S [m/s]")]
    for ax, (key, label) in zip(axes.flat, panels):
        for k, (procedure, items) in enumerate(sorted(by_procedure.items())):
            items = sorted(items, key=lambda t: t[0])
            p = [t[0] for t in items]
            def value(row):
                v = number(row, key)
                return v if v > 0 else math.nan  # no moduli: a gap in the curve
            ax.plot(p, [value(t[1]) for t in items], "o-", color=f"C{k}", label=f"{procedure} wet")
            ax.plot(p, [value(t[2]) for t in items], "s--", color=f"C{k}", mfc="none", label=f"{procedure} dry")
        ax.set_xscale("log")
        if key.startswith("V_"):
            ax.set_yscale("log")
        ax.set_xlabel("P [Pa]")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Wet (0.5 % liquid) against dry packings")
    fig.tight_layout()
    fig.savefig(os.path.join(args.output, "wet_dry.png"), dpi=120)


if __name__ == "__main__":
    main()
