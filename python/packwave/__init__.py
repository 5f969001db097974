"""packwave: granular packings made as laboratories make them, and what a sound wave sees in them.

A thin, typed layer over packwave's C++ library (``packwave._core``), the same
calls as the ``packwave`` command line, so the same numbers::

    import packwave
    state, summary = packwave.prepare(protocol="D", grains=300, seed=7)
    table = packwave.compress(state, pressures=[1e5, 1e6])
    m = packwave.moduli(state)          # m["C"]: 6 x 6 NumPy array [Pa]

Units are SI throughout (m, kg, s, Pa, N). Arrays returned by a State are
copies: changing them changes nothing in the state. Bad arguments raise
``packwave.InputError`` (a ValueError) whose message starts with the argument's
name, as the CLI's errors start with the option's. Long calls release the GIL;
``progress`` is a callable given a dict after each chunk of steps (return False
to stop), or True for a tqdm bar; Ctrl-C (KeyboardInterrupt, also when raised
by the callback) stops the run at the end of its chunk and leaves the state
whole, at the step reached.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from ._core import InputError, State
from ._table import Table

__version__: str = _core.__version__
__all__ = ["InputError", "State", "Table", "load", "prepare", "moduli", "run", "compress", "pulse", "study", "config"]

ConfigLike = Union[None, str, "os.PathLike[str]", Dict[str, Dict[str, Any]], "_core.Config"]
Progress = Union[None, bool, Callable[[Dict[str, Any]], Optional[bool]]]

_PROTOCOLS = ("A", "B", "C", "D")
_PATHS = ("isotropic", "oedometric", "triaxial")


def _toml_value(key: str, v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        f = float(v)
        if math.isnan(f):
            return "nan"
        if math.isinf(f):
            return "inf" if f > 0 else "-inf"
        return repr(f)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(key, x) for x in v) + "]"
    raise InputError(f"config: {key}: expects a number, a string, a boolean or a list, got {type(v).__name__}")


def config(value: ConfigLike = None) -> "_core.Config":
    """The configuration, validated by the CLI's schema (``packwave config --defaults``).

    ``value``: None (the defaults), a TOML file's path, a dict of sections
    (``{"preparation": {"grains": 500}, "cell": {...}}``) or a Config.
    Raises InputError naming the key, with the CLI's messages.
    """
    if value is None:
        return _core.Config()
    if isinstance(value, _core.Config):
        return value
    if isinstance(value, (str, os.PathLike)):
        path = os.fspath(value)
        if not os.path.isfile(path):
            raise InputError(f"config: expects an existing TOML file, got '{path}'")
        return _core.load_config(path)
    if isinstance(value, dict):
        return _core.parse_config(_toml_text(value), "<config dict>")
    raise InputError(f"config: expects None, a TOML file's path or a dict, got {type(value).__name__}")


_config = config  # the functions below take an argument named config


def _toml_text(sections: Dict[str, Dict[str, Any]]) -> str:
    """A dict of sections as TOML text (the schema checks the values)."""
    lines: List[str] = []
    for section, keys in sections.items():
        if not isinstance(keys, dict):
            raise InputError(f"config: {section}: expects a table of keys (a dict), got {type(keys).__name__}")
        lines.append(f"[{section}]")
        for k, v in keys.items():
            lines.append(f"{k} = {_toml_value(section + '.' + k, v)}")
    return "\n".join(lines) + "\n"


def _with(value: ConfigLike, overrides: Dict[str, Dict[str, Any]]) -> "_core.Config":
    """The configuration of `value` with the keys of `overrides` (a function's arguments) on top."""
    base = _config(value)
    overrides = {s: keys for s, keys in overrides.items() if keys}
    return _core.parse_config(_toml_text(overrides), "<arguments>", base) if overrides else base


def _integer(name: str, v: Any, lo: int, hi: float) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not lo <= int(v) <= hi:
        raise InputError(f"{name}: expects an integer in [{lo}, {hi:g}], got {v!r}")
    return int(v)


def _positive(name: str, v: Any, unit: str) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError):
        f = float("nan")
    if isinstance(v, bool) or not math.isfinite(f) or f <= 0.0:
        raise InputError(f"{name}: expects a number > 0 [{unit}], got {v!r}")
    return f


