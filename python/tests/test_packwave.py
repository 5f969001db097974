"""Tests of the Python package against the CLI (run by CTest, label python).

Each compares with an independent path to the same number: the packwave
command line on the same files (PACKWAVE_CLI), whose JSON carries doubles in
their shortest round-trip form, so equal means equal bits.
"""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import packwave

CLI = os.environ["PACKWAVE_CLI"]
DATA = os.environ["PACKWAVE_TEST_DATA"]


def cli(*args):
    out = subprocess.run([CLI, *args], check=True, capture_output=True, text=True)
    return out.stdout


def cli_json(*args):
    return json.loads(cli(*args, "--json"))


@pytest.fixture(scope="module")
def d300(tmp_path_factory):
    """procedure D, 300 grains, seed 7, from Python and from the CLI."""
    d = tmp_path_factory.mktemp("d300")
    state, summary = packwave.prepare(protocol="D", grains=300, seed=7)
    cli("prepare", "--protocol", "D", "--grains", "300", "--seed", "7", "--output", str(d / "cli"))
    return state, summary, d


def test_version_is_the_cli_version():
    assert cli("--version").split()[-1] == packwave.__version__


def test_prepare_gives_the_cli_bits(d300):
    state, summary, d = d300
    cli_summary = json.loads((d / "cli" / "summary.json").read_text())
    for key in ("phi", "z_star", "z", "pressure", "steps", "contacts", "equilibrium"):
        assert summary[key] == cli_summary[key], key
    state.save(str(d / "py.pwstate"))
    assert (d / "py.pwstate").read_bytes() == (d / "cli" / "state.pwstate").read_bytes()


def test_arrays_have_shapes_dtypes_and_units(d300):
    state, _, _ = d300
    n = state.grains
    assert n == 300
    for name in ("positions", "velocities", "angular_velocities", "forces"):
        a = getattr(state, name)
        assert a.shape == (n, 3) and a.dtype == np.float64, name
    assert state.radii.shape == (n,) and state.radii.dtype == np.float64
    assert state.cell.shape == (3, 3) and state.stress.shape == (3, 3)
    # Units: metres and pascals. The grains lie in the cell (reduced coordinates
    # in [0, 1)), the diameters are the glass beads' (0.3-0.4 mm, docs/physics.md
    # section 9), and the pressure is the trace of the stress over 3.
    s = np.linalg.solve(state.cell, state.positions.T).T
    assert np.all(s >= -1e-12) and np.all(s < 1 + 1e-12)
    assert 0.3e-3 <= 2 * state.radii.mean() <= 0.4e-3
    assert state.pressure == pytest.approx(np.trace(state.stress) / 3, rel=1e-15)
    assert state.pressure == pytest.approx(1e4, rel=1e-3)
    # Copies: writing to one changes nothing in the state.
    p = state.positions
    p[:] = 0.0
    assert np.any(state.positions != 0.0)


def test_contacts_are_the_info_contacts(d300):
    state, _, _ = d300
    c = state.contacts()
    for key in ("i", "j", "branch", "normal_force", "tangential_force", "overlap", "sliding"):
        assert key in c
    assert c["branch"].shape == (len(c["i"]), 3)
    assert np.all(c["i"] < c["j"])
    carrying = int(np.sum(c["elastic_normal_force"] > 0))
    assert carrying == state.info()["contacts"]
    # Newton's third law summed: the contact forces balance on every grain to
    # the equilibrium tolerance (1e-4 a^2 P per grain).
    f = np.zeros((state.grains, 3))
    fij = -c["normal_force"][:, None] * c["normal"] + c["tangential_force"]
    np.add.at(f, c["i"], fij)
    np.add.at(f, c["j"], -fij)
    a = 2 * state.radii.mean()
    assert np.abs(f).max() < 1e-4 * a * a * state.pressure * 2


