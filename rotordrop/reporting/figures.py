"""What every figure of the report is drawn with: matplotlib set up once (no display, SVG
text kept as text), a figure as inline SVG, and the envelope that keeps a dense trace's peaks."""

from __future__ import annotations

import io

import numpy as np


def pyplot():
    """matplotlib's pyplot, set up for the report (Agg, 8 pt, light grids, SVG text as
    text)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 8, "axes.grid": True, "grid.alpha": 0.3,
                         "svg.fonttype": "none", "figure.dpi": 100})
    return plt


def svg(fig) -> str:
    """A figure as inline SVG text (no XML prologue), closed afterwards."""
    plt = pyplot()
    buffer = io.StringIO()
    fig.savefig(buffer, format="svg", bbox_inches="tight")
    plt.close(fig)
    text = buffer.getvalue()
    return text[text.index("<svg"):]


def envelope(t, v, bins=1500):
    """Min/max envelope of a dense trace, so that peaks survive the decimation."""
    if len(t) <= 2 * bins:
        return t, v, v
    edges = np.linspace(0, len(t), bins + 1).astype(int)
    tt = t[edges[:-1]]
    lo = np.minimum.reduceat(v, edges[:-1])
    hi = np.maximum.reduceat(v, edges[:-1])
    return tt, lo, hi
