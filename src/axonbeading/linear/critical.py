"""Critical points (the minimum of the marginal curve) and maps of them (paper Sec. III, Figs. 3-4).

``critical_points`` works on a batch of axons that share the active strain, vectorised over
``rho``, and reports a status per axon instead of letting one point abort the batch:

* ``"ok"``: ``(k_cr, mu_cr)`` found;
* ``"stable"``: no neutral ``mu > mu_min`` at any ``k`` (``k_cr = mu_cr = NaN``);
* ``"below_mu_min"``: a mode is neutral at ``0 < mu <= mu_min`` (the straight axon is already
  unstable there; the smallest root above ``mu_min`` would hide it);
* ``"k_limit"``: ``mu(k)`` still decreases at the search limit ``k_limit``;
* ``"stiff"``: beyond the Riccati integrator's step budget;
* ``"riccati_failed"``: a non-finite impedance on the bracketing grid.

``critical_point`` (one axon) turns the non-``ok`` statuses into the explicit errors the
command line reports.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from scipy.optimize import minimize_scalar

from ..basestate import BaseState
from ..constitutive import active_metric
from ..model import Axon, Mode, active_strain, check_m
from ..parameters import PARAMETERS, ParameterError
from .condition import RiccatiError, determinant, determinant_coefficients, finite, interface_matrix, pencil, real_roots, smallest_above
from .impedance import DEFAULT_RICCATI, RiccatiSettings, StiffnessError
from .general import (check_solve_for, critical_newton, critical_newton_batch, long_wave_active_mu, long_wave_gamma, long_wave_mu,
                      lower_bound, marginal_values, tension_crossings_odd, unstable_at)
from .marginal import marginal_mu, pencil_slope

__all__ = ["BelowMuMinError", "STATUSES", "K_GRID", "CriticalPoint", "CriticalPoints", "critical_points", "critical_point", "general_critical_point", "tethered_threshold", "k_max", "REGIMES",
           "CriticalMap", "MAP_AXES", "map_axes", "critical_map", "parameter_map", "Thresholds", "thresholds"]

STATUSES = ("ok", "stable", "below_mu_min", "k_limit", "stiff", "riccati_failed", "unstable_without_tension")

#: Coarse wave-number grid on which the minimum of mu(k) is first bracketed
#: (extended while the minimum sits at one of its ends).
K_GRID = np.geomspace(0.05, 2.5, 24)


class BelowMuMinError(ValueError):
    """A neutral mode exists at 0 < mu <= mu_min: the marginal 'smallest mu > mu_min' would hide it."""


REGIMES = ("finite-wavelength", "long-wave")


@dataclass(frozen=True)
class CriticalPoint:
    """Minimum of the marginal curve: ``(k_cr, mu_cr)``; ``None`` where stable for all values.

    Solved for ``Gamma`` (``gamma_cr`` set, ``mu_cr`` the axon's ``mu``) the minimum may sit at
    ``k -> 0``: ``k_cr = 0``, regime ``"long-wave"`` (the capillary instability), wavelength
    infinite.  A drained axoplasm (``Axon.poisson``) has a long-wave critical point in ``mu`` too (``k_cr = 0``,
    ``general.long_wave_active_mu``).  ``mu_long_wave``: with ``Gamma > 6 rho^2`` the axon is also unstable at long waves
    for ``mu`` below it (the stable window is ``(mu_long_wave, mu_cr)``).
    """

    axon: Axon
    m: int
    k_cr: float | None
    mu_cr: float | None
    status: str = "ok"
    gamma_cr: float | None = None
    mu_long_wave: float | None = None

    @property
    def regime(self) -> str | None:
        """``"long-wave"`` (``k_cr = 0``), ``"finite-wavelength"``, or ``None`` (no critical point)."""
        if self.k_cr is None:
            return None
        return "long-wave" if self.k_cr == 0.0 else "finite-wavelength"

    @property
    def wavelength(self) -> float | None:
        """Critical wavelength ``2 pi / k_cr`` in units of Ro (``inf`` in the long-wave regime)."""
        if self.k_cr is None:
            return None
        return math.inf if self.k_cr == 0.0 else 2.0 * math.pi / self.k_cr

    @property
    def mode(self) -> Mode | None:
        """The critical mode ``(k_cr, m)`` (``None`` if none, or at ``k_cr = 0``)."""
        return None if not self.k_cr else Mode(self.k_cr, self.m)

    def to_dict(self):
        wl = self.wavelength
        out = {**self.axon.parameters(), "m": self.m, "k_cr": self.k_cr, "mu_cr": self.mu_cr,
               "wavelength": None if wl is None or math.isinf(wl) else wl, "regime": self.regime}
        if self.gamma_cr is not None or self.status == "unstable_without_tension":
            out["gamma_cr"] = self.gamma_cr
        if self.axon.gamma:
            out["mu_long_wave"] = self.mu_long_wave
        if self.status != "ok":
            out["status"] = self.status
        return out


class CriticalPoints(NamedTuple):
    """Arrays over a batch of axons: ``k_cr``, ``mu_cr``, ``status``, and ``below`` (the neutral mu
    ``<= mu_min`` of the ``below_mu_min`` points, NaN elsewhere)."""

    k_cr: np.ndarray
    mu_cr: np.ndarray
    status: np.ndarray
    below: np.ndarray


def _bracket(mu):
    """Index ``i`` of the grid minimum of each column of ``mu`` (-1 where none)."""
    col = np.where(np.isfinite(mu), mu, np.inf)
    i = np.argmin(col, axis=0)
    return np.where(np.isfinite(col[i, np.arange(col.shape[1])]), i, -1)


def _wider_grid(kg, end: str) -> np.ndarray:
    """The grid beyond one end of ``kg`` where a minimum sits: 16 points reaching 8 times farther (``end``: ``"up"``
    towards short waves, ``"down"`` towards long waves), overlapping the last interval."""
    return np.geomspace(kg[-2], 8.0 * kg[-1], 16) if end == "up" else np.geomspace(kg[0] / 8.0, kg[1], 16)


def critical_points(axons, m: int = 0, mu_min: float = 1.0, k_grid=None, k_floor: float = 1e-3, k_limit: float = 1000.0,
                    settings: RiccatiSettings = DEFAULT_RICCATI):
    """Critical points of axons sharing the active strain (vectorised over ``rho``).

    1. ``mu(k)`` on a coarse geometric grid brackets the minimum (the grid is extended while
       the minimum sits at one of its ends, within ``[k_floor, k_limit]``);
    2. ``d mu/dk`` (complex step) at 6 Chebyshev points of the bracket is interpolated by a
       polynomial whose root gives ``k1``;
    3. quasi-Newton steps ``k <- k - mu'(k) / mu''`` with ``mu''`` from the interpolant, until
       the step is below 1e-13 k.

    All axons share each pass.  Returns ``CriticalPoints`` (statuses: module docstring).
    A minimum at ``k_floor`` (``mu(k)`` still decreasing towards long waves) is returned as
    found on the grid, except for a drained axoplasm (``Axon.poisson``, m = 0), whose ``mu(k)`` has the
    exact limit ``general.long_wave_active_mu`` as ``k -> 0``: where the curve's minimum is not below
    that limit, the critical point is ``k_cr = 0``, ``mu_cr`` the limit (the long-wave regime).
    """
    axons = list(axons)
    if not all(a.affine_in("mu") for a in axons):
        raise ValueError("critical_points is the fast path (gamma = 0); use general_critical_point")
    state = BaseState.batch(axons, mu=1.0)
    grid = np.array(K_GRID if k_grid is None else k_grid, dtype=float)
    out, lo, hi = _bracket_minima(state, m, mu_min, grid, k_floor, k_limit, settings)
    act = np.flatnonzero(np.isfinite(lo))
    if act.size:
        _refine_minima(state, m, mu_min, settings, out, act, lo[act], hi[act])
    if m == 0 and state.poisson is not None:
        _drained_long_wave(axons, mu_min, k_floor, out)
    return out


def _drained_long_wave(axons, mu_min: float, k_floor: float, out: CriticalPoints) -> None:
    """The drained axons' long-wave limit (``general.long_wave_active_mu``) replaces a minimum that is not below it, or
    that sits at ``k_floor`` (still decreasing towards it); ``below_mu_min`` if the limit is at or below ``mu_min``."""
    k_cr, mu_cr, status, below = out
    lw = np.array([np.nan if (v := long_wave_active_mu(a)) is None else v for a in axons])
    open_ = np.isin(status, ("ok", "stable")) & np.isfinite(lw)
    wins = open_ & ((status == "stable") | (mu_cr >= lw) | (k_cr <= k_floor))
    low = wins & (lw <= mu_min)
    status[low], below[low], k_cr[low], mu_cr[low] = "below_mu_min", lw[low], np.nan, np.nan
    wins &= ~low
    k_cr[wins], mu_cr[wins], status[wins] = 0.0, lw[wins], "ok"


def _bracket_minima(state, m, mu_min, grid, k_floor, k_limit, settings):
    """Step 1 of ``critical_points``: the grid minimum of ``mu(k)`` of every axon of the batch ``state`` and its bracket
    ``(lo, hi)`` (NaN where there is none), the statuses of the others.  Returns ``(CriticalPoints, lo, hi)``."""
    rho = state.rho
    n = len(rho)
    out = CriticalPoints(np.full(n, np.nan), np.full(n, np.nan), np.full(n, "stable", dtype=object), np.full(n, np.nan))
    k_cr, mu_cr, status, below_mu = out
    lo, hi = np.full(n, np.nan), np.full(n, np.nan)
    pending = [(np.arange(n), grid)]
    while pending:
        todo, kg = pending.pop()
        try:
            M0, M1 = pencil(state.with_rho(rho[None, todo]), kg[:, None] * np.ones(todo.size), m, settings)
        except StiffnessError:  # the step budget is set by the stiffest axon of the batch: retry them one by one
            if todo.size > 1:
                pending += [(np.array([j]), kg) for j in todo]
            else:
                status[todo] = "stiff"
            continue
        failed = ~np.all(finite(M0, M1), axis=0)
        status[todo[failed]] = "riccati_failed"
        keep = ~failed
        todo, M0, M1 = todo[keep], M0[:, keep], M1[:, keep]
        roots = real_roots(determinant_coefficients(M0, M1))
        low = np.where((roots > 0) & (roots <= mu_min), roots, np.inf).min(axis=(0, -1))
        below = np.isfinite(low)
        status[todo[below]] = "below_mu_min"
        below_mu[todo[below]] = low[below]
        todo, roots = todo[~below], roots[:, ~below]
        mu = smallest_above(roots, mu_min)
        i = _bracket(mu)
        up = (i == len(kg) - 1) & (kg[-1] < k_limit)
        down = (i == 0) & (kg[0] > k_floor)
        inner = (i > 0) & (i < len(kg) - 1)
        lo[todo[inner]], hi[todo[inner]] = kg[i[inner] - 1], kg[i[inner] + 1]
        # the grid minimum stands until the refinement improves on it
        k_cr[todo[inner]] = kg[i[inner]]
        mu_cr[todo[inner]] = mu[i[inner], np.flatnonzero(inner)]
        status[todo[inner]] = "ok"
        edge = (i >= 0) & ~inner & ~up & ~down
        at_limit = edge & (i == len(kg) - 1)
        status[todo[at_limit]] = "k_limit"
        floor = edge & ~at_limit
        k_cr[todo[floor]] = kg[i[floor]]
        mu_cr[todo[floor]] = mu[i[floor], np.flatnonzero(floor)]
        status[todo[floor]] = "ok"
        pending += [(todo[mask], _wider_grid(kg, end)) for mask, end in ((up, "up"), (down, "down")) if mask.any()]
    return out, lo, hi


def _refine_minima(state, m, mu_min, settings, out: CriticalPoints, act, a, b) -> None:
    """Steps 2 and 3 of ``critical_points`` on the axons ``act`` of the batch, whose minima lie in ``[a, b]``: the root of
    the interpolated ``d mu/dk``, then quasi-Newton; ``out`` is updated where a step improves on the grid minimum."""
    k_cr, mu_cr, status, _ = out
    rho = state.rho
    x = np.cos(np.pi * (np.arange(6) + 0.5) / 6)[:, None]
    kc = 0.5 * (a + b) + 0.5 * (b - a) * x
    try:
        _, dmu = pencil_slope(state.with_rho(rho[None, act]), kc, m, mu_min, settings)
    except StiffnessError:  # beyond the step budget on the refined bracket: the grid minimum is not refined
        status[act] = "stiff"
        k_cr[act] = mu_cr[act] = np.nan
        return
    k1, d2 = np.full(act.size, np.nan), np.full(act.size, np.nan)
    for j in range(act.size):
        ok = np.isfinite(dmu[:, j])
        if ok.sum() < 3:
            continue
        poly = np.polynomial.Polynomial.fit(kc[ok, j], dmu[ok, j], min(5, ok.sum() - 1))
        roots = poly.roots()
        roots = roots[(np.abs(roots.imag) < 1e-12) & (roots.real >= a[j]) & (roots.real <= b[j])].real
        roots = roots[poly.deriv()(roots) > 0]
        if roots.size:
            k1[j] = roots[np.argmin(np.abs(roots - 0.5 * (a[j] + b[j])))]
            d2[j] = poly.deriv()(k1[j])
    live = np.isfinite(k1)
    for _ in range(6):
        if not live.any():
            break
        idx = np.flatnonzero(live)
        try:
            mu_n, dmu_n = pencil_slope(state.with_rho(rho[act[idx]]), k1[idx], m, mu_min, settings)
        except StiffnessError:  # keep the interpolated estimate
            break
        step = dmu_n / d2[idx]
        good = np.isfinite(step) & np.isfinite(mu_n)
        gi = act[idx[good]]
        better = (mu_n[good] - 0.5 * dmu_n[good] * step[good]) <= mu_cr[gi] * (1 + 1e-9)
        k_cr[gi[better]] = (k1[idx[good]] - step[good])[better]
        mu_cr[gi[better]] = (mu_n[good] - 0.5 * dmu_n[good] * step[good])[better]
        k1[idx[good]] -= step[good]
        live[idx] = good & (np.abs(np.where(good, step, 0.0)) > 1e-13 * np.abs(k1[idx]))


def _minimum_newton(axon, m, solve_for, kg, v, i, settings):
    """Refine the grid minimum ``(kg[i], v[i])`` of a marginal curve (general path).

    Newton on ``D = 0``, ``D_k = 0`` (``general.critical_newton``); if it fails or leaves the
    bracket ``[kg[i-1], kg[i+1]]``, Brent's method on the marginal value itself.
    """
    found = critical_newton(axon, m, solve_for, kg[i], v[i], settings)
    if found is not None and kg[i - 1] < found[0] < kg[i + 1] and found[1] <= v[i] * (1 + 1e-9) and found[2] > 0:
        return found[:2]
    f = lambda k: float(marginal_values(axon, Mode(np.array([k]), m), solve_for, settings=settings)[0])  # noqa: E731
    res = minimize_scalar(f, bounds=(kg[i - 1], kg[i + 1]), method="bounded", options={"xatol": 1e-10 * kg[i]})
    return float(res.x), float(res.fun)


def _seeded_minima(axons, m, seeds, mu_min, settings):
    """Newton on ``D = D_k = 0`` from the tension-free critical points ``seeds = (k, mu)`` (arrays) of axons that share the
    strain and the tension (vectorised over ``rho``); where Newton fails from there, it starts again from the tension's
    marginal ``mu`` at the seed's ``k``.  A result is accepted where the curvature of ``mu(k)`` is positive
    and the parity of the neutral values from the lower bound (``general.unstable_at``) up to it says that the mode is
    stable just below it: the first destabilising ``mu`` at ``k_cr``.  Returns ``(k, mu)`` arrays, NaN where not accepted."""
    first = axons[0]
    rho = np.array([a.rho for a in axons], dtype=float)
    metric, gamma, poisson = active_metric(first.lambda_theta, first.lambda_z), first.gamma, first.poisson

    def determinant_at(g):
        def D(vv, kk, idx):
            state = BaseState(np.broadcast_to(rho[idx], vv.shape), metric, vv, g, poisson)
            with np.errstate(all="ignore"):
                return determinant(interface_matrix(state, kk, m, settings))
        return D

    # Newton at the tension from the tension-free seeds; where that fails, continued in Gamma/4, Gamma/2, Gamma
    k0, mu0 = np.array(seeds[0], dtype=float), np.array(seeds[1], dtype=float)
    D = determinant_at(gamma)
    k, mu, curv = critical_newton_batch(D, k0, mu0)
    for i in np.flatnonzero(~np.isfinite(k) & np.isfinite(k0)):
        # far from the seed (a tension comparable to mu): Newton again from the tension's own marginal mu at the seed's k
        v = marginal_values(axons[i], Mode(np.array([k0[i]]), m), "mu", mu_min, samples=32, settings=settings)[0]
        if np.isfinite(v):
            k[i:i + 1], mu[i:i + 1], curv[i:i + 1] = critical_newton_batch(lambda vv, kk, idx, i=i: D(vv, kk, idx + i), [k0[i]], [v])
    lower = np.array([lower_bound(a, m, "mu", mu_min) for a in axons])
    ok = np.isfinite(k) & (curv > 0) & (mu > lower)
    idx = np.flatnonzero(ok)
    if idx.size:
        t = np.linspace(0.0, 1.0, 16)[:, None]
        grid = np.exp(np.log(lower[idx]) + t * (np.log(mu[idx] * (1 - 1e-6)) - np.log(lower[idx])))
        d = D(grid, np.broadcast_to(k[idx], grid.shape), idx)
        crossings = np.sum(np.sign(d[:-1]) * np.sign(d[1:]) < 0, axis=0)
        M0, M1 = pencil(BaseState(rho[idx], metric, 1.0, 0.0, poisson), k[idx], m, settings)
        roots = real_roots(determinant_coefficients(M0, M1))
        unstable = (np.sum((roots > 0) & (roots < lower[idx, None]), axis=-1) % 2) == 1
        if gamma:
            unstable ^= tension_crossings_odd(rho[idx], metric, gamma, k[idx], lower[idx], m, settings, poisson=poisson)
        good = np.all(np.isfinite(d), axis=0) & finite(M0, M1) & ~(unstable ^ (crossings % 2 == 1))
        ok[idx[~good]] = False
    return np.where(ok, k, np.nan), np.where(ok, mu, np.nan)


def general_critical_point(axon: Axon, m: int = 0, solve_for: str = "mu", mu_min: float = 1.0, k_floor: float = 1e-3,
                           k_limit: float = 1000.0, settings: RiccatiSettings = DEFAULT_RICCATI, seed=None) -> CriticalPoint:
    """The minimum over ``k`` of the destabilising ``mu`` or ``Gamma`` by the general path (any model).

    The marginal values (``general.marginal_values``) on ``K_GRID``, extended while the minimum
    sits at an end, then Newton on ``D = D_k = 0``.  For ``Gamma`` and ``m = 0`` the curve is
    compared with its exact long-wave limit ``general.long_wave_gamma``: if no finite ``k`` lies
    below it, the threshold is that limit at ``k_cr = 0`` (the capillary, long-wave regime).
    Statuses as ``critical_points`` (``"below_mu_min"``: a mode is already unstable at the lower end
    of the ``mu`` search, ``general.lower_bound``), plus ``"unstable_without_tension"`` (solving for
    ``Gamma`` with ``mu`` above the tension-free threshold: ``gamma_cr = 0``).

    Solving for ``mu`` with a tension, Newton starts first from the tension-free critical point
    (``seed``, default: the pencil's; ``False``: scan only), and the scan runs only if that is not confirmed.
    A drained axoplasm (``Axon.poisson``, m = 0) has the long-wave limit ``general.long_wave_active_mu``: where the
    minimum found is not below it (or sits at ``k_floor``), the critical point is that limit at ``k_cr = 0``.
    """
    check_solve_for(axon, solve_for)
    cp = _general_critical_point(axon, m, solve_for, mu_min, k_floor, k_limit, settings, seed)
    act = long_wave_active_mu(axon) if solve_for == "mu" and m == 0 else None
    if act is None or cp.status not in ("ok", "stable") or act <= lower_bound(axon, m, "mu", mu_min):
        return cp
    if cp.k_cr is None or cp.mu_cr >= act or cp.k_cr <= k_floor:
        return CriticalPoint(axon, m, 0.0, act, "ok", mu_long_wave=cp.mu_long_wave)
    return cp


def _general_critical_point(axon: Axon, m: int, solve_for: str, mu_min: float, k_floor: float, k_limit: float, settings,
                            seed) -> CriticalPoint:
    """``general_critical_point`` before the drained long-wave limit."""
    mu_lw = long_wave_mu(axon) if solve_for == "mu" and m == 0 else None
    v_lw = long_wave_gamma(axon) if solve_for == "gamma" and m == 0 else None

    def point(k_cr, value, status="ok"):
        if solve_for == "gamma":
            return CriticalPoint(axon, m, k_cr, axon.mu, status, gamma_cr=value)
        return CriticalPoint(axon, m, k_cr, value, status, mu_long_wave=mu_lw)

    if solve_for == "mu" and axon.gamma and seed is not False:
        found = _seeded_critical(axon, m, mu_min, settings, seed)
        if found is not None:
            return point(*found)
    kg, v, i, decided = _scan_minimum(axon, m, solve_for, mu_min, k_floor, k_limit, settings, v_lw)
    if decided is not None:
        return point(*decided)
    if v_lw is not None and (i == 0 or v[i] >= v_lw):
        return point(0.0, v_lw)
    if solve_for == "mu" and axon.gamma:
        # a mode already unstable where the search starts, next to the grid minimum: the minimum is the lower bound
        # itself (where that mode's neutral curve crosses it), not a critical point
        unstable = unstable_at(axon, Mode(kg, m), lower_bound(axon, m, "mu", mu_min), settings)
        if unstable[max(0, i - 1):i + 2].any():
            return point(None, None, "below_mu_min")
    if i == len(kg) - 1:
        return point(None, None, "k_limit")
    if i == 0:  # still decreasing at k_floor
        return point(float(kg[0]), float(v[0]))
    k_cr, v_cr = _minimum_newton(axon, m, solve_for, kg, v, i, settings)
    if v_lw is not None and v_cr >= v_lw:
        return point(0.0, v_lw)
    return point(k_cr, v_cr)


def _seeded_critical(axon: Axon, m: int, mu_min: float, settings, seed):
    """``(k_cr, mu_cr)`` by Newton from the tension-free critical point (``seed``, default the pencil's), confirmed as
    the first destabilising value (``_seeded_minima``); None if not confirmed."""
    if seed is None:
        k0, mu0, st0, _ = critical_points([axon.replace(gamma=0.0)], m, mu_min, settings=settings)
        seed = (k0[0], mu0[0]) if st0[0] == "ok" and k0[0] > 0 else None  # not from a long-wave (drained) point
    if seed is None or not seed[0] > 0:
        return None
    k1, mu1 = _seeded_minima([axon], m, (np.array([seed[0]]), np.array([seed[1]])), mu_min, settings)
    return (float(k1[0]), float(mu1[0])) if np.isfinite(k1[0]) else None


def _scan_minimum(axon: Axon, m: int, solve_for: str, mu_min: float, k_floor: float, k_limit: float, settings, v_lw):
    """The marginal values on ``K_GRID``, extended while the minimum sits at an end (not towards long waves when the
    long-wave limit ``v_lw`` is known): ``(grid, values, index of the minimum, None)``, or ``(.., .., .., (k_cr, value,
    status))`` where the scan decides (stiff, unstable without tension, stable, the long-wave limit)."""
    kg = np.array(K_GRID, dtype=float)
    while True:
        try:
            v = marginal_values(axon, Mode(kg, m), solve_for, mu_min, samples=32, settings=settings,
                                upper=None if v_lw is None else v_lw * (1.0 + 1e-9))  # only values below the k -> 0 limit matter
        except StiffnessError:
            return kg, None, None, (None, None, "stiff")
        if solve_for == "gamma" and np.any(v == 0.0):
            return kg, v, None, (None, 0.0, "unstable_without_tension")
        finite_v = np.isfinite(v)
        if not finite_v.any():
            return kg, v, None, ((0.0, v_lw, "ok") if v_lw is not None else (None, None, "stable"))
        i = int(np.argmin(np.where(finite_v, v, np.inf)))
        if i == len(kg) - 1 and kg[-1] < k_limit:
            kg = _wider_grid(kg, "up")
        elif i == 0 and kg[0] > k_floor and v_lw is None:
            kg = _wider_grid(kg, "down")
        else:
            return kg, v, i, None


def tethered_thresholds(axon: Axon, length: float, solve_for: str = "mu", mu_min: float = 1.0, k_max: float = 3.0) -> tuple:
    """``(n, v)``: the waves ``u_R ~ cos(n pi Z / L)`` that a homogeneous axon of ``length`` with sliding ends admits,
    ``n pi / L <= k_max``, and their linear thresholds ``v(n pi / L)`` in ``mu`` (fast or general path) or in ``gamma``
    (at the axon's ``mu``; its own ``gamma`` is ignored), nan where the wave is stable."""
    n = np.arange(1, max(2, int(math.ceil(k_max * length / math.pi))) + 1)
    mode = Mode(n * math.pi / length)
    if solve_for == "mu":
        return n, np.asarray(marginal_mu(axon.replace(mu=None), mode, mu_min), dtype=float)
    return n, np.asarray(marginal_values(axon.replace(gamma=0.0), mode, solve_for, mu_min), dtype=float)


def tethered_threshold(axon: Axon, length: float, solve_for: str = "mu", mu_min: float = 1.0, k_max: float = 3.0) -> tuple:
    """``(value, n)``: the linear threshold of a homogeneous axon of ``length`` with sliding ends, ``min_n v(n pi / L)``
    of ``tethered_thresholds``; ``(None, None)`` if no admissible wave destabilises."""
    n, v = tethered_thresholds(axon, length, solve_for, mu_min, k_max)
    if not np.isfinite(v).any():
        return None, None
    i = int(np.nanargmin(v))
    return float(v[i]), int(n[i])


def critical_point(axon: Axon, m: int = 0, mu_min: float = 1.0, settings: RiccatiSettings = DEFAULT_RICCATI,
                   k_limit: float = 1000.0, solve_for: str = "mu") -> CriticalPoint:
    """Critical wave number and threshold of one axon: the minimum of ``mu(k)`` (or of ``Gamma(k)``), Sec. III, Fig. 3.

    Parameters
    ----------
    axon : Axon
        The axon (its ``mu`` is used only with ``solve_for="gamma"``).
    m : int
        The azimuthal number.
    mu_min : float
        The threshold is the smallest neutral ``mu`` above this (units of ``mu_i``).
    solve_for : {"mu", "gamma"}
        ``"mu"`` (the fast path when ``Axon.affine_in("mu")``, else the general path) or ``"gamma"`` (the tension
        ``Gamma = gamma/(mu_i Ro)`` at the axon's ``mu``; the long-wave regime has ``k_cr = 0``).

    Returns
    -------
    CriticalPoint
        ``k_cr`` (units 1/Ro), ``mu_cr`` or ``gamma_cr``, ``wavelength`` (Ro), ``regime``, ``status``; ``k_cr = None``
        where the axon is stable for every value.  ``BelowMuMinError`` if a mode is neutral at or below ``mu_min``;
        ``ValueError`` if ``mu(k)`` still decreases at the search limit; ``StiffnessError`` / ``RiccatiError`` if the
        integrator fails.

    Examples
    --------
    >>> cp = critical_point(Axon(0.8, 0.5))
    >>> round(cp.k_cr, 8), round(cp.mu_cr, 5)
    (0.69154358, 361.48753)
    """
    m = check_m(m)
    if solve_for != "mu" or not axon.affine_in("mu"):
        cp = general_critical_point(axon, m, solve_for, mu_min, k_limit=k_limit, settings=settings)
        if cp.status == "stiff":
            raise StiffnessError(f"the cortex is too stiff for the Riccati integrator ({axon.label()}, m = {m})")
        if cp.status == "k_limit":
            raise ValueError(f"the marginal curve still decreases at the search limit k = {k_limit:g} ({axon.label()})")
        if cp.status == "below_mu_min":
            lower = lower_bound(axon, m, "mu", mu_min)
            raise BelowMuMinError(f"a mode is already unstable at mu = {lower:.4g}, the lower end of the search ({axon.label()}; "
                                  "mu_min, Gamma/30 and the capillary band bound it): lower mu_min (--mu-min)")
        return cp
    k_cr, mu_cr, status, below = critical_points([axon], m, mu_min, k_limit=k_limit, settings=settings)
    st = status[0]
    if st == "below_mu_min":
        raise BelowMuMinError(f"a mode is neutral at mu = {below[0]:.4g} <= mu_min = {mu_min:g} ({axon.label()}): the straight "
                              "axon is already unstable there; lower mu_min (--mu-min)")
    if st == "k_limit":
        raise ValueError(f"mu(k) still decreases at the search limit k = {k_limit:g} ({axon.label()}): no critical point bracketed")
    if st == "stiff":
        raise StiffnessError(f"the cortex is too stiff for the Riccati integrator ({axon.label()}, m = {m}: more than "
                             f"{settings.max_steps} steps)")
    if st == "riccati_failed":
        raise RiccatiError(f"the Riccati integration of the cortex impedance blew up (m = {m}, {axon.label()}); use "
                           "axonbeading.linear.collocation for these parameters")
    if st == "stable":
        return CriticalPoint(axon, m, None, None, st)
    return CriticalPoint(axon, m, float(k_cr[0]), float(mu_cr[0]), st)


def k_max(axon: Axon, m: int = 0, mu_min: float = 1.0, k_hi: float = 50.0, tol: float = 1e-10):
    """Wave number above which no ``mu > mu_min`` destabilises (``None`` if unbounded up to ``k_hi``)."""
    cp = critical_point(axon, m, mu_min)
    if cp.k_cr is None:
        return None
    grid = np.geomspace(cp.k_cr, k_hi, 60)
    unstable = np.isfinite(marginal_mu(axon, Mode(grid, m), mu_min))
    if unstable.all():
        return None
    i = int(np.argmin(unstable))  # first stable grid point
    lo, hi = grid[i - 1], grid[i]
    while hi - lo > tol * hi:
        mid = 0.5 * (lo + hi)
        if np.isfinite(marginal_mu(axon, Mode(mid, m), mu_min)):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@dataclass(frozen=True)
class CriticalMap:
    """Critical points over a grid of two model parameters: arrays of shape ``(len(rows), len(columns))``.

    ``axes = ((name, values), (name, values))`` names the grid (``rho`` x ``lambda_a``, Fig. 4;
    ``lambda_theta`` x ``lambda_z``; ...), ``fixed`` the other parameters.  ``solve_for`` is ``"mu"``
    (``value_cr = mu_cr``) or ``"gamma"`` (``value_cr = gamma_cr`` at the fixed ``mu``; the regime
    ``"long-wave"`` where ``k_cr = 0``, and ``long_wave``, the exact ``k -> 0`` limit ``general.long_wave_gamma`` at
    each point).
    """

    axes: tuple
    m: int
    k_cr: np.ndarray
    value_cr: np.ndarray
    status: np.ndarray
    fixed: dict = field(default_factory=dict)
    solve_for: str = "mu"
    long_wave: np.ndarray | None = None  # solved for gamma: the long-wave limit long_wave_gamma at each point

    def axis(self, name: str) -> np.ndarray:
        for n, values in self.axes:
            if n == name:
                return values
        raise AttributeError(f"this map has no axis {name!r} (axes: {', '.join(n for n, _ in self.axes)})")

    @property
    def rho(self):
        return self.axis("rho")

    @property
    def lambda_a(self):
        return self.axis("lambda_a")

    @property
    def mu_cr(self):
        return self.value_cr if self.solve_for == "mu" else np.full(self.k_cr.shape, self.fixed.get("mu", np.nan))

    @property
    def wavelength(self):
        with np.errstate(divide="ignore"):
            return np.where(self.k_cr == 0, np.inf, 2.0 * np.pi / self.k_cr)

    @property
    def regime(self) -> np.ndarray:
        return np.where(np.isnan(self.k_cr), "", np.where(self.k_cr == 0, "long-wave", "finite-wavelength"))

    @property
    def columns(self) -> tuple:
        """The CSV columns of ``rows`` (Fig. 4's map keeps the columns of the paper's reproduction)."""
        value = "mu_cr" if self.solve_for == "mu" else "gamma_cr"
        extra = ("regime",) if self.solve_for == "gamma" or self.fixed.get("gamma") else ()
        return (self.axes[0][0], self.axes[1][0], "k_cr", value, "wavelength", "status", *extra)

    def rows(self):
        """One dict per grid point, with the CSV columns ``columns``."""
        (n0, v0), (n1, v1) = self.axes
        value = "mu_cr" if self.solve_for == "mu" else "gamma_cr"
        wl, regime = self.wavelength, self.regime
        for i, a in enumerate(v0):
            for j, b in enumerate(v1):
                row = {n0: float(a), n1: float(b), "k_cr": float(self.k_cr[i, j]), value: float(self.value_cr[i, j]),
                       "wavelength": float(wl[i, j]), "status": str(self.status[i, j]), "regime": str(regime[i, j])}
                yield {c: row[c] for c in self.columns}

    def counts(self) -> dict:
        """How many grid points have each status."""
        values, counts = np.unique(self.status.astype(str), return_counts=True)
        return dict(zip(values.tolist(), counts.tolist()))


MAP_AXES = ("rho", "lambda_a", "lambda_theta", "lambda_z", "gamma", "mu", "poisson")


def map_axes(given: dict, solve_for: str = "mu") -> tuple:
    """``(rows, columns, fixed)`` of a map from the parameters ``given`` (name in ``MAP_AXES`` -> list of values): those
    with several values are the axes (at most two); with fewer, ``rho`` and then the first strain or tension parameter
    given.  ``rows``, ``columns``: ``(name, values)``; ``fixed``: name -> value.  ``solve_for="gamma"`` needs a fixed ``mu``
    and no ``gamma``; a map of ``mu_cr`` takes no ``mu``."""
    given = {name: list(v) for name, v in given.items() if name in MAP_AXES and v is not None}
    active_strain(*(given[n][0] if n in given else None for n in ("lambda_a", "lambda_theta", "lambda_z")))
    if given.get("gamma") in ([], [0.0]):
        given.pop("gamma")
    if solve_for == "gamma":
        if "mu" not in given:
            raise ParameterError("solving for gamma needs the stiffness ratio mu (--mu, mu_o/mu_i > 0)")
        if "gamma" in given:
            raise ParameterError("solving for gamma computes Gamma: do not give gamma (--gamma) with it")
    elif "mu" in given:
        raise ParameterError("mu (--mu) is the fixed stiffness ratio of solving for gamma; a map of mu_cr takes no mu")
    varying = [n for n in MAP_AXES if n in given and len(given[n]) > 1]
    if len(varying) > 2:
        raise ParameterError(f"a map has two axes; {', '.join(PARAMETERS[n].flag for n in varying)} are all grids")
    if len(varying) < 2:
        pair = ["rho"] + [n for n in varying if n != "rho"]
        for n in (n for n in ("lambda_a", "lambda_theta", "lambda_z", "gamma") if n in given):
            if len(pair) == 2:
                break
            if n not in pair:
                pair.append(n)
        varying = pair
    rows, cols = varying
    fixed = {n: v[0] for n, v in given.items() if n not in varying}
    return (rows, given[rows]), (cols, given[cols]), fixed


def critical_map(rho, lambda_a, m: int = 0, progress=None, mu_min: float = 1.0, gamma: float = 0.0) -> CriticalMap:
    """Critical points on the grid ``rho x lambda_a`` of isotropic axons (Fig. 4; vectorised over ``rho`` when ``gamma = 0``)."""
    return parameter_map(("rho", rho), ("lambda_a", lambda_a), {"gamma": gamma} if gamma else {}, m, "mu", progress, mu_min)


def parameter_map(rows, columns, fixed: dict | None = None, m: int = 0, solve_for: str = "mu", progress=None,
                  mu_min: float = 1.0) -> CriticalMap:
    """Critical points over the grid ``rows x columns``, each ``(name, values)`` with ``name`` in ``MAP_AXES``.

    ``fixed`` gives the other parameters (e.g. ``{"rho": 0.9}`` for ``lambda_theta x lambda_z``;
    ``{"mu": 300}`` with ``solve_for="gamma"``).  Columns of ``rho`` at ``gamma = 0`` go through the
    vectorised ``critical_points``; otherwise point by point (the general path when ``gamma > 0``
    or solving for ``gamma``).  ``progress(n)`` is called after each column with its point count.
    Points that cannot be computed carry their status.
    """
    (n0, v0), (n1, v1) = rows, columns
    fixed = dict(fixed or {})
    for name in (n0, n1, *fixed):
        if name not in MAP_AXES:
            raise ParameterError(f"a map axis must be one of {', '.join(MAP_AXES)}, got {name!r}")
    if n0 == n1 or n0 in fixed or n1 in fixed:
        raise ParameterError("the two map axes and the fixed parameters must be different parameters")
    v0 = np.atleast_1d(np.asarray(v0, dtype=float))
    v1 = np.atleast_1d(np.asarray(v1, dtype=float))
    m = check_m(m)
    grid = [[Axon.from_parameters({**fixed, n0: a, n1: b}) for a in v0] for b in v1]  # validates every grid value
    k_cr = np.full((len(v0), len(v1)), np.nan)
    value = np.full_like(k_cr, np.nan)
    status = np.full(k_cr.shape, "", dtype=object)
    for j, axons in enumerate(grid):
        if solve_for == "mu" and n0 == "rho" and all(a.affine_in("mu") for a in axons):
            k_cr[:, j], value[:, j], status[:, j], _ = critical_points(axons, m, mu_min)
        else:
            todo = np.arange(len(axons))
            if solve_for == "mu" and n0 == "rho":  # the column at once: Newton from its tension-free critical points
                k0, mu0, st0, _ = critical_points([a.replace(gamma=0.0) for a in axons], m, mu_min)
                k1, mu1 = _seeded_minima(axons, m, (np.where(st0 == "ok", k0, np.nan), mu0), mu_min, DEFAULT_RICCATI)
                found = np.isfinite(k1)
                k_cr[found, j], value[found, j], status[found, j] = k1[found], mu1[found], "ok"
                todo = np.flatnonzero(~found)
            for i in todo:
                k_cr[i, j], value[i, j], status[i, j] = _one_point(axons[i], m, solve_for, mu_min)
        if progress is not None:
            progress(len(v0))
    long_wave = np.array([[long_wave_gamma(a) for a in axons] for axons in grid]).T if solve_for == "gamma" else None
    return CriticalMap(((n0, v0), (n1, v1)), m, k_cr, value, status, fixed, solve_for, long_wave)


def _one_point(axon: Axon, m: int, solve_for: str, mu_min: float):
    """``(k_cr, value_cr, status)`` of one axon, never raising for a per-point failure."""
    if solve_for == "mu" and axon.affine_in("mu"):
        k, mu, st, _ = critical_points([axon], m, mu_min)
        return k[0], mu[0], st[0]
    try:
        cp = general_critical_point(axon, m, solve_for, mu_min)
    except (StiffnessError, RiccatiError, FloatingPointError):
        return np.nan, np.nan, "stiff"
    value = cp.gamma_cr if solve_for == "gamma" else cp.mu_cr
    return (np.nan if cp.k_cr is None else cp.k_cr), (np.nan if value is None else value), cp.status


@dataclass(frozen=True)
class Thresholds:
    """What destabilises a straight axon: the critical point in ``mu`` (``critical``, searched from ``mu = 0``: a cortex
    softer than the axoplasm is allowed), and at the axon's ``mu`` the capillary threshold in ``Gamma`` (``tension``,
    without the axon's tension; None unless asked for)."""

    axon: Axon
    critical: CriticalPoint
    tension: CriticalPoint | None = None

    def unstable_active(self, mu: float) -> bool:
        """``mu`` above the finite-wavelength threshold: periodic beads (the active mechanism)."""
        return self.critical.mu_cr is not None and mu > self.critical.mu_cr

    def unstable_capillary(self, mu: float) -> bool:
        """``mu`` below the long-wave threshold of the tension: a localised bulge (the capillary mechanism)."""
        return self.critical.mu_long_wave is not None and mu < self.critical.mu_long_wave

    def mechanism(self, mu: float) -> str | None:
        """``"capillary"``, ``"active"`` or None (stable) at ``mu``."""
        return "capillary" if self.unstable_capillary(mu) else "active" if self.unstable_active(mu) else None


def thresholds(axon: Axon, tension: bool = False) -> Thresholds:
    """The thresholds of ``axon`` (``Thresholds``); ``tension``: also the capillary threshold at ``axon.mu``."""
    cp = critical_point(axon.replace(mu=None), mu_min=0.0)
    tcp = critical_point(axon.replace(gamma=0.0), solve_for="gamma") if tension else None
    return Thresholds(axon, cp, tcp)
