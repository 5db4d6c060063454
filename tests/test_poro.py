"""The poroelastic axoplasm in time (fem/poro.py): the consolidation of a drained cylinder against its exact Bessel
series, the march's step control, and the two limits on the axon's cell (undrained: a fast step; drained: growth)."""

import math
import re

import numpy as np
import pytest

from axonbeading import Axon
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


def test_the_watch_bounds_the_relative_change_of_an_observable():
    """``watch``: each step is at most the one that would change x by ``watch_change`` of its size at the last step's
    rate (x decays by dt/(1 + dt) a step: 0.33, then 0.07, then the steps settle at 0.0526); with a floor above x,
    relative to the floor instead."""
    tr = march(_Decay(), TimeSettings(t_end=3.0, dt=0.5, grow=2.0, watch="x", watch_change=0.05))
    x = tr["x"]
    change = np.abs(np.diff(x)) / np.maximum(x[1:], x[:-1])
    assert change[0] > 0.3 and change[1] < 0.075 and change[2:].max() < 0.05 * 1.03 and tr.times[-1] == 3.0 and tr.rejected == 0
    floored = march(_Decay(), TimeSettings(t_end=3.0, dt=0.5, grow=2.0, watch="x", watch_change=0.05, watch_floor=10.0))
    assert np.abs(np.diff(floored["x"]))[2:].max() < 0.5 * 1.03 and len(floored.times) < len(tr.times) / 5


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
               callback=lambda t, p, _: surface.__setitem__(round(t, 12), p.radial_displacement().mean()))
    T = np.array(tr.times)
    Lam = problem.Lambda
    p_err = [tr["p_axis"][int(np.argmin(abs(T - t)))] / P0 - cylinder_pressure(0.0, t, Lam)[0, 0] for t in times]
    u_err = [surface[round(t, 12)] / P0 - cylinder_displacement(t, Lam)[0] for t in times]
    u_final = 0.5 / (Lam + 1)
    assert max(abs(e) for e in u_err) < 1e-3 * u_final
    assert max(abs(e) for e in p_err) < 6e-3
    length = problem.mesh.geometry.x[:, 0].max()  # the water that left: int (J - 1) R dR dZ = L u(1)
    assert abs(tr["water"][-1] / length - surface[0.3]) < 1e-3 * u_final * P0


K, H = 0.6915, 0.3  # the paper's k_cr at rho = 0.8, lambda_a = 0.5; a coarse mesh


def _cell(mu, imperfection=2.5e-5, quadrature_degree=4):
    from axonbeading import Axon, Mode
    from axonbeading.fem.forms import Discretisation
    from axonbeading.fem.geometry import Domain
    from axonbeading.fem.poro import PoroProblem

    axon = Axon(0.8, 0.5, poisson=0.3, mu=mu)
    return PoroProblem.cell(axon, Domain.cell(Mode(K)), Discretisation(h=H, imperfection=imperfection,
                                                                     quadrature_degree=quadrature_degree))


def test_straight_axon_is_exact():
    """The base-pressure split: the straight axon's residual is the quadrature error of log R (0 at degree 8)."""
    problem = _cell(100.0, imperfection=0.0, quadrature_degree=8)
    assert problem.norm(problem.residual(1.0)) < 1e-10 * 100


def test_fast_step_is_the_undrained_axon():
    """One step of 1e-8: no water moves, the axoplasm as incompressible as the cortex (Taylor-Hood's weak constraint
    in both), and Delta r that of the undrained P2/P0 axon to 2 % at h = 0.3 (1.3 % measured)."""
    from axonbeading import Axon, Mode
    from axonbeading.continuation import NewtonSettings
    from axonbeading.continuation.newton import Correctors
    from axonbeading.fem.forms import Discretisation
    from axonbeading.fem.geometry import Domain
    from axonbeading.fem.problem import AxonProblem

    problem = _cell(100.0)
    fast = march(problem, TimeSettings(t_end=1e-8, dt=1e-8)).observables
    undrained = AxonProblem(Axon(0.8, 0.5, mu=100.0), Domain.cell(Mode(K)), Discretisation(h=H))
    Correctors(undrained, undrained.parameter, NewtonSettings()).natural(100.0)
    assert abs(fast["delta_r"][-1] / undrained.delta_r() - 1) < 0.02
    assert abs(fast["water"][-1]) < 1e-14 and fast["dJ_axoplasm"][-1] < fast["dJ_cortex"][-1]


