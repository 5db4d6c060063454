"""Bifurcation condition, marginal curves and critical points (paper Sec. III, App. A).

Interface condition (derived, not eq. A12 as printed).  With the impedance
defined by ``R S = Z U`` (eq. A5), continuity of displacement and traction at
``R = rho`` for a core field ``U = Omega c``, ``S = Sigma c`` gives
``rho Sigma c = Z(rho) Omega c``, hence::

    D(mu) = det( rho Sigma(rho) - Z(rho) Omega(rho) ) = 0.

The printed criterion ``det(Sigma - Z Omega) = 0`` (with eq. A11 ``S = Z U``)
drops the factor ``rho``; it is not consistent with eq. (A5) and moves the
thresholds (see ``tests/test_stability.py::test_printed_criterion_differs``).

Both sides are affine in ``mu``: the cortex impedance is ``mu Zhat`` (see
``impedance``) and the core tractions are ``Sigma0 + p Sigma1`` with
``p = C1 = 1 + mu q``, ``q = (lambda_a**6 - 1) log(rho) / lambda_a**2``.  So::

    D(mu) = det(M0 + mu M1),   M0 = rho (Sigma0 + Sigma1),
                                M1 = rho q Sigma1 - Zhat Omega,

a polynomial of degree n (2 for m = 0, 3 otherwise) whose real roots are the
neutral stiffness ratios at wave number k.  The marginal ``mu(k)`` is the
smallest root above ``mu_min`` (1 by default).  The derivative ``d mu / dk``
follows from ``dD/dk`` by complex-step differentiation of the whole pipeline.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .axoplasm import axoplasm_solutions
from .impedance import cortex_impedance
from .model import check_k, check_lambda_a, check_m, check_rho, pressure_slope

__all__ = [
    "RiccatiError",
    "BelowMuMinError",
    "pencil",
    "determinant_coefficients",
    "neutral_mus",
    "marginal_mu",
    "marginal_slope",
    "printed_marginal_mu",
    "MarginalCurve",
    "marginal_curve",
    "CriticalPoint",
    "critical_point",
    "critical_points",
    "k_max",
    "ModeShape",
    "mode_shape",
    "CriticalMap",
    "critical_map",
]

_H = 1e-30  # complex-step size


class BelowMuMinError(ValueError):
    """A neutral mode exists at 0 < mu <= mu_min: the marginal 'smallest mu > mu_min' would hide it."""


class RiccatiError(FloatingPointError):
    """The integrated cortex impedance is not finite (m >= 1 at strong contraction)."""


def pencil(k, m: int, rho, lambda_a: float):
    """``(M0, M1)`` with ``D(mu) = det(M0 + mu M1)``; ``k`` and ``rho`` broadcast."""
    k, rho = np.broadcast_arrays(np.asarray(k), np.asarray(rho, dtype=float))
    with np.errstate(over="ignore", invalid="ignore"):
        Zhat = cortex_impedance(k, m, rho, lambda_a)
    if not np.all(np.isfinite(Zhat)):
        raise RiccatiError(
            f"the Riccati integration of the cortex impedance blew up (m = {m}, lambda_a = {lambda_a:g}); "
            "use axonbeading.collocation for these parameters")
    Om, S0, S1, _ = axoplasm_solutions(rho, k, m)
    q = pressure_slope(lambda_a) * np.log(rho)
    r = rho[..., None, None]
    M0 = r * (S0 + S1)
    M1 = r * q[..., None, None] * S1 - Zhat @ Om
    return M0, M1


def _det2(A):
    return A[..., 0, 0] * A[..., 1, 1] - A[..., 0, 1] * A[..., 1, 0]


def _det3(A):
    return (
        A[..., 0, 0] * (A[..., 1, 1] * A[..., 2, 2] - A[..., 1, 2] * A[..., 2, 1])
        - A[..., 0, 1] * (A[..., 1, 0] * A[..., 2, 2] - A[..., 1, 2] * A[..., 2, 0])
        + A[..., 0, 2] * (A[..., 1, 0] * A[..., 2, 1] - A[..., 1, 1] * A[..., 2, 0])
    )


def _adj3(A):
    """Adjugate of 3x3 matrices (last two axes)."""
    C = np.empty_like(A)
    for i in range(3):
        for j in range(3):
            r = [x for x in range(3) if x != i]
            c = [x for x in range(3) if x != j]
            minor = A[..., r[0], c[0]] * A[..., r[1], c[1]] - A[..., r[0], c[1]] * A[..., r[1], c[0]]
            C[..., j, i] = (-1) ** (i + j) * minor
    return C


def determinant_coefficients(M0, M1):
    """Coefficients ``c[j]`` (ascending) of ``det(M0 + mu M1) = sum_j c[j] mu**j``."""
    n = M0.shape[-1]
    if n == 2:
        c1 = M0[..., 0, 0] * M1[..., 1, 1] + M1[..., 0, 0] * M0[..., 1, 1] - M0[..., 0, 1] * M1[..., 1, 0] - M1[..., 0, 1] * M0[..., 1, 0]
        return np.stack([_det2(M0), c1, _det2(M1)], -1)
    c1 = np.einsum("...ij,...ji->...", _adj3(M0), M1)
    c2 = np.einsum("...ij,...ji->...", _adj3(M1), M0)
    return np.stack([_det3(M0), c1, c2, _det3(M1)], -1)


def _real_roots(c):
    """Real roots of the real polynomials ``sum c[j] x**j`` (last axis), sorted, NaN-padded."""
    n = c.shape[-1] - 1
    out = np.full(c.shape[:-1] + (n,), np.nan)
    if n == 2:
        c0, c1, c2 = c[..., 0], c[..., 1], c[..., 2]
        disc = c1 * c1 - 4.0 * c0 * c2
        ok = disc >= 0
        sq = np.sqrt(np.where(ok, disc, 0.0))
        qq = -0.5 * (c1 + np.copysign(sq, c1))
        with np.errstate(divide="ignore", invalid="ignore"):
            r1 = np.where(ok, qq / c2, np.nan)
            r2 = np.where(ok, c0 / qq, np.nan)
        out[..., 0] = np.fmin(r1, r2)
        out[..., 1] = np.fmax(r1, r2)
        return out
    lead = c[..., -1]
    comp = np.zeros(c.shape[:-1] + (n, n))
    comp[..., 1:, :-1] = np.eye(n - 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        comp[..., :, -1] = -c[..., :-1] / lead[..., None]
    good = np.all(np.isfinite(comp), axis=(-1, -2))
    ev = np.full(c.shape[:-1] + (n,), np.nan + 0j)
    if np.any(good):
        ev[good] = np.linalg.eigvals(comp[good])
    real = np.abs(ev.imag) <= 1e-9 * np.abs(ev.real)
    out = np.sort(np.where(real, ev.real, np.nan), axis=-1)
    return out


def neutral_mus(k, rho: float, lambda_a: float, m: int = 0):
    """All real neutral stiffness ratios at each ``k`` (shape ``k.shape + (n,)``, NaN-padded)."""
    M0, M1 = pencil(k, m, rho, lambda_a)
    return _real_roots(determinant_coefficients(M0, M1))


def _smallest_above(roots, mu_min):
    r = np.where(roots > mu_min, roots, np.nan)
    with np.errstate(all="ignore"):
        return np.nanmin(np.where(np.isnan(r), np.inf, r), axis=-1)


def _marginal(k, m, rho, lambda_a, mu_min, slope=False):
    if slope:
        kc = np.asarray(k, dtype=float) + 1j * _H
        M0, M1 = pencil(kc, m, rho, lambda_a)
        c = determinant_coefficients(M0, M1)
        mu = _smallest_above(_real_roots(c.real), mu_min)
        mu = np.where(np.isinf(mu), np.nan, mu)
        j = np.arange(c.shape[-1])
        powers = np.nan_to_num(mu)[..., None] ** j
        dD_dk = np.sum(c.imag / _H * powers, -1)
        dD_dmu = np.sum(j[1:] * c.real[..., 1:] * powers[..., :-1], -1)
        return mu, -dD_dk / dD_dmu
    M0, M1 = pencil(k, m, rho, lambda_a)
    mu = _smallest_above(_real_roots(determinant_coefficients(M0, M1)), mu_min)
    return np.where(np.isinf(mu), np.nan, mu)


def marginal_mu(k, rho: float, lambda_a: float, m: int = 0, mu_min: float = 1.0):
    """Marginal stiffness ratio ``mu(k)``: the smallest neutral ``mu > mu_min`` (NaN if none).

    Vectorised over ``k``.  Where the Riccati integration fails (non-finite
    impedance, m >= 1 at strong contraction) the value comes from the
    Chebyshev collocation method instead.
    """
    k = check_k(k)
    rho, lambda_a, m = check_rho(rho), check_lambda_a(lambda_a), check_m(m)
    try:
        return _marginal(k, m, rho, lambda_a, mu_min)
    except RiccatiError:
        from . import collocation

        out = np.empty(k.shape)
        for i, kk in np.ndenumerate(k):
            try:
                out[i] = _marginal(np.array([kk]), m, rho, lambda_a, mu_min)[0]
            except RiccatiError:
                out[i] = collocation.marginal_mu(float(kk), m, rho, lambda_a, mu_min)
        return out


def printed_marginal_mu(k, rho: float, lambda_a: float, mu_min: float = 1.0):
    """``mu(k)`` from eq. (A12) *as printed*, ``det(Sigma - Z Omega) = 0`` (m = 0): the misprint
    that drops ``rho``, kept only to show its effect (``reproduce`` reports it)."""
    k = check_k(k)
    rho, lambda_a = check_rho(rho), check_lambda_a(lambda_a)
    M0, M1 = pencil(k, 0, rho, lambda_a)  # rho (S0 + S1), rho q S1 - Zhat Omega
    S1 = axoplasm_solutions(rho, k, 0)[2]
    q = pressure_slope(lambda_a) * np.log(rho)
    mu = _smallest_above(_real_roots(determinant_coefficients(M0 / rho, M1 + (1 - rho) * q * S1)), mu_min)
    return np.where(np.isinf(mu), np.nan, mu)


def marginal_slope(k, rho: float, lambda_a: float, m: int = 0, mu_min: float = 1.0):
    """``(mu(k), d mu/dk)`` by complex-step differentiation (NaN where no mode)."""
    k = check_k(k)
    return _marginal(k, check_m(m), check_rho(rho), check_lambda_a(lambda_a), mu_min, slope=True)


@dataclass(frozen=True)
class MarginalCurve:
    """A marginal stability curve ``mu(k)`` (NaN where no mu destabilises)."""

    rho: float
    lambda_a: float
    m: int
    k: np.ndarray = field(repr=False)
    mu: np.ndarray = field(repr=False)

    def to_dict(self):
        return {
            "rho": self.rho,
            "lambda_a": self.lambda_a,
            "m": self.m,
            "k": [float(x) for x in self.k],
            "mu": [None if not np.isfinite(x) else float(x) for x in self.mu],
        }


def marginal_curve(rho: float, lambda_a: float, k=None, m: int = 0, mu_min: float = 1.0) -> MarginalCurve:
    """Marginal curve over ``k`` (default: 200 points on (0, 2])."""
    if k is None:
        k = np.linspace(0.01, 2.0, 200)
    k = check_k(k)
    mu = marginal_mu(k, rho, lambda_a, m, mu_min)
    return MarginalCurve(float(rho), float(lambda_a), int(m), k, mu)


@dataclass(frozen=True)
class CriticalPoint:
    """Minimum of the marginal curve: ``(k_cr, mu_cr)``; ``None`` where stable for all mu."""

    rho: float
    lambda_a: float
    m: int
    k_cr: float | None
    mu_cr: float | None

    @property
    def wavelength(self) -> float | None:
        """Critical wavelength ``2 pi / k_cr`` in units of Ro."""
        return None if self.k_cr is None else 2.0 * math.pi / self.k_cr

    def to_dict(self):
        return {
            "rho": self.rho,
            "lambda_a": self.lambda_a,
            "m": self.m,
            "k_cr": self.k_cr,
            "mu_cr": self.mu_cr,
            "wavelength": self.wavelength,
        }


#: Coarse wave-number grid on which the minimum of mu(k) is first bracketed
#: (extended while the minimum sits at one of its ends).
K_GRID = np.geomspace(0.05, 2.5, 24)


def _bracket(kg, mu):
    """Index ``i`` of the grid minimum of each column of ``mu`` (-1 where none)."""
    col = np.where(np.isfinite(mu), mu, np.inf)
    i = np.argmin(col, axis=0)
    return np.where(np.isfinite(col[i, np.arange(col.shape[1])]), i, -1)


def critical_points(rho, lambda_a: float, m: int = 0, mu_min: float = 1.0, k_grid=None, k_floor: float = 1e-3, k_limit: float = 1000.0):
    """Critical points for an array of ``rho`` at one ``lambda_a`` (vectorised).

    1. ``mu(k)`` on a coarse geometric grid brackets the minimum (the grid is
       extended while the minimum sits at one of its ends, within
       ``[k_floor, k_limit]``);
    2. ``d mu/dk`` (complex step) at 6 Chebyshev points of the bracket is
       interpolated by a polynomial whose root gives ``k1``;
    3. quasi-Newton steps ``k <- k - mu'(k) / mu''`` with ``mu''`` from the
       interpolant, until the step is below 1e-13 k.

    All ``rho`` share each pass.  Returns arrays ``(k_cr, mu_cr)``, NaN where
    no mode destabilises.  A minimum at ``k_floor`` or ``k_limit`` (mu(k)
    monotonic there) is returned as found on the grid.
    """
    rho = np.atleast_1d(np.asarray(rho, dtype=float))
    n = len(rho)
    k_cr, mu_cr = np.full(n, np.nan), np.full(n, np.nan)
    lo, hi = np.full(n, np.nan), np.full(n, np.nan)
    pending = [(np.arange(n), np.array(K_GRID if k_grid is None else k_grid, dtype=float))]
    while pending:
        todo, kg = pending.pop()
        roots = _real_roots(determinant_coefficients(*pencil(kg[:, None] * np.ones(todo.size), m, rho[None, todo], lambda_a)))
        low = np.where((roots > 0) & (roots <= mu_min), roots, np.inf).min(axis=(0, -1))
        if np.any(np.isfinite(low)):
            j = int(np.argmin(low))
            raise BelowMuMinError(
                f"a mode is neutral at mu = {low[j]:.4g} <= mu_min = {mu_min:g} (rho = {rho[todo[j]]:g}, "
                f"lambda_a = {lambda_a:g}): the straight axon is already unstable there; lower mu_min (--mu-min)")
        mu = _smallest_above(roots, mu_min)
        mu = np.where(np.isinf(mu), np.nan, mu)
        i = _bracket(kg, mu)
        up = (i == len(kg) - 1) & (kg[-1] < k_limit)
        down = (i == 0) & (kg[0] > k_floor)
        inner = (i > 0) & (i < len(kg) - 1)
        lo[todo[inner]], hi[todo[inner]] = kg[i[inner] - 1], kg[i[inner] + 1]
        # the grid minimum stands until the refinement improves on it
        k_cr[todo[inner]] = kg[i[inner]]
        mu_cr[todo[inner]] = mu[i[inner], np.flatnonzero(inner)]
        edge = (i >= 0) & ~inner & ~up & ~down
        if np.any(edge & (i == len(kg) - 1)):
            raise ValueError(f"mu(k) still decreases at k = {kg[-1]:.4g} (k_limit) for lambda_a = {lambda_a:g}: "
                             "no critical point bracketed")
        k_cr[todo[edge]] = kg[i[edge]]
        mu_cr[todo[edge]] = mu[i[edge], np.flatnonzero(edge)]
        if up.any():
            pending.append((todo[up], np.geomspace(kg[-2], 8.0 * kg[-1], 16)))
        if down.any():
            pending.append((todo[down], np.geomspace(kg[0] / 8.0, kg[1], 16)))
    act = np.flatnonzero(np.isfinite(lo))
    if act.size == 0:
        return k_cr, mu_cr
    # 2. interpolate mu'(k) on Chebyshev points of each bracket
    x = np.cos(np.pi * (np.arange(6) + 0.5) / 6)[:, None]
    a, b = lo[act], hi[act]
    kc = 0.5 * (a + b) + 0.5 * (b - a) * x
    _, dmu = _marginal(kc, m, rho[None, act], lambda_a, mu_min, slope=True)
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
    # 3. quasi-Newton polish
    live = np.isfinite(k1)
    for _ in range(6):
        if not live.any():
            break
        idx = np.flatnonzero(live)
        mu_n, dmu_n = _marginal(k1[idx], m, rho[act[idx]], lambda_a, mu_min, slope=True)
        step = dmu_n / d2[idx]
        good = np.isfinite(step) & np.isfinite(mu_n)
        gi = act[idx[good]]
        better = (mu_n[good] - 0.5 * dmu_n[good] * step[good]) <= mu_cr[gi] * (1 + 1e-9)
        k_cr[gi[better]] = (k1[idx[good]] - step[good])[better]
        mu_cr[gi[better]] = (mu_n[good] - 0.5 * dmu_n[good] * step[good])[better]
        k1[idx[good]] -= step[good]
        live[idx] = good & (np.abs(np.where(good, step, 0.0)) > 1e-13 * np.abs(k1[idx]))
    return k_cr, mu_cr


def critical_point(rho: float, lambda_a: float, m: int = 0, mu_min: float = 1.0) -> CriticalPoint:
    """Critical wave number and stiffness ratio ``(k_cr, mu_cr)``: the minimum of ``mu(k)``."""
    rho, lambda_a, m = check_rho(rho), check_lambda_a(lambda_a), check_m(m)
    k_cr, mu_cr = critical_points([rho], lambda_a, m, mu_min)
    if not np.isfinite(mu_cr[0]):
        return CriticalPoint(rho, lambda_a, m, None, None)
    return CriticalPoint(rho, lambda_a, m, float(k_cr[0]), float(mu_cr[0]))


def k_max(rho: float, lambda_a: float, m: int = 0, mu_min: float = 1.0, k_hi: float = 50.0, tol: float = 1e-10):
    """Wave number above which no ``mu > mu_min`` destabilises (``None`` if unbounded up to ``k_hi``)."""
    cp = critical_point(rho, lambda_a, m, mu_min)
    if cp.k_cr is None:
        return None
    grid = np.geomspace(cp.k_cr, k_hi, 60)
    mu = _marginal(grid, m, rho, lambda_a, mu_min)
    unstable = np.isfinite(mu)
    if unstable.all():
        return None
    i = int(np.argmin(unstable))  # first stable grid point
    lo, hi = grid[i - 1], grid[i]
    while hi - lo > tol * hi:
        mid = 0.5 * (lo + hi)
        if np.isfinite(_marginal(np.array([mid]), m, rho, lambda_a, mu_min)[0]):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@dataclass(frozen=True)
class ModeShape:
    """Incremental mode ``U, V, W, P`` on ``R`` in [0, 1], normalised so that ``U(1) = 1``."""

    rho: float
    lambda_a: float
    m: int
    k: float
    mu: float
    R: np.ndarray = field(repr=False)
    U: np.ndarray = field(repr=False)
    V: np.ndarray = field(repr=False)
    W: np.ndarray = field(repr=False)
    P: np.ndarray = field(repr=False)


def mode_shape(rho: float, lambda_a: float, k: float | None = None, mu: float | None = None, m: int = 0, n: int = 201) -> ModeShape:
    """The neutral mode at ``(k, mu)`` (default: the critical point).

    In the axoplasm ``U = Omega c`` with ``c`` the null vector of ``M0 + mu M1``.
    In the cortex the displacement follows from the impedance, not from the
    Stroh system (whose fast growing solutions would swamp it at strong
    contraction): ``R U' = (N1 + N2 Z) U`` from ``U(rho) = Omega c``, with
    ``Z = mu Zhat`` from the Riccati equation (dense, Radau) and ``R S = Z U``.
    """
    from scipy.integrate import solve_ivp

    from .impedance import riccati_rhs
    from .stroh import cortex_moduli, stroh_blocks

    rho, lambda_a, m = check_rho(rho), check_lambda_a(lambda_a), check_m(m)
    if k is None or mu is None:
        cp = critical_point(rho, lambda_a, m)
        if cp.k_cr is None:
            raise ValueError("no unstable mode: the straight axon is stable for every mu")
        k, mu = cp.k_cr, cp.mu_cr
    M0, M1 = pencil(np.array([k]), m, rho, lambda_a)
    c = np.linalg.svd((M0 + mu * M1)[0])[2][-1]
    nn = 2 if m == 0 else 3
    # Zhat(s), s = log R, from R = 1 to rho, dense
    ric = solve_ivp(lambda s, z: riccati_rhs(s, z.reshape(nn, nn), k, lambda_a, m).ravel(), (0.0, math.log(rho)),
                    np.zeros(nn * nn), method="Radau", rtol=1e-11, atol=1e-12, dense_output=True)
    Zhat = lambda R: ric.sol(math.log(R)).reshape(nn, nn)  # noqa: E731

    def rhs(R, u):
        N1, N2, _ = stroh_blocks(R, k, m, *cortex_moduli(R, lambda_a))
        return (N1 + N2 @ Zhat(R)) @ u / R

    nc = max(3, int(n * rho))
    Rc = np.linspace(1e-6 * rho, rho, nc)
    Om, _, _, Pc = axoplasm_solutions(Rc, k, m)
    uc, Pcore = Om @ c, Pc @ c
    Ro = np.linspace(rho, 1.0, max(3, n - nc))
    uo = solve_ivp(rhs, (rho, 1.0), uc[-1], method="Radau", t_eval=Ro, rtol=1e-11, atol=1e-14).y.T
    S_RR = np.array([mu * (Zhat(R) @ u)[0] / R for R, u in zip(Ro, uo)])
    cc, _, pp = cortex_moduli(Ro, lambda_a, mu)
    if m == 0:
        (Uo, Wo), Vo, (Uc, Wc), Vc = uo.T, 0 * Ro, uc.T, 0 * Rc
    else:
        (Uo, Vo, Wo), (Uc, Vc, Wc) = uo.T, uc.T
    Po = (cc + pp) * (-(Uo + m * Vo) / Ro - k * Wo) - S_RR
    R = np.concatenate([Rc, Ro[1:]])
    scale = 1.0 / Uo[-1] if Uo[-1] != 0 else 1.0
    cat = lambda a, b: scale * np.concatenate([a, b[1:]])  # noqa: E731
    return ModeShape(rho, lambda_a, m, float(k), float(mu), R, cat(Uc, Uo), cat(Vc, Vo), cat(Wc, Wo), cat(Pcore, Po))


@dataclass(frozen=True)
class CriticalMap:
    """Critical points over a grid of ``(rho, lambda_a)``: arrays of shape ``(len(rho), len(lambda_a))``."""

    rho: np.ndarray
    lambda_a: np.ndarray
    m: int
    k_cr: np.ndarray
    mu_cr: np.ndarray

    @property
    def wavelength(self):
        return 2.0 * np.pi / self.k_cr

    def rows(self):
        """One dict per grid point, with the CSV columns ``rho, lambda_a, k_cr, mu_cr, wavelength``."""
        for i, r in enumerate(self.rho):
            for j, la in enumerate(self.lambda_a):
                yield {
                    "rho": float(r),
                    "lambda_a": float(la),
                    "k_cr": float(self.k_cr[i, j]),
                    "mu_cr": float(self.mu_cr[i, j]),
                    "wavelength": float(self.wavelength[i, j]),
                }


def critical_map(rho, lambda_a, m: int = 0, progress=None, mu_min: float = 1.0) -> CriticalMap:
    """Critical points on the grid ``rho x lambda_a`` (vectorised over ``rho``).

    ``progress(n)`` is called after each ``lambda_a`` column with the number of
    grid points done in it.
    """
    rho = np.array([check_rho(r) for r in np.atleast_1d(rho)])
    lam = np.array([check_lambda_a(x) for x in np.atleast_1d(lambda_a)])
    m = check_m(m)
    k_cr = np.full((len(rho), len(lam)), np.nan)
    mu_cr = np.full_like(k_cr, np.nan)
    for j, la in enumerate(lam):
        k_cr[:, j], mu_cr[:, j] = critical_points(rho, la, m, mu_min)
        if progress is not None:
            progress(len(rho))
    return CriticalMap(rho, lam, m, k_cr, mu_cr)
