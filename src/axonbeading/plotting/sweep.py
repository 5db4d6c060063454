"""Phase diagrams of a sweep (``workflows.sweep``): one figure per reported quantity over the sweep's axes.

Two varying parameters: a map (one cell per task, the value written in it; failed tasks hatched);
one: a curve (log axes for a parameter stepped in its log, e.g. the depolymerisation rate); none or more than
two: no figure (``sweep.csv`` holds everything).  The post-buckling onset is drawn beside its relative difference to
the linear ``mu(k)`` of the same cell; over one parameter, the poroelastic onset time beside the times at which the
drained and the undrained thresholds are crossed.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..parameters import PARAMETERS

__all__ = ["FIGURES", "phase_map", "write_phase_diagrams"]

#: Per task kind: (file stem, column, label) of each map.
FIGURES = {
    "critical": [("mu_cr", "mu_cr", r"$\mu_{cr}$"), ("wavelength", "wavelength", r"critical wavelength $2\pi/k_{cr}$ ($R_o$)")],
    "postbuckle": [("bead_spacing", "bead_spacing", r"bead spacing $2\pi/k$ ($R_o$)"),
                   ("delta_r_final", "delta_r_final", r"$\Delta r / R_o$ at the end")],
    "bloch": [("stable_mu_min", "stable_mu_min", r"smallest Bloch-stable $\mu$"),
              ("first_unstable_mu", "first_unstable_mu", r"first Bloch-unstable $\mu$")],
    "criticality": [("coefficient", "coefficient", r"cubic coefficient $b$ of the normal form ($< 0$: abrupt onset)"),
                    ("amplitude_coefficient", "amplitude_coefficient", r"$C$ of $\Delta r \approx C \sqrt{\mu/\mu_c - 1}$")],
    "poro": [("onset_time", "onset_time", r"onset time $t/\tau$ ($\Delta r$ = onset_delta_r)"),
             ("delta_r_final", "delta_r_final", r"$\Delta r / R_o$ at the end")],
    "damage": [("onset", "onset", "FEM onset"), ("n_beads", "n_beads", "beads at the end"),
               ("spacing_ratio", "spacing_ratio", r"mean spacing / $(2\pi/k_{cr})$ at the end")],
}


def _positions(values):
    """Where the cells of a swept parameter go: its values, or 0, 1, ... for words (``profile``, ``continue``)."""
    words = any(isinstance(v, str) for v in values)
    return (np.arange(len(values), dtype=float) if words else np.asarray(values, dtype=float)), words


def _edges(values):
    v = _positions(values)[0]
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def _value(row, column):
    v = row.get(column)
    try:
        return float(v) if v not in (None, "") else math.nan
    except (TypeError, ValueError):
        return math.nan


def phase_map(ax, rows, axes, grid, column, label, fmt="{:.4g}", missing="-"):
    """Draw ``column`` of ``rows`` over the two ``axes`` (``grid[axis]``: the values) on ``ax``: one cell per task, its value
    written in it (``missing`` where the task has none)."""
    x, y = axes
    X, Y = grid[x], grid[y]
    (px, x_words), (py, y_words) = _positions(X), _positions(Y)
    Z = np.full((len(Y), len(X)), math.nan)
    failed = np.zeros_like(Z, dtype=bool)
    for row in rows:
        i, j = Y.index(row[y]), X.index(row[x])
        Z[i, j] = _value(row, column)
        failed[i, j] = row["status"] != "ok"
    mesh = ax.pcolormesh(_edges(X), _edges(Y), np.ma.masked_invalid(Z), cmap="viridis", shading="flat")
    ax.figure.colorbar(mesh, ax=ax, label=label)
    if Z.size <= 144:
        finite = Z[np.isfinite(Z)]
        mid = 0.5 * (finite.min() + finite.max()) if finite.size else 0.0
        for i, yv in enumerate(py):
            for j, xv in enumerate(px):
                text = "failed" if failed[i, j] else (missing if not np.isfinite(Z[i, j]) else fmt.format(Z[i, j]))
                ax.text(xv, yv, text, ha="center", va="center", fontsize=7, color="white" if Z[i, j] < mid else "black")
    for i, j in zip(*np.nonzero(failed)):
        ex, ey = _edges(X), _edges(Y)
        ax.fill_between(ex[j:j + 2], ey[i], ey[i + 1], facecolor="none", edgecolor="0.5", hatch="//", linewidth=0)
    if x_words:
        ax.set_xticks(px, X)
    if y_words:
        ax.set_yticks(py, Y)
    ax.set_xlabel(PARAMETERS[x].tex)
    ax.set_ylabel(PARAMETERS[y].tex)
    return mesh


def _curve(ax, rows, axis, column, label):
    xs = [row[axis] for row in rows]
    ys = [_value(row, column) for row in rows]
    ax.plot(xs, ys, "o-")
    bad = [(xv, 0) for xv, row in zip(xs, rows) if row["status"] != "ok"]
    if bad:
        ax.plot(*zip(*bad), "rx", label="failed")
        ax.legend()
    ax.set_xlabel(PARAMETERS[axis].tex)
    ax.set_ylabel(label)
    _log_x(ax, axis, xs)


def _log_x(ax, axis, xs) -> None:
    """A log x axis for a parameter stepped in its log (``PARAMETERS[axis].scale``) when every value is a positive number."""
    if PARAMETERS[axis].scale == "log" and all(isinstance(x, (int, float)) and x > 0 for x in xs):
        ax.set_xscale("log")


def _figures(spec):
    figs = list(FIGURES[spec.task])
    if spec.task == "postbuckle":
        figs += [(f"delta_r_at_{mu:g}", f"delta_r_at_{mu:g}", rf"$\Delta r / R_o$ at $\mu = {mu:g}$") for mu in spec.delta_r_at]
    return figs


def write_phase_diagrams(out, spec, rows) -> list[Path]:
    """The phase diagrams of a sweep into ``out`` (PNG and PDF); [] unless one or two parameters vary."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io import save_figure

    out = Path(out)
    axes = spec.axes
    if len(axes) not in (1, 2):
        return []
    files = []

    def save(fig, stem):
        fig.tight_layout()
        files.extend(save_figure(fig, out / f"{stem}.{ext}") for ext in ("png", "pdf"))
        plt.close(fig)

    for stem, column, label in _figures(spec):
        fig, ax = plt.subplots(figsize=(5.2, 4.0))
        if len(axes) == 2:
            phase_map(ax, rows, axes, spec.grid, column, label)
        else:
            _curve(ax, rows, axes[0], column, label)
        ax.set_title(label, fontsize=9)
        save(fig, stem)
    if spec.task == "postbuckle":
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.0))
        onset, rel = r"FEM onset $\mu$", r"FEM onset / linear $\mu(k)$ - 1"
        if len(axes) == 2:
            phase_map(a1, rows, axes, spec.grid, "onset_mu", onset, fmt="{:.5g}", missing="> mu_max")
            phase_map(a2, rows, axes, spec.grid, "relative_difference", rel, fmt="{:+.1e}", missing="> mu_max")
        else:
            _curve(a1, rows, axes[0], "onset_mu", onset)
            a1.plot([r[axes[0]] for r in rows], [_value(r, "linear_mu") for r in rows], "k--", label=r"linear $\mu(k)$")
            a1.legend()
            _curve(a2, rows, axes[0], "relative_difference", rel)
        a1.set_title("onset: finite elements", fontsize=9)
        a2.set_title("against the linear analysis at the same k", fontsize=9)
        save(fig, "onset")
    if spec.task == "poro" and len(axes) == 1:
        fig, ax = plt.subplots(figsize=(5.6, 4.2))
        xs = [r[axes[0]] for r in rows]
        for column, style, label in (("onset_time", "o-", r"onset ($\Delta r$ = onset_delta_r)"),
                                     ("drained_time", "b:", "drained threshold crossed"),
                                     ("undrained_time", "r--", "undrained threshold crossed")):
            ys = [_value(r, column) for r in rows]
            ax.plot(xs, ys, style, label=label)
        _log_x(ax, axes[0], xs)
        ax.set_yscale("log")
        ax.set_xlabel(PARAMETERS[axes[0]].tex)
        ax.set_ylabel(r"$t/\tau$")
        ax.legend(fontsize=8)
        ax.set_title("beads in time: the onset between the drained and the undrained thresholds", fontsize=9)
        save(fig, "onset_times")
    return files
