"""Ground truth files: the true snapshot (memory index) of each current view (query index), 5.1.

Two forms, told apart by the number of fields in the first data row:

* **one column**: one memory index per line, the k-th index (counting from
  0) for query k; there must be exactly one per query;
* **two columns** ``query, memory``: one row per query, in any order;
  every query 0 .. |C| - 1 needs exactly one row.

Fields are separated by a comma or by white space (tabs, spaces).  The
first non-blank line is a header when none of its fields is an integer
(``query,memory``, ``g``); lines starting with ``#`` are comments; a
UTF-8 byte order mark is skipped.  Blank lines are ignored, except between
the indices of the one-column form, where a missing value would silently
renumber the queries after it.

One true snapshot per query: the metrics count a hypothesis within epsilon
snapshots of it as correct (5.1); a query listed twice is an error, not a
second true snapshot.  Every bad row is a one-line
:class:`omnicam.errors.UserError` naming the file and line: a field that is
not an integer, a negative index, an index outside the matrix (queries
0 .. |C| - 1, snapshots 0 .. |M| - 1), a duplicate query, a row with
another number of fields than the first.
"""

import re

import numpy as np

from omnicam.errors import UserError

__all__ = ["read_ground_truth", "MAX_GROUND_TRUTH_BYTES"]

MAX_GROUND_TRUTH_BYTES = 256 << 20   # 10^7 queries are ~100 MB; more is not a ground truth file
_INTEGER = re.compile(r"^[+-]?[0-9]+$")


def _fields(line):
    return [f.strip() for f in line.split(",")] if "," in line else line.split()


def _read_lines(path):
    try:
        with open(path, "rb") as f:
            raw = f.read(MAX_GROUND_TRUTH_BYTES + 1)
    except OSError as e:
        raise UserError(f"{path}: cannot read the ground truth ({e.strerror})") from None
    if len(raw) > MAX_GROUND_TRUTH_BYTES:
        raise UserError(f"{path}: larger than {MAX_GROUND_TRUTH_BYTES} bytes: not a ground truth file")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise UserError(f"{path}: not a text file (a binary file?)") from None
    return text.splitlines()


def _index(path, n, field, what, limit):
    if not _INTEGER.match(field):
        raise UserError(f"{path}: line {n}: {what} index {field!r} is not an integer")
    value = int(field)
    if value < 0:
        raise UserError(f"{path}: line {n}: {what} index {value} is negative")
    if value >= limit:
        counted = {"query": "queries (current views)", "memory": "memory snapshots"}[what]
        raise UserError(f"{path}: line {n}: {what} index {value} is out of range 0 .. {limit - 1} "
                        f"({limit} {counted})")
    return value


def _rows(path, lines):
    """(line number, fields) of the data rows, after header and comments; blank lines as (n, None)."""
    rows = []
    header_done = False
    for n, line in enumerate(lines, start=1):
        text = line.strip()
        if text.startswith("#"):
            continue
        if not text:
            rows.append((n, None))
            continue
        fields = _fields(text)
        if not header_done:
            header_done = True
            if not any(_INTEGER.match(f) for f in fields):
                continue
        rows.append((n, fields))
    while rows and rows[-1][1] is None:
        rows.pop()
    return rows


def read_ground_truth(path, n_memory, n_current):
    """(n_current,) int64: the true memory index of each query, from a ground truth file (module docstring).

    Raises :class:`omnicam.errors.UserError` naming the file (and line) for anything else.
    """
    rows = _rows(path, _read_lines(path))
    data = [(n, f) for n, f in rows if f is not None]
    if not data:
        raise UserError(f"{path}: no ground truth rows")
    columns = len(data[0][1])
    if columns not in (1, 2):
        raise UserError(f"{path}: line {data[0][0]}: {columns} fields; expected one memory index per line or "
                        "two columns query,memory")
    for n, f in data:
        if len(f) != columns:
            raise UserError(f"{path}: line {n}: {len(f)} field(s), but the first row has {columns}")
    if columns == 1:
        blank = next((n for n, f in rows if f is None), None)
        if blank is not None:
            raise UserError(f"{path}: line {blank}: blank line between the indices (a missing value?); one "
                            "memory index per query, the k-th line for query k")
        if len(data) != n_current:
            raise UserError(f"{path}: {len(data)} memory indices for {n_current} queries (current views)")
        return np.array([_index(path, n, f[0], "memory", n_memory) for n, f in data], dtype=np.int64)
    g = np.full(n_current, -1, dtype=np.int64)
    first = {}
    for n, (q, m) in data:
        q = _index(path, n, q, "query", n_current)
        if q in first:
            raise UserError(f"{path}: line {n}: query {q} is listed again (first on line {first[q]}); one true "
                            "memory index per query")
        first[q] = n
        g[q] = _index(path, n, m, "memory", n_memory)
    missing = np.flatnonzero(g < 0)
    if missing.size:
        more = f" and {missing.size - 1} more" if missing.size > 1 else ""
        raise UserError(f"{path}: no row for query {missing[0]}{more}; every query 0 .. {n_current - 1} "
                        "needs one")
    return g
