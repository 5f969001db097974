#!/usr/bin/python3
"""Figures of a packwave pulse directory.

Run by `packwave pulse` (which writes this script into the output directory);
it can be run again by hand: /usr/bin/python3 DIR/pulse_figures.py DIR

Reads DIR/signals.csv and DIR/pulse.json; writes DIR/figures/seismogram.png|svg
(the traces against time, stacked by distance, each scaled by the largest
trace, with the lines t = t0 + x / V of the three pickers) and
DIR/figures/dispersion.png|svg (the phase velocity against frequency, with the
stiffness-matrix speed and the band gap of the copies). A pulse between
pistons ("sample": "pistons", with DIR/pistons.csv) draws the piston's
velocity at 0 and the floor's stress at the height H, each scaled by its own
peak, the first break piston to piston, and the sample's affine speed as the
reference. Uses matplotlib (Debian python3-matplotlib).
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(directory):
    with open(os.path.join(directory, "pulse.json")) as f:
        pulse = json.load(f)
    with open(os.path.join(directory, "signals.csv"), newline="") as f:
        rows = list(csv.reader(f))
    distances = [float(x) for x in rows[0][1:]]
    time = [float(r[0]) for r in rows[1:]]
    traces = [[float(r[k + 1]) for r in rows[1:]] for k in range(len(distances))]
    figures = os.path.join(directory, "figures")
    os.makedirs(figures, exist_ok=True)
    d = pulse["diameter"]
    pistons = pulse.get("sample") == "pistons"
    if pistons:
        title = "{} wave piston to floor, {} grains, H {:.1f} d, wavelength {:.1f} d, {:.4g} kHz".format(
            pulse["wave"], pulse["grains"], pulse["height_over_diameter"], pulse["wavelength_over_diameter"],
            pulse["frequency"] / 1e3)
        reference, reference_label = pulse["velocity_affine"], "affine estimate"
    else:
        title = "{} wave along {}, {} grains ({} copies), wavelength {:g} d, {:.4g} kHz".format(
            pulse["wave"], pulse["axis"], pulse["grains"], pulse["copies"], pulse["wavelength_over_diameter"],
            pulse["frequency"] / 1e3)
        reference, reference_label = pulse["velocity_stiffness"], "stiffness matrix"

    # Seismogram: trace k drawn at its distance (in diameters), scaled so that
    # the largest trace spans 0.8 of the receiver spacing.
    fig, ax = plt.subplots(figsize=(7.5, 6))
    peak = max(max(abs(v) for v in tr) for tr in traces) or 1.0
    spacing = (distances[-1] - distances[0]) / max(1, len(distances) - 1) / d
    scale = 0.8 * spacing / peak
    t_ms = [t * 1e3 for t in time]
    for x, tr in zip(distances, traces):
        # Between pistons the contacts' damping shrinks the pulse with depth: each trace on its own peak.
        own = 0.8 * spacing / (max(abs(v) for v in tr) or 1.0) if pistons else scale
        ax.plot(t_ms, [x / d + own * v for v in tr], color="k", lw=0.8)
    styles = [("velocity_first_arrival", "first_arrival", "tab:blue", "first arrival"),
              ("velocity_peak", "envelope_peak", "tab:red", "envelope peak"),
              ("velocity_xcorr", "cross_correlation", "tab:green", "cross-correlation")]
    x_line = [distances[0], distances[-1]]
    for key, fit, color, label in styles:
        v = pulse.get(key)
        if not v:
            continue
        t0 = pulse["arrivals"][fit]["intercept"]
        if fit == "cross_correlation":
            # the lags are relative to the first receiver: place the line on its envelope peak
            times = pulse["arrivals"]["envelope_peak"]["times"]
            t0 = (times[0] if times[0] is not None else 0.0) - distances[0] / v
        ax.plot([(t0 + x / v) * 1e3 for x in x_line], [x / d for x in x_line], color=color, lw=1.2,
                ls="--", label="{}: {:.1f} m/s".format(label, v))
    if pistons:
        with open(os.path.join(directory, "pistons.csv"), newline="") as f:
            ends = list(csv.reader(f))[1:]
        height = pulse["height"] / d
        for k, (x, color, label) in enumerate(((0.0, "tab:purple", "piston's velocity"),
                                               (height, "tab:orange", "floor's stress"))):
            tr = [float(r[k + 1]) for r in ends]
            top = max(abs(v) for v in tr) or 1.0
            ax.plot([float(r[0]) * 1e3 for r in ends], [x + 0.8 * spacing * v / top for v in tr], color=color,
                    lw=1.0, label=label)
        fb = pulse["piston_to_piston"]["first_break"]
        if fb["velocity"]:
            ax.plot([fb["source"] * 1e3, fb["detector"] * 1e3], [0.0, height], color="tab:cyan", lw=1.2,
                    label="first break piston to piston: {:.1f} m/s".format(fb["velocity"]))
    vs = reference
    ax.plot([], [], " ", label="{}: {:.1f} m/s".format(reference_label, vs))
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("depth under the piston (grain diameters)" if pistons else "distance from the source (grain diameters)")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(figures, "seismogram." + ext), dpi=130)
    plt.close(fig)

    # Dispersion: phase velocity against frequency.
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    disp = pulse["dispersion"]
    if disp:
        ax.plot([p["frequency"] / 1e3 for p in disp], [p["phase_velocity"] for p in disp], "o-", ms=3,
                label="phase velocity (receivers' phases)")
    ax.axhline(vs, color="k", ls=":", label="{} {:.1f} m/s".format(reference_label, vs))
    gap = pulse.get("band_gap")
    if gap:
        ax.axvline(gap["frequency"] / 1e3, color="tab:red", ls="--",
                   label="first band gap of the copies (wavelength {:.1f} d)".format(
                       gap["wavelength_over_diameter"]))
    band = pulse["band"]
    ax.axvspan(band["low"] / 1e3, band["high"] / 1e3, color="0.9", zorder=0, label="band of the pulse")
    ax.set_xlabel("frequency (kHz)")
    ax.set_ylabel("phase velocity (m/s)")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(figures, "dispersion." + ext), dpi=130)
    plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
