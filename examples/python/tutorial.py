"""packwave from Python: prepare A and C at 500 grains, compress them, plot V_P against P.

Run from the repository after the build (about a minute on one core):

    PYTHONPATH=build/python /usr/bin/python3 examples/python/tutorial.py --output tutorial_out

Procedure A (frictionless assembly, dense and well coordinated) and C (A
dilated, mixed and recompressed with friction: as dense, fewer contacts) give
the paper's central contrast: at the same density C is softer, its sound
speeds lower and steeper in pressure (docs/physics.md, sections 5-8).
"""

import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import packwave  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", default="tutorial_out", help="directory for the figure and the tables")
    parser.add_argument("--grains", type=int, default=500)
    args = parser.parse_args()
    os.makedirs(args.output, exist_ok=True)

    pressures = [1e4, 1e5, 1e6, 1e7]  # Pa
    fig, ax = plt.subplots(figsize=(5, 4))
    for protocol, marker in (("A", "o"), ("C", "s")):
        state, summary = packwave.prepare(protocol=protocol, grains=args.grains, seed=1)
        print(f"{protocol}: Phi {summary['phi']:.4f}  z* {summary['z_star']:.3f}  "
              f"{summary['steps']} steps in {summary['wall_seconds']:.1f} s")
        table = packwave.compress(state, pressures=pressures)
        for p, v in zip(table["pressure"], table["V_P"]):
            print(f"   P {p:10.4g} Pa   V_P {v:7.1f} m/s")
        ax.loglog(table["pressure"], table["V_P"], marker=marker, label=f"procedure {protocol}")
        state.save(os.path.join(args.output, f"{protocol}_1e7Pa.pwstate"))
        with open(os.path.join(args.output, f"{protocol}_path.csv"), "w") as f:
            names = [k for k in table.keys() if table[k].dtype.kind == "f"]
            f.write(",".join(names) + "\n")
            for row in zip(*(table[k] for k in names)):
                f.write(",".join(f"{x:.9g}" for x in row) + "\n")
    ax.set_xlabel("pressure P [Pa]")
    ax.set_ylabel("V_P [m/s]")
    ax.set_title(f"{args.grains} glass beads, stiffness-matrix V_P")
    ax.legend()
    fig.tight_layout()
    out = os.path.join(args.output, "vp.png")
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
