"""The path table of `packwave compress` as NumPy columns (io/path_table.hpp owns the format)."""

from __future__ import annotations

import csv
import io
from typing import Any, Dict, Iterator, List, Sequence

import numpy as np

# Columns that are not numbers (io/path_table.hpp).
_TEXT = {"branch", "moduli_status", "contact_numbers", "state"}
_BOOL = {"equilibrium"}


class Table:
    """A table of NumPy columns, one row per step of a loading path.

    ``table["pressure"]`` is a float64 array [Pa]; the column names and units
    are those of ``DIR/path.csv`` (README, ``packwave compress``). Text columns
    (``branch``, ``moduli_status``, ``contact_numbers``) are arrays of str,
    ``equilibrium`` is bool. Moduli columns are NaN where they were skipped.
    """

    def __init__(self, columns: Dict[str, np.ndarray]):
        self.columns = columns

    @classmethod
    def from_csv(cls, text: str, drop: Sequence[str] = ("state",)) -> "Table":
        """Columns of a CSV text: float64 where every field is a number (empty: NaN),
        bool where every field is true or false, str otherwise; `drop` left out."""
        rows = list(csv.reader(io.StringIO(text)))
        header, data = rows[0], rows[1:]
        cols: Dict[str, np.ndarray] = {}
        for k, name in enumerate(header):
            if name in drop:
                continue
            values = [r[k] for r in data]
            if name in _BOOL or (values and all(v in ("true", "false") for v in values)):
                cols[name] = np.array([v == "true" for v in values], dtype=bool)
            elif name in _TEXT:
                cols[name] = np.array(values, dtype=str)
            else:
                try:
                    cols[name] = np.array([float(v) if v != "" else np.nan for v in values], dtype=np.float64)
                except ValueError:
                    cols[name] = np.array(values, dtype=str)
        return cls(cols)

    @classmethod
    def read(cls, path: str, drop: Sequence[str] = ()) -> "Table":
        """A CSV file of packwave (path.csv, table.csv, summary.csv) as a Table."""
        with open(path) as f:
            return cls.from_csv(f.read(), drop)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __contains__(self, name: object) -> bool:
        return name in self.columns

    def __iter__(self) -> Iterator[str]:
        return iter(self.columns)

    def __len__(self) -> int:
        first = next(iter(self.columns.values()), None)
        return 0 if first is None else len(first)

    def keys(self) -> List[str]:
        return list(self.columns)

    def to_pandas(self) -> Any:
        """A pandas DataFrame of the columns (needs pandas)."""
        import pandas  # noqa: PLC0415 - optional dependency

        return pandas.DataFrame(self.columns)

    def __repr__(self) -> str:
        return f"Table({len(self)} rows: {', '.join(list(self.columns)[:6])}, ...)"