def test_lammps_file_gives_the_cli_pressure(d300, tmp_path):
    state, _, d = d300
    data = tmp_path / "d300.data"
    cli("convert", str(d / "cli" / "state.pwstate"), str(data))
    loaded = packwave.load(str(data))
    info = cli_json("info", str(data))
    assert loaded.pressure == info["pressure"]
    assert loaded.info()["pressure"] == info["pressure"]
    assert loaded.positions.shape == (300, 3) and loaded.positions.dtype == np.float64


def test_moduli_equal_the_cli(d300):
    _, _, d = d300
    path = str(d / "cli" / "state.pwstate")
    state = packwave.load(path)
    m = packwave.moduli(state, directions=[(1, 1, 0)])
    ref = cli_json("moduli", path, "--direction", "1,1,0")
    assert m["B"] == ref["B"] and m["G"] == ref["G"]
    assert m["C"].shape == (6, 6)
    np.testing.assert_array_equal(m["C"], np.array(ref["C"]))
    assert len(m["velocities"]) == 4 and m["velocities"][3]["P"] == ref["velocities"][3]["P"]


def test_saved_state_reads_back_in_the_cli_and_in_python(d300, tmp_path):
    state, _, _ = d300
    for name in ("s.pwstate", "s.data"):
        out = tmp_path / name
        state.save(str(out))
        info = cli_json("info", str(out))
        back = packwave.load(str(out))
        assert info["grains"] == 300
        if name.endswith(".pwstate"):
            np.testing.assert_array_equal(back.positions, state.positions)
            assert info["pressure"] == state.pressure
        else:  # LAMMPS: positions and radii written in full precision
            np.testing.assert_allclose(back.positions, state.positions, rtol=0, atol=1e-15)


def test_compress_gives_the_cli_table(d300, tmp_path):
    _, _, d = d300
    path = str(d / "cli" / "state.pwstate")
    state = packwave.load(path)
    table = packwave.compress(state, pressures=[3e4, 1e5], moduli=False)
    cli("compress", path, "--pressures", "3e4,1e5", "--no-moduli", "--output", str(tmp_path / "p"))
    ref = (tmp_path / "p" / "path.csv").read_text().splitlines()
    header = ref[0].split(",")
    rows = [r.split(",") for r in ref[1:]]
    assert len(table) == 2
    for col in ("pressure", "phi", "z_star", "K0", "sigma_zz", "steps"):
        k = header.index(col)
        np.testing.assert_array_equal(table[col], [float(r[k]) for r in rows])
    assert table["equilibrium"].dtype == bool and table["equilibrium"].all()
    assert state.pressure == pytest.approx(1e5, rel=2e-4)  # advanced in place


def test_a_scattered_packing_says_it_was_renumbered(d300, tmp_path):
    # The D state as a LAMMPS file with its atoms in a random order
    # (dynamics/grain_order.hpp): the first path renumbers its grains, and the
    # state says so; the next, on the renumbered state, does not.
    state, _, _ = d300
    state.save(str(tmp_path / "in.data"))
    shuffle = os.path.join(os.path.dirname(__file__), "..", "..", "tests", "support", "shuffle_lammps.py")
    subprocess.run([sys.executable, shuffle, str(tmp_path / "in.data"), str(tmp_path / "shuffled.data")], check=True)
    shuffled = packwave.load(str(tmp_path / "shuffled.data"))
    assert not shuffled.renumbered
    packwave.compress(shuffled, pressures=[1.2e4], moduli=False)
    assert shuffled.renumbered
    packwave.compress(shuffled, pressures=[1.4e4], moduli=False)
    assert not shuffled.renumbered
    prepared = state.copy()
    packwave.run(prepared, steps=10)
    assert not prepared.renumbered  # prepared by packwave: in order


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: packwave.prepare(protocol="E"), "protocol"),
        (lambda: packwave.prepare(grains=1), "grains"),
        (lambda: packwave.prepare(grains="many"), "grains"),
        (lambda: packwave.prepare(pressure=-1.0), "pressure"),
        (lambda: packwave.prepare(config={"preparation": {"grains": -5}}), "preparation.grains"),
        (lambda: packwave.prepare(config={"material": {"density": "heavy"}}), "material.density"),
        (lambda: packwave.prepare(config={"nosuch": {"key": 1}}), "nosuch"),
        (lambda: packwave.load("/nonexistent/file.pwstate"), "path"),
        (lambda: packwave.config("/nonexistent.toml"), "config"),
    ],
)
def test_bad_arguments_raise_input_error_naming_them(call, name):
    with pytest.raises(packwave.InputError) as e:
        call()
    assert name in str(e.value)
    assert isinstance(e.value, ValueError)


