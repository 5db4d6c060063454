"""The locus of a branch point in a second parameter: a minimally augmented system with an unfolding parameter.

At a simple bifurcation of a branch ``x_0(lambda)`` that a symmetry or a trivial solution keeps (a pitchfork, or a
transcritical point on a trivial branch), ``J = F_x`` is singular with null vector ``phi``, and ``F_lambda`` lies in its
range (``J x_0' = -F_lambda``).  The fold's system (``fold.py``, border ``F_lambda``) is then singular: its ``g`` has
a pole there.  The border is instead a fixed residual-space vector ``b`` outside the range, ``b = F_{x lambda}[phi]``
(its pairing with ``phi`` is the speed ``a`` of the critical eigenvalue, non-zero at a transversal crossing), and with a
fixed state-space vector ``c`` (``c . phi != 0``)::

    [ J    b ] [ v ]   [ 0 ]
    [ c^T  0 ] [ g ] = [ 1 ]         y = J^-1 b,   g = -1 / (c . y),   v = y / (c . y),   J v = -g b,

is regular near the point and ``g = 0`` exactly where ``J`` is singular.  With ``(x, lambda)`` alone, ``(F, g) = 0``
is still singular at a branch point (``phi`` is in the kernel of its Jacobian: ``D g[phi] = 0`` by the symmetry),
so the system is unfolded (Werner and Spence, SIAM J. Numer. Anal. 21, 1984; Govaerts 2000, ch. 5) by a scalar ``xi``
and closed by fixing the component along ``c``::

    G(x, lambda, xi; mu) = ( F(x, lambda, mu) + xi b,   g(x, lambda, mu),   c . x - kappa ) = 0,

``kappa = c . x`` at the start (0 on a symmetric branch with an antisymmetric ``c``).  Its Jacobian is regular when the
crossing is transversal; at a solution ``xi = 0`` to the symmetry's accuracy (``xi b`` absorbs what breaks it, e.g.
the quadrature error of a discrete straight state), so ``x`` is the branch's state, ``lambda`` the bifurcation value
and ``mu`` the continued second parameter.  ``D g`` is ``fold.py``'s with the border's term gone (``b`` is fixed):
``D g[d] = -g^2 c . J^-1 D J[d] y``, from differences of the residual.

The first parameter enters as the engine's step variable ``t`` (``log lambda`` on a log scale), so that the arclength
norm weighs a relative change of a stiffness ratio against one of the second parameter.

**The degenerate point.**  With ``normal_form=True`` every point gets the reduced equation
``a (t - t_c) A + c A^2 + b A^3 = 0`` (``normalform.normal_form``, with ``v`` as the mode), and ``stability()`` reports
the cubic coefficient ``b`` as its one eigenvalue: the engine detects and locates its zero as an event, where the
bifurcation turns from supercritical to subcritical (a degenerate pitchfork; on a curve of onsets, a tricritical point).
"""

from __future__ import annotations

import math

import numpy as np

from .fold import FoldCurve
from .normalform import normal_form
from .protocol import Stability

__all__ = ["BranchPointCurve"]


