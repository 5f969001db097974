"""The two front doors give the same documents, key for key.

Every use case runs once, in the library (src/session/); the CLI's commands and
this package only adapt it. Each test runs one use case through both doors on
the same inputs and compares the whole documents: the same keys at every level,
and the same values (doubles in their shortest round-trip form, so equal means
equal bits), except the wall-clock timings, which no two runs share.
"""

import csv
import json
import os
import subprocess

import numpy as np
import pytest

import packwave

CLI = os.environ["PACKWAVE_CLI"]

# Wall-clock measurements (seconds, and rates per second): present in both
# documents, equal in neither.
def timing(key):
    return key == "seconds" or key.endswith("_seconds") or key.startswith("particle_steps_per_second")


def cli(*args):
    return subprocess.run([CLI, *args], check=True, capture_output=True, text=True).stdout


def plain(value):
    """NumPy arrays as lists, so that documents compare as JSON does."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [plain(v) for v in value]
    return value


def assert_same_document(a, b, where="", ignore=()):
    """The same keys everywhere; the same values but for timings and `ignore`."""
    if isinstance(a, dict):
        assert isinstance(b, dict), where
        assert sorted(a) == sorted(b), f"{where}: keys {sorted(set(a) ^ set(b))} in one door only"
        for k in a:
            if timing(k) or k in ignore:
                continue
            assert_same_document(a[k], b[k], f"{where}.{k}", ignore)
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b)):
            assert_same_document(x, y, f"{where}[{k}]", ignore)
    else:
        assert a == b, f"{where}: {a!r} != {b!r}"


@pytest.fixture(scope="module")
def prepared(tmp_path_factory):
    """procedure D, 200 grains, seed 5, one thread, through both doors into directories."""
    d = tmp_path_factory.mktemp("doors")
    cli("prepare", "--protocol", "D", "--grains", "200", "--seed", "5", "--threads", "1", "--output", str(d / "cli"))
    state, summary = packwave.prepare(protocol="D", grains=200, seed=5, threads=1, output=d / "py")
    return d, state, summary


def test_prepare_documents_are_the_same(prepared):
    d, state, summary = prepared
    ref = json.loads((d / "cli" / "summary.json").read_text())
    written = json.loads((d / "py" / "summary.json").read_text())
    # The returned summary is the one written; both are the CLI's, but for the
    # directory each names.
    assert_same_document(summary, written)
    assert_same_document(ref, written, ignore={"state"})
    assert os.path.basename(written["state"]) == os.path.basename(ref["state"]) == "state.pwstate"
    assert (d / "py" / "state.pwstate").read_bytes() == (d / "cli" / "state.pwstate").read_bytes()
    assert state.file == written["state"]


def test_moduli_documents_are_the_same(prepared):
    d, _, _ = prepared
    path = str(d / "cli" / "state.pwstate")
    ref = json.loads(cli("moduli", path, "--direction", "1,1,0", "--threads", "1", "--json"))
    out = packwave.moduli(packwave.load(path, threads=1), directions=[(1, 1, 0)], config={"run": {"threads": 1}})
    assert_same_document(ref, plain(out))


def test_run_documents_are_the_same(prepared, tmp_path):
    d, _, _ = prepared
    path = str(d / "cli" / "state.pwstate")
    ref = json.loads(cli("run", path, "--steps", "300", "--pressure", "2e4", "--threads", "1",
                         "--output", str(tmp_path / "cli.pwstate"), "--json"))
    state = packwave.load(path, threads=1)
    out = packwave.run(state, steps=300, pressure=2e4, output=tmp_path / "py.pwstate")
    assert_same_document(ref, out, ignore={"output"})
    assert (tmp_path / "cli.pwstate").read_bytes() == (tmp_path / "py.pwstate").read_bytes()


def test_compress_documents_are_the_same(prepared, tmp_path):
    d, _, _ = prepared
    path = str(d / "cli" / "state.pwstate")
    cli("compress", path, "--path", "oedometric", "--pressures", "3e4,1e5", "--threads", "1",
        "--output", str(tmp_path / "cli"))
    state = packwave.load(path, threads=1)
    table = packwave.compress(state, pressures=[3e4, 1e5], path="oedometric", output=tmp_path / "py",
                              config={"run": {"threads": 1}})
    ref, written = (list(csv.DictReader(open(tmp_path / door / "path.csv"))) for door in ("cli", "py"))
    assert len(ref) == len(written) == 2
    for r, w in zip(ref, written):
        assert list(r) == list(w)
        assert_same_document(r, w)
    # The returned table is the written one's columns (less the states' names).
    cols = packwave.Table.read(str(tmp_path / "py" / "path.csv"), drop=("state",))
    assert table.keys() == cols.keys()
    for c in cols:
        if not timing(c):
            a, b = np.asarray(table[c]), np.asarray(cols[c])
            assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), c
    for row in ref:
        name = row["state"]
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_pulse_documents_are_the_same(prepared, tmp_path):
    d, _, _ = prepared
    path = str(d / "cli" / "state.pwstate")
    args = ["--axis", "x", "--copies", "12", "--wavelength", "8", "--receivers", "6", "--threads", "1"]
    cli("pulse", path, *args, "--no-figures", "--output", str(tmp_path / "cli"))
    ref = json.loads((tmp_path / "cli" / "pulse.json").read_text())
    state = packwave.load(path, threads=1)
    out = packwave.pulse(state, axis="x", copies=12, wavelength=8, receivers=6, config={"run": {"threads": 1}},
                         output=tmp_path / "py")
    written = json.loads((tmp_path / "py" / "pulse.json").read_text())
    arrays = {"time", "signals", "stresses"}  # the traces, as arrays, in Python only
    assert arrays <= set(out)
    assert_same_document(ref, {k: v for k, v in plain(out).items() if k not in arrays})
    assert_same_document(ref, written)
    for name in ("signals.csv", "stresses.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_a_stopped_preparation_writes_nothing_final_and_resumes(tmp_path):
    """Stopped by its callback, a preparation with an output directory leaves no
    summary.json (it is not finished); resumed, it runs to the end, as the CLI's
    --resume does after a kill."""
    out = tmp_path / "p"
    calls = []

    def stop(info):
        calls.append(info["step"])
        return len(calls) < 3

    state, summary = packwave.prepare(protocol="D", grains=120, seed=3, threads=1, output=out, progress=stop)
    assert not summary["equilibrium"] and len(calls) == 3
    assert not (out / "summary.json").exists() and not (out / "state.pwstate").exists()
    state, summary = packwave.prepare(protocol="D", grains=120, seed=3, threads=1, output=out, resume=True)
    assert summary["equilibrium"] and (out / "summary.json").exists()
    ref, _ = packwave.prepare(protocol="D", grains=120, seed=3, threads=1)
    assert np.array_equal(state.positions, ref.positions)  # from the start again: no checkpoint was due


def test_a_refused_path_leaves_the_state_as_it_was(prepared):
    """The request's rules are checked before anything changes the state (the
    triaxial test's rectangular cell too, session/compress.cpp)."""
    d, _, _ = prepared
    state = packwave.load(str(d / "cli" / "state.pwstate"), threads=1)
    before = state.positions.copy()
    with pytest.raises(packwave.InputError, match="path triaxial"):
        packwave.compress(state, pressures=[1e5, 2e5], path="triaxial", axial_strain=0.01)
    assert np.array_equal(state.positions, before) and state.step == packwave.load(str(d / "cli" / "state.pwstate")).step