def test_bad_path_arguments(d300):
    state = d300[0].copy()
    with pytest.raises(packwave.InputError, match="axial_strain"):
        packwave.compress(state, pressures=[1e5], path="triaxial")
    with pytest.raises(packwave.InputError, match="axial_strain"):
        packwave.compress(state, pressures=[1e5], path="triaxial", axial_strain=-0.04)
    with pytest.raises(packwave.InputError, match="pressures"):
        packwave.compress(state, pressures=[0.0])
    with pytest.raises(packwave.InputError, match="axis"):
        packwave.compress(state, pressures=[1e5], path="oedometric", axis="w")
    # The rules between arguments are the library's, shared with the CLI
    # (session/compress.hpp), in this door's spelling.
    with pytest.raises(packwave.InputError, match="^axis: only with path oedometric or triaxial"):
        packwave.compress(state, pressures=[1e5], axis="x")
    with pytest.raises(packwave.InputError, match="^strain_steps: only with path triaxial"):
        packwave.compress(state, pressures=[1e5], strain_steps=4)
    with pytest.raises(packwave.InputError, match="^path triaxial: expects one pressures value"):
        packwave.compress(state, pressures=[1e5, 2e5], path="triaxial", axial_strain=0.01)
    assert state.step == d300[0].step  # nothing ran


def test_interrupted_run_leaves_a_valid_state(d300, tmp_path):
    state = d300[0].copy()
    start = state.step
    calls = []

    def stop(info):
        calls.append(info["step"])
        if len(calls) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        packwave.run(state, steps=100000, pressure=1e4, progress=stop, config={"run": {"progress_interval": 500}})
    # Stopped where the third call saw it (the observer's chunks end at
    # multiples of 500 steps), not later.
    assert len(calls) == 3 and state.step - start == calls[-1]
    out = tmp_path / "stopped.pwstate"
    state.save(str(out))
    assert cli_json("info", str(out))["step"] == state.step
    report = packwave.run(state, steps=500, pressure=1e4)
    assert report["status"] == "completed" and state.step - start == calls[-1] + 500


def test_a_run_continues_as_the_cli_run(d300, tmp_path):
    _, _, d = d300
    path = str(d / "cli" / "state.pwstate")
    state = packwave.load(path)
    packwave.run(state, steps=300, pressure=2e4)
    state.save(str(tmp_path / "py.pwstate"))
    cli("run", path, "--steps", "300", "--pressure", "2e4", "--output", str(tmp_path / "cli.pwstate"))
    assert (tmp_path / "py.pwstate").read_bytes() == (tmp_path / "cli.pwstate").read_bytes()


def test_study_from_a_dict_gives_the_tables(tmp_path):
    cfg = {"preparation": {"grains": 60}, "study": {"procedures": ["D"], "samples": 2, "pressures": [1e4, 1e5]}}
    # The tables only (report=False, --no-report): the report itself is tests/cli/study.sh's.
    r = packwave.study(cfg, tmp_path / "s", parallel=2, report=False)
    assert r["returncode"] == 0 and r["report"] is None
    assert not (tmp_path / "s" / "report.md").exists() and not (tmp_path / "s" / "figures").exists()
    summary, table = r["summary"], r["table"]
    assert list(table["procedure"]) == ["D"] * 4 and sorted(set(table["seed"])) == [1.0, 2.0]
    # summary.csv's mean is the mean of the samples' rows (study/tables.cpp), 9 digits.
    for k, p in enumerate([1e4, 1e5]):
        rows = table["target_pressure"] == p
        assert summary["V_P_mean"][k] == pytest.approx(table["V_P"][rows].mean(), rel=1e-8)
    with pytest.raises(packwave.InputError, match="study.pressures"):
        packwave.study({"study": {"pressures": [1e5, 1e4]}}, tmp_path / "bad")


