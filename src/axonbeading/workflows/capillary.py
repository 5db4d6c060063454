"""The capillary (Rayleigh-Plateau) regime on a long tethered axon, and the phase-separation picture.

Homogeneous stretches.  A solid bilayer cylinder stretched uniformly by ``lambda`` along its axis
has, by incompressibility, ``r = R / sqrt(lambda)`` in both layers: ``F = diag(lambda^-1/2,
lambda^-1/2, lambda)``.  Its energy per radian and unit reference length (``constitutive``) is::

    e(lambda) = rho^2/2 W_i(F) + (1 - rho^2)/2 W_o(F) + Gamma lambda^(1/2),
    e"(lambda) = rho^2/2 (1 + 2 lambda^-3) + (1 - rho^2)/2 mu ((B_RR + B_TT) lambda^-3 + B_ZZ) - Gamma lambda^(-3/2) / 4.

* ``e''(1) = 0`` is the long-wave limit of the linear analysis (``linear.general.long_wave_gamma``).
* ``e`` loses convexity somewhere once ``Gamma > convexity_threshold`` = ``min_lambda 4 lambda^(3/2)
  e_el''(lambda)`` (``sqrt(32)`` for the homogeneous cylinder, Xuan & Biggins, PRE 95, 053106, 2017).
* Where ``e`` is not convex a long axon at fixed length (mean stretch 1) separates into two
  phases of stretches ``lambda_thick < 1 < lambda_thin`` given by the common tangent (Maxwell
  construction), ``e'(a) = e'(b) = T``, ``e(b) - e(a) = T (b - a)``, in reference-length fractions
  from ``f a + (1 - f) b = 1``: a bulge of radius ``a^-1/2`` and a neck of radius ``b^-1/2``,
  rather than periodic beads.

``run_capillary`` follows this on the finite elements: a tethered axon (sliding ends, length
fixed) of length ``L``, continued in ``Gamma`` by pseudo-arclength from below the linear onset
``min_n Gamma(n pi/L)``, switching onto the bifurcated branch (subcritical: it turns back at a
fold, the hysteresis of the first-order transition), and compares the radii of the final state
with the Maxwell construction.  Run folder: ``params.json``, ``branch.csv`` (gamma, delta_r,
...), checkpoints (``--resume``), ``profiles.npz``, ``final_state.xdmf``, ``summary.json``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from ..constitutive import AXOPLASM_METRIC, AXOPLASM_MODULUS, active_metric, strain_energy
from ..model import Axon

__all__ = ["stretch_energy", "stretch_tension", "stretch_stiffness", "convexity_threshold", "Coexistence", "coexistence",
           "run_capillary"]


def _F(lam):
    lam = np.asarray(lam, dtype=float)
    zero = np.zeros_like(lam)
    s = lam**-0.5
    return np.array([[s, zero, zero], [zero, s, zero], [zero, zero, lam]])


def stretch_energy(axon: Axon, lam, gamma: float | None = None):
    """``e(lambda)``: energy per radian and unit reference length of the homogeneously stretched axon."""
    gamma = axon.gamma if gamma is None else gamma
    F = _F(lam)
    metric = active_metric(axon.lambda_theta, axon.lambda_z)
    inner = strain_energy(F, AXOPLASM_METRIC, AXOPLASM_MODULUS)
    outer = strain_energy(F, metric, axon.mu)
    return axon.rho**2 / 2 * inner + (1 - axon.rho**2) / 2 * outer + gamma * np.sqrt(lam)


def stretch_tension(axon: Axon, lam, gamma: float | None = None):
    """``e'(lambda)``, the axial force per radian of the stretched axon (closed form of the derivative)."""
    gamma = axon.gamma if gamma is None else gamma
    B_rr, B_tt, B_zz = active_metric(axon.lambda_theta, axon.lambda_z)
    lam = np.asarray(lam, dtype=float)
    inner = 0.5 * (-2.0 / lam**2 + 2.0 * lam)
    outer = 0.5 * axon.mu * (-(B_rr + B_tt) / lam**2 + 2.0 * B_zz * lam)
    return axon.rho**2 / 2 * inner + (1 - axon.rho**2) / 2 * outer + 0.5 * gamma / np.sqrt(lam)


