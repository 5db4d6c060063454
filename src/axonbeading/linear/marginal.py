"""Neutral values, marginal curves ``mu(k)`` and their slopes (paper Sec. III, App. A).

For a mode ``(k, m)`` of an ``Axon`` the neutral stiffness ratios are the real roots of the
interface condition ``D(mu) = 0`` (``condition``).  When the model is affine in ``mu``
(``gamma = 0``) ``D`` is a polynomial and its roots come from ``condition.pencil`` at the cost
of one Riccati integration per ``k`` (the fast path, used by ``neutral_mus``, ``marginal_mu``,
``marginal_slope`` and ``critical``); ``neutral_values`` is the general path, which evaluates
``D`` along the solved parameter (``mu``, or an active stretch at fixed ``mu``) and refines
its sign changes, for any model.

The marginal ``mu(k)`` is the smallest neutral ``mu`` above ``mu_min`` (1 by default).
Failures are per wave number: where the Riccati integration blows up or exceeds its step
budget, ``marginal_mu`` takes the value from the independent Chebyshev collocation instead.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..basestate import BaseState
from ..model import Axon, Mode, ParameterError
from . import general
from .axoplasm import axoplasm_solutions
from .condition import (affine_state, determinant_coefficients, neutral_mus, pencil, pencil_roots, real_roots,
                        smallest_above)
from .impedance import DEFAULT_RICCATI, RiccatiSettings, StiffnessError, default_steps

__all__ = ["DEFAULT_K", "SOLVABLE", "neutral_mus", "neutral_values", "marginal_mu", "marginal_slope", "pencil_slope",
           "printed_marginal_mu", "MarginalCurve", "marginal_curve"]

_H = 1e-30  # complex-step size

#: Wave numbers of a default marginal curve (200 points on (0, 2]).
DEFAULT_K = np.linspace(0.01, 2.0, 200)

#: Parameters the general path can solve for, with their default search interval and grid scale.
SOLVABLE = general.SOLVABLE


def _too_stiff(state, k, m, settings) -> np.ndarray:
    """Which wave numbers alone exceed the integrator's step budget."""
    out = np.zeros(k.size, dtype=bool)
    for i, kk in enumerate(k.reshape(-1)):
        try:
            default_steps(state, np.array([kk]), m, settings)
        except StiffnessError:
            out[i] = True
    return out.reshape(k.shape)


def marginal_mu(axon: Axon, mode: Mode, mu_min: float = 1.0, settings: RiccatiSettings = DEFAULT_RICCATI):
    """Marginal stiffness ratio ``mu(k)``: the smallest neutral ``mu > mu_min`` at each ``k`` of ``mode`` (NaN if none).

    Vectorised over ``k`` (a float ``mode.k`` gives a float).  Where the Riccati integration
    fails (a non-finite impedance, or more steps than ``settings.max_steps``) the value at that
    ``k`` comes from the Chebyshev collocation method instead.

    Examples
    --------
    >>> [round(float(v), 4) for v in marginal_mu(Axon(0.8, 0.5), Mode([0.5, 0.7]))]
    [464.337, 361.6931]
    """
    k = np.atleast_1d(np.asarray(mode.k, dtype=float))
    if not axon.affine_in("mu"):
        out = _general_marginal(axon, Mode(k, mode.m), mu_min, settings)
        return float(out[0]) if np.ndim(mode.k) == 0 else out
    state = affine_state(axon)
    out = np.full(k.shape, np.nan)
    try:
        default_steps(state, k, mode.m, settings)
        stiff = np.zeros(k.shape, dtype=bool)
    except StiffnessError:
        stiff = _too_stiff(state, k, mode.m, settings)
    fallback = stiff.copy()
    if (~stiff).any():
        roots, ok = pencil_roots(state, k[~stiff], mode.m, settings)
        idx = np.flatnonzero(~stiff)
        out[idx] = smallest_above(roots, mu_min)
        fallback[idx[~ok]] = True
    if fallback.any():
        from . import collocation

        for i in np.flatnonzero(fallback):
            out[i] = collocation.marginal_mu(axon, Mode(float(k[i]), mode.m), mu_min)
    return float(out[0]) if np.ndim(mode.k) == 0 else out


def _general_marginal(axon: Axon, mode: Mode, mu_min: float, settings: RiccatiSettings) -> np.ndarray:
    """``mu(k)`` by the general path; the Chebyshev collocation where the impedance is not finite or too stiff."""
    lower = general.lower_bound(axon, mode.m, "mu", mu_min)
    try:
        roots, finite_scan = general.neutral_table(axon, mode, "mu", (lower, SOLVABLE["mu"][1]), settings=settings, with_finite=True)
        out = general.first_destabilising(roots, general.unstable_at(axon, mode, lower, settings))
        redo = ~np.isfinite(out) & ~finite_scan
    except StiffnessError:
        out, redo = np.full(mode.ks.shape, np.nan), np.ones(mode.ks.shape, dtype=bool)
    if redo.any():
        from . import collocation

        for i in np.flatnonzero(redo):
            out[i] = collocation.marginal_mu(axon, Mode(float(mode.ks[i]), mode.m), lower)
    return out


