"""Where the benchmark scripts write their tables (benchmarks/results/)."""

from __future__ import annotations

import csv
import pathlib
import time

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


def spin(n: int = 6_000_000) -> float:
    """Seconds of a pure-Python CPU loop (no memory traffic): how fast the machine is right
    now (this shared machine drifts by up to ~1.5× within minutes)."""
    t0 = time.perf_counter()
    x = 0
    for i in range(n):
        x += i & 7
    return time.perf_counter() - t0
