"""Post-buckling run: continuation of the FEM axon in mu, with a run folder that can resume.

Run folder ``out/``: ``params.json`` (parameters and software versions),
``branch.csv`` (mu, delta_r, energy_ratio, min_eigenvalue, stable, ...),
``checkpoint_rank*.npz`` (resume), ``summary.json``.
"""

from __future__ import annotations

import json
import math
from importlib.metadata import version
from pathlib import Path

import numpy as np

from ..continuation import ContinuationError, Settings, load_checkpoint, run_continuation
from ..io import save_npz, write_json
from ..stability import critical_point, marginal_mu
from .axon import AxonFEM, FEMParams

__all__ = ["run_postbuckle", "onset_from_branch", "pitchfork_fit", "COLUMNS"]

COLUMNS = ["mu", "delta_r", "energy_ratio", "min_eigenvalue", "stable", "negative_eigenvalues", "cortex_bulge", "cortex_neck", "newton_iterations", "step",
           "eigenvalues"]


def onset_from_branch(rows, crossings):
    """Onset ``mu`` from a branch: the located zero crossing of the smallest eigenvalue if any
    (perfect axon), else the minimum of the smallest eigenvalue along the branch (imperfect
    axon; biased by the imperfection, ~0.5 % here), refined by a parabola in ``log mu``."""
    if crossings:
        return float(crossings[0])
    ev = np.array([r["min_eigenvalue"] for r in rows], dtype=float)
    if len(ev) < 3 or not np.isfinite(ev).any():
        return None
    i = int(np.nanargmin(ev))
    if i == 0 or i == len(ev) - 1 or ev[i] > 0.1 * np.nanmax(ev[: i + 1]):
        return None  # no pronounced dip of the smallest eigenvalue: onset not reached
    s = np.log([rows[j]["mu"] for j in (i - 1, i, i + 1)])
    c = np.polyfit(s, ev[i - 1 : i + 2], 2)
    return float(math.exp(-c[1] / (2 * c[0]))) if c[0] > 0 else float(rows[i]["mu"])


def run_postbuckle(rho, lambda_a, out, k=None, h=0.0354, mu_max=2000.0, imperfection=2.5e-5, resume=False,
                   ds=0.2, method="arclength", progress=None, comm=None, save_at=()):
    """Continue from mu = 1 to ``mu_max``; returns the summary dict (also in ``summary.json``).

    ``save_at``: values of mu at which the fields are written to ``state_mu<value>.xdmf`` (at the
    first accepted point at or beyond each value); the final state is always in ``final_state.xdmf``.
    """
    from mpi4py import MPI

    comm = comm or MPI.COMM_WORLD
    out = Path(out)
    params_file = out / "params.json"
    if resume and params_file.exists():
        saved = json.loads(params_file.read_text())["parameters"]
        mine = {"rho": rho, "lambda_a": lambda_a, "h": h, "imperfection": imperfection, "mu_max": mu_max}
        diff = [key for key, v in mine.items() if not math.isclose(saved[key], v)]
        if diff or (k is not None and not math.isclose(saved["k"], k)):
            raise ValueError(f"--resume with parameters different from the run in {out}: {', '.join(diff or ['k'])}")
        k = saved["k"]
    if k is None:
        cp = critical_point(rho, lambda_a)
        if cp.k_cr is None:
            raise ValueError(f"the straight axon is stable for every mu at rho = {rho:g}, lambda_a = {lambda_a:g}: give --k")
        k = cp.k_cr
    fem_params = FEMParams(rho, lambda_a, k, h=h, imperfection=imperfection)
    problem = AxonFEM(fem_params, comm=comm)
    if comm.rank == 0:
        versions = {name: version(name) for name in ("axonbeading", "dolfinx-solver-real", "numpy", "scipy")}
        write_json(params_file, {"parameters": {"rho": rho, "lambda_a": lambda_a, "k": k, "h": h, "imperfection": imperfection,
                                                "mu_max": mu_max, "length": fem_params.length},
                                 "dofs": problem.W.dofmap.index_map.size_global, "mpi_processes": comm.size, "versions": versions})
    settings = Settings(lam_start=1.0, lam_max=mu_max, ds=ds, ds_max=ds, method=method, easy_iterations=5,
                        switch_amplitude=2e-2 if imperfection == 0 else 0.0)
    ckpt = out / f"checkpoint_rank{comm.rank}.npz"
    done = load_checkpoint(ckpt).rows if resume and ckpt.exists() else []  # the points a resume keeps
    profiles = _Profiles(out / "profiles.npz", comm.rank, keep=len(done))
    # fields at mu up to the last kept point were written before the interruption
    pending = [v for v in sorted(float(v) for v in save_at) if not done or v > done[-1]["mu"] * (1 + 1e-9)]

    def on_point(row):
        profiles.add(row["mu"], problem.curve("outer"), problem.curve("interface"))
        while pending and row["mu"] >= pending[0] * (1 - 1e-9):
            problem.write_xdmf(out / f"state_mu{pending.pop(0):g}.xdmf")
        if progress is not None:
            progress(row)

    error = None
    try:
        rows, crossings = run_continuation(problem, settings, out, resume=resume, rank=comm.rank, columns=COLUMNS, progress=on_point)
    except ContinuationError as exc:
        error = str(exc)
        st = load_checkpoint(ckpt)
        rows, crossings = st.rows, st.crossings
    linear = float(marginal_mu([k], rho, lambda_a)[0])
    onset = onset_from_branch(rows, crossings)
    onset_dip = None
    if imperfection > 0 and np.isfinite(linear) and mu_max >= 1.05 * linear:
        # the imperfection rounds the bifurcation: locate it on the perfect axon, same mesh and k
        onset_dip = onset
        onset = perfect_onset(fem_params, linear, out / "onset_check", comm, resume)
    summary = {
        "rho": rho, "lambda_a": lambda_a, "k": k, "h": h, "imperfection": imperfection,
        "onset_mu": onset, "onset_mu_imperfect_branch": onset_dip, "linear_mu": linear if np.isfinite(linear) else None,
        "relative_difference": (onset / linear - 1) if onset and np.isfinite(linear) else None,
        "points": len(rows), "mu_reached": rows[-1]["mu"] if rows else None,
        "delta_r_final": rows[-1]["delta_r"] if rows else None,
        "branch_csv": str(out / "branch.csv"), "error": error,
    }
    problem.write_xdmf(out / "final_state.xdmf")
    if comm.rank == 0:
        write_json(out / "summary.json", summary)
    return summary


