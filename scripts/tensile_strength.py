#!/usr/bin/env python3
"""The tensile strength of a wet packing (docs/capillary.md): the packing held
at isotropic tensions of increasing magnitude, each for a fixed number of
steps from the last state that held, until one does not hold; the strength
lies between the last tension held and the first that was not. Compared with
Rumpf's estimate sigma_t = Phi z_b F / (pi d^2) from the packing's own Phi,
bridge coordination z_b = 2 N_bridges / N and mean bridge force F.

    PYTHONPATH=build/python /usr/bin/python3 scripts/tensile_strength.py STATE \
        --step 25 --steps 200000 --output OUT

A tension "holds" when, after the steps, the mean stress is within 5 % of
the target and Phi has changed by less than 0.002 over the last half of the
run: a packing past its strength keeps expanding (its bridges break as the
grains part), one below it comes to rest at the target. Writes
OUT/tension.csv (one row per tension: target, pressure reached, Phi, z,
bridges, held) and OUT/tension.png.
"""
import argparse
import csv
import math
import os
import sys

import packwave


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("state")
    parser.add_argument("--step", type=float, default=25.0, help="tension increment [Pa]")
    parser.add_argument("--start", type=float, default=0.0,
                        help="tension [Pa] the state already holds: the first one tried is start + step")
    parser.add_argument("--steps", type=int, default=200000, help="time steps at each tension")
    parser.add_argument("--max-levels", type=int, default=60)
    parser.add_argument("--diameter", type=float, default=0.35e-3, help="the grains' diameter [m]")
    parser.add_argument("--output", required=True)
    args = parser.parse_args()
    state = packwave.load(args.state)
    info = state.info()
    if "capillary" not in info:
        sys.exit(f"tensile_strength.py: {args.state} is dry (no [capillary] liquid): it has no strength")
    os.makedirs(args.output, exist_ok=True)
    n = info["grains"]
    rows = []
    last_held = None
    for level in range(1, args.max_levels + 1):
        target = -(args.start + args.step * level)
        trial = packwave.load(args.state) if last_held is None else packwave.load(last_held)
        half = args.steps // 2
        packwave.run(trial, half, pressure=target)
        phi_half = trial.info()["phi"]
        report = packwave.run(trial, args.steps - half, pressure=target)
        now = trial.info()
        cap = now["capillary"]
        held = abs(report["pressure"] - target) < 0.05 * abs(target) and abs(now["phi"] - phi_half) < 0.002
        z_b = 2.0 * cap["bridges"] / n
        estimate = now["phi"] * z_b * cap["mean_bridge_force"] / (math.pi * args.diameter**2)
        rows.append({"target": target, "pressure": report["pressure"], "phi": now["phi"], "z": now["z"],
                     "bridges": cap["bridges"], "separated_bridges": cap["separated_bridges"],
                     "mean_bridge_force": cap["mean_bridge_force"], "rumpf": estimate, "held": held})
        print(f"tension {-target:7.1f} Pa: reached {-report['pressure']:8.2f} Pa, Phi {now['phi']:.4f}, "
              f"z {now['z']:.3f}, bridges {cap['bridges']} ({cap['separated_bridges']} apart), "
              f"Rumpf {estimate:.1f} Pa: {'held' if held else 'NOT held'}", flush=True)
        if not held:
            break
        last_held = os.path.join(args.output, f"held_{-target:.0f}.pwstate")
        trial.save(last_held)
    with open(os.path.join(args.output, "tension.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    held = [r for r in rows if r["held"]]
    first_rumpf = rows[0]["rumpf"]
    if held and not rows[-1]["held"]:
        print(f"strength between {-held[-1]['target']:.1f} and {-rows[-1]['target']:.1f} Pa; "
              f"Rumpf's estimate of the initial state {first_rumpf:.1f} Pa")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, ax = plt.subplots(figsize=(6, 4))
    t = [-r["target"] for r in rows]
    ax.plot(t, [-r["pressure"] for r in rows], "o-", label="tension reached")
    ax.plot(t, t, ":", color="0.5", label="target")
    ax.plot(t, [r["rumpf"] for r in rows], "s--", label="Rumpf: Phi z_b F / (pi d^2)")
    for r in rows:
        if not r["held"]:
            ax.axvline(-r["target"], color="C3", alpha=0.4)
    ax.set_xlabel("target tension [Pa]")
    ax.set_ylabel("[Pa]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(args.output, "tension.png"), dpi=120)


if __name__ == "__main__":
    main()
