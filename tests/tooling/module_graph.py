"""The module graph is what src/CMakeLists.txt and ARCHITECTURE.md say it is.

For each module src/<module>/ (a packwave_module(...) of src/CMakeLists.txt):
- every include of another module's header is reached through the module's
  link dependencies (directly or through theirs);
- every direct link dependency on another module is used: some file of the
  module includes a header of it (an edge nothing needs is a false statement
  of the graph, and a cost in build order);
- the graph has no cycle;
- config/config.hpp, which every use of the configuration includes, reaches
  neither the engine (dynamics/simulation.hpp) nor toml++ through its
  includes (its users get the parameter structs, not what runs them);
- ARCHITECTURE.md's table has a row for the module whose "depends on" column
  names exactly its direct module dependencies, and every header of the
  module is named somewhere in ARCHITECTURE.md.
Run as `python3 tests/tooling/module_graph.py` from anywhere.
"""

import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SRC = os.path.join(ROOT, "src")


def cmake_modules():
    text = open(os.path.join(SRC, "CMakeLists.txt")).read()
    deps = {"core": set()}
    for m in re.finditer(r"packwave_module\((\w+)(.*?)\)\s*$", text, re.S | re.M):
        name, body = m.group(1), m.group(2)
        after = body.split("DEPS", 1)[1] if "DEPS" in body else ""
        deps[name] = set(re.findall(r"packwave::(\w+)", after))
    return deps


def includes(module):
    used = set()
    for dirpath, _, files in os.walk(os.path.join(SRC, module)):
        for f in files:
            if f.endswith((".hpp", ".cpp")):
                for inc in re.findall(r'#include "(\w+)/[\w./]+"', open(os.path.join(dirpath, f)).read()):
                    if inc != module:
                        used.add(inc)
    return used


def closure(deps, m, seen=None):
    seen = set() if seen is None else seen
    for d in deps.get(m, ()):
        if d not in seen:
            seen.add(d)
            closure(deps, d, seen)
    return seen


def architecture_rows():
    rows = {}
    for line in open(os.path.join(ROOT, "ARCHITECTURE.md")):
        m = re.match(r"\|\s*`(\w+)`\s*\|(.*)\|(.*)\|\s*$", line)
        if m:
            rows[m.group(1)] = set(re.findall(r"\b(\w+)\b", m.group(3)))
    return rows


def reached(header, seen=None):
    """Every header `header` includes, directly or not: the project's as paths
    under src/, the others as written."""
    seen = set() if seen is None else seen
    path = os.path.join(SRC, header)
    if not os.path.isfile(path):
        return seen
    for inc in re.findall(r'#include [<"]([^>"]+)[>"]', open(path).read()):
        if inc not in seen:
            seen.add(inc)
            reached(inc, seen)
    return seen


def main():
    deps = cmake_modules()
    modules = set(deps)
    errors = []
    on_disk = {d for d in os.listdir(SRC) if os.path.isdir(os.path.join(SRC, d))}
    if on_disk != modules:
        errors.append(f"src/ folders and packwave modules differ: {sorted(on_disk ^ modules)}")
    for m in sorted(modules):
        if m in closure(deps, m):
            errors.append(f"{m}: depends on itself (a cycle)")
        reach = closure(deps, m)
        used = includes(m) & modules
        for inc in sorted(used - reach):
            errors.append(f"{m}: includes {inc}/ without a link dependency on it")
        for d in sorted(deps[m] - used):
            errors.append(f"{m}: links {d} but includes none of its headers")
    light = reached("config/config.hpp")
    for heavy in ("dynamics/simulation.hpp", "toml++/toml.h"):
        if heavy in light:
            errors.append(f"config/config.hpp reaches {heavy} through its includes")
    rows = architecture_rows()
    arch = open(os.path.join(ROOT, "ARCHITECTURE.md")).read()
    for m in sorted(modules):
        if m not in rows:
            errors.append(f"ARCHITECTURE.md: no row for the module {m}")
            continue
        said = rows[m] & modules
        if said != deps[m]:
            errors.append(f"ARCHITECTURE.md: {m} depends on {sorted(deps[m])}, its row says {sorted(said)}")
        for f in sorted(os.listdir(os.path.join(SRC, m))):
            if f.endswith(".hpp") and f not in arch:
                errors.append(f"ARCHITECTURE.md: src/{m}/{f} is named nowhere")
    for e in errors:
        print(e)
    print(f"module graph: {len(modules)} modules, {sum(len(d) for d in deps.values())} edges, "
          f"{'true' if not errors else f'{len(errors)} problems'}")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
