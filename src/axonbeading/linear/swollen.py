"""The linear stability of the swollen straight axon in an osmotic bath, by collocation (issue 23; docs/derivations.md,
"An osmotic bath").

The base state (``swelling``): the core ``F0 = diag(a, a, 1)`` (``J0 = a^2``) at the bath's pore pressure
``p_b = p_w + dpi``; the cortex ``F0 = diag(R/r, r/R, 1)``, ``r^2 = R^2 + (a^2 - 1) rho^2``, its multiplier
``q0(R) = mu (R/r)^2 B_RR - sigma_rr(R)`` (``sigma_rr`` the cortex's radial Cauchy stress, integrated from its free
surface).  Long after the step the water is drained into equilibrium with the bath, so a perturbation leaves the pore
pressure at ``p_b`` (``dp = 0``).  Linearising ``P = P_net(F) - p_b J F^-T`` (the network of ``constitutive.network_energy``)
and ``P = mu F diag(B) - q F^-T`` (the cortex) about the diagonal ``F0 = diag(f)``, in the reference frame
``(R, Theta, Z)`` with ``Gamma`` the displacement gradient of ``collocation``::

    core:    dP_ia = Gamma_ia + (1 - Lambda ln J0 + p_b J0) Gamma_ai/(f_i f_a) + (Lambda - p_b J0) tr_F delta_ia/f_i,
    cortex:  dP_ia = mu B_a Gamma_ia + q0 Gamma_ai/(f_i f_a) - dq delta_ia/f_i,     tr_F = sum_j Gamma_jj/f_j = 0,

with ``tr_F = tr(F0^-1 Gamma)``.  At ``dpi = 0`` (``f = 1``) these are ``collocation``'s drained core and cortex.  The
collocation (``collocation._tensor_layer``, the same rows: equilibrium, the interface's continuity, the free outer
surface) is no longer affine in ``mu`` or ``dpi`` (``a`` depends on both): the neutral values are the zeros of its
determinant, bracketed on a grid and refined by Brent, kept where two resolutions agree (spurious roots of the
discretisation do not converge).  The FEM's route is the zero of the swollen cell's leading growth rate
(``workflows.poro.swollen_growth_rate``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from ..basestate import BaseState
from ..constitutive import active_metric, lame_lambda
from ..model import Axon, Mode
from ..swelling import cortex_radial_stress, swollen_stretch
from .collocation import FLOAT, _core_grid, _surface_rows, _tensor_layer, cheb, default_points

__all__ = ["SOLVABLE", "OsmoticCriticalPoint", "osmotic_stability", "swollen_critical_point", "swollen_neutral_values",
           "swollen_system"]

#: What the swollen axon's neutral values are solved for.
SOLVABLE = ("dpi", "mu")


def _cortex_multiplier(axon: Axon, mu: float, a: float, R: np.ndarray) -> np.ndarray:
    """``q0(R) = mu (R/r)^2 B_RR - sigma_rr(R)`` at the nodes ``R`` of the swollen cortex (the module;
    ``swelling.cortex_radial_stress``)."""
    B_RR = active_metric(axon.lambda_theta, axon.lambda_z)[0]
    s = (a * a - 1.0) * axon.rho**2
    return np.array([mu * B_RR * x * x / (x * x + s) - cortex_radial_stress(axon, a, mu, x) for x in np.asarray(R, dtype=float)],
                    dtype=FLOAT)


def swollen_system(axon: Axon, mode: Mode, mu: float, dpi: float, n_core: int = 20, n_cortex: int | None = None) -> np.ndarray:
    """The square collocation matrix of the swollen axon (``axon.poisson`` its network's, no tension) for the mode at
    ``(mu, dpi)``, rows and columns scaled by positive factors (its determinant's sign is the unscaled one's)."""
    if axon.poisson is None:
        raise ValueError("the swollen axon needs the poroelastic axoplasm (poisson)")
    if axon.gamma:
        raise ValueError("the swollen axon's collocation has no surface tension (gamma must be 0)")
    k, m = FLOAT(mode.k), mode.m
    with_v = m != 0
    n_cortex = default_points(axon, mode) if n_cortex is None else n_cortex
    rho = float(axon.rho)
    a = swollen_stretch(axon, dpi, mu)
    Lambda, J0 = FLOAT(lame_lambda(axon.poisson)), FLOAT(a * a)
    p_b = FLOAT(float(BaseState.of(axon, mu).pore_pressure()) + dpi)
    f_core = (FLOAT(a), FLOAT(a), FLOAT(1))
    pre = 1 - Lambda * np.log(J0) + p_b * J0  # the core's Gamma^T coefficient

    def core_stress(G, _):
        trF = sum(G[j][j] / f_core[j] for j in range(3))
        return lambda i, b: G[i][b] + pre * G[b][i] / (f_core[i] * f_core[b]) + ((Lambda - p_b * J0) * trF / f_core[i]
                                                                                  if i == b else 0)

    Rc, Dc = _core_grid(FLOAT(rho), n_core)
    core = _tensor_layer(Rc, lambda s: Dc[s], m, k, core_stress, with_v)
    x, D = cheb(n_cortex - 1)
    Ro = FLOAT(rho) + (1 - FLOAT(rho)) * (x + 1) / 2
    Do = D * 2 / (1 - FLOAT(rho))
    r = np.sqrt(Ro * Ro + FLOAT((a * a - 1.0) * rho**2))
    inv = (np.diag(r / Ro), np.diag(Ro / r), np.eye(len(Ro), dtype=FLOAT))  # f^-1 of the cortex's (R/r, r/R, 1)
    q0 = np.diag(_cortex_multiplier(axon, mu, a, Ro.astype(float)))
    B = [FLOAT(mu) * FLOAT(b) for b in active_metric(axon.lambda_theta, axon.lambda_z)]

    def cortex_stress(G, P):
        def dP(i, b=None):
            if i == "inc":
                return sum(inv[j] @ G[j][j] for j in range(3))
            return B[b] * G[i][b] + q0 @ inv[i] @ inv[b] @ G[b][i] - (inv[i] @ P if i == b else 0)
        return dP

    cortex = _tensor_layer(Ro, lambda s: Do, m, k, cortex_stress, with_v, multiplier=True)
    nf = 4 if with_v else 3
    nfc, nc, no = nf - 1, len(Rc), len(Ro)
    eqs = ["E_R", "E_T", "E_Z"] if with_v else ["E_R", "E_Z"]
    disp = ["U", "V", "W"] if with_v else ["U", "W"]
    trac = ["S_RR", "S_RT", "S_RZ"] if with_v else ["S_RR", "S_RZ"]

    def pad(block_core=None, block_cortex=None):
        a_ = block_core if block_core is not None else np.zeros((block_cortex.shape[0], nfc * nc), dtype=FLOAT)
        b_ = block_cortex if block_cortex is not None else np.zeros((a_.shape[0], nf * no), dtype=FLOAT)
        return np.hstack([a_, b_])

    rows = [pad(core[e][1:], None) for e in eqs]
    rows += [pad(None, cortex[e][1:-1]) for e in eqs]
    rows.append(pad(None, cortex["inc"]))
    rows += [pad(core[f][:1], -cortex[f][-1:]) for f in disp + trac]
    rows += [pad(None, row) for row in _surface_rows(cortex, k, m, 0.0, with_v)]
    A = np.vstack(rows).astype(float)
    A /= np.abs(A).max(1)[:, None]
    return A / np.abs(A).max(0)[None, :]


def _signed_determinant(A: np.ndarray) -> float:
    """``sign(det A) |det A|^(1/n)``: continuous, of the determinant's sign, without over- or underflow."""
    sign, logdet = np.linalg.slogdet(A)
    return float(sign * math.exp(logdet / A.shape[0]))


def swollen_neutral_values(axon: Axon, mode: Mode, solve_for: str = "dpi", bracket: tuple = (0.0, 5.0), grid: int = 41,
                           n_core: int = 20, n_cortex: int | None = None, mu: float | None = None,
                           dpi: float | None = None) -> np.ndarray:
    """The neutral values of the swollen axon for the mode in ``bracket``: of ``dpi`` at ``mu`` (default
    ``axon.mu``), or of ``mu`` at ``dpi``: the zeros of the collocation's determinant on a ``grid`` (linear in ``dpi``,
    geometric in ``mu``), refined by Brent, kept where ``n_core - 4, n_cortex - 6`` points put one within 1e-3."""
    if solve_for not in SOLVABLE:
        raise ValueError(f"solve_for must be one of {', '.join(SOLVABLE)}, got {solve_for!r}")
    mu = axon.mu if mu is None else mu
    if solve_for == "dpi" and mu is None:
        raise ValueError("solving for dpi needs mu")
    if solve_for == "mu" and dpi is None:
        raise ValueError("solving for mu needs dpi")
    n_cortex = default_points(axon, mode) if n_cortex is None else n_cortex
    lo, hi = bracket
    values = np.linspace(lo, hi, grid) if solve_for == "dpi" else np.geomspace(lo, hi, grid)

    def roots(nc, no):
        def f(v):
            args = (mu, v) if solve_for == "dpi" else (v, dpi)
            return _signed_determinant(swollen_system(axon, mode, *args, n_core=nc, n_cortex=no))
        fv = [f(v) for v in values]
        return [brentq(f, x0, x1, xtol=1e-14, rtol=1e-13) for x0, x1, f0, f1 in zip(values[:-1], values[1:], fv[:-1], fv[1:])
                if f0 * f1 < 0]

    fine, coarse = roots(n_core, n_cortex), np.array(roots(n_core - 4, n_cortex - 6))
    return np.array([v for v in fine if coarse.size and np.min(np.abs(coarse - v)) <= 1e-3 * max(abs(v), 1e-3)])


@dataclass(frozen=True)
class OsmoticCriticalPoint:
    """The smallest osmotic step that destabilises the straight axon at ``mu`` (``swollen_critical_point``):
    ``regime`` ``"finite-k"`` (beads of wave number ``k_cr``), ``"long-wave"`` (``k_cr = 0``: the slice's Hessian,
    ``swelling.long_wave_step``; localised bulging), ``"fold"`` (none before the largest step the axon holds,
    ``dpi_max``: the swelling runs away there) or ``"unstable"`` (the drained axon is unstable without a step:
    ``mu`` at or above its drained critical ``mu``, ``critical_point``); ``a_cr`` the swelling at the onset."""

    mu: float
    regime: str
    k_cr: float | None
    dpi_cr: float | None
    a_cr: float | None
    dpi_max: float
    a_max: float
    long_wave: float | None

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def swollen_critical_point(axon: Axon, mu: float | None = None, k_range: tuple = (0.05, 3.0), n_k: int = 16,
                           grid: int = 21) -> OsmoticCriticalPoint:
    """The osmotic critical point of the axon at ``mu`` (default ``axon.mu``; ``OsmoticCriticalPoint``): the
    lowest neutral step of each ``k`` on a geometric grid of ``n_k`` in ``k_range`` (``swollen_neutral_values``
    below the long-wave step and the fold), its minimum refined by a bounded Brent search in ``k``, against the
    long-wave step."""
    from ..swelling import long_wave_step, osmotic_maximum
    from .critical import critical_point

    mu = axon.mu if mu is None else mu
    a_max, dpi_max = osmotic_maximum(axon, mu)
    drained = critical_point(axon.replace(mu=None))
    common = {"mu": mu, "dpi_max": dpi_max, "a_max": a_max}
    if drained.mu_cr is not None and mu >= drained.mu_cr:
        return OsmoticCriticalPoint(regime="unstable", k_cr=drained.k_cr, dpi_cr=0.0, a_cr=1.0, long_wave=None, **common)
    long_wave = long_wave_step(axon, mu)
    upper = (long_wave if long_wave is not None else dpi_max) * (1 - 1e-9)

    def lowest(k, bracket=(0.0, upper), n=grid):
        roots = swollen_neutral_values(axon, Mode(k), "dpi", bracket, n, mu=mu)
        roots = roots[roots > 0]
        return float(roots[0]) if roots.size else math.inf

    ks = np.geomspace(*k_range, n_k)
    values = np.array([lowest(k) for k in ks])
    if not np.isfinite(values).any():
        if long_wave is None:
            return OsmoticCriticalPoint(regime="fold", k_cr=0.0, dpi_cr=dpi_max, a_cr=a_max, long_wave=None, **common)
        return OsmoticCriticalPoint(regime="long-wave", k_cr=0.0, dpi_cr=long_wave, a_cr=swollen_stretch(axon, long_wave, mu),
                                    long_wave=long_wave, **common)
    i = int(np.argmin(values))
    if i == 0 and long_wave is not None and long_wave <= values[0]:  # decreasing towards the long waves
        return OsmoticCriticalPoint(regime="long-wave", k_cr=0.0, dpi_cr=long_wave, a_cr=swollen_stretch(axon, long_wave, mu),
                                    long_wave=long_wave, **common)
    lo, hi = ks[max(i - 1, 0)], ks[min(i + 1, n_k - 1)]
    near = lambda k: lowest(k, (0.7 * values[i], min(1.3 * values[i], upper)), 9)
    res = minimize_scalar(near, bounds=(lo, hi), method="bounded", options={"xatol": 1e-6 * hi})
    k_cr, dpi_cr = float(res.x), float(res.fun)
    return OsmoticCriticalPoint(regime="finite-k", k_cr=k_cr, dpi_cr=dpi_cr, a_cr=swollen_stretch(axon, dpi_cr, mu),
                                long_wave=long_wave, **common)


def osmotic_stability(axon: Axon, dpi: float | None = None, k: float | None = None, m: int = 0) -> dict:
    """What an osmotic bath does to the straight axon at ``axon.mu`` (the ``osmotic`` command): the swelling stiffness,
    the largest step it holds (``swelling.osmotic_maximum``), the long-wave step (``swelling.long_wave_step``); with
    ``k`` the neutral steps of the mode ``(k, m)`` below the largest, else the osmotic critical point
    (``swollen_critical_point``, m = 0); with ``dpi`` the swollen axon there (``swelling.swollen_radii``)."""
    from ..swelling import long_wave_step, osmotic_maximum, swelling_stiffness, swollen_radii

    if axon.mu is None:
        raise ValueError("mu is required")
    swollen = None if dpi is None else {"osmotic": dpi, **swollen_radii(axon, dpi)}  # first: a step it cannot hold fails at once
    a_max, dpi_max = osmotic_maximum(axon)
    from .critical import critical_point

    drained = critical_point(axon.replace(mu=None))
    out = {"mu": axon.mu, "poisson": axon.poisson, "unstable_without_step": drained.mu_cr is not None and axon.mu >= drained.mu_cr,
           "swelling_stiffness": swelling_stiffness(axon), "osmotic_maximum": dpi_max, "swelling_maximum": a_max,
           "long_wave_step": long_wave_step(axon)}
    if k is not None:
        roots = swollen_neutral_values(axon, Mode(k, m), "dpi", (0.0, dpi_max * (1 - 1e-9)), 41)
        out.update(k=k, m=m, neutral_steps=[float(v) for v in roots if v > 0])
    else:
        if m != 0:
            raise ValueError("the osmotic critical point is axisymmetric (m = 0): give --k for m >= 1")
        out["critical"] = swollen_critical_point(axon).to_dict()
    if swollen is not None:
        out["swollen"] = swollen
    return out
