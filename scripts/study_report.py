#!/usr/bin/python3
"""Figures and report of a packwave study directory.

Run by `packwave study` (which writes this script into the study directory);
it can be run again by hand: /usr/bin/python3 DIR/study_report.py DIR

Reads DIR/table.csv, DIR/summary.csv, DIR/lab_data.csv, DIR/study.toml and
DIR/failures.csv; writes DIR/figures/*.png and *.svg, DIR/report.md and
DIR/report.html (figures inline). Uses matplotlib (Debian python3-matplotlib).
"""
import base64
import csv
import html
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

NAMES = {
    "A": "A (mu = 0, perfect lubrication)",
    "B": "B (mu0 = 0.02, imperfect lubrication)",
    "C": "C (dilated, mixed, mu = 0.3: vibrated dry)",
    "D": "D (direct compression, mu = 0.3)",
}
NAMES.update({
    "E1": "E1 (cylinder, layers and taps: dry)",
    "E2": "E2 (cylinder, poured with mu0 = 0.02: lubricated)",
})
MARKERS = {"A": "s", "B": "*", "C": "o", "D": "^", "E1": "P", "E2": "X"}
COLORS = {"A": "tab:blue", "B": "tab:orange", "C": "tab:green", "D": "tab:red", "E1": "tab:purple",
          "E2": "tab:brown"}


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return [r for r in csv.DictReader(line for line in f if not line.startswith("#"))]


def num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def series(summary, proc, key):
    """(pressure, mean, std) of the loading branch of one procedure."""
    rows = [r for r in summary if r["procedure"] == proc and r["branch"] == "loading"]
    rows.sort(key=lambda r: num(r["target_pressure"]))
    return ([num(r["target_pressure"]) for r in rows], [num(r.get(key + "_mean")) for r in rows],
            [num(r.get(key + "_std")) for r in rows])


def save(fig, outdir, name):
    os.makedirs(os.path.join(outdir, "figures"), exist_ok=True)
    # The layout fitted once, before the two formats: bbox_inches="tight" would
    # draw each figure twice per format (a third of the report's time,
    # docs/performance.md, "The tests' unity builds").
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(outdir, "figures", name + "." + ext), dpi=130)
    plt.close(fig)
    return "figures/" + name + ".png"


