"""The general path: neutral values of any model, along any solved parameter (docs/derivations.md, "General path").

When the interface condition is not a polynomial in the solved parameter (a surface tension
``Gamma > 0`` breaks the homogeneity ``Z = mu Zhat``, and ``D`` is never polynomial in ``Gamma``
or in an active stretch), the determinant ``D(v; k) = det(rho Sigma - Z Omega)``
(``condition.interface_matrix``) is evaluated along the solved parameter ``v``:

1. ``D`` on a grid of ``v`` for all wave numbers at once (batched Riccati integrations, in blocks
   of grid rows so that the stiffest values do not set everyone's step count);
2. every sign change refined, all brackets at once: safeguarded Newton (``dD/dv`` by a complex
   step) for ``mu`` and ``Gamma``, the Illinois variant of regula falsi for an active stretch;
   a sign change through a pole of the impedance (``|D|`` grows instead of vanishing) is
   discarded;
3. the marginal value is the first root at which the mode *destabilises*: with a tension a very
   soft cortex is itself unstable (``unstable_at``: the parity of the neutral values from the
   tension-free pencil along ``Gamma``), and the first root above it restabilises;
4. critical points: Newton's method on ``D = 0``, ``dD/dk = 0`` in ``(k, log v)``, with the
   first derivatives by complex steps (exact to rounding) and the second ones by differences
   of them (``linear.critical`` starts it from the tension-free critical point when it can).

The long-wave limit ``k -> 0`` of the axisymmetric mode is known in closed form
(``long_wave_gamma``): the straight axon is a family of homogeneous stretches
``F = diag(lambda^-1/2, lambda^-1/2, lambda)`` whose energy per unit length,

    e(lambda)/(2 pi) = rho^2/2 W_i + (1 - rho^2)/2 W_o + Gamma lambda^(1/2),

loses convexity at ``lambda = 1`` when ``Gamma = 6 rho^2 + 2 (1 - rho^2) mu (B_RR + B_TT + B_ZZ)``
(``6`` for the homogeneous cylinder: Mora et al. 2010).  The capillary (Rayleigh-Plateau)
instability of the axon is this long-wave mode; activity ``mu B`` stabilises it.  With a drained
axoplasm (``Axon.poisson``) the core's slices also change their volume, ``F = diag(a, a, lambda)``,
and the limit is where the 2x2 Hessian of the slice's Lagrangian in ``(a, lambda)`` (``long_wave_hessian``)
stops being positive definite.
"""

from __future__ import annotations

import numpy as np

from ..basestate import BaseState
from ..constitutive import active_metric
from ..model import Axon, Mode
from ..parameters import PARAMETERS, ParameterError
from .condition import determinant, interface_matrix, neutral_mus
from .impedance import DEFAULT_RICCATI, RiccatiSettings

__all__ = ["SOLVABLE", "states_along", "determinant_along", "neutral_table", "long_wave_hessian", "long_wave_gamma", "long_wave_mu",
           "long_wave_active_mu",
           "lower_bound", "marginal_values", "unstable_without_tension", "unstable_at", "tension_crossings_odd",
           "first_destabilising", "critical_newton", "critical_newton_batch", "MAX_TENSION_RATIO"]

_H = 1e-30  # complex-step size

#: A cortex softer than ``Gamma / MAX_TENSION_RATIO`` (units of mu_i) is a liquid-like film under the tension, itself
#: capillary-unstable at finite k; the impedance route is not validated there (its Riccati solutions pass through
#: poles) and the search for a destabilising mu starts above it.
MAX_TENSION_RATIO = 30.0

#: Parameters the general path can solve for: default search interval and scale of the grid (``parameters``).
SOLVABLE = {name: spec.solve for name, spec in PARAMETERS.items() if spec.solve is not None}


