"""A pitchfork continued in a second parameter on the generic engine, and the point where it turns subcritical.

    u'' + lambda f(u; mu) = 0 on (0, 1),   u(0) = u(1) = 0,   f(u; mu) = (u + mu u^3 - u^5) / (1 + mu^2).

``u = 0`` is a solution for every ``(lambda, mu)`` and ``u -> -u`` a symmetry, so the first eigenvalue of the
linearisation crossing zero is a pitchfork.  On the finite differences of ``bratu_fold.py`` (its class, this ``f``; N
intervals) everything is known in closed form, which is the independent route:

* the Jacobian at ``u = 0`` is ``T / h - h lambda f'(0) I`` with ``T = tridiag(-1, 2, -1)``, whose first eigenvalue
  vanishes at ``lambda_c(mu) = lambda_1 (1 + mu^2)``, ``lambda_1 = (4 / h^2) sin^2(pi h / 2)`` (-> pi^2);
* the critical mode is ``phi_i = s sin(pi i h)``, ``s^2 = 2 (1 - h)`` for the unit arclength norm
  (``sum phi_i^2 / (N - 1) = 1``, ``sum sin^2 = N/2``), and with ``f''(0) = 0`` the reduced equation
  ``a (lambda - lambda_c) A + b A^3 = 0`` has ``a = -h f'(0) sum phi_i^2 = -(1 - h) / (1 + mu^2)`` and
  ``b = -h lambda_c f'''(0) sum phi_i^4 / 6 = -(3/2) (1 - h)^2 lambda_1 mu`` (``sum sin^4 = 3N/8``):
  supercritical for ``mu < 0``, subcritical for ``mu > 0``, degenerate (tricritical) at ``mu = 0``.

Here ``BranchPointCurve`` starts from a guess 1 % off ``lambda_c`` at mu = -0.5 and is continued by the engine to
mu = 0.5 with the normal form at every point: the curve, ``a`` and ``b`` against the closed forms, and the degenerate
point located as an event.
"""

import math
import sys
import tempfile
from pathlib import Path

import numpy as np

from axonbeading.continuation import BranchPointCurve, Parameter, Settings, continuation

sys.path.insert(0, str(Path(__file__).parent))
from bratu_fold import Bratu  # noqa: E402  (the examples share the discretisation)


class Quintic(Bratu):
    """The finite differences of ``bratu_fold.Bratu`` with ``f(u; mu)`` (module docstring) and the second parameter."""

    second = Parameter("mu", scale="linear")

    def __init__(self, n: int = 200, mu: float = -0.5):
        super().__init__(n)
        self.mu = mu

    def f(self, u):
        return (u + self.mu * u**3 - u**5) / (1.0 + self.mu**2)

    def df(self, u):
        return (1.0 + 3.0 * self.mu * u**2 - 5.0 * u**4) / (1.0 + self.mu**2)

    def set_second(self, mu):
        self.mu = float(mu)

    def pairing(self, r, dx):
        """The residual is the gradient of the discrete energy: ``r . dx`` is its derivative along ``dx``."""
        return float(np.dot(r, dx))


def lambda_1(n: int) -> float:
    h = 1.0 / n
    return 4.0 / h**2 * math.sin(math.pi * h / 2) ** 2


def pitchfork_curve(n: int = 200, run=None):
    """The pitchfork of ``u = 0`` continued in ``mu`` from -0.5 to 0.5, with the normal form at every point."""
    run = run or tempfile.mkdtemp()
    q = Quintic(n, mu=-0.5)
    mode = np.sin(math.pi * np.arange(1, n) / n)
    curve = BranchPointCurve(q, 1.01 * lambda_1(n) * 1.25, -0.5, mode, normal_form=True)
    return continuation(curve, Settings(start=-0.5, stop=0.5, ds=0.1, ds_max=0.2, method="arclength", locate_tol=1e-10,
                                        land_on=(0.25,)), run)


if __name__ == "__main__":
    n = 200
    locus = pitchfork_curve(n)
    lam1, h = lambda_1(n), 1.0 / n
    curve_error = max(abs(p["lambda"] / (lam1 * (1 + p["mu"] ** 2)) - 1) for p in locus.points)
    a_error = max(abs(p["nf_a"] * (1 + p["mu"] ** 2) / (1 - h) + 1) for p in locus.points)
    b_exact = lambda mu: -1.5 * (1 - h) ** 2 * lam1 * mu  # noqa: E731
    b_error = max(abs(p["nf_b"] - b_exact(p["mu"])) / abs(b_exact(1.0)) for p in locus.points)
    (event,) = locus.events
    at = next(p for p in locus.points if p["mu"] == 0.25)
    print(f"{len(locus.points)} points on mu in [-0.5, 0.5]; lambda_c against lambda_1 (1 + mu^2) = {lam1:.10f} (1 + mu^2): "
          f"largest relative difference {curve_error:.1e}; a against -(1 - h)/(1 + mu^2): {a_error:.1e}; b against "
          f"-(3/2) (1 - h)^2 lambda_1 mu: {b_error:.1e} (of its value at mu = 1)")
    print(f"the pitchfork turns subcritical at mu = {event.value:.2e} (exact 0), lambda = {event.at['lambda']:.10f} "
          f"(lambda_1 = {lam1:.10f}); at mu = 0.25: b = {at['nf_b']:.8f} "
          f"(exact {b_exact(0.25):.8f})")
    assert curve_error < 1e-9 and a_error < 1e-6 and b_error < 1e-6 and abs(event.value) < 1e-8
    assert abs(event.at["lambda"] / lam1 - 1) < 1e-12 and abs(event.at["nf_b"]) < 1e-9
