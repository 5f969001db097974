#!/usr/bin/env python3
"""Wet against dry: two studies of the same procedures, seeds and pressures,
one with a liquid (examples/wet.toml) and its dry twin
(examples/wet_dry_twin.toml), compared step by step (docs/capillary.md).

    /usr/bin/python3 scripts/wet_dry.py WET_DIR DRY_DIR [WET_DIR DRY_DIR ...] --output OUT

Several pairs (studies of different procedures, e.g. one per procedure at
4000 grains) are compared together, each wet study with the dry one after it.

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
    parser.add_argument("studies", nargs="+", metavar="WET_DIR DRY_DIR")
    parser.add_argument("--output", required=True)
    args = parser.parse_args()
    if len(args.studies) % 2 != 0:
        sys.exit("wet_dry.py: the studies come in pairs: WET_DIR DRY_DIR [WET_DIR DRY_DIR ...]")
    wet_dirs, dry_dirs = args.studies[0::2], args.studies[1::2]
    wet, dry = [], []
    wet_dir_of = {}  # procedure -> the wet study that holds it (for its grains)
    for wet_dir, dry_dir in zip(wet_dirs, dry_dirs):
        rows_wet = read_table(wet_dir)
        for r in rows_wet:
            wet_dir_of.setdefault(r["procedure"], wet_dir)
        wet += rows_wet
        dry += read_table(dry_dir)
    rows = pairs(wet, dry)
    if not rows:
        sys.exit("wet_dry.py: no step is in equilibrium in both studies")
    os.makedirs(args.output, exist_ok=True)
    lines = ["# Wet against dry", "",
             f"Wet: {', '.join(f'`{d}`' for d in wet_dirs)}, dry: {', '.join(f'`{d}`' for d in dry_dirs)} "
             "(scripts/wet_dry.py). Means over the seeds in "
             "equilibrium in both studies, +- their standard deviation (one seed: none); speeds' ratios "
             "wet / dry of each seed, over the seeds whose two states have moduli. N_b / N: bridges per grain, "
             "those between separated grains in brackets (a grain touches twice that many bridges); "
             "P_cap / P: the bridges' share of the mean stress (negative: tension).", ""]
    by_procedure = {}
    for procedure, pressure, w, d in rows:
        by_procedure.setdefault(procedure, {}).setdefault(pressure, []).append((w, d))

    def stats(values):
        values = [v for v in values if not math.isnan(v)]
        if not values:
            return math.nan, math.nan, 0
        m = sum(values) / len(values)
        sd = math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else math.nan
        return m, sd, len(values)

    def show(values, digits):
        m, sd, k = stats(values)
        if k == 0:
            return "-"
        return f"{m:.{digits}f}" + (f" +- {sd:.{digits}f}" if k > 1 else "")

    def has_moduli(row):
        return row.get("moduli_status") not in ("skipped", "singular", "ill-conditioned", "no-network", None)

    summary = {}
    for procedure, at in sorted(by_procedure.items()):
        seeds = sorted({w["seed"] for items in at.values() for w, _ in items})
        n = grains_of(wet_dir_of[procedure], procedure, seeds[0])
        lines += [f"## {procedure} (seeds {', '.join(seeds)}, {n} grains)", "",
                  "| P [Pa] | Phi wet | Phi dry | z* wet | z* dry | V_P wet / dry | V_S wet / dry | "
                  "N_b / N | P_cap / P |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for pressure in sorted(at):
            items = at[pressure]
            both = [(w, d) for w, d in items if has_moduli(w) and has_moduli(d)]
            vp = [number(w, "V_P") / number(d, "V_P") for w, d in both]
            vs = [number(w, "V_S") / number(d, "V_S") for w, d in both]
            nb = [number(w, "bridges") / n for w, _ in items] if n else [math.nan]
            sep = [number(w, "separated_bridges") / n for w, _ in items] if n else [math.nan]
            cap = [number(w, "capillary_pressure") / number(w, "pressure") for w, _ in items]
            missing = len(items) - len(both)
            note = f" ({missing} without moduli)" if missing else ""
            lines.append(
                f"| {pressure:.3g} | {show([number(w, 'phi') for w, _ in items], 4)} | "
                f"{show([number(d, 'phi') for _, d in items], 4)} | "
                f"{show([number(w, 'z_star') for w, _ in items], 3)} | "
                f"{show([number(d, 'z_star') for _, d in items], 3)} | {show(vp, 3)}{note} | {show(vs, 3)} | "
                f"{show(nb, 2)} ({show(sep, 2)}) | {show(cap, 4)} |")
            summary.setdefault(procedure, []).append((pressure, items, both))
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
        for k, (procedure, steps) in enumerate(sorted(summary.items())):
            p = [t[0] for t in steps]
            for side, style, fill in ((0, "o-", None), (1, "s--", "none")):
                def value(row):
                    v = number(row, key)
                    return v if v > 0 and (not key.startswith("V_") or has_moduli(row)) else math.nan
                ms = [stats([value(pair[side]) for pair in t[1]]) for t in steps]
                ax.errorbar(p, [m[0] for m in ms], yerr=[0.0 if math.isnan(m[1]) else m[1] for m in ms],
                            fmt=style, color=f"C{k}", mfc=fill, capsize=2,
                            label=f"{procedure} {'wet' if side == 0 else 'dry'}")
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
