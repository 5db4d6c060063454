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
import json
import math
from importlib.metadata import version
from pathlib import Path

import numpy as np

from ..continuation import ContinuationError, Settings, checkpointed_rows, continuation
from ..fem.forms import Discretisation
from ..fem.geometry import Domain
from ..fem.problem import AxonProblem
from ..io import AppendableArray, save_npz, write_json
from ..linear import critical_point, marginal_mu
from ..model import Axon, Mode

from .onset import fem_onset

__all__ = ["run_postbuckle", "onset_from_branch", "Profiles", "States", "read_states", "continue_with_profiles", "check_resume",
           "resumed_cortex_cells", "delta_r_at"]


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


def _finite(value) -> bool:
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
    rows = [r for r in rows if _finite(r["min_eigenvalue"])]  # the points with eigenvalues (eigenvalue_every)
    ev = np.array([r["min_eigenvalue"] for r in rows], dtype=float)
    if len(ev) < 3:
        return None
    i = int(np.nanargmin(ev))
    if i == 0 or i == len(ev) - 1 or ev[i] > 0.1 * np.nanmax(ev[: i + 1]):
        return None  # no pronounced dip of the smallest eigenvalue: onset not reached
    s = np.log([rows[j]["mu"] for j in (i - 1, i, i + 1)])
    c = np.polyfit(s, ev[i - 1 : i + 2], 2)
    return float(math.exp(-c[1] / (2 * c[0]))) if c[0] > 0 else float(rows[i]["mu"])


class Profiles:
    """Deformed outer surface and interface at every accepted point.

    Appended to ``profiles.npy`` (one record ``[value, outer, interface]`` per point, O(1) each) and
    exported to ``profiles.npz`` (``name`` (the continued parameter, ``mu`` by default), ``outer``,
    ``interface``) by ``export``.  Appended before
    the point's checkpoint, so after a crash the store may hold one point more than the
    checkpoint: a resume keeps the first ``keep`` (the checkpointed points)."""

    def __init__(self, out: Path, n_outer: int, n_interface: int, rank: int, keep: int = 0, name: str = "mu"):
        self.out, self.rank, self.n, self.name = Path(out), rank, (n_outer, n_interface), name
        self.store = None
        if rank == 0:
            path = self.out / "profiles.npy"
            if not keep:
                path.unlink(missing_ok=True)
            self.store = AppendableArray(path, (1 + 2 * (n_outer + n_interface),))
            self.store.truncate(keep)

    def add(self, mu, outer, interface) -> None:
        if self.store is not None:
            self.store.append(np.concatenate([[mu], outer.ravel(), interface.ravel()]))

    def export(self) -> None:
        """Write ``profiles.npz`` from the store."""
        if self.store is None:
            return
        rec = self.store.read()
        n_o, n_i = self.n
        save_npz(self.out / "profiles.npz", **{self.name: rec[:, 0]}, outer=rec[:, 1:1 + 2 * n_o].reshape(-1, n_o, 2),
                 interface=rec[:, 1 + 2 * n_o:].reshape(-1, n_i, 2))


class States:
    """The full state at every accepted point, ``states.npy`` (one record ``[value, w...]`` per point, append-only;
    periodic cells on one process only: under MPI the state is distributed, and a tethered axon has no Bloch
    analysis).  The Bloch analysis of a run's states reads it (``read_states``); a resume keeps the first ``keep``
    records, as ``Profiles``."""

    FILE = "states.npy"

    def __init__(self, out: Path, size: int, comm, keep: int = 0, store: bool = True):
        self.store = None
        if comm.size == 1 and store:
            path = Path(out) / self.FILE
            if not keep:
                path.unlink(missing_ok=True)
            self.store = AppendableArray(path, (1 + size,))
            self.store.truncate(keep)

    def add(self, value, state) -> None:
        if self.store is not None:
            self.store.append(np.concatenate([[value], state]))


