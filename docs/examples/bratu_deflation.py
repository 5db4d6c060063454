"""Deflation finds every solution: the 1-D Bratu problem at lambda = 2 has exactly two.

    u'' + lambda exp(u) = 0 on (0, 1),     u(0) = u(1) = 0.

Below its fold (lambda* = 3.5138) the problem has two solutions, ``u(x) = -2 log(cosh((x - 1/2) theta/2) / cosh(theta/4))``
with ``theta`` the two roots of ``theta^2 = 2 lambda cosh^2(theta/4)``, so ``u(1/2) = 2 log cosh(theta/4)``.  Here: the
finite differences of ``bratu_fold.py`` (N intervals), deflated Newton (``continuation.deflation``) from the zero guess
again and again: the first run finds the lower solution, the second (the lower one deflated) the upper one, the third
(both deflated) fails.  ``u(1/2)`` on N = 2000 and 4000, extrapolated in h^2, against the closed form.
"""

import math
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from axonbeading.continuation.deflation import find_solutions

sys.path.insert(0, str(Path(__file__).parent))
from bratu_fold import Bratu  # noqa: E402  (the examples share the discretisation)

LAMBDA = 2.0


def exact_midpoints(lam: float = LAMBDA) -> list:
    """``u(1/2) = 2 log cosh(theta/4)`` for the two roots of ``theta^2 = 2 lambda cosh^2(theta/4)`` (lower, upper)."""
    f = lambda t: t * t - 2.0 * lam * math.cosh(t / 4.0) ** 2  # noqa: E731
    roots = [brentq(f, 0.1, 4.7987), brentq(f, 4.7987, 40.0)]  # either side of the fold's theta = 4 y* (y tanh y = 1)
    return [2.0 * math.log(math.cosh(t / 4.0)) for t in roots]


def midpoints(n: int) -> list:
    """``u(1/2)`` of every solution deflation finds from the zero guess on N = ``n`` intervals, sorted."""
    problem = Bratu(n)
    found = find_solutions(problem, LAMBDA, [np.zeros(n - 1)])
    return sorted(float(u[n // 2 - 1]) for u in found)


if __name__ == "__main__":
    coarse, fine = midpoints(2000), midpoints(4000)
    extrapolated = [(4 * b - a) / 3 for a, b in zip(coarse, fine)]
    exact = exact_midpoints()
    print(f"deflation from the zero guess finds {len(fine)} solutions at lambda = 2 (N = 4000), then no third one; "
          f"u(1/2) = {fine[0]:.10f} and {fine[1]:.10f}")
    print(f"extrapolated in h^2 (N = 2000, 4000): {extrapolated[0]:.12f} and {extrapolated[1]:.12f}; "
          f"closed form {exact[0]:.12f} and {exact[1]:.12f}; largest relative difference "
          f"{max(abs(e / x - 1) for e, x in zip(extrapolated, exact)):.1e}")
    assert len(coarse) == len(fine) == 2
    assert max(abs(e / x - 1) for e, x in zip(extrapolated, exact)) < 1e-10
