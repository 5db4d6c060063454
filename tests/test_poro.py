"""The poroelastic axoplasm in time (fem/poro.py): the consolidation of a drained cylinder against its exact Bessel
series, the march's step control, and the two limits on the axon's cell (undrained: a fast step; drained: growth)."""

import numpy as np
import pytest

from axonbeading.continuation import ConvergenceError
from axonbeading.continuation.timestep import TimeSettings, march
from axonbeading.linear.consolidation import cylinder_displacement, cylinder_pressure, cylinder_roots


def test_consolidation_series_limits():
    """t = 0+: the undrained response (p = P0 inside, u = 0); the series against its Laplace transform (Talbot)."""
    mp = pytest.importorskip("mpmath")
    Lam = 1.5  # nu = 0.3
    M, c = Lam + 2, Lam + 2
    early = cylinder_pressure([0.0, 0.5], 1e-6, Lam, roots=cylinder_roots(Lam, 2000))[0]
    assert np.abs(early - 1).max() < 1.5e-3  # 1 + O(sqrt(t)): the Mandel-Cryer rise
    assert cylinder_pressure(0.0, 0.01, Lam)[0, 0] > 1.1
    assert abs(cylinder_displacement(0.0, Lam)[0]) < 1e-3 * 0.5 / (M - 1)
    assert abs(cylinder_displacement(50.0, Lam)[0] + 0.5 / (Lam + 1)) < 1e-14

    def pbar(s):
        q = mp.sqrt(s / c)
        return -M * (mp.besseli(0, 0) - mp.besseli(0, q)) / (s * (M * mp.besseli(0, q) - 2 * mp.besseli(1, q) / q))

    roots = cylinder_roots(Lam)
    for t in (0.01, 0.1):
        assert abs(cylinder_pressure(0.0, t, Lam, roots=roots)[0, 0] - float(mp.invertlaplace(pbar, t, method="talbot"))) < 1e-10


class _Decay:
    """dx/dt = -x by backward Euler; Newton fails for steps above ``fail_above``."""

    def __init__(self, fail_above=np.inf):
        self.x, self.x_n, self.fail_above = np.array([1.0]), np.array([1.0]), fail_above

    def get_state(self):
        return self.x.copy()

    def set_state(self, x):
        self.x = np.array(x)

    def residual(self, dt):
        return self.x - self.x_n + dt * self.x

    def norm(self, r):
        return float(np.abs(r).max())

    def factorize(self, dt):
        if dt > self.fail_above:
            raise ConvergenceError("too long a step")
        self.dt = dt

    def solve(self, r):
        return r / (1 + self.dt)

    def accept(self, dt):
        self.x_n = self.x.copy()

    def observables(self):
        return {"x": float(self.x[0])}


def test_march_grows_shrinks_and_lands():
    problem = _Decay(fail_above=0.3)
    tr = march(problem, TimeSettings(t_end=2.0, dt=0.1, grow=2.0, land_on=(0.55,)))
    assert tr.times[0] == 0.0 and tr.times[-1] == 2.0 and 0.55 in tr.times
    steps = np.diff(tr.times)
    assert tr.rejected >= 1 and steps.max() <= 0.3
    exact = np.prod(1 / (1 + steps))  # backward Euler, step by step
    assert abs(tr["x"][-1] - exact) < 1e-12


fem = pytest.importorskip("dolfinx_solver")


def test_consolidation_of_a_drained_cylinder():
    """Radial pressure P0 on a drained, axially constrained cylinder (nu = 0.3): the surface displacement u(1, t) to
    1e-3 of its final value, and the pore pressure on the axis (its Mandel-Cryer rise above P0 included) to 6e-3 of
    P0, at h = 0.1 with steps from 1e-5 growing by 1.05 up to 2e-4 (validation/poro.py: the convergence in h, dt)."""
    from axonbeading.fem.poro import PoroProblem

    P0, times = 1e-4, (0.01, 0.03, 0.1, 0.3)
    problem = PoroProblem.cylinder(0.3, h=0.1, traction=P0)
    surface = {}
    tr = march(problem, TimeSettings(t_end=0.3, dt=1e-5, grow=1.05, dt_max=2e-4, land_on=times),
               callback=lambda t, p: surface.__setitem__(round(t, 12), p.radial_displacement().mean()))
    T = np.array(tr.times)
    Lam = problem.Lambda
    p_err = [tr["p_axis"][int(np.argmin(abs(T - t)))] / P0 - cylinder_pressure(0.0, t, Lam)[0, 0] for t in times]
    u_err = [surface[round(t, 12)] / P0 - cylinder_displacement(t, Lam)[0] for t in times]
    u_final = 0.5 / (Lam + 1)
    assert max(abs(e) for e in u_err) < 1e-3 * u_final
    assert max(abs(e) for e in p_err) < 6e-3
    length = problem.mesh.geometry.x[:, 0].max()  # the water that left: int (J - 1) R dR dZ = L u(1)
    assert abs(tr["water"][-1] / length - surface[0.3]) < 1e-3 * u_final * P0
