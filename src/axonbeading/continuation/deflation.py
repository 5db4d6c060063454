"""Deflation: Newton that cannot converge to the solutions it already knows (Farrell, Birkisson and Funke, SIAM J.
Sci. Comput. 37, 2015), on the engine's protocol.

With known solutions ``u_1 ... u_n`` of ``F(u) = 0`` at a parameter value, Newton is run on the deflated residual::

    G(u) = M(u) F(u),     M(u) = prod_i m_i(u),     m_i(u) = ||u - u_i||^-p + sigma,

(power ``p``, shift ``sigma``; ``||v||^2 = v . W v`` the problem's arclength norm, ``weighted_dot``).  ``G`` has the
zeros of ``F`` except the ``u_i`` (near each, ``M ~ ||u - u_i||^-p`` outgrows ``F ~ ||u - u_i||``), and the shift keeps
``M -> sigma^n`` far from them, so that the deflated problem has no spurious zero at infinity.

**The step is the undeflated one, rescaled.**  ``G' = M J + F (grad M)^T``, a rank-one update of ``M J``, so by the
Sherman-Morrison formula the Newton step of ``G``, with ``d = J^-1 F`` the undeflated one, is::

    G'^-1 G = d / (1 + (grad M . d) / M),     (grad M . d) / M = sum_i (grad m_i . d) / m_i
                                                               = -p sum_i ||e_i||^(-p-2) (e_i . W d) / m_i,   e_i = u - u_i,

one solve with the problem's own factorisation per iteration, nothing else (``Deflation.step``).  Convergence is
judged on ``F`` itself (``|F| <= max(atol * residual_scale, rtol |F_0|)``, as ``Correctors.natural``), and a candidate
within ``distinct`` (relative, in the norm) of a known solution is refused: it is the same solution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .newton import NewtonSettings
from .protocol import ConvergenceError, weighted_dot

__all__ = ["Deflation", "deflated_newton", "find_solutions"]


@dataclass
class Deflation:
    """The deflation operator of ``known`` solutions (state arrays) in ``problem``'s norm: ``power`` p, ``shift``
    sigma (module docstring)."""

    problem: object
    known: list = field(default_factory=list)
    power: float = 2.0
    shift: float = 1.0

    def __post_init__(self):
        if not (self.power >= 1 and self.shift >= 0):
            raise ValueError(f"deflation needs power >= 1 and shift >= 0, got {self.power!r}, {self.shift!r}")

    def _dot(self, a, b) -> float:
        return weighted_dot(self.problem, a, b)

    def factor(self, u: np.ndarray) -> float:
        """``M(u)``."""
        out = 1.0
        for k in self.known:
            e = u - k
            out *= self._dot(e, e) ** (-0.5 * self.power) + self.shift
        return out

    def step(self, u: np.ndarray, d: np.ndarray) -> np.ndarray:
        """The deflated Newton step from the undeflated one ``d = J^-1 F`` at ``u``: ``d / (1 + (grad M . d) / M)``."""
        ratio = 0.0
        for k in self.known:
            e = u - k
            n2 = self._dot(e, e)
            m = n2 ** (-0.5 * self.power) + self.shift
            ratio += -self.power * n2 ** (-0.5 * self.power - 1.0) * self._dot(e, d) / m
        return d / (1.0 + ratio)

    def distance(self, u: np.ndarray) -> float:
        """The smallest norm of ``u - u_i`` relative to ``max(1, |u_i|)`` (inf with no known solution)."""
        return min((math.sqrt(self._dot(u - k, u - k)) / max(1.0, math.sqrt(self._dot(k, k))) for k in self.known),
                   default=math.inf)


def deflated_newton(problem, value: float, deflation: Deflation, settings: NewtonSettings = NewtonSettings(),
                    max_iterations: int = 100, distinct: float = 1e-6, polish: int = 2, stagnation: int = 0) -> int:
    """Newton on the deflated residual at the parameter ``value`` from the problem's current state (module docstring),
    with a backtracking line search on the deflated merit ``M |F|``, then up to ``polish`` full steps while they lower
    ``|F|``; returns the iterations before the polish.  ``ConvergenceError``
    when it does not converge in ``max_iterations``, when the line search fails, when it converges to within
    ``distinct`` of a known solution, or (``stagnation = k > 0``) when ``k`` iterations in a row have neither taken a
    full step nor halved the deflated merit since ``k`` iterations before (a search wandering between deflated roots)."""
    if deflation.distance(problem.get_state()) == 0.0:
        raise ConvergenceError("deflated Newton cannot start at a known solution (M is infinite there)")
    scale = getattr(problem, "residual_scale", lambda v: 1.0)(value)
    r = problem.residual(value)
    rn = r0 = problem.norm(r)
    tol = max(settings.atol * scale, settings.rtol * r0)
    history, damped = [], 0  # the deflated merit before each iteration; damped steps in a row
    for it in range(max_iterations + 1):
        if rn <= tol:
            x = problem.get_state()
            if deflation.distance(x) <= distinct:
                raise ConvergenceError(f"deflated Newton returned to a known solution (distance {deflation.distance(x):.1e})")
            for _ in range(polish):  # further full steps while they lower |F|: the solution carries no tolerance's error
                problem.factorize(value)
                trial = x - deflation.step(x, problem.solve(r))
                problem.set_state(trial)
                r_trial = problem.residual(value)
                if not problem.norm(r_trial) < rn:
                    problem.set_state(x)
                    break
                x, r, rn = trial, r_trial, problem.norm(r_trial)
            return it
        if it == max_iterations:
            break
        x = problem.get_state()
        problem.factorize(value)
        dx = deflation.step(x, problem.solve(r))
        merit = deflation.factor(x) * rn
        history.append(merit)
        if stagnation and damped >= stagnation and merit > 0.5 * history[-1 - stagnation]:
            raise ConvergenceError(f"deflated Newton stagnated ({stagnation} damped steps, residual {rn:.3e})")
        step = 1.0
        for _ in range(settings.line_search_steps):
            trial = x - step * dx
            problem.set_state(trial)
            r = problem.residual(value)
            rn = problem.norm(r)
            if np.isfinite(rn) and deflation.factor(trial) * rn < (1.0 - settings.armijo * step) * merit:
                break
            step *= 0.5
        else:
            problem.set_state(x)
            raise ConvergenceError(f"deflated Newton: the line search failed (residual {rn:.3e})")
        damped = 0 if step == 1.0 else damped + 1
    raise ConvergenceError(f"deflated Newton did not converge in {max_iterations} iterations (residual {rn:.3e})")


def find_solutions(problem, value: float, guesses, known=(), power: float = 2.0, shift: float = 1.0,
                   settings: NewtonSettings = NewtonSettings(), max_iterations: int = 100, max_solutions: int = 100) -> list:
    """Every solution deflation finds at ``value``: from each of ``guesses`` (states), deflated Newton again and again,
    each new solution deflated in turn, until it fails; ``known``: solutions deflated from the start (not returned).
    Returns the new solutions (state arrays) in the order found."""
    deflation = Deflation(problem, [np.array(k, dtype=float) for k in known], power, shift)
    found = []
    for guess in guesses:
        while len(found) < max_solutions:
            problem.set_state(np.array(guess, dtype=float))
            try:
                deflated_newton(problem, value, deflation, settings, max_iterations)
            except ConvergenceError:
                break
            x = problem.get_state()
            found.append(x)
            deflation.known.append(x)
    return found
