"""The locus of folds in a second parameter: a minimally augmented system on the engine's protocol.

A **two-parameter problem** is a ``ContinuationProblem`` in its first parameter ``lambda`` that also has a second one:
``second: Parameter`` and ``set_second(value)`` (the residual, its factorisation and its derivative then hold at that
value).  At a fold (a quadratic turning point) of its branches in ``lambda``, ``J = F_x`` is singular and ``F_lambda``
is outside its range.  With the border ``b = F_lambda`` and a fixed state-space vector ``c`` (``c . v != 0`` for the
null vector ``v``), the bordered system (Govaerts, *Numerical methods for bifurcations of dynamical equilibria*, 2000,
ch. 4: minimally augmented systems)::

    [ J    F_lambda ] [ v ]   [ 0 ]
    [ c^T  0        ] [ g ] = [ 1 ]

is regular at the fold and near it; its solution is ``v = y / (c . y)``, ``g = -1 / (c . y)`` with ``J y = F_lambda``
(one solve on the problem's factorisation), and ``g = 0`` exactly where ``J`` is singular.  ``FoldCurve`` is the
problem ``G(x, lambda; mu) = (F(x, lambda, mu), g(x, lambda, mu)) = 0`` in the second parameter ``mu``, its state
``(x, lambda)``: the engine continues it as any other problem (pseudo-arclength through its own turning points).

The derivative of ``g`` along ``d = (dx, dlambda, dmu)``, from ``d(c . y) = c . J^-1 (D F_lambda[d] - D J[d] y)``::

    D g[d] = g^2  c . J^-1 (D F_lambda[d] - D J[d] y),

finite (``g^2`` cancels the ``1/mu_min^2`` of ``J^-1`` near the fold) and computed from the protocol alone:
``D J[d] y`` by the mixed second difference of four residuals, ``D F_lambda[d]`` by a central difference of two
parameter derivatives.  It is the last row of the Jacobian of ``G``, solved by block elimination on ``J``
(``solve``), so that a problem needs nothing beyond its one-parameter interface.

**The cusp.**  Along the fold curve the fold's quadratic normal-form coefficient ``a = w^T F_xx[v, v]`` (``w`` the
left null vector) is proportional to ``D g[v, 0, 0]``: ``FoldCurve.stability()`` reports it as the one eigenvalue,
so that the engine detects and locates its zero as an event, where the fold curve turns in ``mu`` (two folds meet and
vanish: a cusp; the engine names it a fold of the fold curve).
"""

from __future__ import annotations

import math

import numpy as np

from .protocol import Parameter, Stability, weighted_dot

__all__ = ["FoldCurve"]