def _elastic_stiffness(axon: Axon, lam):
    B_rr, B_tt, B_zz = active_metric(axon.lambda_theta, axon.lambda_z)
    return axon.rho**2 / 2 * (1.0 + 2.0 / lam**3) + (1 - axon.rho**2) / 2 * axon.mu * ((B_rr + B_tt) / lam**3 + B_zz)


def stretch_stiffness(axon: Axon, lam, gamma: float | None = None):
    """``e''(lambda)``."""
    gamma = axon.gamma if gamma is None else gamma
    lam = np.asarray(lam, dtype=float)
    return _elastic_stiffness(axon, lam) - 0.25 * gamma * lam**-1.5


def convexity_threshold(axon: Axon) -> tuple:
    """``(Gamma_c, lambda_c)``: the smallest tension at which ``e`` loses convexity, and where (``sqrt(32)``, ``2^(1/3)`` homogeneous)."""
    f = lambda x: 4.0 * math.exp(1.5 * x) * float(_elastic_stiffness(axon, math.exp(x)))  # noqa: E731
    res = minimize_scalar(f, bounds=(-3.0, 3.0), method="bounded", options={"xatol": 1e-12})
    return float(res.fun), float(math.exp(res.x))


@dataclass(frozen=True)
class Coexistence:
    """The two phases of the Maxwell construction at ``gamma`` (stretches, radii, axial force, thick fraction at mean stretch 1)."""

    gamma: float
    lambda_thick: float
    lambda_thin: float
    tension: float
    radius_bulge: float
    radius_neck: float
    thick_fraction: float | None  # None: a mean stretch 1 lies outside the binodal (the straight axon is stable)

    def to_dict(self):
        return asdict(self)


def coexistence(axon: Axon, gamma: float | None = None) -> Coexistence | None:
    """The common tangent of ``e(lambda)`` at ``gamma`` (default the axon's), or ``None`` if ``e`` is convex.

    Spinodal points ``s1 < s2`` (``e'' = 0``, Brent on each side of the minimum of ``lambda^(3/2) e''``),
    then the axial force ``T`` in ``(e'(s2), e'(s1))`` at which the outer roots ``a(T) < s1``,
    ``b(T) > s2`` of ``e' = T`` bound equal areas, ``e(b) - e(a) = T (b - a)`` (Brent on ``T``).
    """
    gamma = axon.gamma if gamma is None else gamma
    g_c, lam_c = convexity_threshold(axon)
    if gamma <= g_c:
        return None
    x = lambda lam: math.log(lam)  # noqa: E731
    ess = lambda t: float(stretch_stiffness(axon, math.exp(t), gamma))  # noqa: E731
    s1 = math.exp(brentq(ess, x(lam_c) - 12.0, x(lam_c), xtol=1e-15))
    s2 = math.exp(brentq(ess, x(lam_c), x(lam_c) + 12.0, xtol=1e-15))
    tension = lambda lam: float(stretch_tension(axon, lam, gamma))  # noqa: E731

    def outer_roots(T):
        a = math.exp(brentq(lambda t: tension(math.exp(t)) - T, x(s1) - 20.0, x(s1), xtol=1e-15))
        b = math.exp(brentq(lambda t: tension(math.exp(t)) - T, x(s2), x(s2) + 20.0, xtol=1e-15))
        return a, b

    def area(T):
        a, b = outer_roots(T)
        return float(stretch_energy(axon, b, gamma) - stretch_energy(axon, a, gamma)) - T * (b - a)

    lo, hi = tension(s2), tension(s1)
    eps = 1e-12 * (hi - lo)
    T = brentq(area, lo + eps, hi - eps, xtol=1e-15 * max(1.0, abs(hi)), rtol=1e-15)
    a, b = outer_roots(T)
    f = (b - 1.0) / (b - a)
    return Coexistence(gamma, a, b, T, a**-0.5, b**-0.5, f if 0.0 < f < 1.0 else None)


