"""Where the benchmark scripts write their tables (benchmarks/results/)."""

from __future__ import annotations

import csv
import pathlib

RESULTS = pathlib.Path(__file__).parent / "results"


def write_csv(path, rows, first=(), sort: bool = False) -> pathlib.Path:
    """``rows`` (dicts whose keys may differ) as CSV: the columns ``first``, then the
    others in order of appearance (or sorted); missing cells are empty."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rest = [k for k in dict.fromkeys(k for r in rows for k in r) if k not in first]
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, [*first, *(sorted(rest) if sort else rest)])
        w.writeheader()
        w.writerows(rows)
    return path