def test_ctrl_c_stops_a_run_cleanly(d300, tmp_path):
    """A real SIGINT (Ctrl-C) during a long run: KeyboardInterrupt in Python, the state whole."""
    import signal
    import sys
    import time

    _, _, d = d300
    out = tmp_path / "interrupted.pwstate"
    script = f"""
import sys, packwave
state = packwave.load({str(d / "cli" / "state.pwstate")!r})
start = state.step
print("ready", flush=True)
try:
    packwave.run(state, steps=10**8, pressure=1e4)
    print("finished")
except KeyboardInterrupt:
    state.save({str(out)!r})
    print("interrupted", state.step - start, flush=True)
"""
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, env=os.environ, cwd=tmp_path)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    line = p.communicate(timeout=60)[0].strip()
    assert p.returncode == 0
    assert line.startswith("interrupted"), line
    steps = int(line.split()[1])
    assert 0 < steps < 10**8
    assert cli_json("info", str(out))["grains"] == 300


def test_pulse_gives_the_cli_pulse(d300, tmp_path):
    _, _, d = d300
    path = str(d / "cli" / "state.pwstate")
    state = packwave.load(path, threads=1)
    args = dict(axis="x", wave="P", copies=12, wavelength=10, receivers=8)
    out = packwave.pulse(state, config={"run": {"threads": 1}}, **args)
    cli("pulse", path, "--axis", "x", "--copies", "12", "--wavelength", "10", "--receivers", "8", "--threads", "1",
        "--no-figures", "--output", str(tmp_path / "p"))
    ref = json.load(open(tmp_path / "p" / "pulse.json"))
    for key in ("velocity_xcorr", "velocity_peak", "velocity_first_arrival", "velocity_stiffness", "receivers"):
        assert out[key] == ref[key], key
    table = np.loadtxt(tmp_path / "p" / "signals.csv", delimiter=",", skiprows=1)
    assert out["signals"].shape == (8, table.shape[0])
    np.testing.assert_allclose(out["signals"], table[:, 1:].T, rtol=1e-8, atol=0)
    np.testing.assert_allclose(out["time"], table[:, 0], rtol=1e-8)
    stresses = np.loadtxt(tmp_path / "p" / "stresses.csv", delimiter=",", skiprows=1)
    assert out["stresses"].shape == out["signals"].shape
    np.testing.assert_allclose(out["stresses"], stresses[:, 1:].T, rtol=1e-8, atol=1e-12)
    for bad, name in [(dict(axis="w"), "axis"), (dict(wave="R"), "wave"), (dict(wavelength=1.0), "wavelength: expects a number in [2, 1e+06]"),
                      (dict(copies=0), "copies"), (dict(signal="square"), "signal")]:
        with pytest.raises(packwave.InputError) as e:
            packwave.pulse(state, **bad)
        assert name in str(e.value)


def test_auto_threads_are_measured_on_copies_and_keep_the_bits():
    # threads "auto" (the configuration's default): the first run times one thread
    # against auto_threads() on copies of the state, as the CLI does, and keeps the
    # faster; the trial must not advance or change the state itself, so the run
    # gives the bits of an explicit run with the thread count it chose.
    path = os.path.join(DATA, "D4000_long_z.pwstate")
    auto = packwave.load(path)
    packwave.run(auto, steps=200)
    chosen = auto.threads
    assert chosen >= 1
    explicit = packwave.load(path, threads=chosen)
    packwave.run(explicit, steps=200)
    assert auto.step == explicit.step
    assert np.array_equal(auto.positions, explicit.positions)