def marginal_slope(axon: Axon, mode: Mode, mu_min: float = 1.0, settings: RiccatiSettings = DEFAULT_RICCATI):
    """``(mu(k), d mu/dk)`` by complex-step differentiation of the whole pipeline (NaN where no mode)."""
    return pencil_slope(affine_state(axon), np.asarray(mode.k, dtype=float), mode.m, mu_min, settings)


def pencil_slope(state: BaseState, k, m: int, mu_min: float = 1.0, settings: RiccatiSettings = DEFAULT_RICCATI):
    """Fast-path ``(mu, d mu/dk)`` of a (batched) mu-free base state: ``d mu/dk = -(dD/dk)/(dD/dmu)``, ``dD/dk`` by a
    complex step in ``k``."""
    M0, M1 = pencil(state, np.asarray(k, dtype=float) + 1j * _H, m, settings)
    c = determinant_coefficients(M0, M1)
    mu = smallest_above(real_roots(c.real), mu_min)
    j = np.arange(c.shape[-1])
    powers = np.nan_to_num(mu)[..., None] ** j
    dD_dk = np.sum(c.imag / _H * powers, -1)
    dD_dmu = np.sum(j[1:] * c.real[..., 1:] * powers[..., :-1], -1)
    return mu, -dD_dk / dD_dmu


def printed_marginal_mu(axon: Axon, mode: Mode, mu_min: float = 1.0):
    """``mu(k)`` from eq. (A12) *as printed*, ``det(Sigma - Z Omega) = 0`` (m = 0): the misprint
    that drops ``rho``, kept only to show its effect (``reproduce`` reports it)."""
    state = affine_state(axon)
    k = np.asarray(mode.k, dtype=float)
    M0, M1 = pencil(state, k, 0)  # rho (S0 + S1), rho q S1 - Zhat Omega
    S1 = axoplasm_solutions(axon.rho, k, 0, axon.poisson)[2]
    q = state.axoplasm_pressure_slope
    return smallest_above(real_roots(determinant_coefficients(M0 / axon.rho, M1 + (1 - axon.rho) * q * S1)), mu_min)


def neutral_values(axon: Axon, mode: Mode, solve_for: str = "mu", bracket=None, samples: int = 200,
                   settings: RiccatiSettings = DEFAULT_RICCATI, xtol: float = 1e-14) -> np.ndarray:
    """Values of ``solve_for`` (``mu``, ``gamma``, an active stretch) at which the mode ``(k, m)`` is neutral (general path).

    ``D = det(rho Sigma - Z Omega)`` on ``samples`` values over ``bracket`` (defaults in
    ``general.SOLVABLE``), each sign change refined (``general.neutral_table``).  ``mode.k`` is one
    wave number.  Returns the sorted roots.
    """
    if np.ndim(mode.k):
        raise ParameterError("neutral_values takes one wave number (Mode with a float k)")
    roots = general.neutral_table(axon, mode, solve_for, bracket, samples, settings, rtol=xtol)[0]
    return roots[np.isfinite(roots)]


@dataclass(frozen=True)
class MarginalCurve:
    """A marginal stability curve ``mu(k)`` (or ``Gamma(k)``) of an axon (NaN where no value destabilises)."""

    axon: Axon
    m: int
    k: np.ndarray = field(repr=False)
    values: np.ndarray = field(repr=False)
    solve_for: str = "mu"

    @property
    def mu(self) -> np.ndarray:
        """``mu(k)`` (solved for ``mu``), or the axon's ``mu`` at every ``k`` (solved for ``gamma``)."""
        return self.values if self.solve_for == "mu" else np.full(self.k.shape, self.axon.mu)

    def to_dict(self):
        out = {**self.axon.parameters(include_mu=self.solve_for != "mu"), "m": self.m, "k": [float(x) for x in self.k]}
        out[self.solve_for] = [None if not np.isfinite(x) else float(x) for x in self.values]
        return out


def marginal_curve(axon: Axon, mode: Mode | None = None, mu_min: float = 1.0, solve_for: str = "mu") -> MarginalCurve:
    """The marginal curve over the wave numbers of ``mode`` (default: ``DEFAULT_K``, m = 0), in ``mu`` or ``gamma``."""
    mode = Mode(DEFAULT_K, 0) if mode is None else mode
    if solve_for == "mu":
        values = np.atleast_1d(marginal_mu(axon, mode, mu_min))
    else:
        values = general.marginal_values(axon, Mode(mode.ks, mode.m), solve_for, mu_min)
    return MarginalCurve(axon, mode.m, mode.ks, values, solve_for)
