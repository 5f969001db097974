"""Lets `pytest` run plainly from the repository root (or from here): the
package and the CLI of the build tree (scripts/bootstrap.sh builds them in
build/, or $PACKWAVE_BUILD) unless the environment already names them, as CTest
does (python/CMakeLists.txt) or an installed package (pip install .) provides."""

import os
import shutil
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("PACKWAVE_BUILD", os.path.join(ROOT, "build"))

try:
    import packwave  # noqa: F401 - installed, or on PYTHONPATH
except ImportError:
    # here, and in the interpreters the tests start
    sys.path.insert(0, os.path.join(BUILD, "python"))
    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [sys.path[0], os.environ.get("PYTHONPATH")]))

if "PACKWAVE_CLI" not in os.environ:
    tree = os.path.join(BUILD, "packwave")
    found = tree if os.access(tree, os.X_OK) else shutil.which("packwave")
    if found:
        os.environ["PACKWAVE_CLI"] = found
os.environ.setdefault("PACKWAVE_TEST_DATA", os.path.join(ROOT, "tests", "data"))
os.environ.setdefault("MPLBACKEND", "Agg")


def pytest_report_header(config):
    return f"packwave CLI: {os.environ.get('PACKWAVE_CLI', 'none found')}"
