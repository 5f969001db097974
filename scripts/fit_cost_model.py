#!/usr/bin/env python3
"""Refit the study's cost model (src/study/cost_model.csv) from finished studies.

    /usr/bin/python3 scripts/fit_cost_model.py STUDY_DIR [STUDY_DIR ...] [--output FILE]

Each STUDY_DIR is the output of `packwave study` (its cost.json, the rate the
study measured at its start, and for each sample <procedure>/s<seed>/
prepare/summary.json and path/path.csv). Each term of the model is
scale * (N / 4000)^exponent of N grains (study/cost_model.hpp):

- preparation_steps of a procedure: the preparation's wall time in steps of the
  measured rate, wall_seconds * rate / N (A with the minimising end game is
  A_minimised);
- path_steps: the mean steps per point of the paths (the `steps` column);
- moduli_seconds: the mean moduli_seconds per point, scaled to 1e7
  particle-steps/s (times rate / 1e7);
- a wet study (its study.toml with [capillary] liquid_content > 0) measures
  the terms of its own keys instead: preparation_steps of <procedure>_wet and
  path_steps of wet (its slower steps and longer assemblies in steps of the
  dry rate the study measured), and no moduli_seconds; a term the table does
  not have yet is added, with its dry twin's exponent where one grain count
  is all the studies hold;
- laboratory_pulse_steps: for each laboratory sample (E1, E2) with pulses,
  the wall time of its four pulses per step of the path (pulse/step_NN_*/
  pulse.json: wall_seconds, and the static solve of the step once) in steps
  of the measured rate, wall * rate / N.

A term is refitted by least squares of log(value) on log(N / 4000) when the
studies hold at least two grain counts, else its scale alone, with the
table's exponent kept. Terms the studies do not measure (the pulses, when no
study sent any) are kept as they are. The table is written with its comment
lines, and the studies it came from are printed: record them in
docs/performance.md, "Cost of a study".
"""

import argparse
import csv
import glob
import io
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
TABLE = os.path.join(HERE, "..", "src", "study", "cost_model.csv")


def read_table(path):
    with open(path) as f:
        lines = f.read().splitlines()
    comments = [line for line in lines if line.startswith("#")]
    rows = list(csv.reader(line for line in lines if line and not line.startswith("#")))
    header, body = rows[0], rows[1:]
    terms = [dict(zip(header, r[:4] + [",".join(r[4:])])) for r in body]
    return comments, header, terms


def samples(study):
    """(procedure, grains, summary, path rows) of each finished sample of a study."""
    for summary_path in sorted(glob.glob(os.path.join(study, "*", "s*", "prepare", "summary.json"))):
        sample = os.path.dirname(os.path.dirname(summary_path))
        procedure = os.path.basename(os.path.dirname(sample))
        with open(summary_path) as f:
            summary = json.load(f)
        path_csv = os.path.join(sample, "path", "path.csv")
        rows = list(csv.DictReader(open(path_csv))) if os.path.isfile(path_csv) else []
        yield procedure, summary["grains"], summary, rows


def is_wet(study):
    """Whether the study's configuration has a liquid ([capillary] liquid_content > 0)."""
    import tomllib

    path = os.path.join(study, "study.toml")
    if not os.path.isfile(path):  # a study from before the configuration was kept: dry
        return False
    try:
        with open(path, "rb") as f:
            return float(tomllib.load(f).get("capillary", {}).get("liquid_content", 0.0)) > 0.0
    except (OSError, ValueError) as e:
        sys.exit(f"fit_cost_model: {path}: {e}")


def measurements(studies):
    """{(quantity, key): [(grains, value), ...]} over the studies."""
    out = {}
    for study in studies:
        with open(os.path.join(study, "cost.json")) as f:
            cost = json.load(f)
        rate, end_game = cost["rate"], cost.get("end_game", "minimise")
        wet = is_wet(study)
        for procedure, n, summary, rows in samples(study):
            if not summary.get("equilibrium"):
                continue
            key = "A_minimised" if procedure == "A" and end_game == "minimise" else procedure
            if wet:
                key = procedure + "_wet"
            out.setdefault(("preparation_steps", key), []).append((n, summary["wall_seconds"] * rate / n))
            done = [r for r in rows if r["equilibrium"] == "true"]
            if done:
                out.setdefault(("path_steps", "wet" if wet else "all"), []).append(
                    (n, sum(float(r["wall_seconds"]) for r in done) / len(done) * rate / n if wet
                     else sum(float(r["steps"]) for r in done) / len(done)))
                timed = [float(r["moduli_seconds"]) for r in done if r["moduli_seconds"] not in ("", "0")]
                if timed and not wet:
                    out.setdefault(("moduli_seconds", "all"), []).append((n, sum(timed) / len(timed) * rate / 1e7))
        for n, per_step in laboratory_pulses(study):
            out.setdefault(("laboratory_pulse_steps", "all"), []).append((n, per_step * rate / n))
    return out