def check_solve_for(axon: Axon, solve_for: str) -> None:
    """``ParameterError`` unless ``solve_for`` is solvable for this axon."""
    if solve_for not in SOLVABLE:
        raise ParameterError(f"solve_for must be one of {', '.join(SOLVABLE)}, got {solve_for!r}")
    if solve_for != "mu" and axon.mu is None:
        raise ParameterError(f"solving for {solve_for} needs the stiffness ratio mu (set Axon.mu, --mu)")
    if solve_for == "gamma" and axon.gamma:
        raise ParameterError("solving for gamma computes Gamma: the axon's tension must be 0 (do not give --gamma with it)")
    if solve_for == "lambda_a" and not axon.isotropic:
        raise ParameterError("solving for lambda_a needs an isotropic axon (or solve for lambda_theta / lambda_z)")


def states_along(axon: Axon, solve_for: str, values) -> BaseState:
    """One base state per value of the solved parameter (any array shape; complex for ``mu``, ``gamma``)."""
    values = np.asarray(values)
    metric = active_metric(axon.lambda_theta, axon.lambda_z)
    if solve_for == "mu":
        return BaseState(axon.rho, metric, values, axon.gamma, axon.poisson)
    if solve_for == "gamma":
        return BaseState(axon.rho, metric, axon.mu, values, axon.poisson)
    lt = values if solve_for in ("lambda_a", "lambda_theta") else np.full(values.shape, axon.lambda_theta)
    lz = values if solve_for in ("lambda_a", "lambda_z") else np.full(values.shape, axon.lambda_z)
    return BaseState(axon.rho, active_metric(lt, lz), axon.mu, axon.gamma, axon.poisson)


def determinant_along(axon: Axon, solve_for: str, values, k, m: int, settings: RiccatiSettings = DEFAULT_RICCATI):
    """``D(v; k)`` for arrays ``values`` and ``k`` that broadcast (NaN where the impedance is not finite)."""
    values, k = np.broadcast_arrays(np.asarray(values), np.asarray(k))
    state = states_along(axon, solve_for, values)
    with np.errstate(all="ignore"):
        return determinant(interface_matrix(state.with_rho(np.full(k.shape, axon.rho)), k, m, settings))


def _to_x(v, scale):
    return np.log(v) if scale == "log" else v


def _to_v(x, scale):
    return np.exp(x) if scale == "log" else x


def neutral_table(axon: Axon, mode: Mode, solve_for: str = "mu", bracket=None, samples: int = 64,
                  settings: RiccatiSettings = DEFAULT_RICCATI, rtol: float = 1e-14, max_iter: int = 60, with_finite: bool = False):
    """All neutral values of ``solve_for`` in ``bracket`` at each wave number of ``mode``: shape ``(nk, n_max)``, sorted, NaN-padded.

    ``bracket`` is ``(lo, hi)`` (default ``SOLVABLE``) or arrays of them per wave number.  Roots
    closer together than the grid spacing (a tangency) are not resolved.  ``with_finite``: also
    return, per wave number, whether ``D`` was finite on the whole grid (else roots may be missing).
    """
    check_solve_for(axon, solve_for)
    lo_d, hi_d, scale = SOLVABLE[solve_for]
    lo, hi = (lo_d, hi_d) if bracket is None else bracket
    k = mode.ks
    lo, hi = np.broadcast_to(np.asarray(lo, dtype=float), k.shape), np.broadcast_to(np.asarray(hi, dtype=float), k.shape)
    t = np.linspace(0.0, 1.0, samples)[:, None]
    xg = _to_x(lo, scale) + t * (_to_x(hi, scale) - _to_x(lo, scale))  # (samples, nk)
    # in blocks of rows: the integrator's step count is set by the stiffest point of a call (a tension with a small mu)
    d = np.concatenate([determinant_along(axon, solve_for, _to_v(xg[r:r + 8], scale), k[None, :], mode.m, settings)
                        for r in range(0, samples, 8)])
    ok = np.isfinite(d[:-1]) & np.isfinite(d[1:]) & (np.sign(d[:-1]) * np.sign(d[1:]) < 0)
    i, j = np.nonzero(ok)
    finite_scan = np.all(np.isfinite(d), axis=0)
    if i.size == 0:
        empty = np.full((k.size, 1), np.nan)
        return (empty, finite_scan) if with_finite else empty
    a, b, fa, fb = xg[i, j], xg[i + 1, j], d[i, j], d[i + 1, j]
    ends = np.maximum(np.abs(fa), np.abs(fb))
    x, fx = _refine_brackets(lambda xs, jj, h=0.0: determinant_along(axon, solve_for, _to_v(xs + 1j * h if h else xs, scale), k[jj],
                                                                     mode.m, settings), a, b, fa, fb, j,
                             rtol * (1.0 if scale == "log" else np.abs(a)), max_iter, newton=solve_for in ("mu", "gamma"))
    root = np.isfinite(fx) & (np.abs(fx) <= 1e-6 * ends)  # a pole leaves |D| large
    out = np.full((k.size, max(1, int(np.bincount(j[root], minlength=k.size).max(initial=0)))), np.nan)
    fill = np.zeros(k.size, dtype=int)
    for r, jj in sorted(zip(_to_v(x[root], scale), j[root])):
        out[jj, fill[jj]] = r
        fill[jj] += 1
    return (out, finite_scan) if with_finite else out