def fig_phi_z(summary, procs, outdir):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for p in procs:
        for ax, key, label in ((axes[0], "phi", "solid fraction $\\Phi$"),
                               (axes[1], "z_star", "coordination $z^*$ (rattlers removed)")):
            x, y, e = series(summary, p, key)
            ax.errorbar(x, y, yerr=e, marker=MARKERS[p], color=COLORS[p], capsize=3, label=NAMES[p])
            ax.set_ylabel(label)
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xlabel("pressure P [Pa]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("Solid fraction and coordination number along the isotropic compression")
    return save(fig, outdir, "phi_zstar")


def plot_procedures(ax, summary, procs, key):
    """One series per procedure, mean with the standard deviation as error bars."""
    for p in procs:
        x, y, e = series(summary, p, key)
        ax.errorbar(x, y, yerr=e, marker=MARKERS[p], color=COLORS[p], capsize=3, label=NAMES[p])


def log_axes(ax, label):
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("pressure P [Pa]")
    ax.set_ylabel(label)
    ax.grid(True, which="both", alpha=0.3)


def fig_velocities(summary, lab, procs, outdir):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, key, label in ((axes[0], "V_P", "$V_P$ [m/s]"), (axes[1], "V_S", "$V_S$ [m/s]")):
        plot_procedures(ax, summary, procs, key)
        sources = sorted({(r["source"], r["sample"]) for r in lab})
        for k, (src, sample) in enumerate(sources):
            rows = [r for r in lab if r["source"] == src and r["sample"] == sample and r[key]]
            if rows:
                ax.plot([num(r["pressure"]) for r in rows], [num(r[key]) for r in rows], ls="none",
                        marker="x+.dv"[k % 5], color="k", label=f"lab: {src} {sample}")
        log_axes(ax, label)
    axes[0].legend(fontsize=7)
    fig.suptitle("Sound velocities from the stiffness-matrix moduli")
    return save(fig, outdir, "velocities")


def fig_moduli(summary, procs, outdir):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, key, label in ((axes[0], "B", "bulk modulus B [Pa]"), (axes[1], "G", "shear modulus G [Pa]")):
        plot_procedures(ax, summary, procs, key)
        for p in procs:
            xe, ye, _ = series(summary, p, key + "_emt")
            ax.plot(xe, ye, ls="--", color=COLORS[p], alpha=0.7, label=f"{p}: effective medium")
        log_axes(ax, label)
    axes[0].legend(fontsize=7)
    fig.suptitle("Elastic moduli (symbols) and Digby-Walton effective-medium estimates (dashed)")
    return save(fig, outdir, "moduli")


def fig_contacts(table, procs, outdir):
    fig, ax = plt.subplots(figsize=(7, 4.2))
    width = 0.8 / max(1, len(procs))
    pmin = min(num(r["target_pressure"]) for r in table)
    for k, p in enumerate(procs):
        counts = {}
        for r in table:
            if r["procedure"] == p and r["branch"] == "loading" and num(r["target_pressure"]) == pmin:
                for c, n in enumerate(r["contact_numbers"].split(";")):
                    counts[c] = counts.get(c, 0) + int(n)
        total = sum(counts.values()) or 1
        xs = sorted(counts)
        ax.bar([x + (k - (len(procs) - 1) / 2) * width for x in xs], [counts[x] / total for x in xs], width,
               color=COLORS[p], label=NAMES[p])
    ax.set_xlabel("force-carrying contacts per grain")
    ax.set_ylabel("fraction of grains")
    ax.set_title(f"Distribution of contact numbers at P = {pmin:.3g} Pa")
    ax.legend(fontsize=8)
    ax.grid(True, axis="y", alpha=0.3)
    return save(fig, outdir, "contact_numbers")


def fig_oedometric(summary, procs, outdir):
    """K0, the anisotropy of fabric and forces, and V_P along and across the
    axis against the axial stress, for a study along an oedometric path."""
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for p in procs:
        kw = dict(marker=MARKERS[p], color=COLORS[p], label=p)
        x, k0, _ = series(summary, p, "K0")
        axes[0].plot(x, k0, **kw)
        _, fab, _ = series(summary, p, "fabric_anisotropy")
        _, force, _ = series(summary, p, "force_anisotropy")
        axes[1].plot(x, fab, **kw)
        axes[1].plot(x, force, linestyle="--", marker=MARKERS[p], color=COLORS[p], mfc="none")
        _, vz, _ = series(summary, p, "V_P_z")
        _, vx, _ = series(summary, p, "V_P_x")
        axes[2].plot(x, vz, **kw)
        axes[2].plot(x, vx, linestyle="--", marker=MARKERS[p], color=COLORS[p], mfc="none")
    axes[0].set_ylabel("K0")
    axes[0].set_title("mean lateral / axial stress")
    axes[1].set_ylabel("deviator along z")
    axes[1].set_title("fabric (full), forces (dashed)")
    axes[2].set_ylabel("V_P [m/s]")
    axes[2].set_title("along z (full), along x (dashed)")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xlabel("axial stress sigma_zz [Pa]")
        ax.grid(True, which="both", alpha=0.3)
    axes[2].set_yscale("log")
    axes[0].legend()
    return save(fig, outdir, "oedometric")


def fig_laboratory(summary, procs, labs, outdir):
    """Phi of the periodic samples and of the laboratory samples' cores; K0 and the Janssen ratio of the latter."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for p in procs:
        x, y, e = series(summary, p, "phi")
        axes[0].errorbar(x, y, yerr=e, marker=MARKERS[p], color=COLORS[p], capsize=3, label=NAMES[p])
    for p in labs:
        x, y, e = series(summary, p, "phi_core")
        axes[0].errorbar(x, y, yerr=e, marker=MARKERS[p], color=COLORS[p], capsize=3, label=NAMES[p] + ", core")
        x, y, e = series(summary, p, "K0")
        axes[1].errorbar(x, y, yerr=e, marker=MARKERS[p], color=COLORS[p], capsize=3, label=p + ": K0")
        x, y, e = series(summary, p, "janssen_ratio")
        axes[1].plot(x, y, ls="--", marker=MARKERS[p], color=COLORS[p], mfc="none", label=p + ": bottom / top")
    axes[0].set_xscale("log")
    axes[0].set_xlabel("stress [Pa] (periodic: pressure; laboratory: on the top piston)")
    axes[0].set_ylabel("solid fraction")
    axes[0].legend(fontsize=7)
    axes[1].set_xscale("log")
    axes[1].set_xlabel("stress on the top piston [Pa]")
    axes[1].legend(fontsize=7)
    return save(fig, outdir, "laboratory")


def periodic_key(oedometric, wave):
    """The periodic samples' speed comparable to piston to piston: along z (an oedometric study), else isotropic."""
    return f"V_{wave}_z" if oedometric else f"V_{wave}"


def ratio_series(summary, num_proc, den_proc, key_num, key_den=None):
    """(stress, ratio) at the stresses where both procedures have the speed."""
    xn, yn, _ = series(summary, num_proc, key_num)
    xd, yd, _ = series(summary, den_proc, key_den or key_num)
    den = {x: y for x, y in zip(xd, yd) if y == y and y > 0}
    pts = [(x, y / den[x]) for x, y in zip(xn, yn) if x in den and y == y]
    return [x for x, _ in pts], [r for _, r in pts]


def fig_laboratory_velocities(summary, procs, labs, oedometric, outdir):
    """The paper's figure: V_P and V_S of E1 and E2 piston to piston at the
    laboratory's frequency and at a long wavelength, their static sqrt(M / rho),
    the periodic samples' speeds along z; and the ratio E2 / E1 (the paper's
    10-20 %) beside the periodic B / C."""
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.3))
    for ax, w in ((axes[0], "P"), (axes[1], "S")):
        for p in procs:
            x, y, _ = series(summary, p, periodic_key(oedometric, w))
            ax.plot(x, y, color=COLORS[p], lw=1, marker=MARKERS[p], ms=4, alpha=0.7, label=f"{p}: stiffness matrix")
        for p in labs:
            for key, style, what in ((f"V_{w}_lab", "-", "500 kHz"), (f"V_{w}_long", "--", "long wavelength"),
                                     (f"V_{w}_M", ":", "static")):
                x, y, e = series(summary, p, key)
                e = [v if v == v else 0.0 for v in e]  # matplotlib refuses error bars that are all NaN
                ax.errorbar(x, y, yerr=e, ls=style, marker=MARKERS[p] if key.endswith("lab") else None,
                            color=COLORS[p], capsize=2, label=f"{p}: {what}")
        log_axes(ax, f"$V_{w}$ [m/s]")
        ax.set_xlabel("axial stress [Pa] (laboratory: on the top piston)")
    axes[0].legend(fontsize=6)
    ax = axes[2]
    ax.axhspan(1.10, 1.20, color="0.85", label="paper: E2 / E1, 1.10-1.20")
    for w, marker in (("P", "o"), ("S", "s")):
        if {"E1", "E2"} <= set(labs):
            for key, style in ((f"V_{w}_lab", "-"), (f"V_{w}_M", ":")):
                x, r = ratio_series(summary, "E2", "E1", key)
                ax.plot(x, r, ls=style, marker=marker, color="k", label=f"E2 / E1, {key}")
        if {"B", "C"} <= set(procs):
            x, r = ratio_series(summary, "B", "C", periodic_key(oedometric, w))
            ax.plot(x, r, ls="-", marker=marker, color=COLORS["B"], mfc="none", label=f"B / C, V_{w} matrix")
    ax.set_xscale("log")
    ax.set_xlabel("axial stress [Pa]")
    ax.set_ylabel("ratio of speeds")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=6)
    fig.suptitle("Sound velocities of the laboratory's samples piston to piston, and of the periodic ones")
    return save(fig, outdir, "laboratory_velocities")


