"""Studies: many samples, run by the packwave command's scheduler."""

from __future__ import annotations

import os
import shutil
import subprocess
from typing import Any, Dict, Optional, Union

from ._arguments import PathLike, _declared
from ._core import InputError
from ._table import Table
from .configuration import _toml_text
from .configuration import config as _config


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
    output: PathLike,
    parallel: Optional[int] = None,
    threads: Optional[int] = None,
    quiet: bool = True,
    report: bool = True,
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
    ``report=False`` (``--no-report``): the tables only, no figures or report
    (no matplotlib needed).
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
        args += ["--parallel", str(_declared("parallel", parallel, "study.parallel"))]
    if threads is not None:
        args += ["--threads", str(_declared("threads", threads, "run.threads"))]
    if not report:
        args.append("--no-report")
    r = subprocess.run(args, capture_output=quiet, text=True)
    if r.returncode == 2:
        raise InputError((r.stderr or "").strip().removeprefix("packwave: ") or "study: bad input")
    result: Dict[str, Any] = {"returncode": r.returncode, "report": None}
    for name in ("table", "summary"):
        f = os.path.join(out, name + ".csv")
        result[name] = Table.read(f) if os.path.isfile(f) else None
    md = os.path.join(out, "report.md")
    if report and os.path.isfile(md):  # without it, a report there is an earlier run's
        result["report"] = md
    if r.returncode not in (0, 1):
        raise RuntimeError(f"packwave study exited with {r.returncode}: {(r.stderr or '').strip()[-500:]}")
    return result
