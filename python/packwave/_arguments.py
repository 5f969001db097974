"""The argument checks of the Python door and its common types.

Each check raises InputError whose message begins with the argument's name, as
the CLI's begin with the option's (README, exit code 2). The rules between
arguments are the library's (src/session/), shared with the CLI.
"""

from __future__ import annotations

import os
from typing import Any, Callable, Dict, Optional, Sequence, Tuple, Union
import math

import numpy as np

from . import _core
from ._core import InputError

ConfigLike = Union[None, str, "os.PathLike[str]", Dict[str, Dict[str, Any]], "_core.Config"]
PathLike = Union[str, "os.PathLike[str]"]
Progress = Union[None, bool, Callable[[Dict[str, Any]], Optional[bool]]]


def _declared(name: str, v: Any, key: str) -> Any:
    """`v` as a value of the configuration key `key`, within its declared range
    (the bound the CLI's option and the configuration file use: one owner,
    config/config.hpp declared_value_error); InputError naming `name` otherwise."""
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise InputError(f"{name}: expects a number, got {v!r}")
    text = str(int(v)) if isinstance(v, (int, np.integer)) else repr(float(v))
    error = _core.declared_value_error(key, text)
    if error:
        raise InputError(f"{name}: {error}")
    return v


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


def _dir(output: Optional[PathLike]) -> str:
    """An output directory as the C++ call takes it ("" for none)."""
    return "" if output is None else os.fspath(output)


def _file(name: str, path: Optional[PathLike]) -> str:
    if path is None:
        return ""
    p = os.fspath(path)
    if not os.path.isfile(p):
        raise InputError(f"{name}: expects an existing file, got '{p}'")
    return p


def _threads(cfg: "_core.Config", threads: Optional[int]) -> int:
    return cfg.threads if threads is None else int(_declared("threads", threads, "run.threads"))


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
            if bar.total is None and info.get("expected_steps"):
                bar.total = info["expected_steps"]  # the laboratory's plan: a guide, not a bound
            key = "step" if "step" in info and bar.total is not None and unit == "step" else None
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
