"""The bifurcation condition at the interface (derived; not eq. A12 as printed).

With the impedance defined by ``R S = Z U`` (eq. A5), continuity of displacement and
traction at ``R = rho`` for a core field ``U = Omega c``, ``S = Sigma c`` (``axoplasm``) gives
``rho Sigma c = Z(rho) Omega c``, hence::

    D = det( rho Sigma(rho) - Z(rho) Omega(rho) ) = 0.                      (interface_matrix)

The printed criterion ``det(Sigma - Z Omega) = 0`` (with eq. A11 ``S = Z U``) drops the factor
``rho``; it is not consistent with eq. (A5) and moves the thresholds.

Fast path, when the model is affine in ``mu`` (``Axon.affine_in("mu")``, i.e. ``gamma = 0``):
the cortex impedance is ``mu Zhat`` and the core tractions are ``Sigma0 + C1 Sigma1`` with
``C1 = 1 + mu q``, ``q = A log(rho)`` (``BaseState``), so::

    D(mu) = det(M0 + mu M1),   M0 = rho (Sigma0 + Sigma1),   M1 = rho q Sigma1 - Zhat Omega,   (pencil)

a polynomial of degree n (2 for m = 0, 3 otherwise) whose real roots are the neutral
stiffness ratios at wave number k.  A drained axoplasm (``state.poisson``) keeps this form: its solutions
do not depend on ``mu`` and its tractions are again ``Sigma0 + C1 Sigma1`` (``axoplasm``).  Otherwise (general path) ``D`` is evaluated at each value
of the solved parameter (``general``: the general path).

Failures are per point: a wave number whose Riccati integration blew up gives NaN entries
(``finite`` tells which), so that one bad point does not abort a vectorised scan.
"""

from __future__ import annotations

import numpy as np

from ..basestate import BaseState
from ..model import Axon, Mode
from .axoplasm import axoplasm_solutions
from .impedance import DEFAULT_RICCATI, RiccatiSettings, cortex_impedance

__all__ = ["RiccatiError", "interface_matrix", "pencil", "finite", "determinant", "determinant_coefficients", "real_roots",
           "smallest_above", "require_affine", "affine_state", "pencil_roots", "neutral_mus"]


class RiccatiError(FloatingPointError):
    """The integrated cortex impedance is not finite (m >= 1 at strong contraction)."""


def _impedance(state, k, m, settings):
    with np.errstate(over="ignore", invalid="ignore"):
        return cortex_impedance(state, k, m, settings)


def interface_matrix(state: BaseState, k, m: int, settings: RiccatiSettings = DEFAULT_RICCATI):
    """``rho Sigma(rho) - Z(rho) Omega(rho)`` at the state's ``mu`` (any model); ``k`` and the state broadcast."""
    k, rho = np.broadcast_arrays(np.asarray(k), np.asarray(state.rho, dtype=float))
    Z = _impedance(state.with_rho(rho), k, m, settings)
    Om, S0, S1, _ = axoplasm_solutions(rho, k, m, state.poisson)
    p = np.asarray(state.with_rho(rho).axoplasm_pressure())
    return rho[..., None, None] * (S0 + p[..., None, None] * S1) - Z @ Om


def pencil(state: BaseState, k, m: int, settings: RiccatiSettings = DEFAULT_RICCATI):
    """``(M0, M1)`` with ``D(mu) = det(M0 + mu M1)`` (affine models); ``k`` and the state's ``rho`` broadcast."""
    if state.gamma:
        raise ValueError("the pencil needs a model affine in mu (gamma = 0); use interface_matrix")
    k, rho = np.broadcast_arrays(np.asarray(k), np.asarray(state.rho, dtype=float))
    state = state.with_rho(rho)
    Zhat = _impedance(state.with_mu(1.0), k, m, settings)
    Om, S0, S1, _ = axoplasm_solutions(rho, k, m, state.poisson)
    q = np.asarray(state.axoplasm_pressure_slope)
    r = rho[..., None, None]
    M0 = r * (S0 + S1)
    M1 = r * q[..., None, None] * S1 - Zhat @ Om
    return M0, M1


def finite(*matrices) -> np.ndarray:
    """Points (leading axes) at which every matrix is finite."""
    ok = True
    for M in matrices:
        ok = ok & np.all(np.isfinite(M), axis=(-1, -2))
    return np.asarray(ok)


def _det2(A):
    return A[..., 0, 0] * A[..., 1, 1] - A[..., 0, 1] * A[..., 1, 0]


def _det3(A):
    return (
        A[..., 0, 0] * (A[..., 1, 1] * A[..., 2, 2] - A[..., 1, 2] * A[..., 2, 1])
        - A[..., 0, 1] * (A[..., 1, 0] * A[..., 2, 2] - A[..., 1, 2] * A[..., 2, 0])
        + A[..., 0, 2] * (A[..., 1, 0] * A[..., 2, 1] - A[..., 1, 1] * A[..., 2, 0])
    )


def determinant(A):
    """Determinant of 2x2 or 3x3 matrices (last two axes), written out (no pivoting: smooth in the entries)."""
    return _det2(A) if A.shape[-1] == 2 else _det3(A)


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


def real_roots(c):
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
    return np.sort(np.where(real, ev.real, np.nan), axis=-1)


def smallest_above(roots, lower):
    """The smallest of ``roots`` (last axis) above ``lower``; NaN where none."""
    r = np.where(roots > lower, roots, np.nan)
    with np.errstate(all="ignore"):
        out = np.nanmin(np.where(np.isnan(r), np.inf, r), axis=-1)
    return np.where(np.isinf(out), np.nan, out)


def require_affine(axon: Axon) -> Axon:
    """The fast path needs ``D`` polynomial in ``mu`` (``Axon.affine_in("mu")``: no surface tension)."""
    if not axon.affine_in("mu"):
        raise ValueError(f"the pencil (fast path) needs a model affine in mu, not {axon.label()}: use the general path "
                         "(linear.general, neutral_values)")
    return axon


def affine_state(axon: Axon) -> BaseState:
    """The mu-free base state (``mu = 1``) of the fast path."""
    return BaseState.of(require_affine(axon), mu=1.0)


def pencil_roots(state: BaseState, k, m: int, settings: RiccatiSettings = DEFAULT_RICCATI):
    """All real neutral ``mu`` at each ``k`` (the roots of ``det(M0 + mu M1)``) and where the integration was finite."""
    M0, M1 = pencil(state, k, m, settings)
    return real_roots(determinant_coefficients(M0, M1)), finite(M0, M1)


def neutral_mus(axon: Axon, mode: Mode, settings: RiccatiSettings = DEFAULT_RICCATI):
    """All real neutral stiffness ratios at each ``k`` of ``mode`` (shape ``k.shape + (n,)``, NaN-padded; the fast path).

    ``RiccatiError`` if the integration is not finite at some ``k`` (named in the message).
    """
    k = np.asarray(mode.k, dtype=float)
    roots, ok = pencil_roots(affine_state(axon), k, mode.m, settings)
    if not np.all(ok):
        bad = np.atleast_1d(k)[~np.atleast_1d(ok)]
        raise RiccatiError(f"the Riccati integration of the cortex impedance blew up (m = {mode.m}, {axon.label()}, "
                           f"k = {bad[0]:g}); use axonbeading.linear.collocation for these parameters")
    return roots