def _refine_brackets(D, a, b, fa, fb, j, tol, max_iter, newton: bool):
    """Every bracket ``[a, b]`` (values ``fa``, ``fb`` of opposite signs) refined at once; returns the roots and ``D`` at
    the last iterate.  ``newton``: safeguarded Newton (``D_x`` by a complex step, ``D(x, j, h)``; bisection when it
    leaves the bracket), stopped once the step is below ``tol`` or 1e-10 (an error ~ step^2); otherwise the Illinois
    variant of regula falsi (the end kept twice has its value halved), stopped once the bracket is narrower than
    ``tol``.  A point where ``D`` is not finite stops its bracket."""
    live = np.ones(a.size, dtype=bool)
    fx, side = np.full(a.size, np.nan), np.zeros(a.size)
    x = (a * fb - b * fa) / (fb - fa) if newton else a.copy()
    for _ in range(max_iter):
        idx = np.flatnonzero(live)
        if idx.size == 0:
            break
        if not newton:
            x[idx] = (a[idx] * fb[idx] - b[idx] * fa[idx]) / (fb[idx] - fa[idx])
        z = D(x[idx], j[idx], _H) if newton else D(x[idx], j[idx])
        f = z.real if newton else z
        fx[idx] = f
        bad = ~np.isfinite(f)
        left = np.sign(f) == np.sign(fa[idx])
        ia, ib = idx[left & ~bad], idx[~left & ~bad]
        a[ia], fa[ia] = x[ia], f[left & ~bad]
        b[ib], fb[ib] = x[ib], f[~left & ~bad]
        live[idx[bad]] = False
        if newton:
            with np.errstate(all="ignore"):
                nx = x[idx] - f / (z.imag / _H)
            outside = ~np.isfinite(nx) | (nx < np.minimum(a[idx], b[idx])) | (nx > np.maximum(a[idx], b[idx]))
            nx = np.where(outside, 0.5 * (a[idx] + b[idx]), np.where(f == 0, x[idx], nx))
            step = np.abs(nx - x[idx])
            x[idx] = nx
            live[idx] &= (step > np.maximum(np.broadcast_to(tol, x.shape)[idx], 1e-10 * np.maximum(1.0, np.abs(x[idx])))) & (f != 0)
        else:  # the other end is halved where it was kept twice
            fb[ia] *= np.where(side[ia] == -1, 0.5, 1.0)
            side[ia] = -1
            fa[ib] *= np.where(side[ib] == 1, 0.5, 1.0)
            side[ib] = 1
            live[idx] &= (np.abs(b[idx] - a[idx]) > np.broadcast_to(tol, x.shape)[idx]) & (f != 0)
    return x, fx