def read_states(out) -> tuple:
    """``(values, states)`` of a run folder's ``states.npy`` (``ValueError`` if the run stored none)."""
    path = Path(out) / States.FILE
    if not path.exists():
        raise ValueError(f"{out} has no stored states ({States.FILE}): runs before issue 11 and MPI runs have none; "
                         "run postbuckle again (one process) or leave out --run")
    rec = np.load(path, mmap_mode="r")
    return np.array(rec[:, 0]), rec[:, 1:]


def continue_with_profiles(problem, settings: Settings, out: Path, resume: bool, comm, progress=None, extra=None):
    """Run the engine on ``problem`` into ``out``, recording the surfaces at every point (``Profiles``, keyed by the
    continued parameter) and the states (``States``); ``extra(row)`` runs at each point before ``progress(row)``.
    Returns ``(branch, error)``: a ``ContinuationError`` is kept as its message with the points accepted so far."""
    name = problem.parameter.name
    done = checkpointed_rows(out, comm.rank) if resume else []
    outer, inner = problem.curve("outer"), problem.curve("interface")
    profiles = Profiles(out, len(outer), len(inner), comm.rank, keep=len(done), name=name)
    states = States(out, problem.get_state().size, comm, keep=len(done), store=problem.domain.periodic)  # Bloch: cells only

    def on_point(row):
        profiles.add(row[name], problem.curve("outer"), problem.curve("interface"))
        states.add(row[name], problem.get_state())
        if extra is not None:
            extra(row)
        if progress is not None:
            progress(row)

    error = None
    try:
        branch = continuation(problem, settings, out, resume=resume, rank=comm.rank, columns=problem.columns, progress=on_point)
    except ContinuationError as exc:
        error, branch = str(exc), exc.branch
    profiles.export()
    return branch, error


def resumed_cortex_cells(params_file: Path, resume: bool, default: int) -> int:
    """The mesh rule of a run being resumed (cells across the cortex; 2 for runs before issue 11, which had no
    ``cortex_cells``), else ``default``: a resume continues on the run's own mesh."""
    if resume and Path(params_file).exists():
        return int(json.loads(Path(params_file).read_text())["parameters"].get("cortex_cells", 2))
    return default


def check_resume(params_file: Path, mine: dict, defaults: dict | None = None) -> dict:
    """The saved parameters of a run folder; ``ValueError`` (one line) if a resume would change any of ``mine``.
    ``defaults``: values of keys that older run folders do not have."""
    saved = {**(defaults or {}), **json.loads(params_file.read_text())["parameters"]}

    def same(a, b):
        if isinstance(a, (int, float)) and isinstance(b, (int, float)):
            return math.isclose(a, b)
        return a == b

    diff = [key for key, v in mine.items() if key not in saved or not same(saved[key], v)]
    if diff:
        raise ValueError(f"--resume with parameters different from the run in {params_file.parent}: {', '.join(diff)}")
    return saved


def _check_resume(params_file: Path, mine: dict, k):
    saved = check_resume(params_file, {**mine, **({} if k is None else {"k": k})}, defaults={"augmentation": 1.0, "cortex_cells": 2})
    return saved["k"]