def test_growth_rate_vanishes_at_the_drained_threshold():
    """The linearised growth rate of the cell's mode changes sign at the drained linear threshold (linear.marginal_mu
    with poisson = 0.3: 26.566 against 361.49 undrained), its zero within 2e-4 of it at h = 0.3."""
    from axonbeading import Axon, Mode
    from axonbeading.linear import marginal_mu

    mu_d = float(marginal_mu(Axon(0.8, 0.5, poisson=0.3), Mode(K)))
    below, above = (_cell(f * mu_d, imperfection=0.0).growth_rates(4, 0.3)[0].real for f in (0.99, 1.01))
    assert below < 0 < above
    zero = 0.99 * mu_d - 0.02 * mu_d * below / (above - below)
    assert abs(zero / mu_d - 1) < 2e-4


def test_growth_rates_scale_with_kappa_and_diverge_at_the_undrained_threshold():
    """kappa only rescales time (the Darcy block is the only kappa and H' shares its rows): s(2 kappa) = 2 s(kappa).
    Towards the undrained threshold (361.49) the leading rate diverges (the mode needs no water to move)."""
    from axonbeading import Axon, Mode
    from axonbeading.fem.forms import Discretisation
    from axonbeading.fem.geometry import Domain
    from axonbeading.fem.poro import PoroProblem

    def cell(mu, kappa=1.0):
        return PoroProblem.cell(Axon(0.8, 0.5, poisson=0.3, mu=mu), Domain.cell(Mode(K)), Discretisation(h=H, imperfection=0.0),
                                kappa=kappa)

    slow, fast = cell(100.0).growth_rates(2, 0.3)[0].real, cell(100.0, 2.0).growth_rates(2, 0.6)[0].real
    assert abs(fast / slow - 2) < 1e-9
    rates = [cell(mu).leading_growth_rate() for mu in (300.0, 355.0)]
    assert 50 < rates[0] < 80 and rates[1] > 500


def test_imperfection_grows_at_the_linear_rate():
    """Between the thresholds (mu = 100) the imperfect cell's Delta r grows from its undrained value; by t = 1 its
    rate per step is backward Euler's of the leading growth rate, -log(1 - s dt)/dt, to 3 % (dt = 0.02; the second
    mode, s = 3.55, still fades)."""
    problem, dt = _cell(100.0), 0.02
    s = _cell(100.0, imperfection=0.0).growth_rates(2, 0.3)[0].real
    tr = march(problem, TimeSettings(t_end=1.0, dt=dt, dt_max=dt))
    d = tr["delta_r"]
    assert 4.0 < s < 4.2 and d[-1] > 100 * d[1]
    assert abs(np.log(d[-1] / d[-2]) / dt / (-np.log(1 - s * dt) / dt) - 1) < 0.03


def test_jacobian_is_the_derivative_of_the_residual():
    """The step's Jacobian (ufl.derivative, not symmetric: the Darcy flux depends on u) against central differences of
    the assembled residual, at a random state with a random history, in a random reduced direction."""
    problem, dt = _cell(100.0), 0.05
    rng = np.random.default_rng(7)

    def admissible(scale):  # P x_r: a state that satisfies the constraints, and x_r
        x_r = problem.red.vector()
        x_r.setArray(scale * rng.standard_normal(x_r.getLocalSize()))
        return problem.red.expand(x_r, problem._dx).getArray().copy(), x_r

    problem.w_n.x.array[:] = admissible(1e-3)[0]
    problem.set_state(admissible(1e-3)[0])
    x0 = problem.get_state()
    dx, direction = admissible(1.0)
    J = problem.jacobian(dt)
    exact = J.createVecLeft()
    J.mult(direction, exact)
    eps = 1e-6
    problem.set_state(x0 + eps * dx)
    plus = problem.residual(dt).getArray().copy()
    problem.set_state(x0 - eps * dx)
    minus = problem.residual(dt).getArray().copy()
    fd = (plus - minus) / (2 * eps)
    assert np.abs(fd - exact.getArray()).max() < 1e-6 * np.abs(exact.getArray()).max()
    assert J.isSymmetric(1e-8) is False