def sum_metric(axon: Axon) -> float:
    """``B_RR + B_TT + B_ZZ`` of the cortex."""
    return float(sum(active_metric(axon.lambda_theta, axon.lambda_z)))


def long_wave_hessian(axon: Axon, mu, gamma) -> np.ndarray:
    """The drained axon's long-wave Hessian: ``d^2 L / d(a, lambda)^2`` at ``a = lambda = 1`` (docs/derivations.md,
    "The drained axoplasm").  ``L`` is the energy per radian and unit reference length of a slice whose core is stretched
    homogeneously, ``F = diag(a, a, lambda)``, with the incompressible cortex around it and the pore pressure
    ``p' = mu A log(rho) + Gamma`` as the multiplier of the water's volume; with ``c = 1 - rho^2``, ``L = log(rho)``::

        H_aa = rho^2 (2 + 2 Lambda + 2 c mu B_RR - Gamma rho^2)
        H_al = rho^2 (Lambda + c mu B_RR - mu A L + Gamma c/2)
        H_ll = rho^2 (Lambda + 2)/2 + mu (c (B_TT + B_ZZ) + (1 - rho^4) B_RR)/2 - mu rho^2 A L - Gamma c^2/4.

    Along ``a = lambda^-1/2`` (``(-1/2, 1) H (-1/2, 1)``) it is the undrained ``e''(1)``."""
    B_rr, B_tt, B_zz = active_metric(axon.lambda_theta, axon.lambda_z)
    lam = BaseState.of(axon, mu=1.0).axoplasm_lame[0]
    rho, c, L, A = axon.rho, 1.0 - axon.rho**2, np.log(axon.rho), B_rr - B_tt
    h_aa = rho**2 * (2.0 + 2.0 * lam + 2.0 * c * mu * B_rr - gamma * rho**2)
    h_al = rho**2 * (lam + c * mu * B_rr - mu * A * L + gamma * c / 2.0)
    h_ll = rho**2 * (lam + 2.0) / 2.0 + mu * (c * (B_tt + B_zz) + (1.0 - rho**4) * B_rr) / 2.0 - mu * rho**2 * A * L - gamma * c**2 / 4.0
    return np.array([[h_aa, h_al], [h_al, h_ll]])


def long_wave_gamma(axon: Axon, mu=None) -> float:
    """``Gamma`` at which the axisymmetric mode is neutral as ``k -> 0``: ``6 rho^2 + 2 (1 - rho^2) mu (B_RR + B_TT + B_ZZ)``.

    Drained (``axon.poisson``): the zero of ``det long_wave_hessian``, which is linear in ``Gamma`` (its ``Gamma^2`` terms
    cancel)."""
    mu = axon.mu if mu is None else mu
    if axon.poisson is not None:
        c0, c1, _ = _det_coefficients(long_wave_hessian(axon, mu, 0.0), long_wave_hessian(axon, mu, 1.0))
        return float(-c0 / c1)
    return 6.0 * axon.rho**2 + 2.0 * (1.0 - axon.rho**2) * mu * sum_metric(axon)


def _det_coefficients(H0, H1):
    """``(c0, c1, c2)`` of ``det(H0 + t (H1 - H0)) = c0 + c1 t + c2 t^2`` for 2x2 ``H0, H1``."""
    D = H1 - H0
    return (np.linalg.det(H0), H0[0, 0] * D[1, 1] + D[0, 0] * H0[1, 1] - 2.0 * H0[0, 1] * D[0, 1], np.linalg.det(D))


def _long_wave_mu_roots(axon: Axon):
    """The positive zeros in ``mu`` of the drained ``det long_wave_hessian`` at the axon's tension (sorted), whether the
    Hessian is indefinite at ``mu = 0`` and the sign of the ``mu^2`` coefficient."""
    H0, H1 = long_wave_hessian(axon, 0.0, axon.gamma), long_wave_hessian(axon, 1.0, axon.gamma)
    c0, c1, c2 = _det_coefficients(H0, H1)
    roots = np.roots([c2, c1, c0])
    roots = np.sort(roots[np.isreal(roots) & (roots.real > 0)].real)
    return roots, bool(c0 < 0 or H0[0, 0] < 0), np.sign(c2)


