"""Small matplotlib helpers that save real work: a thermo panel and an RDF overlay."""
from __future__ import annotations

import numpy as np


def _plt():
    from .errors import optional_import
    return optional_import("matplotlib.pyplot", "analysis", "plotting")


def thermo_panel(table, columns=None, x="Step", axes=None):
    """One stacked axis per thermo column against ``x``; returns the axes."""
    plt = _plt()
    columns = [c for c in (columns or table.keys()) if c != x]
    if axes is None:
        _, axes = plt.subplots(len(columns), 1, sharex=True, figsize=(6, 1.8 * len(columns)), squeeze=False)
        axes = axes[:, 0]
    for ax, c in zip(axes, columns):
        ax.plot(table[x], table[c], lw=1)
        ax.set_ylabel(c)
    axes[-1].set_xlabel(x)
    return axes


def rdf_overlay(curves, labels, ax=None, diff=True):
    """Overlay g(r) curves [(r, g), ...]; with ``diff`` a lower panel shows g - g_first."""
    plt = _plt()
    if ax is None:
        if diff and len(curves) > 1:
            _, (ax, axd) = plt.subplots(2, 1, sharex=True, figsize=(6, 5), gridspec_kw={"height_ratios": [3, 1]})
        else:
            _, ax = plt.subplots(figsize=(6, 4))
            axd = None
    else:
        axd = None
    for (r, g), lab in zip(curves, labels):
        ax.plot(r, g, label=lab, lw=1.2)
    ax.set_ylabel("g(r)")
    ax.legend()
    if axd is not None:
        r0, g0 = curves[0]
        for (r, g), lab in zip(curves[1:], labels[1:]):
            axd.plot(r, np.asarray(g) - np.asarray(g0), lw=1, label=f"{lab} - {labels[0]}")
        axd.axhline(0, color="k", lw=0.5)
        axd.set_ylabel("difference")
        axd.set_xlabel("r (sigma)")
    else:
        ax.set_xlabel("r (sigma)")
    return ax


class offscreen:
    """The two pyplot calls the report writers use, on figures that belong to no pyplot
    backend: writing a PNG never switches a notebook's backend (inline plots stay inline) and
    never opens a window."""

    _FIGURE_KEYS = ("figsize", "dpi", "layout", "constrained_layout")

    @staticmethod
    def subplots(nrows=1, ncols=1, **kwargs):
        from matplotlib.figure import Figure
        fig = Figure(**{k: kwargs.pop(k) for k in offscreen._FIGURE_KEYS if k in kwargs})
        return fig, fig.subplots(nrows, ncols, **kwargs)

    @staticmethod
    def close(fig):
        fig.clear()
