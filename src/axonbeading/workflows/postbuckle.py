"""Post-buckling run: continuation of one periodic cell of the axon in mu, with a run folder that can resume.

Run folder ``out/``: ``params.json`` (parameters and software versions), ``branch.csv`` (mu,
delta_r, energy_ratio, min_eigenvalue, stable, ...; appended point by point),
``checkpoint_rank*.npz`` (resume), ``profiles.npz`` (outer surface and interface at every
point; its append-only store during the run is ``profiles.npy``), ``states.npy`` (the state at every point, one
process; the Bloch analysis reads it), ``state_mu<MU>.xdmf`` and
``final_state.xdmf`` (fields), ``onset_check/`` (the perfect-axon onset), ``summary.json``.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from ..continuation import Settings, before_issue_20, checkpointed_rows
from ..fem.forms import Discretisation
from ..fem.geometry import Domain
from ..fem.problem import AxonProblem
from ..linear import critical_point, marginal_mu
from ..model import Axon, Mode
from ..runfolder import RunFolder, check_run_options
from .onset import fem_onset

__all__ = ["run_postbuckle", "onset_from_branch", "delta_r_at", "postbuckle_figures"]


def delta_r_at(mu, delta_r, at: float) -> float:
    """``Delta r`` at ``mu = at`` on a branch (arrays ``mu``, ``delta_r`` of its points): a branch point within 1e-9,
    else the shape-preserving cubic (PCHIP) in ``log mu`` through the points, on the last part of the branch along
    which ``mu`` increases; NaN outside the branch."""
    from scipy.interpolate import PchipInterpolator

    mu, dr = np.asarray(mu, dtype=float), np.asarray(delta_r, dtype=float)
    near = np.flatnonzero(np.abs(mu / at - 1) <= 1e-9)
    if near.size:
        return float(dr[near[-1]])
    start = len(mu) - 1
    while start > 0 and mu[start - 1] < mu[start]:
        start -= 1
    s, d = np.log(mu[start:]), dr[start:]
    if len(s) < 2 or not s[0] <= math.log(at) <= s[-1]:
        return math.nan
    return float(PchipInterpolator(s, d)(math.log(at)))


def _is_number(value) -> bool:
    try:
        return math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def onset_from_branch(rows, bifurcations) -> float | None:
    """Onset ``mu`` from a branch: the first located bifurcation if any (perfect axon), else the minimum of
    the smallest eigenvalue along the branch (imperfect axon; biased by the imperfection, ~0.5 % here),
    refined by a parabola in ``log mu``; None if the smallest eigenvalue has no pronounced dip."""
    if bifurcations:
        return float(bifurcations[0])
    rows = [r for r in rows if _is_number(r["min_eigenvalue"])]  # the points with eigenvalues (eigenvalue_every)
    ev = np.array([r["min_eigenvalue"] for r in rows], dtype=float)
    if len(ev) < 3:
        return None
    i = int(np.nanargmin(ev))
    if i == 0 or i == len(ev) - 1 or ev[i] > 0.1 * np.nanmax(ev[: i + 1]):
        return None  # no pronounced dip of the smallest eigenvalue: onset not reached
    s = np.log([rows[j]["mu"] for j in (i - 1, i, i + 1)])
    c = np.polyfit(s, ev[i - 1 : i + 2], 2)
    return float(math.exp(-c[1] / (2 * c[0]))) if c[0] > 0 else float(rows[i]["mu"])


def run_postbuckle(axon: Axon, out, k: float | None = None, disc: Discretisation = Discretisation(), mu_max: float = 2000.0,
                   mu_min: float = 1.0, resume: bool = False, ds: float = 0.2, method: str = "arclength", progress=None, comm=None,
                   save_at=(), eigenvalues: bool = True, eigenvalue_every: int = 1, land_on=(), engine_rules: str = "current") -> dict:
    """Continue one cell (wave number ``k``, default the critical ``k_cr``) from mu = 1 to ``mu_max``; returns the
    summary dict (also in ``summary.json``).

    Parameters
    ----------
    axon : Axon
        The axon (its ``mu`` is the continued parameter: ignored).
    out : path
        The run folder (``runfolder``).
    k : float, optional
        The wave number of the cell (units 1/Ro; the cell is ``2 pi / k`` long); default ``k_cr`` above ``mu_min``.
    disc : Discretisation
        Mesh size ``h`` (Ro), imperfection, augmentation, cells across the cortex.
    mu_max : float
        The end of the continuation (> 1).
    save_at : sequence of float
        Values of mu at which the fields are written to ``state_mu<value>.xdmf`` (at the first accepted point at or
        beyond each value); the final state is always in ``final_state.xdmf``.
    eigenvalues, eigenvalue_every : bool, int
        ``eigenvalues=False``: no stability along the branch (the ``stable`` and eigenvalue columns stay empty; for
        the plain P2/P0 formulation, ``disc.augmentation = 0``, whose spurious negative modes past the onset would be
        taken for events); ``eigenvalue_every``: the smallest eigenvalues at every this-many-th point only (the
        inertia at every point; ``Settings.eigenvalue_every``).
    land_on : sequence of float
        Values of mu the branch has a point at (``Settings.land_on``), so that ``delta_r_at`` reads them exactly.
    engine_rules : {"current", "before_issue_20"}
        ``"before_issue_20"``: the steps of the engine before issue 20 (``continuation.before_issue_20``), for a run
        whose numbers are set by where Newton fails (the plain P2/P0 branch).

    Returns
    -------
    dict
        ``onset_mu`` (the perfect axon's FEM onset at ``k``), ``linear_mu`` (the linear ``mu(k)``),
        ``relative_difference``, ``points``, ``dofs``, ``mu_reached``, ``delta_r_final``, ``error`` (None, or why the
        continuation stopped), ...
    """
    from mpi4py import MPI

    check_run_options(ds, mu_max=mu_max)
    comm = MPI.COMM_WORLD if comm is None else comm
    out = Path(out)
    folder = RunFolder(out, comm)
    disc = dataclasses.replace(disc, cortex_cells=folder.mesh_rule(resume, disc.cortex_cells))
    mine = {**axon.parameters(), "h": disc.h, "imperfection": disc.imperfection, "augmentation": disc.augmentation,
            "cortex_cells": disc.cortex_cells, "mu_max": mu_max}
    if resume:
        k = folder.check_resume({**mine, **({} if k is None else {"k": k})}, {"augmentation": 1.0, "cortex_cells": 2}).get("k", k)
    if k is None:
        cp = critical_point(axon, mu_min=mu_min)
        if cp.k_cr is None:
            raise ValueError(f"the straight axon is stable for every mu at {axon.label()}: give --k")
        k = cp.k_cr
    mode = Mode(k)
    problem = AxonProblem(axon, Domain.cell(mode), disc, comm=comm)
    folder.write_parameters({**mine, "k": k, "mu_min": mu_min, "length": problem.domain.length}, problem.dofs)
    settings = Settings(start=1.0, stop=mu_max, ds=ds, ds_max=ds, method=method, easy_iterations=5, eigenvalues=eigenvalues,
                        eigenvalue_every=eigenvalue_every, land_on=tuple(float(v) for v in land_on),
                        switch_amplitude=2e-2 if disc.imperfection == 0 and eigenvalues else 0.0)
    if engine_rules not in ("current", "before_issue_20"):
        raise ValueError(f"engine_rules must be 'current' or 'before_issue_20', got {engine_rules!r}")
    if engine_rules == "before_issue_20":
        settings = before_issue_20(settings)
    done = checkpointed_rows(out, comm.rank) if resume else []  # the points a resume keeps
    # fields at mu up to the last kept point were written before the interruption
    pending = [v for v in sorted(float(v) for v in save_at) if not done or v > done[-1]["mu"] * (1 + 1e-9)]

    def save_fields(row):
        while pending and row["mu"] >= pending[0] * (1 - 1e-9):
            problem.write_xdmf(out / f"state_mu{pending.pop(0):g}.xdmf", row["mu"])

    branch, error = folder.follow(problem, settings, resume, progress, save_fields)
    rows = branch.points
    linear = marginal_mu(axon, mode, mu_min)
    onset = onset_from_branch(rows, branch.bifurcations)
    onset_dip = None
    if disc.imperfection > 0 and np.isfinite(linear) and mu_max >= 1.05 * linear:
        # the imperfection rounds the bifurcation: locate it on the perfect axon, same mesh and k
        onset_dip = onset if eigenvalue_every == 1 else None  # the dip needs the eigenvalues at consecutive points
        onset = fem_onset(axon, mode, disc, out / "onset_check", linear=linear, comm=comm, resume=resume)
    summary = {
        **axon.parameters(), "k": k, "h": disc.h, "imperfection": disc.imperfection, "augmentation": disc.augmentation,
        "cortex_cells": disc.cortex_cells, "onset_mu": onset, "onset_mu_imperfect_branch": onset_dip,
        "linear_mu": linear if np.isfinite(linear) else None,
        "relative_difference": (onset / linear - 1) if onset and np.isfinite(linear) else None,
        "points": len(rows), "dofs": problem.dofs, "mu_reached": rows[-1]["mu"] if rows else None,
        "delta_r_final": rows[-1]["delta_r"] if rows else None,
        "branch_csv": str(out / "branch.csv"), "error": error,
    }
    if rows:
        problem.write_xdmf(out / "final_state.xdmf", rows[-1]["mu"])
    folder.write_summary(summary)
    return summary


def postbuckle_figures(runs, out, frames: int = 60) -> tuple:
    """Figs. 5-8 (PNG and PDF) and one GIF animation per run (``frames`` frames) into ``out`` from ``postbuckle`` run
    folders ``runs`` (``ValueError`` naming a folder that cannot be read); returns the paths and the runs read
    (``runfolder.Run``)."""
    import matplotlib.pyplot as plt

    from ..io import save_animation, save_figure
    from ..plotting.postbuckling import animation, figures

    loaded = []
    for path in runs:
        try:
            loaded.append(RunFolder(path).load())
        except (OSError, KeyError, ValueError, StopIteration) as exc:
            raise ValueError(f"{path} is not a readable postbuckle run folder ({exc.__class__.__name__}: {exc})") from None
    out = Path(out)
    files = []
    for stem, fig in figures(loaded).items():
        files += [save_figure(fig, out / f"{stem}.{ext}") for ext in ("png", "pdf")]
        plt.close(fig)
    files += [save_animation(animation(run, frames=frames), out / f"animation_rho{run.summary['rho']:g}.gif") for run in loaded]
    return files, loaded