def laboratory_comparison(summary, procs, oedometric):
    """The paper's comparison on the study's numbers: rows of the table, the
    checks, and the sentences of the report."""
    rows, checks = [], []
    if not {"E1", "E2"} <= {r["procedure"] for r in summary}:
        return rows, checks
    stresses = series(summary, "E1", "V_P_M")[0]
    for x in stresses:
        def val(p, key):
            xs, ys, _ = series(summary, p, key)
            return ys[xs.index(x)] if x in xs else float("nan")
        line = [f"{x:.3g}"]
        for key in ("V_P_lab", "V_S_lab", "V_P_long", "V_P_M", "V_S_M"):
            e1, e2 = val("E1", key), val("E2", key)
            line.append(f"{e1:.4g} / {e2:.4g} ({e2 / e1:.3f})" if e1 == e1 and e2 == e2 and e1 > 0 else "-")
        bc = [val("B", periodic_key(oedometric, w)) / val("C", periodic_key(oedometric, w)) for w in "PS"]
        line.append(" / ".join(f"{r:.3f}" if r == r else "-" for r in bc))
        rows.append(line)
    lab_ratios = [r for w in "PS" for r in ratio_series(summary, "E2", "E1", f"V_{w}_lab")[1]]
    static_ratios = [r for w in "PS" for r in ratio_series(summary, "E2", "E1", f"V_{w}_M")[1]]
    if lab_ratios:
        checks.append(("E2 10-20 % faster than E1 at the laboratory's 500 kHz (paper)",
                       "holds" if all(1.10 <= r <= 1.20 for r in lab_ratios) else "differs",
                       f"V_P and V_S lab, E2 / E1 from {min(lab_ratios):.3f} to {max(lab_ratios):.3f}"))
    if static_ratios:
        checks.append(("the same at the long-wavelength limit, sqrt(M / rho) and sqrt(G_p / rho)",
                       "holds" if all(1.10 <= r <= 1.20 for r in static_ratios) else "differs",
                       f"E2 / E1 from {min(static_ratios):.3f} to {max(static_ratios):.3f}"))
    phi1, phi2 = at(summary, "E1", "phi_core")[0], at(summary, "E2", "phi_core")[0]
    checks.append(("E2 less dense than E1 (paper: about 0.62 against 0.64)", "holds" if phi2 < phi1 else "differs",
                   f"Phi of the core at the lowest stress: E1 {phi1:.4f}, E2 {phi2:.4f}"))
    bc = [r for w in "PS" for r in ratio_series(summary, "B", "C", periodic_key(oedometric, w))[1]]
    if bc and lab_ratios:
        def miss(rs):
            return sum(abs(r - 1.15) for r in rs) / len(rs)
        checks.append(("the laboratory's preparation brings the ratio nearer the laboratory's 1.10-1.20 than the "
                       "periodic B / C", "holds" if miss(lab_ratios) < miss(bc) else "differs",
                       f"mean distance to 1.15: E2 / E1 at 500 kHz {miss(lab_ratios):.3f}, B / C {miss(bc):.3f} "
                       f"(B / C from {min(bc):.3f} to {max(bc):.3f})"))
    return rows, checks