def _choice(name: str, v: Any, choices: Sequence[str]) -> str:
    if v not in choices:
        raise InputError(f"{name}: expects one of {', '.join(choices)}, got {v!r}")
    return str(v)


def _dir(output: Optional[Union[str, "os.PathLike[str]"]]) -> str:
    """An output directory as the C++ call takes it ("" for none)."""
    return "" if output is None else os.fspath(output)


def _file(name: str, path: Optional[Union[str, "os.PathLike[str]"]]) -> str:
    if path is None:
        return ""
    p = os.fspath(path)
    if not os.path.isfile(p):
        raise InputError(f"{name}: expects an existing file, got '{p}'")
    return p


def _threads(cfg: "_core.Config", threads: Optional[int]) -> int:
    return cfg.threads if threads is None else _integer("threads", threads, 1, 4096)


def _progress(progress: Progress, total: Optional[int], unit: str) -> Tuple[Any, Any]:
    """The callback for the C++ call, and a bar to close (or None)."""
    if progress is None or progress is False:
        return None, None
    if progress is True:
        try:
            from tqdm import tqdm  # noqa: PLC0415 - optional
        except ImportError:
            return None, None
        bar = tqdm(total=total, unit=unit)

        def update(info: Dict[str, Any]) -> bool:
            key = "step" if "step" in info and total is not None and unit == "step" else None
            if key:
                bar.update(info["step"] - bar.n)
            elif "index" in info:
                bar.update(info["index"] + 1 - bar.n)
            bar.set_postfix(P=f"{info.get('pressure', 0):.4g}", refresh=False)
            return True

        return update, bar
    if not callable(progress):
        raise InputError(f"progress: expects None, True or a callable, got {type(progress).__name__}")
    return progress, None


def load(path: Union[str, "os.PathLike[str]"], config: ConfigLike = None, threads: Optional[int] = None) -> State:
    """A packing from a packwave state (.pwstate) or a LAMMPS data file (atom_style sphere).

    LAMMPS grains take the configuration's elastic constants and friction, as
    ``packwave info`` does. ``threads`` None: the configuration's
    ``run.threads``, whose default 0 (auto) is measured, as the CLI does, at the
    state's first ``run`` or ``compress`` (trial steps on copies: one thread
    against one per 2000 grains, the faster kept; the state is not advanced).
    Raises InputError naming the file when it is not a valid packing.
    """
    cfg = _config(config)
    p = os.fspath(path)
    if not os.path.isfile(p):
        raise InputError(f"path: expects an existing file, got '{p}'")
    return _core.load(p, cfg, _threads(cfg, threads))


