"""The capillary (Rayleigh-Plateau) regime on a long tethered axon, against the phase-separation picture (``stretch``).

``run_capillary`` follows a tethered axon (sliding ends, length fixed) of length ``L`` on the finite elements,
continued in ``Gamma`` by pseudo-arclength from below the linear onset ``min_n Gamma(n pi/L)``, switching onto the
bifurcated branch (subcritical: it turns back at a fold, the hysteresis of the first-order transition), and compares
the radii of the final state with the Maxwell construction (``stretch.coexistence``).  Run folder: ``params.json``,
``branch.csv`` (gamma, delta_r, ...), checkpoints (``--resume``), ``profiles.npz``, ``final_state.xdmf``,
``summary.json``, ``capillary.png``.
"""

from __future__ import annotations

from pathlib import Path

from ..model import Axon
from ..stretch import coexistence, convexity_threshold

__all__ = ["run_capillary"]


def run_capillary(axon: Axon, out, length: float, gamma_stop: float, gamma_start: float | None = None, h: float = 0.2,
                  ds: float = 0.05, resume: bool = False, progress=None, comm=None, figures: bool = False,
                  fold_mus=(), keep_states: list | None = None) -> dict:
    """Continue a tethered axon of ``length`` in ``Gamma`` up to ``gamma_stop`` (the axon's ``mu`` fixed).

    Parameters
    ----------
    axon : Axon
        With its stiffness ratio ``mu`` (its ``gamma`` is the continued parameter: ignored).
    out : path
        The run folder (``runfolder``).
    length : float
        The axon's length in Ro (sliding ends).
    gamma_stop, gamma_start : float
        The end and the start of the continuation in ``Gamma = gamma/(mu_i Ro)``; the start defaults to 0.9 x the
        linear onset ``min_n Gamma(n pi / L)``.
    h, ds : float
        The mesh size (Ro) and the largest arclength step.
    figures : bool
        Also ``capillary.png`` and ``.pdf`` in the folder (their paths under ``figures``).
    fold_mus : sequence of float
        Stiffness ratios at which to give the fold: the located fold continued in ``mu`` from the axon's by the minimally
        augmented system (``continuation.fold.FoldCurve``, folder ``fold_curve/``), each beside the linear onset of the
        tethered axon and the Maxwell tension (``stretch.maxwell_tension``), which bound it (``fold_curve`` in the summary).
    keep_states : list, optional
        Each point's ``(Gamma, state)`` appended to it (the seeds of ``states --gamma``: the branch past its fold).

    Returns
    -------
    dict
        The summary (also ``summary.json``): ``onset_gamma`` (the located bifurcation) and ``linear_onset_gamma``,
        ``fold_gamma`` (the hysteresis), ``radius_bulge`` / ``radius_neck`` of the last state and their errors against
        the Maxwell construction at its ``Gamma`` (``maxwell``), ``convexity_threshold``, ``error``.
    """
    from mpi4py import MPI

    from ..continuation import Settings
    from ..continuation.newton import Correctors, NewtonSettings
    from ..fem.forms import Discretisation
    from ..fem.geometry import Domain
    from ..fem.problem import AxonProblem
    from ..linear.critical import tethered_threshold
    from ..runfolder import RunFolder, check_run_options

    if axon.mu is None:
        raise ValueError("the capillary run continues in gamma at a fixed stiffness ratio: give mu (--mu)")
    check_run_options(ds, length=length, gamma_max=gamma_stop)
    comm = MPI.COMM_WORLD if comm is None else comm
    out, folder = Path(out), RunFolder(out, comm)
    lin, n = tethered_threshold(axon.replace(gamma=0.0), length, "gamma")
    if gamma_start is None:
        if lin is None:
            raise ValueError(f"no surface tension destabilises a tethered axon of length {length:g} at {axon.label()}")
        gamma_start = 0.9 * lin
    if not gamma_stop > gamma_start:
        raise ValueError(f"gamma-max ({gamma_stop:g}) must exceed the start of the continuation ({gamma_start:g})")
    disc = Discretisation(h=h, imperfection=0.0, cortex_cells=folder.mesh_rule(resume, Discretisation(h=h).cortex_cells))
    params = {**axon.parameters(include_mu=True), "length": length, "h": h, "cortex_cells": disc.cortex_cells,
              "gamma_start": gamma_start, "gamma_max": gamma_stop}
    if resume:
        folder.check_resume(params, {"cortex_cells": 2})
    problem = AxonProblem(axon.replace(gamma=gamma_start), Domain.tethered(length), disc, comm=comm, parameter="gamma",
                          second="mu")
    folder.write_parameters(params, problem.dofs)
    Correctors(problem, problem.parameter, NewtonSettings()).natural(gamma_start)
    settings = Settings(start=gamma_start, stop=gamma_stop, ds=ds, ds_max=2 * ds, method="arclength", switch_amplitude=0.05,
                        max_points=1000)
    states = [] if keep_states is None else keep_states  # (gamma, state) of this run's points: the fold curve starts
    keep = (lambda row: states.append((row["gamma"], problem.get_state()))) if fold_mus or keep_states is not None else None
    branch, error = folder.follow(problem, settings, resume, progress, extra=keep)
    rows = branch.points
    folds = [e.value for e in branch.events if e.kind == "fold" and e.located]
    final = problem.curve("outer") if rows else None
    g_last = rows[-1]["gamma"] if rows else None
    phases = coexistence(axon, g_last) if rows else None
    radii = None if final is None else (float(final[:, 1].max()), float(final[:, 1].min()))
    onset = branch.bifurcations[0] if branch.bifurcations else None
    summary = {
        **axon.parameters(include_mu=True), "length": length, "h": h, "dofs": problem.dofs,
        "onset_gamma": onset, "linear_onset_gamma": lin, "linear_mode_n": n,
        "relative_difference": (onset / lin - 1) if onset and lin else None,
        "fold_gamma": folds[0] if folds else None, "gamma_reached": g_last, "points": len(rows),
        "radius_bulge": None if radii is None else radii[0], "radius_neck": None if radii is None else radii[1],
        "maxwell": None if phases is None else phases.to_dict(),
        "convexity_threshold": convexity_threshold(axon)[0],
        "branch_csv": str(out / "branch.csv"), "error": error,
    }
    if phases is not None and radii is not None:
        summary["radius_bulge_error"] = radii[0] / phases.radius_bulge - 1
        summary["radius_neck_error"] = radii[1] / phases.radius_neck - 1
    if rows:
        problem.write_xdmf(out / "final_state.xdmf", g_last)
    if fold_mus and folds:
        summary["fold_curve"] = _fold_curve(problem, axon, length, folds[0], states, fold_mus, out / "fold_curve")
    folder.write_summary(summary)
    if figures and rows and comm.rank == 0:
        summary["figures"] = [str(f) for f in capillary_figure(out, out / "capillary")]
    return summary


