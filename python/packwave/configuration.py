"""The configuration: a TOML file, a dict of sections or a Config, validated by
the library's declared schema (``packwave config --defaults``)."""

from __future__ import annotations

import math
import os
from typing import Any, Dict, List

import numpy as np

from . import _core
from ._arguments import ConfigLike
from ._core import InputError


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
    base = config(value)
    overrides = {s: keys for s, keys in overrides.items() if keys}
    return _core.parse_config(_toml_text(overrides), "<arguments>", base) if overrides else base