def test_laboratory_documents_are_the_same(tmp_path):
    """A small cylinder poured and tapped, loaded to one stress: the same summary, states and tables."""
    lab = tmp_path / "lab.toml"
    lab.write_text(
        "[laboratory]\nwidth = 5.0\nheight = 3.0\nlayers = 1\ntaps = 1\npreload = [1e5]\nstresses = [1e5]\n"
        "max_steps = 300000\n"
    )
    ref = json.loads(cli("laboratory", "--config", str(lab), "--threads", "1", "--output", str(tmp_path / "cli"), "--json"))
    events = []
    summary = packwave.laboratory(tmp_path / "py", config=lab, threads=1,
                                  progress=lambda e: events.append(e) or True)
    written = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert_same_document(summary, written)
    assert_same_document(ref, written)
    # The progress says how far the run is against the plan's expected steps, the summary's.
    assert events and all(e["expected_steps"] == summary["expected_steps"] > 0 for e in events)
    assert events[-1]["step"] > events[0]["step"]
    assert summary["status"] == "completed"
    for name in ("deposited.pwstate", "step_01.pwstate", "step_02.pwstate", "profiles.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    # The pulse between its pistons (docs/physics.md section 12): the same document, the signals as arrays.
    # At 1e5 Hz (an S wavelength of 5.5 a): at 2e5 (4.2 a, in a bed 3 a high) some of this tiny bed's
    # states give the cross-correlation no arrival, and the table an empty cell.
    step = str(tmp_path / "py" / "step_02.pwstate")
    ref = json.loads(cli("pulse", step, "--wave", "S", "--frequency", "1e5", "--output", str(tmp_path / "pc"),
                         "--json", "--no-figures"))
    p = packwave.pulse(packwave.load(step), wave="S", frequency=1e5, output=tmp_path / "pp")
    assert p["sample"] == "pistons" and p["status"] == "ok"
    assert p["pistons"].shape == (2, p["signals"].shape[1]) and p["signals"].shape[0] == len(p["receivers"])
    assert_same_document({k: v for k, v in p.items() if k not in ("time", "signals", "pistons")}, ref)
    for name in ("signals.csv", "pistons.csv"):
        assert (tmp_path / "pp" / name).read_bytes() == (tmp_path / "pc" / name).read_bytes(), name
    # The static reference of the same sample (docs/physics.md section 13): the same document through both
    # doors, V_S = sqrt(G_piston / rho), and the pulse's velocity_stiffness is it.
    m_ref = json.loads(cli("moduli", step, "--json"))
    m = packwave.moduli(packwave.load(step))
    # Moduli, solved as they are or with the shift or without the geometric term (the status says which).
    assert m["sample"] == "pistons" and m["status"] in ("ok", "shifted", "no-geometric")
    assert m["K_piston"].shape == (3, 3)
    assert_same_document({k: v.tolist() if isinstance(v, np.ndarray) else v for k, v in m.items()}, m_ref)
    assert m["V_S"] == pytest.approx(np.sqrt(m["G_piston"] / m["rho"]), rel=1e-12)
    assert p["velocity_stiffness"] == pytest.approx(m["V_S"], rel=1e-12)
    # Every step of the laboratory's path (`packwave pulse DIR/laboratory.csv`): a row per step with the
    # speeds at the frequency asked and at the long wavelength, and the static ones of the same states.
    table = json.loads(cli("pulse", str(tmp_path / "py" / "laboratory.csv"), "--frequency", "1e5",
                           "--output", str(tmp_path / "lp"), "--json", "--no-figures"))
    assert table["failed"] == 0
    with open(tmp_path / "lp" / "pulses.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["state"] for r in rows] == ["step_01.pwstate", "step_02.pwstate"]
    for r in rows:
        assert all(r[c] for c in ("V_P_lab", "V_S_lab", "V_P_long", "V_S_long", "V_P_M", "V_S_M")), r
    assert float(rows[1]["V_S_M"]) == pytest.approx(m["V_S"], rel=1e-8)
    assert float(rows[1]["V_S_lab"]) == pytest.approx(p["velocity_xcorr"], rel=1e-8)