def _check(length, gamma_stop, ds):
    if not (math.isfinite(length) and length > 0):
        raise ValueError(f"length must be a finite number > 0 (units of Ro), got {length!r}")
    if not (math.isfinite(gamma_stop) and gamma_stop > 0):
        raise ValueError(f"gamma-max must be a finite number > 0, got {gamma_stop!r}")
    if not 1e-4 <= ds <= 10.0:
        raise ValueError(f"ds must be in [1e-4, 10], got {ds:g}")


def run_capillary(axon: Axon, out, length: float, gamma_stop: float, gamma_start: float | None = None, h: float = 0.2,
                  ds: float = 0.05, resume: bool = False, progress=None, comm=None) -> dict:
    """Continue a tethered axon of ``length`` (units of Ro) in ``Gamma`` up to ``gamma_stop`` (the axon's ``mu`` fixed).

    Starts at ``gamma_start`` (default 0.9 x the linear onset), pseudo-arclength with branch
    switching at the first bifurcation.  Returns the summary (also ``summary.json``): the FEM
    onset and the linear one, the fold (hysteresis), the radii of the last state against the
    Maxwell construction at its ``Gamma``.
    """
    from importlib.metadata import version

    from mpi4py import MPI

    from ..continuation import Settings
    from ..continuation.newton import Correctors, NewtonSettings
    from ..fem.forms import Discretisation
    from ..fem.geometry import Domain
    from ..fem.problem import AxonProblem
    from ..io import write_json
    from ..linear.critical import tethered_threshold
    from .postbuckle import check_resume, continue_with_profiles, resumed_cortex_cells

    if axon.mu is None:
        raise ValueError("the capillary run continues in gamma at a fixed stiffness ratio: give mu (--mu)")
    _check(length, gamma_stop, ds)
    comm = MPI.COMM_WORLD if comm is None else comm
    out = Path(out)
    lin, n = tethered_threshold(axon.replace(gamma=0.0), length, "gamma")
    if gamma_start is None:
        if lin is None:
            raise ValueError(f"no surface tension destabilises a tethered axon of length {length:g} at {axon.label()}")
        gamma_start = 0.9 * lin
    if not gamma_stop > gamma_start:
        raise ValueError(f"gamma-max ({gamma_stop:g}) must exceed the start of the continuation ({gamma_start:g})")
    cells = resumed_cortex_cells(out / "params.json", resume, Discretisation(h=h).cortex_cells)
    disc = Discretisation(h=h, imperfection=0.0, cortex_cells=cells)
    problem = AxonProblem(axon.replace(gamma=gamma_start), Domain.tethered(length), disc, comm=comm, parameter="gamma")
    params = {**axon.parameters(include_mu=True), "length": length, "h": h, "cortex_cells": disc.cortex_cells,
              "gamma_start": gamma_start, "gamma_max": gamma_stop}
    params_file = out / "params.json"
    if resume and params_file.exists():
        check_resume(params_file, params, defaults={"cortex_cells": 2})
    if comm.rank == 0:
        versions = {name: version(name) for name in ("axonbeading", "dolfinx-solver-real", "numpy", "scipy")}
        write_json(params_file, {"parameters": params, "dofs": problem.dofs, "mpi_processes": comm.size, "versions": versions})
    Correctors(problem, problem.parameter, NewtonSettings()).natural(gamma_start)
    settings = Settings(start=gamma_start, stop=gamma_stop, ds=ds, ds_max=2 * ds, method="arclength", switch_amplitude=0.05,
                        max_points=1000)
    branch, error = continue_with_profiles(problem, settings, out, resume, comm, progress)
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
    if comm.rank == 0:
        write_json(out / "summary.json", summary)
    return summary
