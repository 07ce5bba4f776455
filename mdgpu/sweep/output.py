"""The results table of a sweep: one row per run, written as CSV and JSON, and a plot."""
from __future__ import annotations

import csv
import json
import math
import os

# Per-run bookkeeping columns, before the variables' and the thermo means' columns.
META = ("status", "error", "executed", "backend", "wall_s", "host", "pid", "key", "log")


def _number(value):
    for kind in (int, float):
        try:
            return kind(value)
        except (TypeError, ValueError):
            pass
    return value


def table_rows(records: list[dict], names: list[str]) -> list[dict]:
    """Flat rows: the variables (numbers where they parse), META, then mean/_err per column."""
    rows = []
    for rec in records:
        row = {n: _number(rec["variables"][n]) for n in names}
        row.update({k: rec.get(k) for k in META})
        row.update(rec.get("summary", {}))
        rows.append(row)
    return rows


def columns(rows: list[dict]) -> list[str]:
    cols = []
    for row in rows:
        cols += [c for c in row if c not in cols]
    return cols


def as_table(rows: list[dict]):
    """A pandas DataFrame when pandas is installed, else the list of dicts itself."""
    try:
        import pandas as pd
    except ImportError:
        return rows
    return pd.DataFrame(rows, columns=columns(rows))


def write_csv(rows: list[dict], path: str) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=columns(rows), restval="")
        w.writeheader()
        for row in rows:
            w.writerow({k: ("" if isinstance(v, float) and math.isnan(v) else v) for k, v in row.items()})


def write_json(rows: list[dict], meta: dict, path: str) -> None:
    def clean(v):
        return None if isinstance(v, float) and not math.isfinite(v) else v
    with open(path, "w") as fh:
        json.dump({**meta, "runs": [{k: clean(v) for k, v in r.items()} for r in rows]}, fh, indent=1)


def default_y(rows: list[dict]) -> str | None:
    means = [c for c in columns(rows) if c + "_err" in columns(rows)]
    return "Press" if "Press" in means else (means[0] if means else None)


def plot(rows: list[dict], names: list[str], x: str, y: str, path: str) -> str | None:
    """``y`` (mean with its standard error) against the variable ``x``, one line per combination
    of the other variables; PNG at ``path``. None when no finished run has ``y``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    ok = [r for r in rows if r.get("status") == "ok" and isinstance(r.get(y), float) and isinstance(r.get(x), (int, float))]
    if not ok:
        return None
    # lines by the other variables that take more than one value (constants go in the title)
    others = [n for n in names if n != x and len({r[n] for r in rows}) > 1]
    fixed = [n for n in names if n != x and n not in others]
    groups: dict = {}
    for r in ok:
        groups.setdefault(tuple(r[n] for n in others), []).append(r)
    fig = Figure(figsize=(6, 4))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    for label, rs in groups.items():
        rs.sort(key=lambda r: r[x])
        ax.errorbar([r[x] for r in rs], [r[y] for r in rs], yerr=[r.get(y + "_err") or 0.0 for r in rs],
                    marker="o", capsize=3, label=", ".join(f"{n}={v}"
                                                          for n, v in zip(others, label)) or None)
    if fixed:
        ax.set_title(", ".join(f"{n}={rows[0][n]}" for n in fixed), fontsize="small")
    ax.set_xlabel(x)
    ax.set_ylabel(f"{y} (block mean +- s.e.)")
    if others:
        ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    return path
