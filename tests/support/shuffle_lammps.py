#!/usr/bin/env python3
"""A LAMMPS data file in another program's order (dynamics/grain_order.hpp):
the atoms given new IDs 1..N in a random order (seed 7), the Velocities section
renamed alike and sorted by the new IDs.

    /usr/bin/python3 tests/support/shuffle_lammps.py IN.data OUT.data
"""
import random
import sys


def main():
    lines = open(sys.argv[1]).read().split("\n")

    def section(name):
        a = next(k for k, line in enumerate(lines) if line.startswith(name)) + 2
        b = a
        while b < len(lines) and lines[b].strip():
            b += 1
        return a, b

    a, b = section("Atoms")
    order = list(range(b - a))
    random.Random(7).shuffle(order)
    new_id = {lines[a + k].split()[0]: str(n + 1) for n, k in enumerate(order)}
    lines[a:b] = [" ".join([str(n + 1)] + lines[a + k].split()[1:]) for n, k in enumerate(order)]
    a, b = section("Velocities")
    renamed = (" ".join([new_id[line.split()[0]]] + line.split()[1:]) for line in lines[a:b])
    lines[a:b] = sorted(renamed, key=lambda line: int(line.split()[0]))
    open(sys.argv[2], "w").write("\n".join(lines))


if __name__ == "__main__":
    main()
