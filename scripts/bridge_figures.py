#!/usr/bin/env python3
"""The force of one liquid bridge between two beads against their gap, on
approach and on retraction (docs/capillary.md): nothing before contact,
the bridge's pull from contact to Lian et al.'s rupture distance, then
nothing: the hysteresis loop of a pendular bridge, for Willett et al.'s
closed form and fit at three volumes (packwave.bridge_force, the law the
engine uses: tests/unit/test_capillary.cpp checks the engine against it).

    PYTHONPATH=build/python /usr/bin/python3 scripts/bridge_figures.py --output OUT

Writes OUT/bridge_hysteresis.png and prints the force at contact and the
rupture distance of each curve.
"""
import argparse
import math
import os

import numpy as np

import packwave

R = 0.175e-3   # the paper's beads [m]
GAMMA = 0.032  # the configuration's default surface tension [N/m]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--output", required=True)
    parser.add_argument("--contact-angle", type=float, default=0.0, help="degrees")
    args = parser.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    theta = args.contact_angle
    os.makedirs(args.output, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    scale = 2 * math.pi * R * GAMMA
    # 4.2e-2: the engine's largest bridge at w = 0.005 (two grains' liquid, 2 w 4/3 pi).
    for k, v_star in enumerate((1e-3, 1e-2, 4.2e-2)):
        volume = v_star * R**3
        rupture = (1 + math.radians(theta) / 2) * volume ** (1 / 3)
        gap = np.linspace(-0.05 * rupture, 1.3 * rupture, 800)
        for law, style in (("willett", "-"), ("willett-fit", "--")):
            f = packwave.bridge_force(gap, R, R, volume, GAMMA, theta, law=law)
            # Retraction: the bridge formed at contact pulls until rupture.
            ax.plot(gap / R, f / scale, style, color=f"C{k}", label=f"V/R^3 = {v_star:g}, {law}")
            print(f"V/R^3 {v_star:g} {law}: F(0) = {f[gap <= 0][-1]:.4g} N "
                  f"({f[gap <= 0][-1] / scale:.3f} of 2 pi R gamma), rupture at s = {rupture / R:.4f} R")
        # Approach: no bridge before contact.
        ax.plot(gap[gap > 0] / R, np.zeros(np.count_nonzero(gap > 0)), ":", color="0.5")
        ax.annotate("", xy=(rupture / R, 0.0), xytext=(rupture / R, 0.25), color=f"C{k}",
                    arrowprops=dict(arrowstyle="->", color=f"C{k}"))
    ax.set_xlabel("full gap s / R")
    ax.set_ylabel("F / (2 pi R gamma)")
    ax.set_title(f"One bridge between two beads (theta = {theta:g} deg)\nsolid, dashed: retraction from contact; dotted: approach (no bridge, no force)", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(args.output, "bridge_hysteresis.png"), dpi=120)


if __name__ == "__main__":
    main()