def test_poro_command(tmp_path, capsys):
    """The command: the cell's two thresholds, the undrained response first, growth into beads, the run folder."""
    import json

    from axonbeading.cli import main

    out = tmp_path / "poro"
    assert main(["poro", "--rho", "0.8", "--lambda-a", "0.5", "--mu", "100", "--h", "0.4", "--t-end", "2", "--frames", "3",
                 "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert abs(summary["undrained_threshold"] - 361.48753) < 1e-4 and abs(summary["drained_threshold"] - 26.568771) < 1e-5
    assert abs(summary["k"] - 0.69154358) < 1e-7 and summary["poisson"] == 0.3 and summary["error"] is None
    assert 4.0 < summary["growth_rate"] < 4.2 and 0.8 < summary["onset_time"] < 1.3
    assert summary["delta_r_undrained"] < 1e-4 and summary["delta_r_final"] > 0.3 and abs(summary["water_final"]) < 1e-6
    assert 0 < summary["J_min"] < 0.9 and summary["J_max"] > 1.1  # the core drained at the necks, swollen at the bulges
    assert 0.2 < summary["water_moved_final"] < 0.4  # a fraction of the core's volume gathered in the bulges (0.30 at t = 3)
    rows = (out / "trajectory.csv").read_text().splitlines()
    assert len(rows) == summary["steps"] + 2 and (out / "summary.json").exists() and (out / "profiles.npz").exists()
    assert (out / "kymograph.png").stat().st_size > 0 and (out / "kymograph.pdf").stat().st_size > 0
    from PIL import Image

    with Image.open(out / "animation.gif") as gif:
        assert gif.n_frames == 3  # the revolved cell in time


def test_onset_time_interpolates_the_exponential_growth():
    """``onset_time``: log Delta r linear between the two steps around the level (exact for an exponential), not the
    first step past it."""
    from axonbeading.workflows.poro import onset_time

    t = np.array([0.0, 0.5, 1.0, 2.0, 3.0])
    assert onset_time(t, 1e-3 * np.exp(2.0 * t), 1e-3 * math.exp(2.0 * 1.7)) == pytest.approx(1.7, rel=1e-12)
    assert onset_time(t, np.full(5, 1e-4), 1e-2) is None


def test_a_fast_mode_bounds_the_first_step(tmp_path):
    """Near the undrained threshold the leading rate exceeds 100 (215 at mu = 340 at rho = 0.8, h = 0.2): the march's
    largest step, a tenth of 1/s, is below the usual first step 1e-3, which then starts at it."""
    from axonbeading.workflows.poro import run_poro

    s = run_poro(Axon(0.8, 0.5, poisson=0.3, mu=340.0), tmp_path, k=K, t_end=2e-3, h=0.4, frames=0)
    assert s["error"] is None and s["growth_rate"] > 100.0 and s["t_final"] == pytest.approx(2e-3)
    t = np.loadtxt(tmp_path / "trajectory.csv", delimiter=",", skiprows=1, usecols=0)
    assert np.max(np.diff(t)) <= 0.1 / s["growth_rate"] * (1 + 1e-9)


# -- a network depolymerising in time (damage.Depolymerisation) ------------------------------------------------------------

def test_the_depolymerisation_law_and_its_crossing_times():
    """m(t) of both laws, ``time_to`` its inverse through mu/m(t), and the one-line errors of bad laws."""
    from axonbeading.damage import Depolymerisation
    from axonbeading.parameters import ParameterError

    exp, ramp = Depolymerisation(0.5, 0.2), Depolymerisation(0.25, 0.4, "ramp")
    assert ramp.time_to(10.0, 25.0) == pytest.approx(2.4) and exp.time_to(10.0, 50.0) is None  # the ramp reaches its floor
    assert exp.settled_time() == pytest.approx(math.log(100) / 0.5) and ramp.settled_time() == pytest.approx(2.4)
    assert exp.modulus(0.0) == 1.0 and exp.modulus(2.0) == pytest.approx(0.2 + 0.8 * math.exp(-1.0), rel=1e-15)
    assert ramp.modulus(2.0) == pytest.approx(0.5) and ramp.modulus(10.0) == 0.4
    for law in (exp, ramp):
        t = law.time_to(100.0, 180.0)
        assert 100.0 / law.modulus(t) == pytest.approx(180.0, rel=1e-12)
        assert law.time_to(100.0, 90.0) == 0.0 and law.time_to(100.0, 1000.0) is None  # below the start; beyond the floor
    assert Depolymerisation().time_to(100.0, 200.0) is None and Depolymerisation().modulus(5.0) == 1.0
    for args, word in (((-1.0,), "depolymerisation_rate must be >= 0"), ((1.0, 1.0), "modulus_floor must be in [0, 1)"),
                       ((1.0, 0.0, "ramp"), "modulus_floor must be > 0 with the ramp law"), ((1.0, 0.0, "step"), "law must be")):
        with pytest.raises(ParameterError, match=re.escape(word)):
            Depolymerisation(*args)


def test_a_softer_network_is_a_stiffer_cortex_in_a_slower_time():
    """The exact scaling of a network of modulus m mu_i: stresses and pressure in units of m mu_i, time in tau/m, so
    the growth rates are s(m; mu) = m s(1; mu/m) (the base pressure is the cortex's and does not change with m)."""
    from axonbeading import Axon, Mode
    from axonbeading.damage import Depolymerisation
    from axonbeading.fem.forms import Discretisation
    from axonbeading.fem.geometry import Domain
    from axonbeading.fem.poro import PoroProblem

    law = Depolymerisation(1.0, 0.5, "ramp")  # m = 0.5 from t = 0.5 on
    soft = PoroProblem.cell(Axon(0.8, 0.5, poisson=0.3, mu=60.0), Domain.cell(Mode(K)), Discretisation(h=0.4, imperfection=0.0),
                            depolymerisation=law)
    soft.time = 1.0
    stiff = PoroProblem.cell(Axon(0.8, 0.5, poisson=0.3, mu=120.0), Domain.cell(Mode(K)), Discretisation(h=0.4, imperfection=0.0))
    a, b = soft.growth_rates(3, 0.3), stiff.growth_rates(3, 0.6)
    assert a[0].real > 0 and np.allclose(a[:3], 0.5 * b[:3], rtol=1e-9, atol=0)
    soft.time = 0.0
    soft.residual(0.75)  # backward Euler: the step's modulus is the one at its end
    assert soft.constants["modulus"].value == pytest.approx(0.5)


def _depolymerised(rates, targets, mu0, imperfection=1e-3):
    """Delta r of the cell (h = 0.4) when ``mu/m(t)`` of exponential laws from ``mu0`` reaches each target (landed on)."""
    from axonbeading import Axon, Mode
    from axonbeading.damage import Depolymerisation
    from axonbeading.fem.forms import Discretisation
    from axonbeading.fem.geometry import Domain
    from axonbeading.fem.poro import PoroProblem

    out = []
    for r in rates:
        law = Depolymerisation(r)
        times = [law.time_to(mu0, x) for x in targets]
        p = PoroProblem.cell(Axon(0.8, 0.5, poisson=0.3, mu=mu0), Domain.cell(Mode(K)),
                             Discretisation(h=0.4, imperfection=imperfection), depolymerisation=law)
        tr = march(p, TimeSettings(t_end=times[-1], dt=1e-3 / r, grow=1.5, dt_max=0.05 / r, land_on=tuple(times)))
        assert tr.rejected == 0
        out.append(np.array([tr["delta_r"][tr.times.index(t)] for t in times]))
    return out


def _equilibrium(mu, dt, imperfection=1e-3):
    """Delta r of the cell (h = 0.4) after one step ``dt`` from its undrained reference: 1e6 drains it, 1e-8 does not."""
    from axonbeading import Axon, Mode
    from axonbeading.fem.forms import Discretisation
    from axonbeading.fem.geometry import Domain
    from axonbeading.fem.poro import PoroProblem

    p = PoroProblem.cell(Axon(0.8, 0.5, poisson=0.3, mu=mu), Domain.cell(Mode(K)), Discretisation(h=0.4, imperfection=imperfection))
    return march(p, TimeSettings(t_end=dt, dt=dt))["delta_r"][-1]


def test_a_slow_depolymerisation_follows_the_drained_equilibrium_and_a_fast_one_the_undrained():
    """The two limits of a falling network modulus, each against equilibria at a fixed modulus (m = 1 at mu/m: the
    scaling above): slowly (r = 1e-3, 1e-4 per tau) the cell tracks its drained equilibrium at mu/m(t), lagging by
    O(r) (errors 3.1e-2, 3.3e-3 at 0.8 mu_d, measured); fast (r = 1e3, 1e4) its undrained one, off by O(1/r)
    (4.9e-3, 4.9e-4 at 0.5 mu_u).  Richardson in r (or 1/r) removes most of the lag: 2.1e-4 and 1e-7 measured (the
    slow marches' steps, 0.05/r, leave backward Euler's own lag, |s| dt/(1 + |s| dt) of the exact one)."""
    from axonbeading.workflows.poro import poro_thresholds

    _, undrained, drained = poro_thresholds(Axon(0.8, 0.5, poisson=0.3), K)
    mu0 = 0.5 * drained
    for rates, targets, dt in (((1e-3, 1e-4), (0.8 * drained,), 1e6), ((1e3, 1e4), (0.5 * undrained,), 1e-8)):
        coarse, fine = _depolymerised(rates, targets, mu0)
        exact = np.array([_equilibrium(x, dt) for x in targets])
        ratio = (coarse / exact - 1) / (fine / exact - 1)
        assert np.all(np.abs(fine / exact - 1) < 5e-3) and np.all((8 < ratio) & (ratio < 12)), (coarse, fine, exact)
        assert np.all(np.abs((fine + (fine - coarse) / 9) / exact - 1) < 5e-4)


def test_poro_command_with_a_depolymerisation_and_the_sweep_task(tmp_path, capsys):
    """`poro --rate 10` (10 per tau, from the default mu = 0.8 mu_d): the times at which mu/m(t) crosses the two
    thresholds, the modulus column following the law, mu_final; the sweep's poro task runs the same march.  (When the
    cells bead, slowly and fast: the reproduction's poro step, tests/test_reproduce.py.)"""
    import json

    from axonbeading.cli import main
    from axonbeading.workflows.sweep import TASKS, SweepSpec, run_task

    args = ["--rho", "0.8", "--lambda-a", "0.5", "--h", "0.4", "--t-end", "0.02", "--frames", "0"]
    assert main(["poro", *args, "--rate", "10", "--out", str(tmp_path / "fast"), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["mu"] == pytest.approx(0.8 * s["drained_threshold"], rel=1e-12) and s["error"] is None
    assert s["drained_time"] == pytest.approx(math.log(1.25) / 10, rel=1e-12)
    assert s["undrained_time"] == pytest.approx(math.log(s["undrained_threshold"] / s["mu"]) / 10, rel=1e-12)
    assert s["mu_final"] == pytest.approx(s["mu"] * math.exp(0.2), rel=1e-12) and s["t_final"] == pytest.approx(0.02)
    t, m = np.loadtxt(tmp_path / "fast" / "trajectory.csv", delimiter=",", skiprows=1, usecols=(0, 2)).T
    assert np.allclose(m, np.exp(-10 * t), rtol=1e-12, atol=0) and t.size > 5
    grid = {"rho": [0.8], "lambda_a": [0.5], "h": [0.4], "t_end": [0.02], "depolymerisation_rate": [10.0], "frames": [0]}
    params = {**{name: default for name, default in TASKS["poro"].parameters.items()}, **{n: v[0] for n, v in grid.items()}}
    record = run_task({"task": "poro", "grid": SweepSpec("poro", grid).grid, "delta_r_at": []}, params, str(tmp_path / "task"))
    assert record["status"] == "ok" and record["numbers"]["steps"] == s["steps"]  # the same march as the command's
    assert record["numbers"]["delta_r_final"] == s["delta_r_final"] and record["numbers"]["mu_final"] == s["mu_final"]


def test_poro_sweep_figures_and_bad_input(tmp_path, capsys):
    """The sweep's onset figure over the rate (from rows, no run) and one-line errors of a bad law."""
    from axonbeading.cli import main
    from axonbeading.plotting.sweep import write_phase_diagrams
    from axonbeading.workflows.sweep import SweepSpec

    spec = SweepSpec("poro", {"rho": [0.8], "lambda_a": [0.5], "depolymerisation_rate": [0.1, 10.0]})
    rows = [{"depolymerisation_rate": r, "status": "ok", "onset_time": t, "drained_time": 2.23 / r / 10, "undrained_time": 2.83 / r,
             "delta_r_final": 0.5} for r, t in ((0.1, 10.36), (10.0, 0.2815))]
    names = sorted(p.name for p in write_phase_diagrams(tmp_path, spec, rows))
    assert names == sorted(f"{stem}.{ext}" for stem in ("onset_time", "delta_r_final", "onset_times") for ext in ("png", "pdf"))
    for command, args, word in (("poro", ["--rate", "1", "--law", "ramp"], "modulus_floor must be > 0 with the ramp law"),
                                ("poro", ["--rate", "-1"], "depolymerisation_rate must be >= 0"),
                                ("poro", ["--rate", "1", "--t-end", "20"], "t_end must be at most 13.8155"),
                                ("sweep", ["--task", "poro", "--rate", "1", "--law", "ramp", "--workers", "1"],
                                 "modulus_floor must be > 0 with the ramp law")):
        assert main([command, "--rho", "0.8", "--lambda-a", "0.5", *args, "--out", str(tmp_path / "never")]) == 2
        err = capsys.readouterr().err.strip()
        assert word in err and len(err.splitlines()) == 1, err


def test_an_interrupted_march_resumes_step_for_step(tmp_path):
    """A march stopped after 30 steps (its checkpoint at 20) and resumed writes the trajectory of the march that ran
    through, digit for digit (the growth rates' Arnoldi starts from a fixed vector: without it two runs differed at
    round-off): a depolymerising cell (r tau = 10, the watch on Delta r, the march ending at Delta r = 0.1); a resume
    with other parameters is refused."""
    from axonbeading.damage import Depolymerisation
    from axonbeading.workflows.poro import run_poro

    axon = Axon(0.8, 0.5, poisson=0.3)
    kw = {"k": K, "h": 0.5, "frames": 0, "depolymerisation": Depolymerisation(10.0), "stop_delta_r": 0.1}
    full = run_poro(axon, tmp_path / "full", **kw)

    def stop(t, obs, seen=[]):
        seen.append(t)
        if len(seen) == 30:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_poro(axon, tmp_path / "cut", **kw, progress=stop)
    assert (tmp_path / "cut" / "checkpoint_rank0.npz").exists() and not (tmp_path / "cut" / "trajectory.csv").exists()
    again = run_poro(axon, tmp_path / "cut", **kw, resume=True)
    assert full["steps"] > 40 and again["steps"] == full["steps"] and again["onset_time"] == full["onset_time"]
    assert full["delta_r_final"] >= 0.1 and full["t_final"] < 0.29  # stopped past the onset, before the undrained crossing
    assert (tmp_path / "cut" / "trajectory.csv").read_text() == (tmp_path / "full" / "trajectory.csv").read_text()
    with pytest.raises(ValueError, match="mu"):
        run_poro(axon.replace(mu=20.0), tmp_path / "cut", **kw, resume=True)
    with pytest.raises(ValueError, match="watch_change"):
        run_poro(axon, tmp_path / "cut", **kw, resume=True, watch_change=0.05)


# -- a tethered poroelastic axon ---------------------------------------------------------------------------------------------

def test_the_tethered_axon_destabilises_at_its_drained_threshold():
    """Sliding ends admit the waves cos(n pi Z/L): on one wavelength of the paper's pattern (L = 2 pi/0.6915) the drained
    threshold is that of n = 1, mu(pi/L) = 16.659 (k_cr's own, n = 2, is 26.566: drained, the longer wave goes first);
    the FEM growth rate's zero lies within 1e-4 of it (1.1e-5 measured at h = 0.4)."""
    from axonbeading.fem.forms import Discretisation
    from axonbeading.fem.poro import PoroProblem
    from axonbeading.workflows.poro import tethered_poro_thresholds

    length = 2 * math.pi / K
    k, undrained, drained = tethered_poro_thresholds(Axon(0.8, 0.5, poisson=0.3), length)
    assert k == pytest.approx(math.pi / length) and drained == pytest.approx(16.659405, rel=1e-6)
    assert undrained == pytest.approx(361.4875, rel=1e-4)  # the undrained one is n = 2, k_cr's
    rates = [PoroProblem.tethered(Axon(0.8, 0.5, poisson=0.3, mu=f * drained), length, Discretisation(h=0.4, imperfection=0.0))
             .growth_rates(4, 0.3)[0].real for f in (0.99, 1.01)]
    assert rates[0] < 0 < rates[1] and abs((0.99 - 0.02 * rates[0] / (rates[1] - rates[0])) - 1) < 1e-4


def test_a_localised_depolymerisation_beads_the_damaged_end_only(tmp_path, capsys):
    """`poro --length 2 wavelengths --rate 0.1 --profile front`: the network softens on the far half only; the beads that
    form there leave the healthy half straight (its |r - 1| under a tenth of the damaged half's)."""
    import json

    from axonbeading.cli import main

    length = 2 * 2 * math.pi / K
    assert main(["poro", "--rho", "0.8", "--lambda-a", "0.5", "--h", "0.5", "--length", f"{length}", "--rate", "0.1",
                 "--profile", "front", "--front", f"{length / 2}", "--width", "2", "--frames", "0",
                 "--out", str(tmp_path / "front"), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["error"] is None and s["onset_time"] is not None and s["delta_r_final"] > 0.2 and s["length"] == pytest.approx(length)
    with np.load(tmp_path / "front" / "profiles.npz") as d:
        z, r = d["outer"][-1][:, 0], d["outer"][-1][:, 1]
    healthy, damaged = np.abs(r[z < length / 4] - 1).max(), np.abs(r[z > 3 * length / 4] - 1).max()
    assert damaged > 0.1 and healthy < 0.1 * damaged, (healthy, damaged)
    assert main(["poro", "--rho", "0.8", "--lambda-a", "0.5", "--profile", "front", "--out", str(tmp_path / "never")]) == 2
    assert "give --length and --rate" in capsys.readouterr().err


def test_poro_under_mpi_and_its_resume(tmp_path):
    """``mpirun -n 2 poro`` (with an osmotic bath: the interface's facets across the partition; the growth rates by
    SLEPc) gives the one-process trajectory, and a resume on two processes from its per-process checkpoints the same."""
    import csv
    import json
    import subprocess
    import sys
    from pathlib import Path

    if not Path(sys.executable).with_name("mpirun").exists():
        pytest.skip("no mpirun beside the interpreter")
    exe = str(Path(sys.executable).with_name("axonbeading"))
    args = ["poro", "--rho", "0.8", "--lambda-a", "0.5", "--mu", "20", "--k", "0.6915", "--osmotic", "0.5", "--h", "0.4",
            "--t-end", "2", "--frames", "0", "--json"]
    mpirun = [str(Path(sys.executable).with_name("mpirun")), "-n", "2"]
    runs = {}
    for name, cmd in (("one", [exe]), ("two", mpirun + [exe]), ("resumed", mpirun + [exe])):
        extra = ["--resume"] if name == "resumed" else []
        folder = tmp_path / ("two" if name == "resumed" else name)
        p = subprocess.run(cmd + args + ["--out", str(folder)] + extra, capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr
        assert len(p.stdout.strip().splitlines()) == 1  # rank 0 prints
        with open(folder / "trajectory.csv") as f:
            runs[name] = (json.loads(p.stdout), list(csv.DictReader(f)))
    assert (tmp_path / "two" / "checkpoint_rank1.npz").exists()
    other = subprocess.run(mpirun + [exe] + args + ["--out", str(tmp_path / "one"), "--resume"], capture_output=True, text=True,
                           timeout=300)  # a one-process run resumed on two: refused, naming the processes
    assert other.returncode == 2 and "processes (1 in the folder, 2 now)" in other.stderr
    (one, rows1) = runs["one"]
    for name in ("two", "resumed"):
        summary, rows = runs[name]
        assert len(rows) == len(rows1) and summary["swollen_growth_rate"] == pytest.approx(one["swollen_growth_rate"], rel=1e-10)
        assert max(abs(float(a["delta_r"]) - float(b["delta_r"])) for a, b in zip(rows, rows1)) < 1e-12
        assert summary["onset_time"] == pytest.approx(one["onset_time"], rel=1e-10)