def long_wave_active_mu(axon: Axon) -> float | None:
    """Drained axoplasm (``axon.poisson``): ``mu`` above which the axisymmetric mode is unstable as ``k -> 0``, the
    largest positive zero of ``det long_wave_hessian`` when its ``mu^2`` coefficient is negative (a contracted cortex:
    the pore pressure ``mu A log(rho)`` outgrows the network's stiffness); ``None`` otherwise and for the undrained axon.
    The undrained axon has no such limit: its long-wave mode is stable without a tension (``e''(1) > 0``)."""
    if axon.poisson is None:
        return None
    roots, _, sign = _long_wave_mu_roots(axon)
    return float(roots[-1]) if sign < 0 and roots.size else None


def long_wave_mu(axon: Axon) -> float | None:
    """``mu`` below which the axon is unstable at long waves (capillary): ``(Gamma - 6 rho^2) / (2 (1 - rho^2) sum B)``, ``None`` if none.

    Drained (``axon.poisson``): where the capillary band ends, the smallest positive zero of ``det long_wave_hessian``
    (quadratic in ``mu``) if the axon is unstable at long waves as ``mu -> 0``."""
    if axon.poisson is not None:
        roots, unstable_at_0, _ = _long_wave_mu_roots(axon)
        return float(roots[0]) if unstable_at_0 and roots.size else None
    mu = (axon.gamma - 6.0 * axon.rho**2) / (2.0 * (1.0 - axon.rho**2) * sum_metric(axon))
    return mu if mu > 0 else None


def lower_bound(axon: Axon, m: int, solve_for: str, mu_min: float = 1.0) -> float:
    """Lower end of the search for a destabilising value.

    ``mu``: above ``mu_min``, ``SOLVABLE``'s lower end and ``Gamma / MAX_TENSION_RATIO`` and, for ``m = 0``, above the
    capillary band ``mu < long_wave_mu`` (its neutral values ``mu_c(k) <= long_wave_mu`` restabilise, they do not
    destabilise).
    ``gamma``: ``SOLVABLE``'s lower end.
    """
    if solve_for == "mu":
        lw = long_wave_mu(axon) if m == 0 and axon.gamma else None
        lower = max(mu_min, SOLVABLE["mu"][0], axon.gamma / MAX_TENSION_RATIO)
        return lower if lw is None else max(lower, lw * (1.0 + 1e-9))
    return SOLVABLE[solve_for][0]


def _gamma_upper(axon: Axon, m: int) -> float:
    """Upper end of a ``Gamma`` search: 20 times the long-wave value (tension stabilises short waves; beyond, the
    marginal curve is far from its minimum and the impedance needs many steps)."""
    return 20.0 * max(long_wave_gamma(axon), 1.0) * (1 + m * m)


def unstable_without_tension(axon: Axon, mode: Mode, settings: RiccatiSettings = DEFAULT_RICCATI, mu=None) -> np.ndarray:
    """Whether each wave number of ``mode`` is unstable at ``Gamma = 0`` and ``mu`` (default the axon's; or one per ``k``).

    The straight axon is stable as ``mu -> 0`` (a passive neo-Hookean cylinder), and each simple
    neutral ``mu`` of the (fast) ``Gamma = 0`` pencil changes the stability: an odd number of them
    in ``(0, mu)`` means unstable.
    """
    mu = np.broadcast_to(axon.mu if mu is None else np.asarray(mu, dtype=float), mode.ks.shape)
    roots = np.atleast_2d(neutral_mus(axon.replace(gamma=0.0, mu=None), Mode(mode.ks, mode.m), settings))
    return (np.sum((roots > 0) & (roots < mu[:, None]), axis=-1) % 2) == 1


