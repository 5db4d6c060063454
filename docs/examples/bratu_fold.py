"""The continuation engine knows no physics: the 1-D Bratu problem through its fold.

    u'' + lambda exp(u) = 0 on (0, 1),     u(0) = u(1) = 0.

Exact solutions (Bratu 1914): ``u(x) = -2 log( cosh((x - 1/2) theta/2) / cosh(theta/4) )`` with
``theta = sqrt(2 lambda) cosh(theta/4)``, so ``lambda(theta) = theta^2 / (2 cosh^2(theta/4))``.
Its maximum, where ``d lambda/d theta = theta sech^2(theta/4) (1 - (theta/4) tanh(theta/4)) = 0``,
is the fold: with ``y tanh y = 1``, ``lambda* = 8 y^2 / cosh^2 y = 3.5138307...``.  Below it a
stable lower branch and an upper branch with one unstable direction meet there.

Here: second-order finite differences on N intervals, written as the gradient of the discrete
energy ``sum (u_{i+1} - u_i)^2 / (2h) - h lambda exp(u_i)`` (so the Jacobian is symmetric and
its inertia, a Sturm count, is the number of unstable directions), continued in ``lambda`` by
pseudo-arclength from the lower branch at lambda = 1 over the fold and back down the upper
branch.  The engine reports the fold as an event and locates it; the discrete fold converges
to ``lambda*`` like h^2.
"""

import math
import tempfile

import numpy as np
from scipy.linalg import eigh_tridiagonal, solve_banded
from scipy.optimize import brentq

from axonbeading.continuation import Parameter, Settings, Stability, continuation


class Bratu:
    parameter = Parameter("lambda", scale="linear")

    def __init__(self, n: int = 2000):
        self.h = 1.0 / n
        self.u = np.zeros(n - 1)  # interior values

    def get_state(self):
        return self.u.copy()

    def set_state(self, x):
        self.u = np.array(x, dtype=float)

    def weights(self):
        return np.full(self.u.size, 1.0 / self.u.size)  # the arclength norm uses the RMS of u

    def f(self, u):
        """The nonlinearity ``f(u)`` of ``u'' + lambda f(u) = 0`` (``gelfand_cusp.py`` takes another one)."""
        return np.exp(u)

    def df(self, u):
        return np.exp(u)

    def residual(self, lam):
        u, h = self.u, self.h
        lap = 2 * u - np.r_[u[1:], 0.0] - np.r_[0.0, u[:-1]]
        return lap / h - h * lam * self.f(u)

    def norm(self, r):
        return float(np.linalg.norm(r))

    def factorize(self, lam):
        self.diag = 2.0 / self.h - self.h * lam * self.df(self.u)
        self.off = np.full(self.u.size - 1, -1.0 / self.h)

    def solve(self, r):
        bands = np.zeros((3, self.u.size))
        bands[0, 1:], bands[1], bands[2, :-1] = self.off, self.diag, self.off
        return solve_banded((1, 1), bands, r)

    def parameter_derivative(self, lam):
        return -self.h * self.f(self.u)

    def observables(self):
        return {"u_max": float(self.u.max())}

    def stability(self):
        # inertia by the Sturm sequence of the symmetric tridiagonal Jacobian (LDL^T pivots)
        d, negative = self.diag[0], int(self.diag[0] < 0)
        for a, b in zip(self.diag[1:], self.off):
            d = a - b * b / d
            negative += d < 0
        ev, vec = eigh_tridiagonal(self.diag, self.off, select="i", select_range=(0, 1))
        return Stability(ev, negative, mode=vec[:, 0])


def exact_fold() -> float:
    y = brentq(lambda y: y * math.tanh(y) - 1.0, 0.5, 2.0)
    return 8 * y * y / math.cosh(y) ** 2


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as run:
        branch = continuation(Bratu(), Settings(start=1.0, stop=4.0, ds=0.05, ds_max=0.25, method="arclength", locate_tol=1e-10), run)
    fold = branch.events[0]
    lam_star = exact_fold()
    print(f"{len(branch.points)} points, events: {[(e.kind, round(e.value, 10)) for e in branch.events]}; "
          f"fold at lambda = {fold.value:.9f} (exact {lam_star:.9f}, relative difference {fold.value / lam_star - 1:+.1e}); "
          f"upper branch reached u_max = {branch.points[-1]['u_max']:.4f} at lambda = {branch.points[-1]['lambda']:.4f}")
    assert [e.kind for e in branch.events] == ["fold"] and fold.n_unstable == (0, 1)
    assert abs(fold.value / lam_star - 1) < 1e-6
    assert branch.points[-1]["lambda"] == 1.0 and branch.points[-1]["stable"] is False  # back at lambda = 1, on the upper branch
