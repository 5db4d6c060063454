"""The normal form at a simple bifurcation, from the critical mode and differences of the residual.

For a gradient problem (``F = dE/dx``, ``J`` symmetric), at a point ``(x_c, s_c)`` of a branch ``x_0(s)`` where ``J``
has the simple null vector ``phi``, the Lyapunov-Schmidt reduction ``x = x_0(s) + A phi + A^2 w + ...`` gives the
reduced equation (Golubitsky and Schaeffer, *Singularities and groups in bifurcation theory I*, 1985, ch. I and VII)::

    a (s - s_c) A + c A^2 + b A^3 = 0,
    a = phi . (d/ds J(x_0(s), s)) phi              (the speed of the critical eigenvalue, if |phi| = 1 in its norm),
    c = phi . F''[phi, phi] / 2,
    b = phi . F'''[phi, phi, phi] / 6 + phi . F''[phi, w],     J w = -F''[phi, phi] / 2,  w . phi = 0,

``.`` the pairing of a residual with a state increment (``problem.pairing(r, dx)``: the derivative of the energy along
``dx`` when ``r`` is its gradient).  ``c = 0`` at a pitchfork of a symmetry (mirror, translation); the bifurcated branch
is then ``A^2 = -a (s - s_c) / b``.  The primary branch is unstable along ``phi`` where ``a (s - s_c) < 0``; the
bifurcated one exists there when ``b > 0``: **supercritical** (continuous onset) if ``b > 0``, **subcritical**
(abrupt, with a fold behind) if ``b < 0``.

Every derivative is a difference of residuals at ``x_c + h phi``, ``x_c + h phi + h w`` ... paired with ``phi``, and
``w`` solves with ``J`` (factorised at the parameter just above and just below the point, where it is regular: the
mean of the two solves is ``J^-1`` off ``phi`` to second order); ``d/ds J`` along the branch needs its tangent
``x_0' = -J^-1 F_s``, solved likewise.  The engine's
protocol and ``pairing`` are all it needs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .protocol import weighted_dot

__all__ = ["NormalForm", "normal_form"]


@dataclass(frozen=True)
class NormalForm:
    """The reduced equation ``a (s - s_c) A + c A^2 + b A^3 = 0`` at ``value`` (``s`` the engine's step variable of the
    parameter: ``log(value)`` for a log-scaled one); ``A`` the amplitude along the critical mode ``phi``, of unit
    arclength norm (``a``, ``b``, ``c`` scale like ``|phi|^2, |phi|^4, |phi|^3``; the branch ``A phi``, the
    criticality and ``C`` do not depend on it).  ``observables``: the derivative ``dO/dA`` of each of the problem's
    observables along ``phi`` (one-sided, from the bifurcation point); ``difference_error``: the change of ``a`` and
    ``b`` by the extrapolation in the difference step (an estimate of their error before it)."""

    value: float
    a: float
    b: float
    c: float
    observables: dict
    difference_error: float = 0.0

    @property
    def criticality(self) -> str:
        """``"supercritical"`` (``b > 0``: the bifurcated branch where the primary one is unstable) or ``"subcritical"``."""
        return "supercritical" if self.b > 0 else "subcritical"

    def amplitude(self, s_minus_sc):
        """``A = sqrt(-a (s - s_c) / b)`` of the pitchfork (NaN where that branch does not exist)."""
        with np.errstate(invalid="ignore"):
            return np.sqrt(-self.a * np.asarray(s_minus_sc, dtype=float) / self.b)

    def coefficient(self, name: str) -> float:
        """``C`` of ``O - O_c ~ C sqrt(|s - s_c|)`` on the pitchfork branch for the observable ``name``:
        ``sqrt(|a / b|) dO/dA``."""
        return math.sqrt(abs(self.a / self.b)) * self.observables[name]


def normal_form(problem, value: float, mode: np.ndarray, h: float = 1e-3) -> NormalForm:
    """The normal form of ``problem`` at its current state, a bifurcation point at the parameter ``value``, with the
    critical mode ``mode`` (``Stability.mode``; any normalisation).  ``h``: the difference step along the mode (in the
    arclength norm, relative to ``max(1, |x|)``); the coefficients are extrapolated from ``h`` and ``2 h`` (Richardson:
    ``a``, ``b``, ``c`` are central differences, O(h^2); the observables' slopes one-sided, O(h)), and
    ``NormalForm.difference_error`` is the largest relative change the extrapolation made.  The problem's state is
    left as it was."""
    fine, coarse = _normal_form(problem, value, mode, h), _normal_form(problem, value, mode, 2 * h)
    problem.factorize(value)  # the solves were made with factorisations just beside the point: back at it
    ext = [(4 * f - g) / 3 for f, g in zip(fine[:3], coarse[:3])]
    slopes = {k: 2 * fine[3][k] - coarse[3][k] for k in fine[3]}
    change = max(abs(e / f - 1) for e, f in zip(ext[:2], fine[:2]))
    return NormalForm(float(value), *(float(v) for v in ext), slopes, float(change))


def _normal_form(problem, value: float, mode: np.ndarray, h: float):
    """``(a, b, c, slopes)`` with the difference step ``h`` (``normal_form``)."""
    p, par = problem, problem.parameter
    pair = p.pairing
    x = p.get_state()
    dot = lambda u, v: weighted_dot(p, u, v)  # noqa: E731
    s_c = par.to_s(value)
    phi = np.asarray(mode, dtype=float)
    phi = phi / math.sqrt(dot(phi, phi))  # |phi| = 1 in the arclength norm (a ~ |phi|^2, b ~ |phi|^4: A phi is invariant)
    size = max(1.0, math.sqrt(dot(x, x)))
    e = h * size  # the step along phi, in units of A

    def F_at(y, s):
        p.set_state(y)
        return p.residual(par.from_s(s))

    def paired(y, s):
        return pair(F_at(y, s), phi)

    def project(u):  # remove the component along phi (the nearly singular J's large one)
        return u - (dot(phi, u) / dot(phi, phi)) * phi

    def regular_solves(makers, shift=1e-3):
        """``J^-1`` of the residuals ``makers()`` on the complement of ``phi``.  At the bifurcation ``J`` is singular
        to the location's tolerance, and a solve with it amplifies every rounding error along ``phi`` by
        ``1/sigma`` and spills it into the rest; so ``J`` is factorised at the parameter ``s_c +- shift`` instead
        (``sigma ~ +- a shift``), where the two large components along ``phi`` cancel in the mean and the rest is
        ``J^-1`` to O(shift^2)."""
        out = [0.0] * len(makers)
        for sign in (1.0, -1.0):
            p.set_state(x)
            p.factorize(par.from_s(s_c + sign * shift))
            for i, make in enumerate(makers):
                out[i] = out[i] + 0.5 * p.solve(make())
        p.set_state(x)
        return [project(u) for u in out]

    # the branch tangent x_0' = -J^-1 F_s (d/ds), projected
    p.set_state(x)
    (tangent,) = regular_solves([lambda: p.parameter_derivative(value)])
    tangent = -tangent * par.dvalue_ds(s_c)
    # a = phi . d/ds (J phi) along (x_0', 1): J phi by a central difference, then a central difference along the branch
    t = h * size / max(1.0, math.sqrt(dot(tangent, tangent) + 1.0))
    a = 0.0
    for sign in (1.0, -1.0):
        y, s = x + sign * t * tangent, s_c + sign * t
        a += sign * (paired(y + e * phi, s) - paired(y - e * phi, s)) / (2 * e * 2 * t)
    # F''[phi, phi] paired (c), and solved (w)
    f_plus, f_0, f_minus = paired(x + e * phi, s_c), paired(x, s_c), paired(x - e * phi, s_c)
    c = 0.5 * (f_plus - 2 * f_0 + f_minus) / (e * e)
    parts = regular_solves([lambda y=y: F_at(y, s_c) for y in (x + e * phi, x, x - e * phi)])
    w = -0.5 * (parts[0] - 2 * parts[1] + parts[2]) / (e * e)
    # b: phi . F'''[phi, phi, phi] / 6 by the third central difference, phi . F''[phi, w] by the mixed one
    third = (paired(x + 2 * e * phi, s_c) - 2 * f_plus + 2 * f_minus - paired(x - 2 * e * phi, s_c)) / (2 * e**3)
    q = h * size / max(1e-300, math.sqrt(dot(w, w)))
    mixed = sum(s1 * s2 * paired(x + s1 * e * phi + s2 * q * w, s_c) for s1 in (1.0, -1.0) for s2 in (1.0, -1.0)) / (4 * e * q)
    b = third / 6.0 + mixed
    # dO/dA, one-sided from the bifurcation point
    p.set_state(x)
    o_0 = p.observables()
    p.set_state(x + e * phi)
    o_1 = p.observables()
    p.set_state(x)
    slopes = {k: (o_1[k] - o_0[k]) / e for k in o_0 if isinstance(o_0[k], (int, float)) and k in o_1}
    return a, b, c, slopes
