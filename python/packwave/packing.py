"""Packings: read one from a file, prepare one by procedure A, B, C or D, or make the laboratory's sample."""

from __future__ import annotations

import os
from typing import Any, Dict, Optional, Tuple

from . import _core
from ._arguments import ConfigLike, PathLike, Progress, _choice, _declared, _dir, _file, _progress, _threads
from ._core import InputError, State
from .configuration import _with
from .configuration import config as _config

def load(path: PathLike, config: ConfigLike = None, threads: Optional[int] = None) -> State:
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
    output: Optional[PathLike] = None,
    resume: bool = False,
    from_state: Optional[PathLike] = None,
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
    _choice("protocol", protocol, _core.enum_names("protocol"))
    prep: Dict[str, Any] = {}
    if grains is not None:
        prep["grains"] = int(_declared("grains", grains, "preparation.grains"))
    if seed is not None:
        prep["seed"] = int(_declared("seed", seed, "preparation.seed"))
    if pressure is not None:
        prep["pressure"] = float(_declared("pressure", pressure, "preparation.pressure"))
    run = {} if threads is None else {"threads": int(_declared("threads", threads, "run.threads"))}
    cfg = _with(config, {"preparation": prep, "run": run})
    cb, bar = _progress(progress, None, "check")
    try:
        state, summary = _core.prepare(protocol, cfg, cb, _dir(output), bool(resume), _file("from_state", from_state))
    finally:
        if bar is not None:
            bar.close()
    return state, summary


def laboratory(
    output: PathLike,
    config: ConfigLike = None,
    threads: Optional[int] = None,
    progress: Progress = None,
    resume: bool = False,
    deposit_only: bool = False,
) -> Dict[str, Any]:
    """The laboratory's sample, deposited and loaded piston to piston (``packwave laboratory``).

    The configuration's ``laboratory`` section says the container, the
    deposition (``layers``: the dry E1 surrogate, ``lubricated``: E2,
    ``pour``) and the oedometer's path (docs/laboratory.md). ``output``: the
    directory that receives ``deposited.pwstate``, one ``step_NN.pwstate`` per
    stress, ``laboratory.csv``, ``profiles.csv`` and ``summary.json``, as the
    CLI's ``--output``; ``resume`` continues from its checkpoint;
    ``deposit_only`` stops once the sample is deposited. Returns the summary
    (the keys of ``summary.json``; ``status`` says whether every step reached
    equilibrium, or ``left_domain`` with its ``message`` when a step's state
    left the model's domain and the path stopped there). The same seed and
    threads give the CLI's bits. ``progress`` gets ``stage``, ``step``,
    ``grains``, ``time`` and ``expected_steps``, the whole run's steps as the
    plan expects them (summary.json's ``expected_steps``; how close it comes:
    docs/laboratory.md, "Interfaces").
    """
    run = {} if threads is None else {"threads": int(_declared("threads", threads, "run.threads"))}
    cfg = _with(config, {"run": run})
    cb, bar = _progress(progress, None, "step")
    try:
        return _core.laboratory(cfg, cb, _dir(output), bool(resume), bool(deposit_only))
    finally:
        if bar is not None:
            bar.close()
