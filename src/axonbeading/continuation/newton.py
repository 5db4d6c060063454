"""Correctors: Newton's method at a fixed parameter, and the bordered (pseudo-arclength) Newton.

Both run on the problem's linear-solve interface (``protocol``) with a backtracking line
search (the step is halved until the residual norm, or for the bordered system the merit
``hypot(|F|, N)``, falls by the factor ``1 - armijo * step``).  The bordered system

    F(x, s) = 0,     N(x, s) = <w tau_x, x - x_n> + tau_s (s - s_n) - delta = 0,

is solved by block elimination with one factorisation per iteration: ``J a = F``,
``J b = dF/ds``, ``ds = (<w tau_x, a> - N) / (tau_s - <w tau_x, b>)``, ``dx = -(a + b ds)``.
Its iterations are chord iterations: the Jacobian is refactorised only when the merit falls
by less than ``chord_rate`` or the line search cut the step; with ``chord_finish`` only when the
last contraction predicts that one chord iteration converges (the fresh Newton steps before keep
the convergence quadratic: on a problem with a soft direction a stale factorisation overshoots
along it, issue 20).

With ``second_order`` (off by default) each bordered step follows a parabola instead of a line: one more
residual, at a tenth of the step, gives the residual's second derivative along it, and one more solve with
the same factorisation its correction (Newton with "geodesic acceleration"; used only while the merit is far
above the tolerance and the correction is smaller than the step).  On the long damaged axon of issue 20 it
did not pay: with the Taylor predictor, 157 points and 159 s with it against 129 points and 152 s without.

A continuation step can ask the bordered corrector to give up early (``abort=True``): when an
iteration on a fresh factorisation contracts the merit by less than ``max_contraction``, or its
line search has to cut the step, the predictor lies outside Newton's basin and a shorter step is
cheaper than a damped Newton.  ``Correctors.report`` keeps the worse contraction of the first two
Newton iterations (``contraction``: merit after / before), which the engine's step control reads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .protocol import ConvergenceError

__all__ = ["NewtonSettings", "Correctors"]


@dataclass(frozen=True)
class NewtonSettings:
    """Tolerances: converged when ``|F| <= max(atol * residual_scale(value), rtol * |F_0|)`` (natural), or
    ``|F| <= atol * residual_scale`` and ``|N| <= constraint_tol * max(1, |delta|)`` (bordered)."""

    atol: float = 1e-9
    rtol: float = 1e-12
    max_iterations: int = 25
    bordered_max_iterations: int = 15
    line_search_steps: int = 8
    armijo: float = 1e-4
    chord_rate: float = 0.3
    constraint_tol: float = 1e-9
    chord_finish: bool = True  # chord iterations only when one is expected to converge (False: whenever the merit fell by chord_rate)
    max_contraction: float = 0.5  # abort=True: give up when a fresh iteration contracts the merit by less than this
    second_order: bool = False  # bordered steps along the parabola of the residual's second derivative (one residual, one solve more)
    second_order_step: float = 0.1  # the fraction of the step at which that derivative is sampled
    second_order_ratio: float = 0.75  # the correction is used only when it is at most this fraction of the step

    def __post_init__(self):
        if not (self.atol >= 0 and self.rtol >= 0 and self.max_iterations >= 1 and self.bordered_max_iterations >= 1
                and self.line_search_steps >= 1 and 0 < self.chord_rate < 1 and 0 < self.max_contraction <= 1
                and 0 < self.second_order_step < 1 and self.second_order_ratio > 0):
            raise ValueError(f"invalid Newton settings: {self}")


class Correctors:
    """Newton and bordered Newton for one problem; ``stale`` tells whether the last factorisation is of another state."""

    def __init__(self, problem, parameter, settings: NewtonSettings):
        self.problem, self.parameter, self.cfg = problem, parameter, settings
        self.stale = True
        self.report: dict = {}  # of the last bordered solve: iterations, factorisations, first contraction
        self._scale = getattr(problem, "residual_scale", lambda value: 1.0)
        self._allreduce = getattr(problem, "allreduce", lambda x: x)

    def dot(self, wa: np.ndarray, b: np.ndarray) -> float:
        """Global ``sum(wa * b)`` (``wa`` already weighted)."""
        return self._allreduce(float(np.dot(wa, b)))

    def _line_search(self, x_old, dx, evaluate, current, dx2=None):
        """Halve ``step`` until, at the state ``x_old - step dx`` (``- step^2 dx2`` along a parabola), ``evaluate(step) ->
        (merit, result)`` gives a merit below ``(1 - armijo step) current``; returns ``(step, (merit, result))`` or
        ``(None, None)``."""
        step = 1.0
        for _ in range(self.cfg.line_search_steps):
            self.problem.set_state(x_old - step * dx if dx2 is None else x_old - step * dx - step * step * dx2)
            merit, result = evaluate(step)
            if np.isfinite(merit) and merit < (1.0 - self.cfg.armijo * step) * current:
                return step, (merit, result)
            step *= 0.5
        return None, None

    def natural(self, value: float) -> int:
        """Newton at ``value`` from the current state; returns the iterations (0: already converged)."""
        prob = self.problem
        r = prob.residual(value)
        rn = r0 = prob.norm(r)
        tol = max(self.cfg.atol * self._scale(value), self.cfg.rtol * r0)
        self.stale = True
        if rn <= tol:
            return 0
        for it in range(1, self.cfg.max_iterations + 1):
            prob.factorize(value)
            self.stale = False
            dx = prob.solve(r)
            x_old = prob.get_state()

            def evaluate(step):
                r_ = prob.residual(value)
                return prob.norm(r_), r_

            step, result = self._line_search(x_old, dx, evaluate, rn)
            if step is None:
                raise ConvergenceError(f"Newton line search failed (residual {rn:.3e})")
            rn, r = result
            if rn <= tol:
                return it
        raise ConvergenceError(f"Newton did not converge in {self.cfg.max_iterations} iterations (residual {rn:.3e})")

    def _second_order(self, x, s, dx, ds, a, b, wt, den):
        """The second-order correction of the bordered Newton step ``(-dx, ds)`` at ``(x, s)`` ("geodesic acceleration"):
        with ``F(x - h dx, s + h ds) = (1 - h) F + (h^2 / 2) F''`` (``F''`` the second derivative along the step), the
        bordered system with ``-F'' / 2`` (and 0 for the linear constraint) gives ``(-dx2, ds2)``, and the step follows
        ``(x - t dx - t^2 dx2, s + t ds + t^2 ds2)``: a curved path that a straight Newton step cannot follow (e.g. a
        pattern sliding along a soft mode).  One residual and one solve with the same factorisation (the residual stays
        opaque: ``J^-1 F''`` from the solves).  Returns ``(dx2, ds2)``, or ``(None, 0)`` when the correction is larger
        than ``second_order_ratio`` times the step (the parabola is not to be trusted there)."""
        prob, par, h = self.problem, self.parameter, self.cfg.second_order_step
        prob.set_state(x - h * dx)
        q = prob.residual(par.from_s(s + h * ds))
        a2 = (prob.solve(q) - (1.0 - h) * a) / (h * h)  # J^-1 F'' / 2
        ds2 = self.dot(wt, a2) / den
        dx2 = a2 + ds2 * b
        prob.set_state(x)
        w = prob.weights()
        if math.sqrt(self.dot(w * dx2, dx2) + ds2 * ds2) > self.cfg.second_order_ratio * math.sqrt(self.dot(w * dx, dx) + ds * ds):
            return None, 0.0
        return dx2, ds2

    def bordered(self, x_n, s_n: float, tau_x, tau_s: float, delta: float, s_pred: float, abort: bool = False,
                 polish: bool = False):
        """Solve ``F(x, s) = 0`` with ``<w tau_x, x - x_n> + tau_s (s - s_n) = delta`` from the current state and ``s_pred``.

        Returns ``(iterations, s)``; the state is left at the solution.  ``abort``: raise ``ConvergenceError`` as soon
        as an iteration on a fresh factorisation contracts the merit by less than ``max_contraction`` or needs its
        line search (module docstring).  ``report`` holds ``iterations``, ``factorisations``, ``predictor_merit`` and
        ``contraction`` (the worse merit ratio, after / before, of the first two Newton iterations; None if the predictor
        had converged).
        ``polish``: once converged, one more iteration on a fresh factorisation (kept if it lowers the merit), so that the
        solution does not carry the tolerance's error: the event location, whose crossing eigenvalue is that sensitive
        near a fold.
        """
        prob, par, cfg = self.problem, self.parameter, self.cfg
        wt = prob.weights() * tau_x
        s = s_pred

        def merit(s_):
            """``(hypot(|F|, N), (F, N, |F|))`` at the current state and ``s_``."""
            r_ = prob.residual(par.from_s(s_))
            n_ = self.dot(wt, prob.get_state() - x_n) + tau_s * (s_ - s_n) - delta
            rn_ = prob.norm(r_)
            return math.hypot(rn_, n_), (r_, n_, rn_)

        def converged(rn_, n_, s_):
            return rn_ <= cfg.atol * self._scale(par.from_s(s_)) and abs(n_) <= cfg.constraint_tol * max(1.0, abs(delta))

        m, (r, N, rn) = merit(s)
        self.stale = True
        report = self.report = {"iterations": 0, "factorisations": 0, "contraction": None, "predictor_merit": m}

        def polished(it, s):
            if not polish:
                return it, s
            value = par.from_s(s)
            prob.factorize(value)
            self.stale = False
            a = prob.solve(r)
            b = prob.solve(prob.parameter_derivative(value)) * par.dvalue_ds(s)
            ds = (self.dot(wt, a) - N) / (tau_s - self.dot(wt, b))
            x_old = prob.get_state()
            prob.set_state(x_old - (a + ds * b))
            if merit(s + ds)[0] <= m:
                return it + 1, s + ds
            prob.set_state(x_old)
            return it, s

        if converged(rn, N, s):
            return polished(0, s)
        refactor = True
        for it in range(1, cfg.bordered_max_iterations + 1):  # a retry with a fresh factorisation counts as an iteration
            value = par.from_s(s)
            fresh = refactor
            if refactor:
                prob.factorize(value)
                self.stale = False
                report["factorisations"] += 1
            report["iterations"] = it
            a = prob.solve(r)
            b = prob.solve(prob.parameter_derivative(value)) * par.dvalue_ds(s)
            den = tau_s - self.dot(wt, b)
            ds = (self.dot(wt, a) - N) / den
            dx = a + ds * b
            x_old, s_old = prob.get_state(), s
            tol = cfg.atol * self._scale(value)
            # the parabola only far above the tolerance (its second difference would sample the residual's rounding)
            dx2, ds2 = self._second_order(x_old, s_old, dx, ds, a, b, wt, den) if cfg.second_order and m > 1e3 * tol else (None, 0.0)
            step, result = self._line_search(x_old, dx, lambda st: merit(s_old + st * ds + st * st * ds2), m, dx2)
            if step is None:
                if not refactor:  # a stale factorisation: redo this iteration with a fresh one
                    prob.set_state(x_old)
                    s, refactor = s_old, True
                    continue
                if it <= 2:
                    report["contraction"] = math.inf
                raise ConvergenceError(f"arclength Newton line search failed (residual {m:.3e})")
            s = s_old + step * ds + step * step * ds2
            m_new, (r, N, rn) = result
            rate = m_new / m
            # Newton's first contractions (not a chord's, nor one from next to the tolerance): the distance from the basin
            if it == 1 or (it == 2 and fresh and m > 100.0 * tol):
                report["contraction"] = max(rate, report["contraction"] or 0.0)
            if abort and fresh and m > 100.0 * tol and (step < 1.0 or rate > cfg.max_contraction):
                raise ConvergenceError(f"arclength Newton outside its basin: the merit fell from {m:.3e} to {m_new:.3e} "
                                       f"(step {step:g}) on a fresh factorisation")
            if cfg.chord_finish:  # a chord iteration only when, at this rate, it converges
                refactor = step < 1.0 or rate > cfg.chord_rate or rate * m_new > cfg.atol * self._scale(par.from_s(s))
            else:
                refactor = m_new > cfg.chord_rate * m or step < 1.0
            m = m_new
            if converged(rn, N, s):
                return polished(it, s)
        raise ConvergenceError(f"arclength Newton did not converge in {cfg.bordered_max_iterations} iterations (residual {m:.3e})")
