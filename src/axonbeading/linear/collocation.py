"""Independent thresholds by Chebyshev collocation in primitive variables.

A second route to the neutral stiffness ratios, sharing nothing with the Stroh
matrix, the Riccati equation or the Bessel solutions: the incremental
equations are discretised directly in ``(U, V, W, P)`` in both layers.

Incremental stresses (``dP = mu Gamma B + p Gamma^T - dp I``, moduli
``c = mu B_RR``, ``d_T = mu B_TT``, ``d_Z = mu B_ZZ``, base pressure ``p``, all from
``BaseState``; angular and axial factors as in ``stroh``)::

    S_RR = (c + p) U' - P               S_RT = c V' - p (m U + V)/R
    S_RZ = c W' - p k U                 P_TR = -d_T (m U + V)/R + p V'
    P_TT = (d_T + p)(U + m V)/R - P     P_ZT = -d_T m W/R - p k V
    P_RZ' = -d_Z k U + p W'             P_TZ = -d_Z k V - p m W/R
    P_ZZ = (d_Z + p) k W - P

(``P_TR`` is the (R, Theta) component with the divergence on the second index,
``P_RZ'`` the (R, Z) one) and equilibrium ``Div dP = 0``::

    S_RR' + (m P_TR + S_RR - P_TT)/R + k P_RZ' = 0
    S_RT' + (P_TR + S_RT - m P_TT)/R + k P_TZ  = 0
    S_RZ' + (m P_ZT + S_RZ)/R - k P_ZZ          = 0
    U' + (U + m V)/R + k W = 0.

Derivatives of the stresses are taken by the differentiation matrix applied to
their nodal values, so ``p'(R)`` never appears explicitly.  The axoplasm uses
Chebyshev points on ``[-rho, rho]`` folded by parity (Trefethen, *Spectral
Methods in MATLAB*, ch. 11): ``U, V`` have parity ``(-1)**(m+1)``, ``W, P``
parity ``(-1)**m``, so regularity on the axis is built in.  The cortex uses
Chebyshev points on ``[rho, 1]``.  The outer surface carries ``S + Gamma M U = 0``
(the tension's incremental traction, written out from the second variation of the area).
The system is affine in ``mu`` and in ``Gamma``, ``(A0 + v A1) x = 0``, and is solved as a
generalised eigenproblem in either.

**A drained axoplasm** (``Axon.poisson = nu``; docs/derivations.md, "The drained axoplasm") has no
pressure unknown: the core's fields are ``(U, V, W)``, its stress is assembled as a tensor from the
displacement gradient (``Gamma_ia``, the divergence on the second index)::

    Gamma = [[U', -(m U + V)/R, -k U], [V', (U + m V)/R, -k V], [W', -m W/R, k W]]     (rows R, T, Z)
    dP    = Gamma + Gamma^T + Lambda tr(Gamma) I - p' (tr(Gamma) I - Gamma^T),

``Lambda = 2 nu/(1 - 2 nu)`` (``mu_i = 1``) and the pore pressure ``p' = C1 - 1`` (``BaseState.pore_pressure``),
and it has no incompressibility rows: equilibrium at all but the interface node, as in the cortex.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from ..basestate import BaseState
from ..constitutive import active_metric, lame_lambda
from ..model import Axon, Mode


__all__ = ["cheb", "default_points", "neutral_values", "neutral_mus", "marginal_mu"]


#: Working precision of the collocation matrices (x87 extended where available).
FLOAT = np.longdouble


def cheb(n: int):
    """Chebyshev points ``x_j = cos(pi j / n)`` and differentiation matrix (Trefethen's cheb)."""
    pi = np.arccos(FLOAT(-1))
    x = np.cos(pi * np.arange(n + 1, dtype=FLOAT) / n)
    c = np.ones(n + 1, dtype=FLOAT)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(n + 1)
    X = np.tile(x, (n + 1, 1)).T
    dX = X - X.T
    D = np.outer(c, 1.0 / c) / (dX + np.eye(n + 1, dtype=FLOAT))
    D -= np.diag(D.sum(axis=1))
    return x, D


def _core_grid(rho: float, n: int):
    """Positive half of ``2n`` Chebyshev points on [-rho, rho] and folded D for parities +1, -1."""
    x, D = cheb(2 * n - 1)
    x = rho * x
    D = D / rho
    Dp = D[:n, :n] + D[:n, n:][:, ::-1]
    Dm = D[:n, :n] - D[:n, n:][:, ::-1]
    return x[:n], {1: Dp, -1: Dm}


def _layer_equations(R, Dfun, m, k, moduli, with_v):
    """Stress operators and equilibrium operators of one layer on its nodes.

    ``Dfun(parity)`` returns the differentiation matrix for a nodal function of
    that parity (ignored in the cortex).  Returns dict of operators acting on the
    stacked nodal vector ``[U, (V,) W, P]``.
    """
    n = len(R)
    Id = np.eye(n, dtype=FLOAT)
    Z = np.zeros((n, n), dtype=FLOAT)
    sm = (-1) ** m  # parity of W, P
    su = -sm  # parity of U, V
    invR = np.diag(1.0 / R)
    c, d_t, d_z, p = (np.diag(np.broadcast_to(np.asarray(v, dtype=FLOAT), R.shape)) for v in moduli)
    Du, Dw = Dfun(su), Dfun(sm)

    if with_v:
        fields = ["U", "V", "W", "P"]
    else:
        fields = ["U", "W", "P"]

    def op(**blocks):
        return np.hstack([blocks.get(f, Z) for f in fields])

    U = op(U=Id)
    V = op(V=Id) if with_v else 0 * U
    W = op(W=Id)
    P = op(P=Id)
    dU = op(U=Du)
    dV = op(V=Du) if with_v else 0 * U
    dW = op(W=Dw)

    S_RR = (c + p) @ dU - P
    S_RT = c @ dV - p @ invR @ (m * U + V)
    S_RZ = c @ dW - k * p @ U
    P_TR = -d_t @ invR @ (m * U + V) + p @ dV
    P_TT = (d_t + p) @ invR @ (U + m * V) - P
    P_ZT = -m * d_t @ invR @ W - k * p @ V
    P_RZ = -k * d_z @ U + p @ dW
    P_TZ = -k * d_z @ V - m * p @ invR @ W
    P_ZZ = k * (d_z + p) @ W - P

    E_R, E_T, E_Z = _equilibrium(Dfun, invR, m, k, S_RR, S_RT, S_RZ, P_TR, P_TT, P_ZT, P_RZ, P_TZ, P_ZZ)
    inc = dU + invR @ (U + m * V) + k * W
    out = {"U": U, "W": W, "S_RR": S_RR, "S_RZ": S_RZ, "E_R": E_R, "E_Z": E_Z, "inc": inc}
    if with_v:
        out.update(V=V, S_RT=S_RT, E_T=E_T)
    return out


def _equilibrium(Dfun, invR, m, k, S_RR, S_RT, S_RZ, P_TR, P_TT, P_ZT, P_RZ, P_TZ, P_ZZ):
    """``Div dP = 0`` (R, Theta, Z rows) from the stress operators of a layer (names as in the module docstring)."""
    sm = (-1) ** m
    su = -sm
    # parities: S_RR, S_RT like P (sm); S_RZ like U (su)
    E_R = Dfun(sm) @ S_RR + invR @ (m * P_TR + S_RR - P_TT) + k * P_RZ
    E_T = Dfun(sm) @ S_RT + invR @ (P_TR + S_RT - m * P_TT) + k * P_TZ
    E_Z = Dfun(su) @ S_RZ + invR @ (m * P_ZT + S_RZ) - k * P_ZZ
    return E_R, E_T, E_Z


def _tensor_layer(R, Dfun, m, k, dP_of, with_v, multiplier=False):
    """Stress and equilibrium operators of a layer whose incremental stress is a tensor function of ``Gamma``:
    ``dP_of(G, P)`` returns ``dP(i, a)`` (``G`` the 3 x 3 operators of ``Gamma``, ``P`` the multiplier's operator or
    None).  ``multiplier``: the layer
    has a pressure unknown ``P`` and the incompressibility rows ``inc`` (``dP_of`` returns them as ``dP("inc")``)."""
    n = len(R)
    Id = np.eye(n, dtype=FLOAT)
    Z = np.zeros((n, n), dtype=FLOAT)
    sm = (-1) ** m
    su = -sm
    invR = np.diag(1.0 / R)
    fields = (["U", "V", "W"] if with_v else ["U", "W"]) + (["P"] if multiplier else [])

    def op(**blocks):
        return np.hstack([blocks.get(f, Z) for f in fields])

    U, W = op(U=Id), op(W=Id)
    V = op(V=Id) if with_v else 0 * U
    dU, dW = op(U=Dfun(su)), op(W=Dfun(sm))
    dV = op(V=Dfun(su)) if with_v else 0 * U
    G = [[dU, -invR @ (m * U + V), -k * U],
         [dV, invR @ (U + m * V), -k * V],
         [dW, -m * invR @ W, k * W]]
    dP = dP_of(G, op(P=Id) if multiplier else None)
    # (i, a): current component i, reference direction a (the traction on R = const is a = R)
    S_RR, S_RT, S_RZ = dP(0, 0), dP(1, 0), dP(2, 0)
    P_TR, P_TT, P_ZT, P_RZ, P_TZ, P_ZZ = dP(0, 1), dP(1, 1), dP(2, 1), dP(0, 2), dP(1, 2), dP(2, 2)
    E_R, E_T, E_Z = _equilibrium(Dfun, invR, m, k, S_RR, S_RT, S_RZ, P_TR, P_TT, P_ZT, P_RZ, P_TZ, P_ZZ)
    out = {"U": U, "W": W, "S_RR": S_RR, "S_RZ": S_RZ, "E_R": E_R, "E_Z": E_Z}
    if multiplier:
        out["inc"] = dP("inc")
    if with_v:
        out.update(V=V, S_RT=S_RT, E_T=E_T)
    return out


def _drained_core_equations(R, Dfun, m, k, lame, pore, with_v):
    """Stress and equilibrium operators of the drained axoplasm on ``[U, (V,) W]`` (no pressure unknown).

    ``lame = Lambda`` (the shear modulus is ``mu_i = 1``), ``pore`` the base pore pressure ``p'``; the stress is
    assembled as the tensor ``Gamma + Gamma^T + Lambda tr(Gamma) I - p' (tr(Gamma) I - Gamma^T)`` from the
    components of ``Gamma`` (module docstring), not written out per component.
    """
    lam, p = FLOAT(lame), FLOAT(pore)

    def dP_of(G, _):
        tr = G[0][0] + G[1][1] + G[2][2]
        return lambda i, a: G[i][a] + G[a][i] + p * G[a][i] + ((lam - p) * tr if i == a else 0)

    return _tensor_layer(R, Dfun, m, k, dP_of, with_v)


def _surface_rows(cortex, k, m, gamma, with_v):
    """Outer surface ``S + Gamma M U = 0`` at ``R = 1`` (node 0): the tension's incremental traction.

    ``M`` is the second variation of the area (``impedance.surface_matrix``), written out here
    from the area expansion independently of the impedance code.
    """
    U, W = cortex["U"][:1], cortex["W"][:1]
    if not with_v:
        return [cortex["S_RR"][:1] + gamma * (k * k * U + k * W), cortex["S_RZ"][:1] + gamma * k * U]
    V = cortex["V"][:1]
    return [cortex["S_RR"][:1] + gamma * ((m * m + k * k) * U + m * V + k * W),
            cortex["S_RT"][:1] + gamma * (m * U + V),
            cortex["S_RZ"][:1] + gamma * k * U]


def _system(axon: Axon, k: float, m: int, mu: float, gamma: float, n_core: int, n_cortex: int):
    with_v = m != 0
    k, rho, mu, gamma = FLOAT(k), FLOAT(axon.rho), FLOAT(mu), FLOAT(gamma)
    state = BaseState(rho, active_metric(FLOAT(axon.lambda_theta), FLOAT(axon.lambda_z)), mu, gamma)
    drained = axon.poisson is not None
    Rc, Dc = _core_grid(rho, n_core)
    if drained:  # the network: Lame constants (Lambda, 1), the pore pressure p' = C1 - 1, no pressure unknown
        nu = FLOAT(axon.poisson)
        core = _drained_core_equations(Rc, lambda s: Dc[s], m, k, lame_lambda(nu), state.pore_pressure(), with_v)
    else:  # axoplasm: c = d_T = d_Z = 1, p = C1
        core = _layer_equations(Rc, lambda s: Dc[s], m, k, state.axoplasm_moduli(), with_v)
    # cortex on [rho, 1], node 0 at R = 1, last node at R = rho
    x, D = cheb(n_cortex - 1)
    Ro = rho + (1.0 - rho) * (x + 1.0) / 2.0
    Do = D * 2.0 / (1.0 - rho)
    cortex = _layer_equations(Ro, lambda s: Do, m, k, state.cortex_moduli(Ro), with_v)

    nf = 4 if with_v else 3  # fields per node of the cortex
    nfc = nf - 1 if drained else nf  # of the core
    nc, no = len(Rc), len(Ro)
    eqs = ["E_R", "E_T", "E_Z"] if with_v else ["E_R", "E_Z"]
    disp = ["U", "V", "W"] if with_v else ["U", "W"]
    trac = ["S_RR", "S_RT", "S_RZ"] if with_v else ["S_RR", "S_RZ"]
    rows = []

    def pad(block_core=None, block_cortex=None):
        a = block_core if block_core is not None else np.zeros((block_cortex.shape[0], nfc * nc), dtype=FLOAT)
        b = block_cortex if block_cortex is not None else np.zeros((a.shape[0], nf * no), dtype=FLOAT)
        return np.hstack([a, b])

    # core: equilibrium at all but the interface node (index 0, R = rho); incompressibility everywhere (undrained)
    for e in eqs:
        rows.append(pad(core[e][1:], None))
    if not drained:
        rows.append(pad(core["inc"], None))
    # cortex: equilibrium at interior nodes; incompressibility everywhere
    for e in eqs:
        rows.append(pad(None, cortex[e][1:-1]))
    rows.append(pad(None, cortex["inc"]))
    # interface: continuity of displacement and traction (core node 0, cortex node -1)
    for f in disp + trac:
        rows.append(pad(core[f][:1], -cortex[f][-1:]))
    # outer surface (cortex node 0): free, or under the tension gamma
    for row in _surface_rows(cortex, k, m, gamma, with_v):
        rows.append(pad(None, row))
    return np.vstack(rows)


def _pencil(axon: Axon, k, m, n_core, n_cortex, solve_for="mu"):
    """Row- and column-equilibrated ``(A0, A1)`` with ``(A0 + v A1) x = 0``, ``v`` = ``mu`` or ``gamma``.

    The discrete system is affine in both (the moduli are ``mu B``, the pressure ``mu (...) + Gamma``,
    the surface rows ``S + Gamma M U``), whatever the other one's value.
    """
    def system(v):
        mu, gamma = (v, axon.gamma) if solve_for == "mu" else (axon.mu, v)
        return _system(axon, k, m, mu, gamma, n_core, n_cortex)

    A0 = system(0.0)
    A1 = system(1.0) - A0
    r = 1.0 / np.maximum(np.abs(A0).max(1), np.abs(A1).max(1))
    A0, A1 = A0 * r[:, None], A1 * r[:, None]
    c = 1.0 / np.maximum(np.abs(A0).max(0), np.abs(A1).max(0))
    return A0 * c, A1 * c


def _refine(A0, A1, mu, iters: int = 8):
    """Newton on the bordered system ``(A0 + mu A1) x = 0``, ``l . x = 1``.

    Residuals in the working precision ``FLOAT``, corrections in double: the
    eigenvalue is then accurate to about ``cond * eps(FLOAT)``.
    """
    A = (A0 + FLOAT(mu) * A1).astype(float)
    x = np.linalg.svd(A)[2][-1].astype(FLOAT)
    l = x / (x @ x)
    mu = FLOAT(mu)
    n = len(x)
    for _ in range(iters):
        J = np.zeros((n + 1, n + 1))
        J[:n, :n] = (A0 + mu * A1).astype(float)
        J[:n, n] = (A1 @ x).astype(float)
        J[n, :n] = l.astype(float)
        r = np.concatenate([(A0 + mu * A1) @ x, [l @ x - 1]])
        step = np.linalg.solve(J, -r.astype(float)).astype(FLOAT)
        x = x + step[:n]
        mu = mu + step[n]
        if abs(step[n]) <= 1e-17 * abs(mu):
            break
    return float(mu)


def _candidates(axon, k, m, n_core, n_cortex, mu_max, solve_for="mu", v_min=1e-6):
    A0, A1 = _pencil(axon, k, m, n_core, n_cortex, solve_for)
    ev = scipy.linalg.eigvals(A0.astype(float), -A1.astype(float))
    ev = ev[np.isfinite(ev)]
    real = ev[np.abs(ev.imag) <= 1e-6 * np.abs(ev)].real
    real = np.sort(real[(real > v_min) & (real < mu_max)])
    return A0, A1, real


def default_points(axon: Axon, mode: Mode) -> int:
    """Cortex points resolving its boundary layers, of width ``sqrt(c / max(d_T, d_Z)) / sqrt(m**2 + k**2)``."""
    B_rr, B_tt, B_zz = active_metric(axon.lambda_theta, axon.lambda_z)
    q = np.hypot(mode.m, mode.k) * np.sqrt(max(B_tt, B_zz) / B_rr)
    return max(32, int(np.ceil(8.0 * np.sqrt((1.0 - axon.rho) * q))))


def neutral_values(axon: Axon, mode: Mode, solve_for: str = "mu", n_core: int = 20, n_cortex: int | None = None,
                   v_max: float = 1e8, v_min: float = 1e-6) -> np.ndarray:
    """Real neutral values ``v_min < v < v_max`` of ``mu`` or ``gamma`` for the mode ``(k, m)`` (one wave number), sorted.
    (A negative ``v_min`` also returns the unphysical negative roots, to compare them with another route.)

    Candidates from the QZ algorithm at two resolutions; those that agree (to 1e-3)
    are kept, as spurious modes of the discretisation do not converge,
    and polished by Newton's method on the bordered collocation system.
    """
    if solve_for not in ("mu", "gamma"):
        raise ValueError(f"the collocation solves for mu or gamma, got {solve_for!r}")
    if solve_for == "gamma" and axon.mu is None:
        raise ValueError("solving for gamma needs Axon.mu")
    k, m = float(mode.k), mode.m
    if n_cortex is None:
        n_cortex = default_points(axon, mode)
    A0, A1, fine = _candidates(axon, k, m, n_core, n_cortex, v_max, solve_for, v_min)
    _, _, coarse = _candidates(axon, k, m, n_core - 4, n_cortex - 6, v_max, solve_for, v_min)
    # (v = 0, an axon without cortex or tension, is the pencil's degenerate point: a root there at round-off, 1e-136
    # with SciPy 1.18's QZ, is not a neutral value)
    keep = [v for v in fine if abs(v) > 1e-12 and coarse.size and np.min(np.abs(coarse - v)) <= 1e-3 * abs(v)]
    return np.array(sorted(_refine(A0, A1, v) for v in keep))


def neutral_mus(axon: Axon, mode: Mode, n_core: int = 20, n_cortex: int | None = None, mu_max: float = 1e8):
    """Real neutral stiffness ratios ``0 < mu < mu_max`` of the mode ``(k, m)`` (one wave number), sorted."""
    return neutral_values(axon, mode, "mu", n_core, n_cortex, mu_max)


def marginal_mu(axon: Axon, mode: Mode, mu_min: float = 1.0, **kw) -> float:
    """Smallest neutral ``mu > mu_min`` of the mode by collocation (NaN if none)."""
    mus = neutral_mus(axon, mode, **kw)
    mus = mus[mus > mu_min]
    return float(mus[0]) if mus.size else float("nan")