def perfect_onset(fem_params, linear, out, comm, resume=False):
    """Zero crossing of the smallest eigenvalue on the straight branch of the perfect axon,
    searched in [0.95, 1.05] x the linear threshold (None if not found there)."""
    from dataclasses import replace

    check = AxonFEM(replace(fem_params, imperfection=0.0), comm=comm)
    check.solve(0.9 * linear)
    _, crossings = run_continuation(check, Settings(lam_start=0.95 * linear, lam_max=1.05 * linear, ds=0.01, ds_max=0.01),
                                    out, resume=resume, rank=comm.rank, columns=COLUMNS)
    return float(crossings[0]) if crossings else None


def pitchfork_fit(rho, lambda_a, h, out, k=None, window=(1e-4, 0.06), comm=None):
    """Exponent ``beta`` of ``Delta r ~ (mu - mu_c)^beta`` on the bifurcated branch of the perfect axon.

    Straight branch from 0.98 x the linear threshold, zero crossing of the smallest eigenvalue
    (``mu_c``), branch switching along the critical mode, pseudo-arclength continuation to
    1.06 x; least-squares fit of ``log Delta r`` on ``log(mu/mu_c - 1)`` over ``window``.
    Returns ``{mu_c, linear_mu, beta, points, range}``.
    """
    from mpi4py import MPI

    comm = comm or MPI.COMM_WORLD
    k = critical_point(rho, lambda_a).k_cr if k is None else k
    lin = float(marginal_mu([k], rho, lambda_a)[0])
    prob = AxonFEM(FEMParams(rho, lambda_a, k, h=h, imperfection=0.0), comm=comm)
    prob.solve(0.9 * lin)
    rows, crossings = run_continuation(prob, Settings(lam_start=0.98 * lin, lam_max=1.06 * lin, ds=0.004, ds_max=0.004,
                                                      method="arclength", switch_amplitude=2e-2), out, rank=comm.rank, columns=COLUMNS)
    if not crossings:
        raise ContinuationError(f"no zero crossing of the smallest eigenvalue in [0.98, 1.06] x {lin:.6g}")
    mu_c = crossings[0]
    pts = np.array([(r["mu"], r["delta_r"]) for r in rows
                    if window[0] < r["mu"] / mu_c - 1 < window[1] and r["delta_r"] > 1e-6])
    if len(pts) < 3:
        raise ContinuationError(f"only {len(pts)} points of the bifurcated branch in the fit window")
    x, y = np.log(pts[:, 0] / mu_c - 1), np.log(pts[:, 1])
    beta = float(np.polyfit(x, y, 1)[0])
    return {"rho": rho, "lambda_a": lambda_a, "h": h, "k": k, "mu_c": mu_c, "linear_mu": lin, "beta": beta,
            "points": int(len(pts)), "range": [float(np.exp(x.min())), float(np.exp(x.max()))]}


class _Profiles:
    """Deformed outer surface and interface at every accepted point, in ``profiles.npz``.

    Written before the point's checkpoint, so after a crash it may hold one point more than
    the checkpoint: a resume keeps the first ``keep`` (the checkpointed points)."""

    def __init__(self, path: Path, rank: int, keep: int = 0):
        self.path, self.rank = path, rank
        self.mu, self.outer, self.interface = [], [], []
        if keep and path.exists():
            with np.load(path) as d:
                self.mu, self.outer, self.interface = list(d["mu"][:keep]), list(d["outer"][:keep]), list(d["interface"][:keep])

    def add(self, mu, outer, interface):
        self.mu.append(mu)
        self.outer.append(outer)
        self.interface.append(interface)
        if self.rank == 0:
            save_npz(self.path, mu=np.array(self.mu), outer=np.array(self.outer), interface=np.array(self.interface))