def prepare(
    protocol: str = "A",
    grains: Optional[int] = None,
    seed: Optional[int] = None,
    pressure: Optional[float] = None,
    config: ConfigLike = None,
    threads: Optional[int] = None,
    progress: Progress = None,
    output: Optional[Union[str, "os.PathLike[str]"]] = None,
    resume: bool = False,
    from_state: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> Tuple[State, Dict[str, Any]]:
    """Assemble a packing by procedure A, B, C or D (``packwave prepare``).

    ``grains``, ``seed`` and ``pressure`` [Pa] override the configuration's
    ``preparation`` section. Returns the equilibrated state and the summary
    (the keys of ``summary.json``: phi, z_star, equilibrium, residuals, steps,
    wall_seconds, ...). The same seed and threads give the CLI's bits.
    ``output``: a directory that receives ``state.pwstate``, ``summary.json``
    and the checkpoints, as the CLI's ``--output``; ``resume`` continues from
    its checkpoint (``--resume``); ``from_state``: procedure C from an
    equilibrated A state (``--from``).
    """
    _choice("protocol", protocol, _PROTOCOLS)
    prep: Dict[str, Any] = {}
    if grains is not None:
        prep["grains"] = _integer("grains", grains, 2, 1e8)
    if seed is not None:
        prep["seed"] = _integer("seed", seed, 0, 9e18)
    if pressure is not None:
        prep["pressure"] = _positive("pressure", pressure, "Pa")
    run = {} if threads is None else {"threads": _integer("threads", threads, 1, 4096)}
    cfg = _with(config, {"preparation": prep, "run": run})
    cb, bar = _progress(progress, None, "check")
    try:
        state, summary = _core.prepare(protocol, cfg, cb, _dir(output), bool(resume), _file("from_state", from_state))
    finally:
        if bar is not None:
            bar.close()
    return state, summary


def moduli(
    state: State,
    directions: Optional[Iterable[Sequence[float]]] = None,
    probe: bool = False,
    geometric: Optional[bool] = None,
    tangential: Optional[bool] = None,
    config: ConfigLike = None,
) -> Dict[str, Any]:
    """Elastic moduli from the contact stiffness matrix (``packwave moduli --json``).

    Returns the CLI's JSON as a dict, with ``C`` and ``C_voigt`` as 6 x 6
    float64 arrays [Pa] (Voigt order, engineering shears), ``B``, ``G`` [Pa],
    ``V_P``, ``V_S`` [m/s], ``velocities`` along x, y, z and each of
    ``directions`` (Christoffel, m/s), ``anisotropy_index``; with
    ``probe=True`` the strain probes (slow). ``geometric`` and ``tangential``
    override ``elasticity.geometric`` / ``elasticity.tangential``.
    """
    el: Dict[str, Any] = {}
    if geometric is not None:
        el["geometric"] = bool(geometric)
    if tangential is not None:
        el["tangential"] = bool(tangential)
    cfg = _with(config, {"elasticity": el})
    dirs: List[np.ndarray] = []
    for d in directions or []:
        v = np.asarray(d, dtype=np.float64)
        if v.shape != (3,) or not np.all(np.isfinite(v)) or not np.any(v != 0.0):
            raise InputError(f"directions: expects directions nx,ny,nz (three numbers, not all 0), got {d!r}")
        dirs.append(v)
    out = _core.moduli(state, cfg, dirs, bool(probe))
    for key in ("C", "C_voigt"):
        out[key] = np.asarray(out[key], dtype=np.float64)
    if probe and out.get("probe", {}).get("C") is not None:
        out["probe"]["C"] = np.asarray(out["probe"]["C"], dtype=np.float64)
    return out


def run(
    state: State,
    steps: int,
    pressure: Optional[float] = None,
    strain_rate: Optional[float] = None,
    friction: Optional[float] = None,
    config: ConfigLike = None,
    progress: Progress = None,
    output: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> Dict[str, Any]:
    """Advance ``state`` in place by ``steps`` time steps of plain dynamics (``packwave run``).

    ``pressure`` [Pa]: isotropic stress control; ``strain_rate`` [1/s]:
    isotropic strain control; neither: the state's own cell control.
    Returns the CLI's report (steps, wall_seconds, particle_steps_per_second,
    pressure, stress, phi, status). ``output``: a packing file written at the
    end, in the format of its extension, as the CLI's ``--output``.
    """
    steps = _integer("steps", steps, 0, 2**50)
    if pressure is not None and strain_rate is not None:
        raise InputError("pressure: excludes strain_rate (one control of the cell)")
    if pressure is not None and not (isinstance(pressure, (int, float)) and math.isfinite(pressure)):
        raise InputError(f"pressure: expects a number [Pa], got {pressure!r}")
    if friction is not None and (not isinstance(friction, (int, float)) or not 0.0 <= friction <= 100.0):
        raise InputError(f"friction: expects a number in [0, 100], got {friction!r}")
    cfg = _config(config)
    cb, bar = _progress(progress, steps, "step")
    try:
        return _core.run(state, steps, pressure, strain_rate, friction, cfg, cb, _dir(output))
    finally:
        if bar is not None:
            bar.close()


def pulse(
    state: State,
    axis: str = "z",
    wave: str = "P",
    copies: Optional[int] = None,
    wavelength: Optional[float] = None,
    signal: Optional[str] = None,
    amplitude: Optional[float] = None,
    damping: Optional[float] = None,
    receivers: Optional[int] = None,
    duration: Optional[float] = None,
    single: bool = False,
    allow_unrelaxed: bool = False,
    config: ConfigLike = None,
    progress: Progress = None,
    output: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> Dict[str, Any]:
    """A pulse through ``state`` and its time of flight (``packwave pulse``, docs/physics.md section 11).

    Returns the CLI's ``pulse.json`` as a dict (``velocity_first_arrival``,
    ``velocity_peak``, ``velocity_xcorr``, ``velocity_stiffness`` [m/s],
    ``sliding_fraction`` and ``velocity_stiffness_sliding`` (the speed with the
    contacts at the Coulomb bound given no K_T: the lower bound), ``dispersion``, ``attenuation``, ``band_gap``, ``energy``, ``warnings``,
    ...) with ``time`` [s], ``signals`` [m/s] (receivers x samples: each
    receiver's mean velocity along the polarisation) and ``stresses`` [Pa]
    (its stress sigma_ne, positive in compression) as arrays. ``wavelength`` (diameters), ``signal``, ``amplitude`` (peak strain)
    and ``receivers`` override ``pulse.*`` of the configuration; ``state`` is
    not changed (the pulse runs on copies). A state not in equilibrium is
    refused unless ``allow_unrelaxed``. ``output``: a directory that receives
    ``pulse.json``, ``signals.csv`` and ``stresses.csv``, as the CLI's.
    """
    _choice("axis", axis, ("x", "y", "z"))
    _choice("wave", wave, ("P", "S"))
    keys: Dict[str, Any] = {}
    if wavelength is not None:
        keys["wavelength"] = float(_positive("wavelength", wavelength, "diameters"))
    if signal is not None:
        keys["signal"] = _choice("signal", signal, ("ricker", "sine-burst"))
    if amplitude is not None:
        keys["amplitude"] = float(_positive("amplitude", amplitude, ""))
    if receivers is not None:
        keys["receivers"] = _integer("receivers", receivers, 2, 1000)
    cfg = _with(config, {"pulse": keys})
    p = _core.PulseParams(cfg)
    p.axis = "xyz".index(axis)
    p.wave = wave
    if copies is not None:
        p.copies = _integer("copies", copies, 1, 1000)
    if damping is not None:
        d = float(damping)
        if not 0.0 <= d <= 10.0:
            raise InputError(f"damping: expects a number in [0, 10], got {damping!r}")
        p.damping_ratio = d
    if duration is not None:
        p.duration = _positive("duration", duration, "s")
    p.inverted_pair = not single and p.inverted_pair
    cb, bar = _progress(progress, None, "run")
    try:
        return _core.pulse(state, p, bool(allow_unrelaxed), cfg, cb, _dir(output))
    finally:
        if bar is not None:
            bar.close()


def compress(
    state: State,
    pressures: Optional[Sequence[float]] = None,
    path: str = "isotropic",
    axis: str = "z",
    cycle: bool = False,
    axial_strain: Optional[float] = None,
    strain_steps: int = 20,
    moduli: bool = True,
    config: ConfigLike = None,
    progress: Progress = None,
    output: Optional[Union[str, "os.PathLike[str]"]] = None,
    resume: bool = False,
) -> Table:
    """Follow a loading path from ``state``, each step to equilibrium (``packwave compress``).

    ``path``: "isotropic" (every axis at each pressure [Pa]), "oedometric"
    (the stress along ``axis`` at each target, the lateral lengths fixed) or
    "triaxial" (one lateral pressure, the axial strain in ``strain_steps``
    steps to ``axial_strain``). The state is advanced in place (take
    ``state.copy()`` first to keep the start). Returns the rows of
    ``path.csv`` as a Table of NumPy columns. ``output``: a directory that
    receives ``path.csv`` and one state per step, as the CLI's; ``resume``
    continues after its last completed step.
    """
    _choice("path", path, _PATHS)
    _choice("axis", axis, ("x", "y", "z"))
    ps = [] if pressures is None else [_positive("pressures", p, "Pa") for p in pressures]
    e = None if axial_strain is None else _positive("axial_strain", axial_strain, "-")
    steps = _integer("strain_steps", strain_steps, 1, 100000)
    # The rules between the arguments (a triaxial path's one pressure and
    # axial strain, ...) are the library's (session/compress.hpp), as the CLI's.
    ax = None if path == "isotropic" else "xyz".index(axis)
    cfg = _config(config)
    cb, bar = _progress(progress, None, "point")
    try:
        text = _core.compress(
            state, path, ax, ps, bool(cycle), e, steps if path == "triaxial" else None, bool(moduli), cfg, cb,
            _dir(output), bool(resume)
        )
    finally:
        if bar is not None:
            bar.close()
    return Table.from_csv(text)


def _cli() -> str:
    """The packwave command beside this package: $PACKWAVE_CLI, the build tree's
    (build/packwave for build/python/packwave), or the one on PATH (pip install)."""
    env = os.environ.get("PACKWAVE_CLI")
    if env:
        return env
    here = os.path.dirname(os.path.abspath(__file__))
    tree = os.path.join(os.path.dirname(os.path.dirname(here)), "packwave")
    if os.path.isfile(tree) and os.access(tree, os.X_OK):
        return tree
    found = shutil.which("packwave")
    if found is None:
        raise InputError("study: no packwave command found (set PACKWAVE_CLI, or pip install . for the command)")
    return found


def study(
    config: Union[str, "os.PathLike[str]", Dict[str, Dict[str, Any]]],
    output: Union[str, "os.PathLike[str]"],
    parallel: Optional[int] = None,
    threads: Optional[int] = None,
    quiet: bool = True,
) -> Dict[str, Any]:
    """Run a study (``packwave study CONFIG --output DIR``) and return its tables.

    A study is many independent samples, each a child process of the packwave
    command (the scheduler runs them ``parallel`` at a time, longest first,
    resumable: run it again on the same ``output`` to finish an interrupted
    study), so this runs the command rather than the library in this process.
    ``config``: a TOML file with a [study] section, or a dict of sections
    (written to ``output/study_input.toml``). Returns ``{"table": Table of
    table.csv, "summary": Table of summary.csv, "report": path of report.md
    or None, "returncode": ...}``; InputError (exit 2) with the CLI's message.
    """
    out = os.fspath(output)
    if isinstance(config, dict):
        _config(config)  # validated here, with the key in the message
        os.makedirs(out, exist_ok=True)
        path = os.path.join(out, "study_input.toml")
        with open(path, "w") as f:
            f.write(_toml_text(config))
    else:
        path = os.fspath(config)
        if not os.path.isfile(path):
            raise InputError(f"config: expects an existing TOML file, got '{path}'")
    args = [_cli(), "study", path, "--output", out]
    if parallel is not None:
        args += ["--parallel", str(_integer("parallel", parallel, 1, 4096))]
    if threads is not None:
        args += ["--threads", str(_integer("threads", threads, 1, 4096))]
    r = subprocess.run(args, capture_output=quiet, text=True)
    if r.returncode == 2:
        raise InputError((r.stderr or "").strip().removeprefix("packwave: ") or "study: bad input")
    result: Dict[str, Any] = {"returncode": r.returncode, "report": None}
    for name in ("table", "summary"):
        f = os.path.join(out, name + ".csv")
        result[name] = Table.read(f) if os.path.isfile(f) else None
    md = os.path.join(out, "report.md")
    if os.path.isfile(md):
        result["report"] = md
    if r.returncode not in (0, 1):
        raise RuntimeError(f"packwave study exited with {r.returncode}: {(r.stderr or '').strip()[-500:]}")
    return result
