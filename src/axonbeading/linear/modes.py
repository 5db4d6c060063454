"""Shapes of neutral modes: the incremental fields ``U, V, W, P`` over the radius (paper Fig. 3 insets)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from ..basestate import BaseState
from ..model import Axon, Mode
from .axoplasm import axoplasm_solutions
from .condition import pencil
from .critical import critical_point
from .impedance import riccati_rhs, surface_impedance
from .marginal import require_supported
from .stroh import stroh_blocks, traction_to_pressure

__all__ = ["ModeShape", "mode_shape"]


@dataclass(frozen=True)
class ModeShape:
    """Incremental mode ``U, V, W, P`` on ``R`` in [0, 1], normalised so that ``U(1) = 1``."""

    axon: Axon
    mode: Mode
    mu: float
    R: np.ndarray = field(repr=False)
    U: np.ndarray = field(repr=False)
    V: np.ndarray = field(repr=False)
    W: np.ndarray = field(repr=False)
    P: np.ndarray = field(repr=False)


def mode_shape(axon: Axon, mode: Mode | None = None, mu: float | None = None, n: int = 201) -> ModeShape:
    """The neutral mode at ``(mode, mu)`` (default: the critical point of ``axon``).

    In the axoplasm ``U = Omega c`` with ``c`` the null vector of ``M0 + mu M1``.  In the
    cortex the displacement follows from the impedance, not from the Stroh system (whose fast
    growing solutions would swamp it at strong contraction): ``R U' = (N1 + N2 Z) U`` from
    ``U(rho) = Omega c``, with ``Z = mu Zhat`` from the Riccati equation (dense, Radau) and
    ``R S = Z U``.
    """
    require_supported(axon)
    if mode is None or mu is None:
        cp = critical_point(axon, 0 if mode is None else mode.m)
        if cp.k_cr is None:
            raise ValueError("no unstable mode: the straight axon is stable for every mu")
        mode, mu = cp.mode, cp.mu_cr
    k, m, rho = float(mode.k), mode.m, axon.rho
    unit = BaseState.of(axon, mu=1.0)
    M0, M1 = pencil(unit, np.array([k]), m)
    c = np.linalg.svd((M0 + mu * M1)[0])[2][-1]
    nn = 2 if m == 0 else 3
    # Zhat(s), s = log R, from R = 1 to rho, dense
    ric = solve_ivp(lambda s, z: riccati_rhs(unit, k, m, s, z.reshape(nn, nn)).ravel(), (0.0, math.log(rho)),
                    surface_impedance(unit, k, m).ravel(), method="Radau", rtol=1e-11, atol=1e-12, dense_output=True)
    Zhat = lambda R: ric.sol(math.log(R)).reshape(nn, nn)  # noqa: E731

    def rhs(R, u):
        N1, N2, _ = stroh_blocks(R, k, m, unit.cortex_moduli(R))
        return (N1 + N2 @ Zhat(R)) @ u / R

    nc = max(3, int(n * rho))
    Rc = np.linspace(1e-6 * rho, rho, nc)
    Om, _, _, Pc = axoplasm_solutions(Rc, k, m)
    uc, Pcore = Om @ c, Pc @ c
    Ro = np.linspace(rho, 1.0, max(3, n - nc))
    uo = solve_ivp(rhs, (rho, 1.0), uc[-1], method="Radau", t_eval=Ro, rtol=1e-11, atol=1e-14).y.T
    S_RR = np.array([mu * (Zhat(R) @ u)[0] / R for R, u in zip(Ro, uo)])
    cc, _, _, pp = BaseState.of(axon, mu=mu).cortex_moduli(Ro)
    if m == 0:
        (Uo, Wo), Vo, (Uc, Wc), Vc = uo.T, 0 * Ro, uc.T, 0 * Rc
    else:
        (Uo, Vo, Wo), (Uc, Vc, Wc) = uo.T, uc.T
    Po = traction_to_pressure(Ro, k, m, cc, pp, Uo, Vo, Wo, S_RR)
    R = np.concatenate([Rc, Ro[1:]])
    scale = 1.0 / Uo[-1] if Uo[-1] != 0 else 1.0
    cat = lambda a, b: scale * np.concatenate([a, b[1:]])  # noqa: E731
    return ModeShape(axon, Mode(k, m), float(mu), R, cat(Uc, Uo), cat(Vc, Vo), cat(Wc, Wo), cat(Pcore, Po))
