"""Folds in two parameters on the generic engine: the Gelfand (Arrhenius-Bratu) problem and its cusp.

    u'' + lambda exp(u / (1 + eps u)) = 0 on (0, 1),     u(0) = u(1) = 0.

For small ``eps`` its branch of solutions in ``lambda`` is S-shaped: a fold at ``lambda_1`` (the end of the lower,
stable branch) and a second one at ``lambda_2 < lambda_1`` on the way up; as ``eps`` grows the two approach and
vanish together at a cusp ``(eps_c, lambda_c)`` (the "hysteresis" of thermal explosion disappears).

Here: the finite differences of ``bratu_fold.py`` (its class, with this ``f``; N intervals), a fold of the
branch at eps = 0.2 located by the one-parameter engine, then ``FoldCurve`` (the minimally augmented system) continued
in ``eps`` by the same engine: up to the cusp (an event: the fold's quadratic coefficient changes sign, the fold curve
turns in eps) and back down to eps = 0.2 on the other fold.

The independent route, ``quadrature``: the solution is symmetric about 1/2 with ``u(1/2) = m``, and the first
integral gives ``lambda(m) = 4 T(m)^2``, ``T(m) = int_0^m du / sqrt(2 (G(m) - G(u)))``, ``G' = f``: the folds are the
extrema of ``T``, the cusp where ``T' = T'' = 0``.  Gauss-Legendre quadrature after ``u = m (1 - s^2)`` (a smooth
integrand), roots by brentq.  The finite differences converge to it like h^2.
"""

import sys
import tempfile
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from axonbeading.continuation import FoldCurve, Parameter, Settings, continuation

sys.path.insert(0, str(Path(__file__).parent))
from bratu_fold import Bratu  # noqa: E402  (the examples share the discretisation)


class Gelfand(Bratu):
    """The finite differences of ``bratu_fold.Bratu`` with ``f(u) = exp(u / (1 + eps u))`` and the second parameter."""

    second = Parameter("eps", scale="linear")

    def __init__(self, n: int = 400, eps: float = 0.2):
        super().__init__(n)
        self.eps = eps

    def f(self, u):
        return np.exp(u / (1.0 + self.eps * u))

    def df(self, u):
        return self.f(u) / (1.0 + self.eps * u) ** 2

    def set_second(self, eps):
        self.eps = float(eps)


def quadrature(eps: float, nodes: int = 80):
    """``lambda(m)`` and the fold values of the continuum problem (module docstring), by Gauss-Legendre."""
    s, ws = np.polynomial.legendre.leggauss(nodes)
    s, ws = 0.5 * (s + 1.0), 0.5 * ws  # on (0, 1)
    f = lambda u: np.exp(u / (1.0 + eps * u))  # noqa: E731

    def T(m):
        # G(m) - G(m (1 - s^2)) = m s^2 int_0^1 f(m - m s^2 t) dt;  du = 2 m s ds
        inner = (f(m - m * np.outer(s * s, s)) @ ws)
        return float(np.sum(ws * 2.0 * m / np.sqrt(2.0 * m * inner)))

    return T


def _derivatives(T, m, rel=1e-3):
    """``T'(m)`` and ``T''(m)`` by central differences (T is accurate to rounding: the errors are O(rel^2))."""
    e = rel * m
    tp, t0, tm = T(m + e), T(m), T(m - e)
    return (tp - tm) / (2 * e), (tp - 2 * t0 + tm) / (e * e)


def quadrature_folds(eps: float, m_grid=None):
    """The fold values ``lambda = 4 T(m)^2`` at the extrema of ``T`` (roots of ``T'``): ``[(m, lambda), ...]``."""
    m_grid = np.linspace(0.2, 30.0, 600) if m_grid is None else m_grid
    T = quadrature(eps)
    dT = lambda m: _derivatives(T, m, 1e-5)[0]  # noqa: E731
    d = np.array([dT(m) for m in m_grid])
    roots = [brentq(dT, a, b, xtol=1e-12) for a, b, da, db in zip(m_grid, m_grid[1:], d, d[1:]) if da * db < 0]
    return [(m, 4.0 * T(m) ** 2) for m in roots]


def quadrature_cusp():
    """``(eps_c, lambda_c)``: ``T' = T'' = 0``.  Between the two folds ``T`` has an inflection ``m*(eps)``
    (``T''(m*) = 0``) where ``T'`` is extremal; the folds merge where ``T'(m*) = 0``."""
    def slope_at_inflection(eps):
        T = quadrature(eps)
        m_star = brentq(lambda m: _derivatives(T, m)[1], 2.0, 6.0, xtol=1e-13)
        return _derivatives(T, m_star)[0], m_star, T

    eps_c = brentq(lambda e: slope_at_inflection(e)[0], 0.22, 0.27, xtol=1e-13)
    _, m_c, T = slope_at_inflection(eps_c)
    return eps_c, 4.0 * T(m_c) ** 2


def fold_curve(n: int = 400, eps: float = 0.2, run=None):
    """The one-parameter branch at ``eps`` and the fold curve of the finite differences from its first fold (the end
    of the lower branch), over the cusp and back to ``eps`` on the other fold."""
    run = run or tempfile.mkdtemp()
    g = Gelfand(n, eps)
    states = []
    branch = continuation(g, Settings(start=1.0, stop=5.0, ds=0.05, ds_max=0.2, method="arclength", locate_tol=1e-8), f"{run}/branch",
                          progress=lambda row: states.append((row["lambda"], g.get_state())))
    lam_fold = branch.events[0].value
    lam0, x0 = min(states, key=lambda s: abs(s[0] - lam_fold))  # the branch point next to it: Newton's start
    g.set_state(x0)
    locus = continuation(FoldCurve(g, lam0, eps), Settings(start=eps, stop=0.5, ds=0.005, ds_max=0.1, method="arclength",
                                                           locate_tol=1e-10), f"{run}/folds")
    return branch, locus


if __name__ == "__main__":
    branch, locus = fold_curve()
    cusp = locus.events[0]
    at_cusp = cusp.at  # the located point
    first, last = locus.points[0], locus.points[-1]
    print(f"finite differences (N = 400, {len(locus.points)} points on the fold curve): cusp at eps = {cusp.value:.7f}, "
          f"lambda = {at_cusp['lambda']:.6f}; at eps = 0.2 the folds at lambda = {first['lambda']:.7f} and {last['lambda']:.7f}")
    q = quadrature_folds(0.2)
    eps_c, lam_c = quadrature_cusp()
    print(f"quadrature of the first integral: cusp at eps = {eps_c:.7f}, lambda = {lam_c:.6f}; at eps = 0.2 the folds at "
          f"lambda = {q[0][1]:.7f} and {q[1][1]:.7f}")
    assert [e.kind for e in locus.events] == ["fold"] and last["eps"] == 0.2  # the fold curve turns at the cusp, comes back
    assert abs(cusp.value / eps_c - 1) < 1e-5 and abs(first["lambda"] / q[0][1] - 1) < 1e-5 and abs(last["lambda"] / q[1][1] - 1) < 1e-5