def _fold_curve(problem, axon: Axon, length: float, fold: float, states, mus, out) -> list:
    """The fold at ``fold`` (this run's, at the axon's mu) continued in mu to each of ``mus`` by ``FoldCurve`` from the
    stored state next to it (a resumed run's states before the resume are not in memory: the nearest one it has);
    rows ``[mu, fold Gamma, linear onset Gamma, Maxwell Gamma]``, the axon's mu among them (the fold system's own
    solution there, not the engine's location on the branch)."""
    from ..continuation import FoldCurve, Settings, continuation
    from ..continuation.newton import Correctors, NewtonSettings
    from ..linear.critical import tethered_threshold
    from ..stretch import maxwell_tension

    if not states:
        return []
    gamma, x = min(states, key=lambda s: abs(s[0] - fold))
    mu0 = float(axon.mu)
    below = sorted((float(m) for m in mus if m < mu0), reverse=True)
    above = sorted(float(m) for m in mus if m > mu0)
    found = {}
    for side, name in ((below, "down"), (above, "up")):  # each side one continuation from the fold at mu0, landing on its values
        if side:
            problem.set_state(x)
            branch = continuation(FoldCurve(problem, gamma, mu0), Settings(start=mu0, stop=side[-1], ds=0.05, ds_max=0.2,
                                  method="arclength", land_on=tuple(side)), out / name, rank=problem.comm.rank)
            found.update({m: r["gamma"] for r in branch.points for m in (mu0, *side) if abs(r["mu"] - m) <= 1e-12 * m})
    if mu0 not in found:  # no value but mu0: the fold system solved there
        problem.set_state(x)
        curve = FoldCurve(problem, gamma, mu0)
        Correctors(curve, curve.parameter, NewtonSettings()).natural(mu0)
        found[mu0] = curve.lam
    rows = []
    for mu in sorted(found):
        at = axon.replace(mu=mu, gamma=0.0)
        rows.append([mu, found[mu], tethered_threshold(at, length, "gamma")[0], maxwell_tension(at)])
    return rows


def capillary_figure(run_dir, stem) -> list:
    """The figure of a capillary run folder (``plotting.capillary``) as ``<stem>.png`` and ``.pdf``."""
    import matplotlib.pyplot as plt

    from ..io import save_figure
    from ..plotting.capillary import plot_capillary
    from ..runfolder import RunFolder

    fig = plot_capillary(RunFolder(run_dir).load())
    files = [save_figure(fig, Path(f"{stem}.{ext}")) for ext in ("png", "pdf")]
    plt.close(fig)
    return files