class FoldCurve:
    """The folds in ``lambda`` of a two-parameter ``problem`` (module docstring), continued in its second parameter.

    ``problem`` holds a state near a fold at the first parameter's value ``lam``; ``c``: the fixed border (default the
    normalised ``J^-1 F_lambda`` there, about the null vector); ``delta``: the size of the difference steps (relative: the
    state moves by ``delta max(1, |x|)`` in its arclength norm, a parameter by ``delta max(1, |value|)``).  The state is ``(x, lambda)``; the
    observables are the first parameter's value, the problem's observables and ``g``; the one "eigenvalue" of
    ``stability`` is the fold's quadratic coefficient ``D g[v]`` (its zero: a cusp)."""

    def __init__(self, problem, lam: float, second: float, c: np.ndarray | None = None, delta: float = 1e-4):
        self.p, self.lam, self.delta = problem, float(lam), delta
        self.parameter: Parameter = problem.second
        self.first: Parameter = problem.parameter
        self.mu = float(second)
        self._point = self._p_at = self._fact = None  # the last point's pieces; where the problem is factorised; solve's
        problem.set_second(self.mu)
        self.c = None
        if c is None:
            problem.factorize(self.lam)
            y = problem.solve(problem.parameter_derivative(self.lam))
            c = y / math.sqrt(self._dot(y, y))
        self.c = np.asarray(c, dtype=float)

    # -- helpers ---------------------------------------------------------------------------
    def _dot(self, a, b) -> float:
        return weighted_dot(self.p, a, b)

    def _at(self, x, lam, mu):
        self.p.set_state(x)
        self.p.set_second(mu)
        return lam

    def _factor(self, x, lam, mu):
        """``y = J^-1 F_lambda`` and ``g`` at ``(x, lam, mu)``, the problem factorised there (kept for the last point)."""
        key = (lam, mu)
        if self._point is not None and self._point["key"] == key and np.array_equal(self._point["x"], x):
            self._refactor(self._point)
            return self._point
        self._at(x, lam, mu)
        self.p.factorize(lam)
        y = self.p.solve(self._border(lam))
        self._point = {"key": key, "x": x.copy(), "y": y, "g": -1.0 / self._dot(self.c, y)}
        self._p_at = self._point
        return self._point

    def _border(self, lam):
        """The border ``b`` of the bordered system: here ``F_lambda`` at the current state (it moves with the point)."""
        return self.p.parameter_derivative(lam)

    #: whether the border moves with the point (``D g`` then has the term ``D b[d]``)
    _moving_border = True

    def _refactor(self, point):
        """The problem's factorisation back at ``point`` if another one was made since (its state unchanged)."""
        if self._p_at is not point:
            x = self.p.get_state()
            self._at(point["x"], *point["key"])
            self.p.factorize(point["key"][0])
            self._at(x, self.lam, self.mu)
            self._p_at = point

    def _dg(self, point, dx, dlam=0.0, dmu=0.0) -> float:
        """``D g[dx, dlam, dmu]`` at ``point`` (module docstring), by differences of the residual."""
        self._refactor(point)
        x, (lam, mu), y, g, p = point["x"], point["key"], point["y"], point["g"], self.p
        scale = max(1.0, math.sqrt(self._dot(x, x)))  # each part of d moves by at most delta relative to its own scale
        size = math.sqrt(self._dot(dx, dx) / scale**2 + (dlam / max(1.0, abs(lam))) ** 2 + (dmu / max(1.0, abs(mu))) ** 2)
        if size == 0.0:
            return 0.0
        t = self.delta / size
        h = self.delta * scale / math.sqrt(self._dot(y, y))
        z = 0.0  # J^-1 (D F_lambda[d] - D J[d] y): central and mixed second differences, each term solved at once
        for sign in (1.0, -1.0):  # (a problem may return its residuals in one work vector)
            xs, ls, ms = x + sign * t * dx, lam + sign * t * dlam, mu + sign * t * dmu
            self._at(xs, ls, ms)
            if self._moving_border:
                z = z + (sign / (2.0 * t)) * p.solve(self._border(ls))
            for s2 in (1.0, -1.0):
                p.set_state(xs + s2 * h * y)
                z = z - (sign * s2 / (4.0 * t * h)) * p.solve(p.residual(ls))
        self._at(x, lam, mu)  # the differences change the state, not the factorisation the solves use
        return g * g * self._dot(self.c, z)

    # -- the protocol ----------------------------------------------------------------------
    def get_state(self) -> np.ndarray:
        return np.append(self.p.get_state(), self.lam)

    def set_state(self, X) -> None:
        X = np.asarray(X, dtype=float)
        self.p.set_state(X[:-1])
        self.lam = float(X[-1])

    def weights(self) -> np.ndarray:
        return np.append(self.p.weights(), 1.0)

    def residual(self, value: float):
        """``(F, g)`` at the current state and the second parameter ``value`` (``F`` a copy: a problem may reuse its
        residual vector; ``g`` needs a factorisation at this point, after which ``solve`` returns to the engine's)."""
        x = self.p.get_state()
        self.mu = float(value)
        g = self._factor(x, self.lam, self.mu)["g"]
        self._at(x, self.lam, self.mu)
        return (self.p.residual(self.lam).copy(), g)

    def norm(self, R) -> float:
        return math.hypot(self.p.norm(R[0]), R[1])

    def factorize(self, value: float) -> None:
        """The factorisation ``solve`` uses: ``J`` at the current point, ``y``, ``g``, the null vector
        ``v = y / (c . y)``, ``D g[v]`` and ``D g[0, 1]`` there."""
        x = self.p.get_state()
        self.mu = float(value)
        point = self._factor(x, self.lam, self.mu)
        if "g_v" not in point:
            point["v"] = point["y"] / self._dot(self.c, point["y"])
            point["g_v"] = self._dg(point, point["v"])
            point["g_lam"] = self._dg(point, np.zeros_like(x), 1.0)
        self._fact = point

    def solve(self, R) -> np.ndarray:
        """``[dx, dlambda]`` with ``J dx + F_lambda dlambda = r`` and ``D g[dx, dlambda] = rho`` (``R = (r, rho)``),
        ``J`` and ``D g`` those of the last ``factorize``.

        Near a fold ``u = J^-1 r`` and ``y`` are large along the null vector ``v``; the elimination keeps that component
        apart (so that the differences in ``D g`` are not amplified by ``1 / mu_min``): ``u = (c . u) v + u_perp``,
        ``dx = u_perp + alpha v`` and ``dlambda = g (alpha - c . u)`` satisfy the first row for any ``alpha``
        (``J v = -g F_lambda``), and the second gives
        ``alpha = (rho - D g[u_perp] + g (c . u) D g[0, 1]) / (D g[v] + g D g[0, 1])``."""
        point = self._fact
        self._refactor(point)
        u = self.p.solve(R[0])
        cu = self._dot(self.c, u)
        u_perp = u - cu * point["v"]
        g, g_lam = point["g"], point["g_lam"]
        alpha = (R[1] - self._dg(point, u_perp) + g * cu * g_lam) / (point["g_v"] + g * g_lam)
        return np.append(u_perp + alpha * point["v"], g * (alpha - cu))

    def parameter_derivative(self, value: float):
        """``(F_mu, g_mu)`` at the current state: a central difference of the residual and ``D g[0, 0, 1]``."""
        x, lam, mu = self.p.get_state(), self.lam, float(value)
        point = self._factor(x, lam, mu)
        t = self.delta * max(1.0, abs(mu))
        self._at(x, lam, mu + t)
        f = self.p.residual(lam).copy()
        self._at(x, lam, mu - t)
        f = (f - self.p.residual(lam)) * (1.0 / (2.0 * t))
        gm = self._dg(point, np.zeros_like(x), 0.0, 1.0)
        self._at(x, lam, mu)
        return (f, gm)

    def observables(self) -> dict:
        point = self._point
        return {self.first.name: self.lam, **self.p.observables(), "g": point["g"] if point is not None else math.nan}

    def stability(self) -> Stability:
        """The fold's quadratic coefficient ``D g[v]`` (``v`` the null vector with ``c . v = 1``) at the last
        factorisation, as the one eigenvalue: it changes sign at a cusp; ``n_unstable`` is 1 where it is negative."""
        a = self._fact["g_v"]
        return Stability(np.array([a]), int(a < 0))
