"""The text of the small CSV files the package reads (measured histories, MIP exports).

One reading for both: the file is read as UTF-8 with an optional byte-order mark (Excel's
"CSV UTF-8" writes one; it is stripped), empty lines and lines starting with ``#`` are
skipped, and the delimiter is the one of ``,``, ``;`` and tab that the header row holds
most of (``,`` when it holds none: a one-column file). Every line keeps its number in the
file, so that a message can name it.
"""

from __future__ import annotations

import csv
from pathlib import Path

__all__ = ["DELIMITERS", "read_lines", "read_header", "sniff_delimiter", "split_line",
           "decimal_comma_hint"]

#: the delimiters recognised, in the order that breaks a tie
DELIMITERS = (",", ";", "\t")


def read_lines(path, what: str) -> list[tuple[int, str]]:
    """``(line number, text)`` of the lines of ``path`` that hold data or a header.

    ``what`` names the file in the messages (e.g. ``"MIP file"``). ``ValueError`` naming
    the file if it cannot be read or decoded as UTF-8.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as err:
        raise ValueError(f"{path}: cannot read the {what} ({err})") from err
    return [(k + 1, ln) for k, ln in enumerate(text.splitlines())
            if ln.strip() and not ln.lstrip().startswith("#")]


def read_header(path, what: str, empty: str):
    """The lines of ``path`` (:func:`read_lines`) read as a table: ``(header cells,
    delimiter, the header's line number, the data lines)``; ``ValueError("{path}:
    {empty}")`` if it has no line at all."""
    lines = read_lines(path, what)
    if not lines:
        raise ValueError(f"{Path(path)}: {empty}")
    head_no, head = lines[0]
    delimiter = sniff_delimiter(head)
    return split_line(head, delimiter), delimiter, head_no, lines[1:]


def sniff_delimiter(header: str) -> str:
    """The delimiter of a file whose header row is ``header``: the most frequent of
    :data:`DELIMITERS` in it (``,`` if none occurs)."""
    return max(DELIMITERS, key=header.count)


def split_line(line: str, delimiter: str) -> list[str]:
    """The cells of one line, stripped of surrounding blanks (CSV quoting understood)."""
    return [c.strip() for c in next(csv.reader([line], delimiter=delimiter))]


def decimal_comma_hint(cell: str) -> str:
    """``"; decimal commas are not read: write 0.5, not 0,5"`` if ``cell`` looks like a
    number with a decimal comma, else ``""`` (for a 'not a number' message)."""
    try:
        float(cell.replace(",", ".", 1))
    except ValueError:
        return ""
    return "; decimal commas are not read: write 0.5, not 0,5" if "," in cell else ""