def unstable_at(axon: Axon, mode: Mode, mu, settings: RiccatiSettings = DEFAULT_RICCATI, samples: int = 48) -> np.ndarray:
    """Whether each wave number of ``mode`` is unstable at ``mu`` (one per ``k``) and the axon's ``Gamma``.

    From ``Gamma = 0`` (``unstable_without_tension``) along the tension: each sign change of ``D`` on
    ``[0, Gamma]`` at that ``mu`` is a simple neutral ``Gamma``, and changes the stability.  Needed
    because with a tension a very soft cortex is itself unstable (the capillary instability of a
    liquid-like film at finite ``k``, and the long-wave mode): the first neutral ``mu`` above it
    restabilises, the next one destabilises.
    """
    mu = np.broadcast_to(np.asarray(mu, dtype=float), mode.ks.shape)
    out = unstable_without_tension(axon, mode, settings, mu)
    if not axon.gamma:
        return out
    rho = np.full(mode.ks.shape, axon.rho)
    return out ^ tension_crossings_odd(rho, active_metric(axon.lambda_theta, axon.lambda_z), axon.gamma, mode.ks, mu, mode.m,
                                       settings, samples, axon.poisson)


def tension_crossings_odd(rho, metric, gamma: float, k, mu, m: int, settings: RiccatiSettings = DEFAULT_RICCATI,
                          samples: int = 48, poisson: float | None = None) -> np.ndarray:
    """Per point ``(rho, k, mu)`` (1-D arrays): whether ``D`` changes sign an odd number of times on ``[0, Gamma]``
    (``poisson``: the drained axoplasm's Poisson ratio, ``None``: undrained)."""
    g = np.concatenate([[0.0], np.geomspace(1e-8 * gamma, gamma, samples)])
    shape = (g.size, np.size(k))
    state = BaseState(np.broadcast_to(rho, shape), metric, np.broadcast_to(mu, shape), np.broadcast_to(g[:, None], shape), poisson)
    with np.errstate(all="ignore"):
        d = determinant(interface_matrix(state, np.broadcast_to(k, shape), m, settings))
    ok = np.isfinite(d[:-1]) & np.isfinite(d[1:])
    return (np.sum(ok & (np.sign(d[:-1]) * np.sign(d[1:]) < 0), axis=0) % 2) == 1


def first_destabilising(roots: np.ndarray, unstable_below: np.ndarray) -> np.ndarray:
    """Per row of sorted ``roots`` (NaN-padded): the first root at which the mode becomes unstable, given whether it is
    already unstable below the first (then the first restabilises and the second destabilises)."""
    roots = np.atleast_2d(roots)
    idx = np.where(unstable_below, 1, 0)
    out = np.full(roots.shape[0], np.nan)
    has = idx < roots.shape[1]
    out[has] = roots[np.flatnonzero(has), idx[has]]
    return out


def marginal_values(axon: Axon, mode: Mode, solve_for: str = "mu", mu_min: float = 1.0, samples: int = 64,
                    settings: RiccatiSettings = DEFAULT_RICCATI, upper: float | None = None) -> np.ndarray:
    """The destabilising threshold of ``solve_for`` at each wave number of ``mode`` (general path).

    ``mu``: the first neutral ``mu`` above ``lower_bound`` at which the mode destabilises (``unstable_at``
    says whether it is already unstable at the lower bound).  ``gamma``: 0 where the mode is
    unstable without tension, else the smallest neutral ``Gamma > 0``; NaN where no value
    destabilises (below ``upper``, default: ``SOLVABLE``, for ``Gamma`` 20 times its long-wave
    value).  An active stretch: the largest neutral value below 1 (contraction destabilises).
    """
    check_solve_for(axon, solve_for)
    lo, hi, _ = SOLVABLE[solve_for]
    if solve_for == "mu":
        lower = lower_bound(axon, mode.m, "mu", mu_min)
        roots = neutral_table(axon, mode, "mu", (lower, upper or hi), samples, settings)
        if not axon.gamma:
            return roots[:, 0]
        return first_destabilising(roots, unstable_at(axon, mode, lower, settings))
    if solve_for == "gamma":
        hi = upper or _gamma_upper(axon, mode.m)
        roots = neutral_table(axon, mode, "gamma", (min(lo, 1e-6 * hi), hi), samples, settings)
        out = roots[:, 0].copy()
        out[unstable_without_tension(axon, mode, settings)] = 0.0
        return out
    roots = neutral_table(axon, mode, solve_for, (lo, hi), samples, settings)
    with np.errstate(all="ignore"):
        return np.where(np.all(np.isnan(roots), -1), np.nan, np.nanmax(np.where(np.isnan(roots), -np.inf, roots), -1))