def laboratory_pulses(study):
    """(grains, mean seconds per step) of each laboratory sample's pulses."""
    for pulses in sorted(glob.glob(os.path.join(study, "E*", "s*", "pulse"))):
        steps = {}
        for path in glob.glob(os.path.join(pulses, "step_*_*_*", "pulse.json")):
            with open(path) as f:
                j = json.load(f)
            step = os.path.basename(os.path.dirname(path)).split("_")[1]
            seconds, grains, static = steps.get(step, (0.0, j["grains"], 0.0))
            s = j.get("static") or {}
            solve = sum(s.get(k, 0.0) for k in ("assembly_seconds", "factor_seconds", "solve_seconds"))
            steps[step] = (seconds + j["wall_seconds"], grains, max(static, solve))
        if steps:
            grains = next(iter(steps.values()))[1]
            yield grains, sum(w + s for w, _, s in steps.values()) / len(steps)


def fit(points, exponent):
    """(scale, exponent): log-log least squares with two grain counts or more, else the scale at `exponent`."""
    xs = [math.log(n / 4000.0) for n, _ in points]
    ys = [math.log(v) for _, v in points]
    if len(set(xs)) >= 2:
        mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
        exponent = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
        return math.exp(my - exponent * mx), exponent
    return math.exp(sum(y - exponent * x for x, y in zip(xs, ys)) / len(xs)), exponent


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("studies", nargs="+", help="output directories of packwave study")
    parser.add_argument("--output", default=TABLE, help="the table to write (default: src/study/cost_model.csv)")
    parser.add_argument("--table", default=TABLE, help="the table whose terms are kept where not measured")
    args = parser.parse_args(argv)
    for s in args.studies:
        if not os.path.isfile(os.path.join(s, "cost.json")):
            print(f"fit_cost_model: {s}: no cost.json (not a study directory, or made before it was written)",
                  file=sys.stderr)
            return 2
    comments, header, terms = read_table(args.table)
    measured = measurements(args.studies)
    # Terms measured that the table does not have yet (the wet ones): added
    # after their dry twin, with its exponent and unit.
    for quantity, key in sorted(measured):
        if any(t["quantity"] == quantity and t["key"] == key for t in terms):
            continue
        dry_key = key[: -len("_wet")] if key.endswith("_wet") else "all"
        twin = next((k for k, t in enumerate(terms) if t["quantity"] == quantity and t["key"] == dry_key), None)
        if twin is None:
            continue
        terms.insert(twin + 1, {"quantity": quantity, "key": key, "scale": terms[twin]["scale"],
                                "exponent": terms[twin]["exponent"],
                                "unit": terms[twin]["unit"].split(" (")[0] + " (wet: a [capillary] liquid)"})
    for t in terms:
        points = measured.get((t["quantity"], t["key"]))
        if points:
            scale, exponent = fit(points, float(t["exponent"]))
            print(f"{t['quantity']:>18} {t['key']:<12} {float(t['scale']):.3g} (N/4000)^{float(t['exponent']):.3g}"
                  f" -> {scale:.3g} (N/4000)^{exponent:.3g} from {len(points)} sample(s)")
            t["scale"], t["exponent"] = f"{scale:.3g}", f"{exponent:.3g}"
    out = io.StringIO()
    out.write("\n".join(comments) + "\n")
    w = csv.writer(out, lineterminator="\n")
    w.writerow(header)
    for t in terms:
        w.writerow([t["quantity"], t["key"], t["scale"], t["exponent"], t["unit"]])
    tmp = args.output + ".tmp"
    with open(tmp, "w") as f:
        f.write(out.getvalue())
    os.replace(tmp, args.output)
    print(f"wrote {args.output} from {', '.join(args.studies)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
