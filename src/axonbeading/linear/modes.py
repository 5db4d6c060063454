"""Shapes of neutral modes: the incremental fields ``U, V, W, P`` over the radius (paper Fig. 3 insets)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from ..basestate import BaseState
from ..model import Axon, Mode
from .axoplasm import axoplasm_solutions
from .condition import interface_matrix
from .critical import critical_point
from .impedance import riccati_rhs, surface_impedance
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

    In the axoplasm ``U = Omega c`` with ``c`` the null vector of the interface matrix
    ``rho Sigma - Z Omega``.  In the cortex the displacement follows from the impedance, not from
    the Stroh system (whose fast growing solutions would swamp it at strong contraction):
    ``R U' = (N1 + N2 Z) U`` from ``U(rho) = Omega c``, with ``Z`` from the Riccati equation
    (dense, Radau, started at the outer surface's ``surface_impedance``) and ``R S = Z U``.
    Any model (a surface tension included).
    """
    if mode is None or mu is None:
        cp = critical_point(axon, 0 if mode is None else mode.m)
        if cp.k_cr is None or cp.mode is None:
            raise ValueError("no finite-wavelength unstable mode: no mode shape to draw")
        mode, mu = cp.mode, cp.mu_cr
    k, m, rho = float(mode.k), mode.m, axon.rho
    state = BaseState.of(axon, mu=mu)
    c = np.linalg.svd(interface_matrix(state, np.array([k]), m)[0])[2][-1]
    nn = 2 if m == 0 else 3
    # Z(s), s = log R, from R = 1 (Z = surface_impedance) to rho, dense
    ric = solve_ivp(lambda s, z: riccati_rhs(state, k, m, s, z.reshape(nn, nn)).ravel(), (0.0, math.log(rho)),
                    surface_impedance(state, k, m).ravel(), method="Radau", rtol=1e-11, atol=1e-12 * max(1.0, mu),
                    dense_output=True)
    Z = lambda R: ric.sol(math.log(R)).reshape(nn, nn)  # noqa: E731

    def rhs(R, u):
        N1, N2, _ = stroh_blocks(R, k, m, state.cortex_moduli(R))
        return (N1 + N2 @ Z(R)) @ u / R

    nc = max(3, int(n * rho))
    Rc = np.linspace(1e-6 * rho, rho, nc)
    Om, _, _, Pc = axoplasm_solutions(Rc, k, m, axon.poisson)
    uc, Pcore = Om @ c, Pc @ c
    Ro = np.linspace(rho, 1.0, max(3, n - nc))
    uo = solve_ivp(rhs, (rho, 1.0), uc[-1], method="Radau", t_eval=Ro, rtol=1e-11, atol=1e-14).y.T
    S_RR = np.array([(Z(R) @ u)[0] / R for R, u in zip(Ro, uo)])
    cc, _, _, pp = state.cortex_moduli(Ro)
    if m == 0:
        (Uo, Wo), Vo, (Uc, Wc), Vc = uo.T, 0 * Ro, uc.T, 0 * Rc
    else:
        (Uo, Vo, Wo), (Uc, Vc, Wc) = uo.T, uc.T
    Po = traction_to_pressure(Ro, k, m, cc, pp, Uo, Vo, Wo, S_RR)
    R = np.concatenate([Rc, Ro[1:]])
    scale = 1.0 / Uo[-1] if Uo[-1] != 0 else 1.0
    cat = lambda a, b: scale * np.concatenate([a, b[1:]])  # noqa: E731
    return ModeShape(axon, Mode(k, m), float(mu), R, cat(Uc, Uo), cat(Vc, Vo), cat(Wc, Wo), cat(Pcore, Po))