def laboratory_reading(summary, oedometric):
    """The report's sentence on what the model gets and misses, from the numbers."""
    def span(rs):
        return f"{min(rs):.2f} to {max(rs):.2f}" if rs else "not measured"
    lab = [r for w in "PS" for r in ratio_series(summary, "E2", "E1", f"V_{w}_lab")[1]]
    static = [r for w in "PS" for r in ratio_series(summary, "E2", "E1", f"V_{w}_M")[1]]
    bc = [r for w in "PS" for r in ratio_series(summary, "B", "C", periodic_key(oedometric, w))[1]]
    phi1, phi2 = at(summary, "E1", "phi_core")[0], at(summary, "E2", "phi_core")[0]
    def side(rs):
        if not rs:
            return "-"
        lo, hi = min(rs), max(rs)
        if lo >= 1.10 and hi <= 1.20:
            return "within"
        if hi < 1.10 or lo > 1.20:
            return "below" if hi < 1.10 else "above"
        return "within and above" if lo >= 1.10 else "below and within" if hi <= 1.20 else "across"
    return (f"What the model gets and misses, on these numbers: E2 / E1 is {span(lab)} piston to piston at the "
            f"laboratory's frequency ({side(lab)} the paper's 1.10 to 1.20) and {span(static)} in the static "
            f"speeds of the same samples ({side(static)} it); the periodic B / C is {span(bc)} ({side(bc)} it). "
            f"The densities of the cores are E1 {phi1:.3f} and E2 {phi2:.3f}: "
            + ("the paper's order (E2 looser)." if phi2 < phi1 else
               "the reverse of the paper's (its E2 is the looser), so these surrogates do not make the "
               "laboratory's dry and lubricated samples yet.") +
            " At the size of these samples (laboratory.width and laboratory.height, in diameters) the 500 kHz "
            "pulse has a wavelength of a few diameters, where the packing disperses (a pick under 2 diameters "
            "is left out, the S pulses at the lower stresses), and the wave has little room between the "
            "pistons; the static speeds are the same sample's long-wavelength limit.")


def at(summary, proc, key, which=0):
    x, y, e = series(summary, proc, key)
    return (y[which], e[which], x[which]) if y else (float("nan"), float("nan"), float("nan"))


def nearest(summary, proc, key, pressure):
    x, y, _ = series(summary, proc, key)
    if not x:
        return float("nan")
    k = min(range(len(x)), key=lambda i: abs(math.log(x[i] / pressure)))
    return y[k]


