#!/usr/bin/env python3
"""Two study tables are the same, row for row, apart from their timing columns."""
import csv
import sys

TIMING = {"wall_seconds", "moduli_seconds"}


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


a, b = rows(sys.argv[1]), rows(sys.argv[2])
if len(a) != len(b):
    sys.exit(f"{sys.argv[2]}: {len(b)} rows, {sys.argv[1]}: {len(a)}")
key = lambda r: (r["procedure"], int(r["seed"]), int(r["index"]))
a.sort(key=key)
b.sort(key=key)
for ra, rb in zip(a, b):
    for col in ra:
        if col not in TIMING and ra[col] != rb.get(col):
            sys.exit(f"row {key(ra)}, column {col}: {ra[col]} against {rb.get(col)}")
print(f"same table: {len(a)} rows, {len(a[0]) - len(TIMING) if a else 0} columns compared")
