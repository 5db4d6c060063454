"""Regular incremental solutions in the axoplasm (paper eq. 14, extended to any m).

In the axoplasm ``c = d = 1`` and ``p = C1`` is uniform, so ``Div(p Gamma^T) =
p Grad(div du) = 0`` and the incremental equations reduce to the Stokes-like
system ``Lap du = Grad dp``, ``div du = 0``, independent of ``p``.  With
``x = k R`` and ``I_m`` the modified Bessel function of the first kind, three
independent solutions bounded at the axis are (derivation in docs/derivations.md):

1. ``du = Grad(I_m(kR) cos mT cos kZ) / k``::

       U = I_m'(x),  V = -m I_m(x)/x,  W = -I_m(x),  P = 0;

2. ``du = Curl(I_m(kR) sin mT cos kZ E_Z) / k`` (absent for m = 0, where it is torsion)::

       U = m I_m(x)/x,  V = -I_m'(x),  W = 0,  P = 0;

3. ``dp = 2 I_m(kR) cos mT cos kZ`` with ``du = R h E_R + w E_Z``::

       U = R I_m(x),  V = 0,  W = -R I_m'(x) - (2/k) I_m(x),  P = 2 I_m(x).

For ``m = 0`` solutions 1 and 3 are those printed in eq. (14).  The tractions
depend on ``p`` linearly, ``S = Sigma0 + p Sigma1`` with::

    S_RR = (1 + p) U' - P,  S_RT = V' - p (m U + V)/R,  S_RZ = W' - p k U.

**The drained axoplasm** (``poisson = nu``, docs/derivations.md, "The drained axoplasm"): the network's
Navier equations ``Lap du + (1 + Lambda) Grad div du = 0`` (``Lambda = 2 nu/(1 - 2 nu)``, ``mu_i = 1``)
and no pressure unknown.  Solutions 1 and 2 are unchanged (``div du = 0``, ``Lap du = 0``); solution 3
becomes the Papkovich-Neuber field ``4(1 - nu) b E_Z - Grad(R I_m'(kR) cos mT cos kZ)`` (``b = I_m cos mT sin kZ``),
less ``m/k`` times solution 2, divided by ``-k``::

    U = R I_m(x),  V = 0,  W = -R I_m'(x) - (4 (1 - nu)/k) I_m(x),  div du = -2 (1 - 2 nu) I_m(x),

so that ``nu = 1/2`` is solution 3 above.  The tractions are those of ``dP = Gamma + Gamma^T + Lambda div du I
- p' (div du I - Gamma^T)`` with the pore pressure ``p' = C1 - 1``; written as ``Sigma0 + C1 Sigma1`` like
the undrained ones, with ``Lambda div du = -4 nu I_m`` (finite as ``nu -> 1/2``)::

    S_RR = (1 + C1) U' + (Lambda + 1 - C1) div du,  S_RT = V' - C1 (m U + V)/R,  S_RZ = W' - C1 k U,

and the returned ``P`` is ``-Lambda div du`` (``4 nu I_m`` for solution 3), the network's incremental mean
stress with its sign as a pressure: at ``nu = 1/2`` the undrained ``P``.  The undrained axoplasm is
``nu = 1/2`` in these formulas, which is how it is evaluated (``poisson = None``).

All Bessel functions are exponentially scaled (``scipy.special.ive``); the
scale is common to a column and so does not change the bifurcation condition.
"""

from __future__ import annotations

import numpy as np
from scipy.special import ive

__all__ = ["axoplasm_solutions"]


def _bessel(m: int, x):
    i_m = ive(m, x)
    di_m = 0.5 * (ive(m - 1, x) + ive(m + 1, x))
    return i_m, di_m


def axoplasm_solutions(R, k, m: int, poisson: float | None = None):
    """Displacements ``Omega``, traction parts ``Sigma0, Sigma1`` (the traction is ``Sigma0 + C1 Sigma1``) and pressures
    at radius ``R``.

    Returns arrays with trailing shape ``(n, n)`` (rows U, [V,] W; columns the
    solutions; ``n = 2`` for m = 0 and 3 otherwise) and ``P`` with trailing
    shape ``(n,)``.  ``k`` may be an array (and complex, for complex-step
    differentiation); ``R > 0``.  ``poisson``: the drained Poisson ratio ``nu`` in ``[0, 1/2]``
    (``None``: the undrained, incompressible axoplasm, which is ``nu = 1/2``).
    """
    nu = 0.5 if poisson is None else poisson
    k, R = np.broadcast_arrays(np.asarray(k), np.asarray(R))
    x = k * R
    i_m, di = _bessel(m, x)
    ddi = (1.0 + m * m / (x * x)) * i_m - di / x
    zero = np.zeros_like(x)
    # components of solutions 1, 2, 3 (each an array shaped like x)
    U = [di, m * i_m / x, R * i_m]
    V = [-m * i_m / x, -di, zero]
    W = [-i_m, zero, -R * di - 4.0 * (1.0 - nu) * i_m / k]
    P = [zero, zero, 4.0 * nu * i_m]  # -Lambda div du
    div = [zero, zero, -2.0 * (1.0 - 2.0 * nu) * i_m]
    dV = [-m * k * (di / x - i_m / (x * x)), -k * ddi, zero]
    dW = [-k * di, zero, -4.0 * (1.0 - nu) * di - (x + m * m / x) * i_m]
    dU = [d - (u + m * v) / R - k * w for d, u, v, w in zip(div, U, V, W)]

    def mat(*rows):
        return np.stack([np.stack(r, -1) for r in rows], -2)

    Om = mat(U, V, W)
    S0 = mat([a + d - b for a, d, b in zip(dU, div, P)], dV, dW)
    S1 = mat([a - d for a, d in zip(dU, div)], [-(m * u + v) / R for u, v in zip(U, V)], [-k * u for u in U])
    P = np.stack(P, -1)
    if m == 0:
        rows, cols = [0, 2], [0, 2]
        sel = np.ix_(rows, cols)
        return Om[..., sel[0], sel[1]], S0[..., sel[0], sel[1]], S1[..., sel[0], sel[1]], P[..., cols]
    return Om, S0, S1, P