def findings(summary, procs):
    """The paper's qualitative findings, checked on the study's numbers."""
    out = []

    def check(claim, ok, detail):
        out.append((claim, "holds" if ok else "differs", detail))

    has = set(procs)
    if "A" in has:
        z, _, p = at(summary, "A", "z_star")
        check("A: random close packing, isostatic (z* close to 6)", abs(z - 6) < 0.3 and at(summary, "A", "phi")[0] > 0.63,
              f"Phi = {at(summary, 'A', 'phi')[0]:.4f}, z* = {z:.2f} at {p:.3g} Pa")
    if {"A", "B"} <= has:
        pa, pb = at(summary, "A", "phi")[0], at(summary, "B", "phi")[0]
        za, zb = at(summary, "A", "z_star")[0], at(summary, "B", "z_star")[0]
        check("B slightly looser and less coordinated than A", pb < pa and zb < za,
              f"Phi {pb:.4f} vs {pa:.4f}, z* {zb:.2f} vs {za:.2f}")
    if {"A", "B", "C"} <= has:
        pa, pb, pc = (at(summary, k, "phi")[0] for k in "ABC")
        za, zc = at(summary, "A", "z_star")[0], at(summary, "C", "z_star")[0]
        check("C nearly as dense as A, denser than B, with a much lower z*",
              abs(pc - pa) < 0.01 and pc > pb and zc < za - 0.7,
              f"Phi C {pc:.4f}, A {pa:.4f}, B {pb:.4f}; z* C {zc:.2f}, A {za:.2f}")
        x, ya, _ = series(summary, "A", "z_star")
        _, yc, _ = series(summary, "C", "z_star")
        if len(x) > 1 and len(ya) == len(yc):
            check("the C-A coordination gap shrinks as P grows", ya[-1] - yc[-1] < ya[0] - yc[0],
                  f"{ya[0] - yc[0]:.2f} at {x[0]:.3g} Pa, {ya[-1] - yc[-1]:.2f} at {x[-1]:.3g} Pa")
    if "D" in has:
        pd, zd = at(summary, "D", "phi")[0], at(summary, "D", "z_star")[0]
        check("D: Phi about 0.593 and z* about 4.5 (published values)", abs(pd - 0.593) < 0.01 and abs(zd - 4.5) < 0.3,
              f"Phi = {pd:.4f}, z* = {zd:.2f}")
    if {"A", "C"} <= has:
        ba, bc = at(summary, "A", "B")[0], at(summary, "C", "B")[0]
        ga, gc = at(summary, "A", "G")[0], at(summary, "C", "G")[0]
        check("well-coordinated states are stiffer, by much more in G than in B (A against C)",
              ga / gc > ba / bc > 1, f"B_A / B_C = {ba / bc:.2f}, G_A / G_C = {ga / gc:.2f} at the lowest pressure")
    for p in procs:
        b, be = at(summary, p, "B")[0], at(summary, p, "B_emt")[0]
        g, ge = at(summary, p, "G")[0], at(summary, p, "G_emt")[0]
        out.append((f"effective medium, {p}", "", f"B_EMT / B = {be / b:.2f}, G_EMT / G = {ge / g:.2f} at the lowest pressure"))
    if {"B", "C"} <= has:
        vb, vc = nearest(summary, "B", "V_P", 1e5), nearest(summary, "C", "V_P", 1e5)
        sb, sc = nearest(summary, "B", "V_S", 1e5), nearest(summary, "C", "V_S", 1e5)
        check("laboratory trend: lubricated (B, like E2) less dense but faster than dry vibrated (C, like E1); "
              "E2 is 10-20 % faster than E1 (docs/physics.md, section 9)",
              vb > vc and at(summary, "B", "phi")[0] < at(summary, "C", "phi")[0],
              f"near 100 kPa: V_P(B) / V_P(C) = {vb / vc:.2f}, V_S(B) / V_S(C) = {sb / sc:.2f}")
        x, yb, _ = series(summary, "B", "V_P")
        _, yc, _ = series(summary, "C", "V_P")
        if len(x) > 1 and len(yb) == len(yc):
            i0 = min(range(len(x)), key=lambda i: abs(math.log(x[i] / 1e5)))
            i1 = min(range(len(x)), key=lambda i: abs(math.log(x[i] / 1e6)))
            if i1 > i0:
                slope = lambda y: math.log(y[i1] / y[i0]) / math.log(x[i1] / x[i0])  # noqa: E731
                check("velocities of the lubricated samples grow a little slower with P (B against C)",
                      slope(yb) < slope(yc),
                      f"d ln V_P / d ln P between {x[i0]:.3g} and {x[i1]:.3g} Pa: B {slope(yb):.3f}, C {slope(yc):.3f}")
    return out


def fmt_pm(m, s, digits=4):
    if math.isnan(m):
        return "-"
    return f"{m:.{digits}g} ± {s:.2g}" if s > 0 else f"{m:.{digits}g}"


def tof_rows(table, proc):
    """Rows of one procedure with time-of-flight speeds (study.pulse), by pressure."""
    rows = [r for r in table if r["procedure"] == proc and r.get("V_P_tof")]
    return sorted(rows, key=lambda r: num(r["p"]))


