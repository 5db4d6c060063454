"""Secondary bifurcations of a periodic beaded branch: where ``lambda_min(theta)`` crosses zero along it, the supercell
of ``N`` cells with ``theta* = 2 pi / N``, the switch onto the secondary branch and its continuation.

``locate_secondary``: along a ``postbuckle`` run (its stored states), for each ``N = 2 ... n_max``
the stiffness ratio ``mu*(N)`` where the smallest eigenvalue at ``theta = 2 pi/N`` crosses zero
between two analysed states of different Bloch stability (Brent's method; each trial state by
Newton from the nearest stored one); the secondary bifurcation is the ``N`` of the first
crossing.  ``follow_secondary``: the supercell (``Domain.cell(mode, N)``, ``N`` copies of the
cell's mesh and state, ``fem.bloch.replicate_state``) continued from the stable side through
``mu*``: the engine locates the bifurcation (the supercell's mode at ``theta*`` is periodic on it)
and switches along its critical mode onto the secondary branch (period ``N`` beads: coarsening,
period doubling), which it follows with its stability; its run folder holds ``branch.csv``,
``profiles.npz`` and ``secondary.gif``.

Caveat: the supercell is continued as an ``AxonProblem``, whose gauge is the section ``u_Z = 0`` on
``Z = 0``.  It fixes the translation but also restricts the perturbations to those with
``u_Z(0, R) = 0``: a secondary mode that is not mirror-symmetric about ``Z = 0`` is seen late or
not at all (rho = 0.8, k = 0.6, h = 0.1: the supercell of 4 cells switches at mu = 1855.5, the Bloch
crossings are 1837.2 (N = 4) and 1851.1 (N = 2), and at mu = 1845 ``BlochProblem`` on the supercell
has a negative direction that the sectioned problem lacks).  Check a followed branch with
``BlochProblem`` on the supercell.
"""

from __future__ import annotations

import math
from pathlib import Path

from ..continuation import NewtonSettings, Settings
from ..continuation.newton import Correctors
from ..fem.bloch import BlochProblem, replicate_state
from ..fem.geometry import Domain
from ..fem.problem import AxonProblem
from ..io import save_animation, write_json
from ..model import Mode
from ..runfolder import RunFolder
from .bloch import state_at, state_from_run

__all__ = ["locate_secondary", "follow_secondary"]


class _Branch:
    """States of a run folder and Newton to any mu between them on the cell problem."""

    def __init__(self, run):
        self.run = Path(run)
        self.values, self.states = RunFolder(self.run).states()
        self.problem = state_from_run(self.run, float(self.values[-1]))

    def at(self, mu: float) -> AxonProblem:
        return state_at(self.problem, self.values, self.states, mu)


def locate_secondary(run, mu_a: float, mu_b: float, n_max: int = 8, m: int = 0) -> dict:
    """The first zero crossing of ``lambda_min(2 pi/N)`` between the branch points ``mu_a`` and ``mu_b`` of the run
    folder ``run`` (Bloch-stable at one end, unstable at the other), over ``N = 2 ... n_max``; returns ``{"N", "theta",
    "mu", "per_N": {N: mu* or None}}`` (``mu`` None if no ``theta = 2 pi/N`` crosses: the instability is at another
    phase, e.g. long waves beyond ``n_max`` cells)."""
    from scipy.optimize import brentq

    branch = _Branch(run)
    bp = BlochProblem(branch.problem, m)

    def lam(mu, theta):
        branch.at(mu)
        bp.assemble()
        return bp.spectrum(theta, n=2).min_eigenvalue

    per_n = {}
    for n in range(2, n_max + 1):
        theta = 2 * math.pi / n
        fa, fb = lam(mu_a, theta), lam(mu_b, theta)
        per_n[n] = float(brentq(lambda mu: lam(mu, theta), mu_a, mu_b, xtol=1e-8 * mu_a)) if fa * fb < 0 else None
    found = {n: v for n, v in per_n.items() if v is not None}
    if not found:
        return {"N": None, "theta": None, "mu": None, "per_N": per_n}
    first = min(found, key=lambda n: found[n] if mu_b > mu_a else -found[n])
    return {"N": first, "theta": 2 * math.pi / first, "mu": found[first], "per_N": per_n}


def follow_secondary(run, n_cells: int, mu_star: float, out, mu_range=(300.0, 2000.0), offset: float = 0.01,
                     switch_amplitude: float = 2e-2, ds: float = 0.1, progress=None) -> dict:
    """The supercell of ``n_cells`` cells of the run's branch, continued over ``mu_star * (1 -+ offset, 1 +- 3 offset)``
    from the side where the cell is stable to ``theta = 2 pi/N`` (``switch/``): the engine locates the bifurcation and
    switches onto the secondary branch, which leaves the window at one end; from there the secondary branch is
    followed to the end of ``mu_range`` on that side (``secondary/``: branch, profiles, ``secondary.gif``).  Returns
    the summary (also ``out/summary.json``)."""
    out = Path(out)
    branch = _Branch(run)
    k = branch.problem.domain.k
    bp = BlochProblem(branch.problem, 0)
    theta = 2 * math.pi / n_cells
    below = mu_star * (1 - offset)
    bp_state = branch.at(below)
    bp.assemble()
    stable_below = bp.spectrum(theta, n=2).min_eigenvalue > 0
    start, through = (below, mu_star * (1 + 3 * offset)) if stable_below else (mu_star * (1 + offset), mu_star * (1 - 3 * offset))
    cell = branch.at(start) if start != below else bp_state
    sup = AxonProblem(cell.axon, Domain.cell(Mode(k), n_cells), cell.disc)
    replicate_state(cell, sup)
    Correctors(sup, sup.parameter, NewtonSettings()).natural(start)
    settings = Settings(start=start, stop=through, ds=ds, ds_max=ds, method="arclength", easy_iterations=5,
                        switch_amplitude=switch_amplitude)
    first, error = RunFolder(out / "switch", sup.comm).follow(sup, settings, False, progress)
    summary = {**cell.axon.parameters(), "k": k, "cells": n_cells, "theta": theta, "h": cell.disc.h, "mu_star_bloch": mu_star,
               "switch_window": [start, through], "bifurcations": first.bifurcations, "error": error, "run": str(run)}
    if first.bifurcations and first.points and error is None:
        last = first.points[-1]["mu"]
        end = mu_range[1] if last > mu_star else mu_range[0]
        settings = Settings(start=last, stop=end, ds=ds, ds_max=ds, method="arclength", easy_iterations=5)
        second, error = RunFolder(out / "secondary", sup.comm).follow(sup, settings, False, progress)
        rows = second.points
        summary.update({"secondary_direction": "up" if end > last else "down", "points": len(rows),
                        "mu_reached": rows[-1]["mu"] if rows else None, "delta_r_final": rows[-1]["delta_r"] if rows else None,
                        "stable": [bool(r["stable"]) for r in rows], "mu": [r["mu"] for r in rows], "error": error})
        write_json(out / "secondary" / "summary.json", summary)
        if rows:
            from ..plotting.postbuckling import animation

            save_animation(animation(RunFolder(out / "secondary").load(), periods=1), out / "secondary.gif")
    write_json(out / "summary.json", summary)
    return summary
