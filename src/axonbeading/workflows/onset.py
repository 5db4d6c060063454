"""The perfect axon on the finite-element mesh: its onset (the first bifurcation of the straight branch)
and the supercritical pitchfork past it.

The straight axon is an exact discrete solution (``fem.forms``), so on the perfect axon
(imperfection 0) the bifurcation is sharp: the smallest eigenvalue of the constrained Hessian
crosses zero at the FEM onset, which the continuation engine locates as an event.  This is
the onset ``postbuckle`` reports (the dip of the smallest eigenvalue on an imperfect branch is
biased by the imperfection), and the start of the pitchfork fit.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..continuation import Branch, ContinuationError, NewtonSettings, Settings, continuation
from ..continuation.newton import Correctors
from ..continuation.normalform import normal_form
from ..continuation.protocol import weighted_dot
from ..fem.forms import Discretisation
from ..fem.geometry import Domain
from ..fem.problem import AxonProblem
from ..linear import critical_point, marginal_mu
from ..model import Axon, Mode

__all__ = ["perfect_axon_branch", "fem_onset", "pitchfork_fit", "criticality"]


def perfect_axon_branch(axon: Axon, mode: Mode, disc: Discretisation, out, window, ds: float, method: str = "natural",
                        switch_amplitude: float = 0.0, comm=None, resume: bool = False, ds_max: float | None = None,
                        warm_start: float | None = None, locate_tol: float = 1e-6) -> Branch:
    """Continue one periodic cell of the perfect axon (no imperfection) over ``window = (mu_start, mu_stop)``.

    ``warm_start``: a stiffness ratio below the window at which the straight state is first converged
    (the discrete straight state carries the quadrature error of the base pressure, ~1e-12)."""
    problem = AxonProblem(axon, Domain.cell(mode), dataclasses.replace(disc, imperfection=0.0), comm)
    if warm_start is not None:
        Correctors(problem, problem.parameter, NewtonSettings()).natural(warm_start)
    settings = Settings(start=window[0], stop=window[1], ds=ds, ds_max=ds if ds_max is None else ds_max, method=method,
                        switch_amplitude=switch_amplitude, locate_tol=locate_tol)
    return continuation(problem, settings, out, resume=resume, rank=problem.comm.rank, columns=problem.columns)


def fem_onset(axon: Axon, mode: Mode, disc: Discretisation, out, linear: float | None = None, window=(0.95, 1.05), ds: float = 0.01,
              ds_max: float | None = None, comm=None, resume: bool = False, locate_tol: float = 1e-10) -> float | None:
    """The FEM onset at the mode's wave number: the first located bifurcation of the perfect axon's straight branch,
    searched in ``window`` x the linear ``mu(k)`` (None if none there).

    Located to ``locate_tol`` in ``log mu``, so that the reported digits are converged: at 1e-6 the
    last secant iterate can be 2.5e-7 off (rho = 0.9, h = 0.1: 594.512286, where the converged value
    is 594.5121351), and a rounding-level change of the Jacobian moves it that much."""
    linear = float(marginal_mu(axon, mode)) if linear is None else linear
    branch = perfect_axon_branch(axon, mode, disc, out, (window[0] * linear, window[1] * linear), ds, ds_max=ds_max, comm=comm,
                                 resume=resume, warm_start=0.9 * linear, locate_tol=locate_tol)
    return float(branch.bifurcations[0]) if branch.bifurcations else None


def pitchfork_fit(axon: Axon, h: float, out, k: float | None = None, window=(1e-4, 0.06), comm=None) -> dict:
    """Exponent ``beta`` of ``Delta r ~ (mu - mu_c)^beta`` on the bifurcated branch of the perfect axon.

    Straight branch from 0.98 x the linear threshold, zero crossing of the smallest eigenvalue
    (``mu_c``), branch switching along the critical mode, pseudo-arclength continuation to
    1.06 x; least-squares fit of ``log Delta r`` on ``log(mu/mu_c - 1)`` over ``window``.
    Returns ``{mu_c, linear_mu, beta, points, range, ...}``.
    """
    mode = critical_point(axon).mode if k is None else Mode(k)
    lin = float(marginal_mu(axon, mode))
    branch = perfect_axon_branch(axon, mode, Discretisation(h=h), out, (0.98 * lin, 1.06 * lin), 0.004, method="arclength",
                                 switch_amplitude=2e-2, comm=comm, warm_start=0.9 * lin)
    if not branch.bifurcations:
        raise ContinuationError(f"no zero crossing of the smallest eigenvalue in [0.98, 1.06] x {lin:.6g}", branch)
    mu_c = branch.bifurcations[0]
    pts = np.array([(r["mu"], r["delta_r"]) for r in branch.points
                    if window[0] < r["mu"] / mu_c - 1 < window[1] and r["delta_r"] > 1e-6])
    if len(pts) < 3:
        raise ContinuationError(f"only {len(pts)} points of the bifurcated branch in the fit window", branch)
    x, y = np.log(pts[:, 0] / mu_c - 1), np.log(pts[:, 1])
    beta = float(np.polyfit(x, y, 1)[0])
    return {**axon.parameters(), "h": h, "k": float(mode.k), "mu_c": mu_c, "linear_mu": lin, "beta": beta,
            "points": int(len(pts)), "range": [float(np.exp(x.min())), float(np.exp(x.max()))]}


def criticality(axon: Axon, mode: Mode, disc: Discretisation, out, comm=None) -> dict:
    """The normal form of the perfect cell's first bifurcation (``continuation.normalform``): the FEM onset ``mu_c``
    (``fem_onset``), then at the straight state there, with the critical eigenvector, the coefficients of
    ``a log(mu/mu_c) A + c A^2 + b A^3 = 0``; ``criticality`` (``"supercritical"``: b > 0, a continuous onset;
    ``"subcritical"``: abrupt) and ``amplitude_coefficient`` ``C`` of ``Delta r ~ C sqrt(log(mu/mu_c))`` (to first
    order ``C sqrt(mu/mu_c - 1)``), on the same mesh.  Returns those with ``a``, ``b``, ``c``, ``linear_mu``."""
    from pathlib import Path

    lin = float(marginal_mu(axon, mode))
    mu_c = fem_onset(axon, mode, disc, Path(out) / "onset", linear=lin, comm=comm)
    if mu_c is None:
        raise ContinuationError(f"no FEM onset within 5 % of the linear mu(k) = {lin:.6g}", Branch("mu", [], []))
    problem = AxonProblem(axon, Domain.cell(mode), dataclasses.replace(disc, imperfection=0.0), comm)
    newton = Correctors(problem, problem.parameter, NewtonSettings())
    newton.natural(0.9 * lin)
    newton.natural(mu_c * math.exp(-1e-4))  # the straight state (an exact discrete solution for every mu) just below
    below = problem.get_state()
    newton.natural(mu_c)
    # at mu_c J is singular to the location's tolerance: Newton's last step drifts along the critical mode by rounding
    # over sigma (3e-5 at h = 0.2).  The straight branch has no component along the mode (its symmetry): remove it.
    problem.factorize(mu_c)
    problem.stability()
    phi, x = problem.eigenvector, problem.get_state()
    drift = weighted_dot(problem, phi, x - below) / weighted_dot(problem, phi, phi)
    problem.set_state(x - drift * phi)
    problem.factorize(mu_c)
    problem.stability()
    nf = normal_form(problem, mu_c, problem.eigenvector)
    return {**axon.parameters(), "k": float(mode.k), "h": disc.h, "mu_c": mu_c, "linear_mu": lin, "a": nf.a, "b": nf.b,
            "c": nf.c, "criticality": nf.criticality, "amplitude_coefficient": nf.coefficient("delta_r")}