def fig_time_of_flight(table, procs, outdir):
    """Time of flight (cross-correlation of the pulse along z) against the
    stiffness matrix's Christoffel speed along z, per procedure."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, w in ((axes[0], "P"), (axes[1], "S")):
        for p in procs:
            rows = tof_rows(table, p)
            if not rows:
                continue
            x = [num(r["p"]) for r in rows]
            ax.plot(x, [num(r[f"V_{w}_z"]) for r in rows], color=COLORS[p], ls="-", lw=1,
                    label=f"{p}: stiffness matrix")
            ax.plot(x, [num(r[f"V_{w}_tof"]) for r in rows], color=COLORS[p], ls="none", marker=MARKERS[p],
                    label=f"{p}: time of flight")
        log_axes(ax, f"$V_{w}$ along z [m/s]")
    axes[0].legend(fontsize=7)
    fig.suptitle("Time of flight of a pulse against the stiffness-matrix speed (first sample of each procedure)")
    return save(fig, outdir, "time_of_flight")


def main():
    outdir = sys.argv[1] if len(sys.argv) > 1 else "."
    table = read_csv(os.path.join(outdir, "table.csv"))
    summary = read_csv(os.path.join(outdir, "summary.csv"))
    lab = read_csv(os.path.join(outdir, "lab_data.csv"))
    failures = read_csv(os.path.join(outdir, "failures.csv"))
    study = open(os.path.join(outdir, "study.toml")).read() if os.path.exists(os.path.join(outdir, "study.toml")) else ""
    if not table:
        print("no finished sample: nothing to plot", file=sys.stderr)
        return 1
    procs = [p for p in "ABCD" if any(r["procedure"] == p for r in summary)]
    figures = [
        ("Solid fraction and coordination number", fig_phi_z(summary, procs, outdir)),
        ("Sound velocities", fig_velocities(summary, lab, procs, outdir)),
        ("Elastic moduli and effective-medium estimates", fig_moduli(summary, procs, outdir)),
        ("Contact-number distribution", fig_contacts(table, procs, outdir)),
    ]
    pulses = any(r.get("V_P_tof") for r in table)
    if pulses:
        figures.append(("Time of flight against the stiffness matrix", fig_time_of_flight(table, procs, outdir)))
    oedometric = 'path = "oedometric"' in study
    if oedometric:
        figures.append(("Oedometric path: K0, anisotropy, velocities along and across the axis",
                        fig_oedometric(summary, procs, outdir)))
    samples = sorted({(r["procedure"], r["seed"]) for r in table})
    grains = next((line.split("=")[1].strip() for line in study.splitlines() if line.startswith("grains")), "?")

    md, body = [], []

    def para(text):
        md.append(text + "\n")
        body.append(f"<p>{html.escape(text)}</p>")

    def heading(text, level=2):
        md.append("#" * level + " " + text + "\n")
        body.append(f"<h{level}>{html.escape(text)}</h{level}>")

    def table_out(header, rows):
        md.append("| " + " | ".join(header) + " |")
        md.append("|" + "---|" * len(header))
        for r in rows:
            md.append("| " + " | ".join(r) + " |")
        md.append("")
        body.append("<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>" +
                    "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows) +
                    "</table>")

    heading("packwave study report", 1)
    para(f"{len(samples)} sample(s) of {grains} grains: " +
         ", ".join(f"{p} ({sum(1 for s in samples if s[0] == p)})" for p in procs) +
         ". Glass beads, Hertz-Mindlin contacts with Coulomb friction (docs/physics.md); every state in static "
         "equilibrium; moduli from the contact stiffness matrix. Configuration: study.toml; every state: table.csv.")
    if failures:
        para("Samples not finished: " + "; ".join(f"{r['procedure']} s{r['seed']}: {r['reason']}" for r in failures))
    heading("Findings of the paper, checked")
    table_out(["finding", "here", "numbers"], [list(f) for f in findings(summary, procs)])
    heading("Mean over samples (± standard deviation), loading branch")
    rows = []
    for p in procs:
        for r in sorted((r for r in summary if r["procedure"] == p and r["branch"] == "loading"),
                        key=lambda r: num(r["target_pressure"])):
            rows.append([p, f"{num(r['target_pressure']):.3g}", r["samples"],
                         fmt_pm(num(r["phi_mean"]), num(r["phi_std"])), fmt_pm(num(r["z_star_mean"]), num(r["z_star_std"]), 3),
                         fmt_pm(num(r["x0_mean"]), num(r["x0_std"]), 2),
                         fmt_pm(num(r["B_mean"]) / 1e6, num(r["B_std"]) / 1e6), fmt_pm(num(r["G_mean"]) / 1e6, num(r["G_std"]) / 1e6),
                         fmt_pm(num(r["V_P_mean"]), num(r["V_P_std"])), fmt_pm(num(r["V_S_mean"]), num(r["V_S_std"])),
                         f"{num(r['B_emt_mean']) / 1e6:.4g}", f"{num(r['G_emt_mean']) / 1e6:.4g}"])
    table_out(["proc.", "P [Pa]", "n", "Phi", "z*", "x0", "B [MPa]", "G [MPa]", "V_P [m/s]", "V_S [m/s]",
               "B_EMT [MPa]", "G_EMT [MPa]"], rows)
    statuses = sorted({r.get("moduli_status", "") for r in table if r.get("moduli_status") not in (None, "", "skipped")})
    if statuses:
        heading("How the stiffness matrices were solved")
        para("ok: factorised as it is; shifted: only with the diagonal shift (a mechanism of several grains that "
             "the strain does not excite, the moduli changed at the order of the shift, 1e-10); no-geometric: the "
             "matrix with the geometric term of the contact forces stayed indefinite (the state's own pre-stress "
             "makes a mode unstable) and the moduli are those of the elastic springs alone, which a strain probe or "
             "a pulse of the same state may find softer (docs/physics.md section 7). The summaries take all three; "
             "the others carry no moduli. Rows of table.csv per procedure:")
        def unstable(p):
            counts = [int(num(r.get("unstable_modes"))) for r in table if r["procedure"] == p
                      and num(r.get("unstable_modes")) > 0]
            return f"{min(counts)} to {max(counts)}" if counts else "0"
        para("unstable modes: the negative eigenvalues of the matrix with the geometric term, from the fewest "
             "to the most over the rows that have any (table.csv's unstable_modes).")
        table_out(["proc."] + statuses + ["unstable modes"],
                  [[p] + [str(sum(1 for r in table if r["procedure"] == p and r.get("moduli_status") == st))
                          for st in statuses] + [unstable(p)] for p in procs])
    labs = [p for p in ("E1", "E2") if any(r["procedure"] == p for r in summary)]
    if labs:
        heading("The laboratory's samples beside the periodic ones")
        para("E1: beads poured in layers into the duralumin cylinder, each layer tapped; E2: poured with the friction "
             "mu0 everywhere (the lubricant), untapped (packwave laboratory, docs/laboratory.md; the [laboratory] "
             "section of study.toml). Loaded by the top piston, the floor fixed, after the preload cycle. Phi core and "
             "z* are those of the core, farther than laboratory.core_margin diameters from every wall; K0 is the side "
             "wall's mean normal stress over the mean of the pistons'; bottom / top is the Janssen ratio.")
        rows = []
        for p in labs:
            for r in sorted((r for r in summary if r["procedure"] == p), key=lambda r: num(r["target_pressure"])):
                rows.append([p, f"{num(r['target_pressure']):.3g}", r["samples"],
                             fmt_pm(num(r["phi_mean"]), num(r["phi_std"])),
                             fmt_pm(num(r["phi_core_mean"]), num(r["phi_core_std"])),
                             fmt_pm(num(r["z_star_mean"]), num(r["z_star_std"]), 3),
                             fmt_pm(num(r["K0_mean"]), num(r["K0_std"]), 3),
                             f"{num(r['sigma_top_mean']):.4g}", f"{num(r['sigma_bottom_mean']):.4g}",
                             f"{num(r['janssen_ratio_mean']):.3f}"])
        table_out(["proc.", "sigma top [Pa]", "n", "Phi", "Phi core", "z* core", "K0", "top [Pa]", "bottom [Pa]",
                   "bottom / top"], rows)
        figures.append(("The laboratory's samples: Phi of the core, K0, the Janssen ratio",
                        fig_laboratory(summary, procs, labs, outdir)))
        comparison, checks = laboratory_comparison(summary, procs, oedometric)
        if comparison:
            heading("The paper's comparison: E2 against E1, piston to piston")
            para("P and S pulses from the top piston to the floor through every step of each laboratory sample's "
                 "path (packwave pulse DIR/laboratory.csv, docs/laboratory.md): V lab by cross-correlation at the "
                 "laboratory's frequency (pulse.piston_frequency, 500 kHz), V long at pulse.wavelength diameters, "
                 "V_M = sqrt(M / rho) and sqrt(G_p / rho) the static speeds of the same walled sample from its "
                 "stiffness matrix. Each cell: E1 / E2 (E2 / E1); the last column the periodic B / C along z, the "
                 "surrogates the paper compares. Files: <sample>/pulse/.")
            table_out(["sigma top [Pa]", "V_P lab [m/s]", "V_S lab [m/s]", "V_P long [m/s]", "V_P_M [m/s]",
                       "V_S_M [m/s]", "B / C: V_P, V_S"], comparison)
            table_out(["finding", "here", "numbers"], [list(c) for c in checks])
            para(laboratory_reading(summary, oedometric))
            figures.append(("The paper's comparison: speeds against stress, E2 / E1 and B / C",
                            fig_laboratory_velocities(summary, procs, labs, oedometric, outdir)))
    if oedometric:
        heading("Oedometric path: the axial velocity against the isotropic one")
        para("Each sample is loaded along z with fixed lateral cell lengths (study.pressures are axial stresses). "
             "V_P_z and V_P_x are the Christoffel velocities of the full C along and across the axis. "
             "V_P iso. is the velocity of the same samples compressed isotropically (their reference path, "
             "<sample>/isotropic), interpolated log-log at the mean stress p of the oedometric state; "
             "V_P proj. is the velocity of the isotropic projections B, G of the oedometric state's own C.")
        rows = []
        for p in procs:
            for r in sorted((r for r in summary if r["procedure"] == p and r["branch"] == "loading"),
                            key=lambda r: num(r["target_pressure"])):
                vz, vp, vi = num(r["V_P_z_mean"]), num(r["V_P_mean"]), num(r.get("V_P_iso_mean", ""))
                rows.append([p, f"{num(r['sigma_zz_mean']):.3g}", f"{num(r['p_mean']):.3g}",
                             fmt_pm(num(r["K0_mean"]), num(r["K0_std"]), 3), f"{vz:.4g}", f"{num(r['V_P_x_mean']):.4g}",
                             f"{vi:.4g}" if vi == vi else "(outside)", f"{vz / vi:.3f}" if vi == vi and vi > 0 else "",
                             f"{vp:.4g}"])
        table_out(["proc.", "sigma_zz [Pa]", "p [Pa]", "K0", "V_P_z [m/s]", "V_P_x [m/s]", "V_P iso. [m/s]",
                   "V_P_z / V_P iso.", "V_P proj. [m/s]"], rows)
    if pulses:
        heading("Time of flight against the stiffness matrix")
        para("P and S pulses along z through every state of the first sample of each procedure (packwave pulse, "
             "docs/physics.md section 11, the [pulse] parameters of study.toml): the cross-correlation speed over "
             "the receivers, against the Christoffel speed of the state's C along z. Each pulse's files: "
             "<sample>/pulse/.")
        rows = []
        for p in procs:
            for r in tof_rows(table, p):
                vp, vpz, vs, vsz = (num(r[k]) for k in ("V_P_tof", "V_P_z", "V_S_tof", "V_S_z"))
                rows.append([p, r["seed"], f"{num(r['p']):.3g}", f"{vp:.4g}", f"{vpz:.4g}",
                             f"{vp / vpz:.3f}" if vpz > 0 else "", f"{vs:.4g}" if vs == vs else "",
                             f"{vsz:.4g}", f"{vs / vsz:.3f}" if vsz > 0 and vs == vs else ""])
        table_out(["proc.", "seed", "p [Pa]", "V_P tof [m/s]", "V_P_z matrix [m/s]", "ratio", "V_S tof [m/s]",
                   "V_S_z matrix [m/s]", "ratio"], rows)
    heading("Figures")
    for title, path in figures:
        md.append(f"![{title}]({path})\n")
        with open(os.path.join(outdir, path), "rb") as f:
            data = base64.b64encode(f.read()).decode()
        body.append(f"<figure><img alt='{html.escape(title)}' src='data:image/png;base64,{data}' style='max-width:100%'>"
                    f"<figcaption>{html.escape(title)} (SVG: {html.escape(path[:-4])}.svg)</figcaption></figure>")
    if lab:
        para("Laboratory data overlaid: " + ", ".join(sorted({r["source"] for r in lab})) + " (lab_data.csv).")
    else:
        para("No laboratory data overlaid (study.lab_data is empty). The comparison with the experiments uses the "
             "paper's reported trend: lubricated E2 samples (Phi about 0.62) carry sound 10-20 % faster than dry "
             "vibrated E1 ones (Phi about 0.64), with velocities that grow slightly slower with pressure.")
    with open(os.path.join(outdir, "report.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    with open(os.path.join(outdir, "report.html"), "w") as f:
        f.write("<!DOCTYPE html><html><head><meta charset='utf-8'><title>packwave study report</title>"
                "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:collapse}"
                "td,th{border:1px solid #bbb;padding:2px 6px;font-size:90%}</style></head><body>" +
                "\n".join(body) + "</body></html>\n")
    print(f"wrote {os.path.join(outdir, 'report.md')}, report.html and {len(figures)} figures")
    return 0


if __name__ == "__main__":
    sys.exit(main())
