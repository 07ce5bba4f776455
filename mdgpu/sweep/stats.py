"""Block averages of thermo series: the mean and its standard error from contiguous blocks.

Method: the series is cut into ``nblocks`` contiguous blocks of equal length (the remainder
rows at the START are dropped, so the end of the run always counts); the mean is the mean of
the block means, the standard error their standard deviation (ddof=1) / sqrt(nblocks). The
error is meaningful when a block is longer than the correlation time of the column.
"""
from __future__ import annotations

import math

import numpy as np


def block_mean_error(x, nblocks: int = 5) -> tuple[float, float]:
    """(mean, standard error) of the series ``x``; error NaN with fewer rows than blocks."""
    x = np.asarray(x, dtype=float)
    nb = max(2, int(nblocks))
    n = len(x) // nb * nb
    if n < nb:
        return (float(x.mean()) if len(x) else math.nan), math.nan
    means = x[len(x) - n:].reshape(nb, -1).mean(axis=1)
    return float(means.mean()), float(means.std(ddof=1) / math.sqrt(nb))


def production_rows(thermo: dict) -> dict:
    """The rows averaged: those of the script's LAST run command, without its first row
    (the set-up state of that run, not a step it took)."""
    return {k: np.asarray(v, dtype=float)[1:] for k, v in thermo.items()}


def summarize(thermo: dict, nblocks: int = 5) -> dict:
    """{column: mean, column_err: standard error, n_rows: rows used} of one run's thermo table."""
    rows = production_rows(thermo)
    out = {}
    for col, series in rows.items():
        if col == "Step":
            continue
        out[col], out[col + "_err"] = block_mean_error(series, nblocks)
    out["n_rows"] = len(next(iter(rows.values()))) if rows else 0
    return out