def run_postbuckle(axon: Axon, out, k: float | None = None, disc: Discretisation = Discretisation(), mu_max: float = 2000.0,
                   mu_min: float = 1.0, resume: bool = False, ds: float = 0.2, method: str = "arclength", progress=None, comm=None,
                   save_at=(), eigenvalues: bool = True, eigenvalue_every: int = 1, land_on=()) -> dict:
    """Continue one cell (wave number ``k``, default the critical ``k_cr``) from mu = 1 to ``mu_max``; returns the
    summary dict (also in ``summary.json``).

    ``mu_min``: the linear threshold is the smallest neutral mu above it (``linear``).  ``save_at``:
    values of mu at which the fields are written to ``state_mu<value>.xdmf`` (at the first accepted
    point at or beyond each value); the final state is always in ``final_state.xdmf``.  ``eigenvalues=False``: no
    stability along the branch (the ``stable`` and eigenvalue columns stay empty; for the plain P2/P0 formulation,
    ``disc.augmentation = 0``, whose spurious negative modes past the onset would be taken for events);
    ``eigenvalue_every``: the smallest eigenvalues at every this-many-th point only (the inertia at every point; events
    are located with the eigenvalues), ``Settings.eigenvalue_every``.  ``land_on``: values of mu the branch has a
    point at (``Settings.land_on``), so that ``delta_r_at`` reads them exactly rather than between points.
    """
    from mpi4py import MPI

    if not mu_max > 1.0:
        raise ValueError(f"mu-max must be > 1 (the continuation starts at mu = 1), got {mu_max:g}")
    if not 1e-4 <= ds <= 10.0:
        raise ValueError(f"ds must be in [1e-4, 10] (the smallest step is 1e-4), got {ds:g}")
    comm = MPI.COMM_WORLD if comm is None else comm
    out = Path(out)
    params_file = out / "params.json"
    mine = {**axon.parameters(), "h": disc.h, "imperfection": disc.imperfection, "augmentation": disc.augmentation,
            "cortex_cells": disc.cortex_cells, "mu_max": mu_max}
    disc = dataclasses.replace(disc, cortex_cells=resumed_cortex_cells(params_file, resume, disc.cortex_cells))
    mine["cortex_cells"] = disc.cortex_cells
    if resume and params_file.exists():
        k = _check_resume(params_file, mine, k)
    if k is None:
        cp = critical_point(axon, mu_min=mu_min)
        if cp.k_cr is None:
            raise ValueError(f"the straight axon is stable for every mu at {axon.label()}: give --k")
        k = cp.k_cr
    mode = Mode(k)
    problem = AxonProblem(axon, Domain.cell(mode), disc, comm=comm)
    if comm.rank == 0:
        versions = {name: version(name) for name in ("axonbeading", "dolfinx-solver-real", "numpy", "scipy")}
        write_json(params_file, {"parameters": {**mine, "k": k, "mu_min": mu_min, "length": problem.domain.length},
                                 "dofs": problem.dofs, "mpi_processes": comm.size, "versions": versions})
    settings = Settings(start=1.0, stop=mu_max, ds=ds, ds_max=ds, method=method, easy_iterations=5, eigenvalues=eigenvalues,
                        eigenvalue_every=eigenvalue_every, land_on=tuple(float(v) for v in land_on),
                        switch_amplitude=2e-2 if disc.imperfection == 0 and eigenvalues else 0.0)
    done = checkpointed_rows(out, comm.rank) if resume else []  # the points a resume keeps
    # fields at mu up to the last kept point were written before the interruption
    pending = [v for v in sorted(float(v) for v in save_at) if not done or v > done[-1]["mu"] * (1 + 1e-9)]

    def save_fields(row):
        while pending and row["mu"] >= pending[0] * (1 - 1e-9):
            problem.write_xdmf(out / f"state_mu{pending.pop(0):g}.xdmf", row["mu"])

    branch, error = continue_with_profiles(problem, settings, out, resume, comm, progress, save_fields)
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
        "cortex_cells": disc.cortex_cells, "onset_mu": onset, "onset_mu_imperfect_branch": onset_dip, "linear_mu": linear if np.isfinite(linear) else None,
        "relative_difference": (onset / linear - 1) if onset and np.isfinite(linear) else None,
        "points": len(rows), "dofs": problem.dofs, "mu_reached": rows[-1]["mu"] if rows else None,
        "delta_r_final": rows[-1]["delta_r"] if rows else None,
        "branch_csv": str(out / "branch.csv"), "error": error,
    }
    if rows:
        problem.write_xdmf(out / "final_state.xdmf", rows[-1]["mu"])
    if comm.rank == 0:
        write_json(out / "summary.json", summary)
    return summary