def critical_newton_batch(D, k0, v0, max_iter: int = 30):
    """Stationary points of marginal curves: Newton on ``D(k, v) = 0``, ``D_k(k, v) = 0`` in ``(k, log v)``, for a batch.

    ``D(v, k)`` evaluates the interface determinant for arrays of shape ``(6, n)`` (the batch's points
    in the columns).  ``D_k`` and ``D_x`` (``x = log v``) by complex steps; ``D_kk`` and ``D_kx`` by
    central differences of complex-step ``D_k``.  Returns arrays ``(k, v, curvature)`` with
    ``curvature = -D_kk / D_x``, the sign of ``d^2 v / dk^2`` (> 0: a minimum); NaN where Newton failed.
    """
    k, x = np.array(k0, dtype=float), np.log(np.array(v0, dtype=float))
    curv = np.full(k.shape, np.nan)
    live = np.isfinite(k) & np.isfinite(x)
    done = np.zeros(k.shape, dtype=bool)
    for _ in range(max_iter):
        idx = np.flatnonzero(live)
        if idx.size == 0:
            break
        ki, xi = k[idx], x[idx]
        dk, dx = 1e-4 * ki, 1e-4
        h = 1j * _H
        kk = np.stack([ki + h, ki + 0j, ki + dk + h, ki - dk + h, ki + h, ki + h])
        xx = np.stack([xi + 0j, xi + h, xi + 0j, xi + 0j, xi + dx + 0j, xi - dx + 0j])
        Dv = D(np.exp(xx), kk, idx)
        f1, D_k, D_x = Dv[0].real, Dv[0].imag / _H, Dv[1].imag / _H
        D_kk = (Dv[2].imag - Dv[3].imag) / _H / (2 * dk)
        D_kx = (Dv[4].imag - Dv[5].imag) / _H / (2 * dx)
        det = D_k * D_kx - D_x * D_kk
        with np.errstate(all="ignore"):
            sk = -(f1 * D_kx - D_x * D_k) / det
            sx = -(D_k * D_k - f1 * D_kk) / det
        bad = ~(np.all(np.isfinite(Dv), axis=0) & np.isfinite(sk) & np.isfinite(sx)) | (np.abs(sk) > 0.5 * ki) | (np.abs(sx) > 1.0)
        live[idx[bad]] = False
        good = ~bad
        k[idx[good]] += sk[good]
        x[idx[good]] += sx[good]
        conv = good & (np.abs(sk) <= 1e-12 * k[idx]) & (np.abs(sx) <= 1e-12)  # quadratic: the next step is at rounding
        done[idx[conv]] = True
        curv[idx[conv]] = -D_kk[conv] / D_x[conv]
        live[idx[conv]] = False
    return np.where(done, k, np.nan), np.where(done, np.exp(x), np.nan), curv


def critical_newton(axon: Axon, m: int, solve_for: str, k0: float, v0: float, settings: RiccatiSettings = DEFAULT_RICCATI,
                    max_iter: int = 30):
    """``critical_newton_batch`` for one axon: ``(k, v, curvature)``, or ``None`` if Newton fails."""
    k, v, c = critical_newton_batch(lambda vv, kk, _: determinant_along(axon, solve_for, vv, kk, m, settings), [k0], [v0], max_iter)
    return None if not np.isfinite(k[0]) else (float(k[0]), float(v[0]), float(c[0]))