class BranchPointCurve(FoldCurve):
    """A simple bifurcation point of a two-parameter ``problem``'s branch in ``lambda``, continued in its second
    parameter (module docstring).

    ``problem`` holds a state of the branch near the point at the first parameter's value ``lam``, with the second at
    ``second``; ``mode``: the critical mode there (any normalisation; ``c`` defaults to it normalised, ``b`` to
    ``F_{x lambda}[mode]`` by a central difference); ``normal_form``: compute the reduced equation at every point (its
    ``a``, ``b``, ``c`` and the amplitude coefficient of every observable as observables ``nf_a`` ..., ``C_<name>``;
    the cubic coefficient is the eigenvalue of ``stability``).  The state is ``(x, t, xi)``."""

    _moving_border = False

    def __init__(self, problem, lam: float, second: float, mode: np.ndarray, b=None, c: np.ndarray | None = None,
                 delta: float = 1e-4, normal_form: bool = False, normal_form_step: float = 1e-3):
        self.p, self.lam, self.delta, self.xi = problem, float(lam), delta, 0.0
        self.parameter, self.first = problem.second, problem.parameter
        self.mu = float(second)
        self.with_normal_form, self.nf_step, self._nf = normal_form, normal_form_step, None
        self._point = self._p_at = self._fact = None
        problem.set_second(self.mu)
        phi = np.asarray(mode, dtype=float)
        self.c = phi / math.sqrt(self._dot(phi, phi)) if c is None else np.asarray(c, dtype=float)
        x = problem.get_state()
        if b is None:  # F_{x lambda}[phi]: the derivative in lambda of J phi, by a central difference along phi
            t = delta * max(1.0, math.sqrt(self._dot(x, x))) / math.sqrt(self._dot(phi, phi))
            problem.set_state(x + t * phi)
            b = problem.parameter_derivative(self.lam).copy()
            problem.set_state(x - t * phi)
            b = (b - problem.parameter_derivative(self.lam)) * (1.0 / (2.0 * t))
            problem.set_state(x)
        self.b = b
        self.kappa = self._dot(self.c, x)

    def _border(self, lam):
        return self.b

    # -- the protocol ----------------------------------------------------------------------
    def get_state(self) -> np.ndarray:
        return np.append(self.p.get_state(), [self.first.to_s(self.lam), self.xi])

    def set_state(self, X) -> None:
        X = np.asarray(X, dtype=float)
        self.p.set_state(X[:-2])
        self.lam, self.xi = float(self.first.from_s(X[-2])), float(X[-1])

    def weights(self) -> np.ndarray:
        """The problem's, 1 on ``t`` and 0 on ``xi`` (its scale is ``b``'s, arbitrary: it is no coordinate of the curve)."""
        return np.append(self.p.weights(), [1.0, 0.0])

    def residual_scale(self, value: float) -> float:
        scale = getattr(self.p, "residual_scale", None)
        return 1.0 if scale is None else scale(self.lam)

    def residual(self, value: float):
        """``(F + xi b, g, c . x - kappa)`` at the current state and the second parameter ``value``."""
        x = self.p.get_state()
        self.mu = float(value)
        g = self._factor(x, self.lam, self.mu)["g"]
        self._at(x, self.lam, self.mu)
        return (self.p.residual(self.lam).copy() + self.xi * self.b, g, self._dot(self.c, x) - self.kappa)

    def norm(self, R) -> float:
        return math.sqrt(self.p.norm(R[0]) ** 2 + R[1] ** 2 + R[2] ** 2)

    def factorize(self, value: float) -> None:
        """``J`` at the current point and what ``solve`` needs: ``v``, ``w = J^-1 F_t`` off ``v``, ``D g[v]`` and the
        transversality ``D g[-w_perp, F_t]`` (the derivative of ``g`` along the branch, non-zero at a simple crossing)."""
        x = self.p.get_state()
        self.mu = float(value)
        point = self._factor(x, self.lam, self.mu)
        if "g_v" not in point:
            dlam = self.first.dvalue_ds(self.first.to_s(self.lam))
            point["v"] = v = point["y"] / self._dot(self.c, point["y"])
            w = self.p.solve(self.p.parameter_derivative(self.lam)) * dlam
            point["cw"] = cw = self._dot(self.c, w)
            point["w_perp"] = w - cw * v
            point["g_v"] = self._dg(point, v)
            point["transversality"] = self._dg(point, -point["w_perp"], dlam)
            point["dlam"] = dlam
        self._fact = point
        self._nf = None

    def solve(self, R) -> np.ndarray:
        """``[dx, dt, dxi]`` with ``J dx + F_t dt + b dxi = r``, ``D g[dx, dt] = rho``, ``c . dx = sigma``
        (``R = (r, rho, sigma)``), by elimination on ``J`` with the null component kept apart:
        ``u = J^-1 r = (c . u) v + u_perp``, ``dx = u_perp - dt w_perp + sigma v``,
        ``dt = (rho - D g[u_perp] - sigma D g[v]) / D g[-w_perp, F_t]``, ``dxi = g (sigma - c . u + dt c . w)``."""
        point = self._fact
        self._refactor(point)
        r, rho, sigma = R
        u = self.p.solve(r)
        cu = self._dot(self.c, u)
        u_perp = u - cu * point["v"]
        dt = (rho - self._dg(point, u_perp) - sigma * point["g_v"]) / point["transversality"]
        dx = u_perp - dt * point["w_perp"] + sigma * point["v"]
        return np.append(dx, [dt, point["g"] * (sigma - cu + dt * point["cw"])])

    def parameter_derivative(self, value: float):
        """``(F_mu, g_mu, 0)`` (``xi b`` and ``c . x`` do not depend on ``mu``)."""
        f, gm = super().parameter_derivative(value)
        return (f, gm, 0.0)

    @property
    def null_vector(self) -> np.ndarray:
        """``v = y / (c . y)`` at the last factorised point: the critical mode, ``c . v = 1``."""
        return self._fact["v"]

    def normal_form(self):
        """The reduced equation at the current point (``normalform.normal_form`` with the null vector ``v`` there; the
        point is factorised first if the last factorisation was elsewhere, e.g. at the corrector's previous iterate),
        computed once per point; the problem's factorisation is back at the point after it."""
        x = self.p.get_state()
        point = self._fact
        if point is None or point["key"] != (self.lam, self.mu) or not np.array_equal(point["x"], x):
            self.factorize(self.mu)
            point = self._fact
        if self._nf is None:
            self._refactor(point)
            self._nf = normal_form(self.p, self.lam, point["v"], self.nf_step)
            self._at(x, self.lam, self.mu)
        return self._nf

    def observables(self) -> dict:
        out = {**super().observables(), "xi": self.xi}
        if self.with_normal_form and self._fact is not None:
            nf = self.normal_form()
            out.update({"nf_a": nf.a, "nf_b": nf.b, "nf_c": nf.c})
            out.update({f"C_{name}": nf.coefficient(name) for name in nf.observables})
        return out

    def stability(self) -> Stability:
        """With ``normal_form``: the cubic coefficient ``b`` as the one eigenvalue (``n_unstable`` 1 where it is
        negative: subcritical), so that its zero is an event; else the transversality, and no events."""
        if self.with_normal_form:
            b = self.normal_form().b
            return Stability(np.array([b]), int(b < 0))
        return Stability(np.array([self._fact["transversality"]]), 0)
