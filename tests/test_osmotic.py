"""The straight axon in an osmotic bath (issue 23; docs/derivations.md, "An osmotic bath"): its swollen equilibrium by
the traction balance against the minimum of the grand potential, the small step's history in time (Laplace, Talbot)
against the FEM, the long-wave Hessian against the closed axon's, and the step that beads it by collocation against the
FEM's growth rate and the long-wave limit."""

import json
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import minimize_scalar

from axonbeading import Axon, Mode
from axonbeading.basestate import BaseState
from axonbeading.cli import main
from axonbeading.constitutive import lame_lambda, network_energy, strain_energy
from axonbeading.linear import marginal_mu
from axonbeading.linear.consolidation import osmotic_swelling, osmotic_swelling_time
from axonbeading.linear.general import long_wave_hessian
from axonbeading.linear.swollen import swollen_neutral_values
from axonbeading.swelling import (long_wave_step, osmotic_maximum, osmotic_step, slice_hessian, swelling_stiffness,
                                  swollen_radii, swollen_stretch)

#: parameters that appear nowhere else
AXON = Axon(rho=0.74, lambda_a=0.47, poisson=0.27)


def grand_potential(axon, a, dpi):
    """The second route: ``G(a)`` per radian and unit length of the swollen straight axon at the bath's pressure, from
    ``constitutive``'s energies (the network's and the active cortex's) by quadrature."""
    base = BaseState.of(axon)
    rho, p_b = axon.rho, float(base.pore_pressure()) + dpi
    core = rho**2 / 2 * (network_energy(np.diag([a, a, 1.0]), a * a, lame_lambda(axon.poisson), np.log) - p_b * (a * a - 1))
    s = (a * a - 1) * rho**2

    def w(R):
        r = math.sqrt(R * R + s)
        return strain_energy(np.diag([R / r, r / R, 1.0]), base.metric, base.mu) * R

    return core + quad(w, rho, 1.0, epsabs=1e-15, epsrel=1e-13)[0]


@pytest.mark.parametrize("dpi", [0.41, -0.3, 1.3])
def test_swollen_state_balance_against_the_minimum_of_the_grand_potential(dpi):
    axon = AXON.replace(mu=13.7)
    a = swollen_stretch(axon, dpi)
    best = minimize_scalar(lambda x: grand_potential(axon, x, dpi), bracket=(0.8 * a, a, 1.2 * a), tol=1e-12)
    assert abs(best.x / a - 1) < 1e-7


def test_small_step_and_the_largest_one():
    axon = AXON.replace(mu=13.7)
    assert (swollen_stretch(axon, 1e-7) - 1) / 1e-7 == pytest.approx(1 / swelling_stiffness(axon), rel=1e-5)
    a_max, dpi_max = osmotic_maximum(axon)
    assert a_max > 1.5 and osmotic_step(axon, 0.99 * a_max) < dpi_max and osmotic_step(axon, 1.01 * a_max) < dpi_max
    # the cortex's and the network's stresses saturate: dpi(a) falls back to 1 + mu B_RR log(1/rho)
    B_RR = BaseState.of(axon).metric[0]
    assert osmotic_step(axon, 1e4) == pytest.approx(1 + 13.7 * B_RR * math.log(1 / axon.rho), rel=1e-6)
    with pytest.raises(ValueError, match="osmotic must be at most"):
        swollen_stretch(axon, 1.01 * dpi_max)
    # at the fold H_aa = 0: the long-wave step (det H = 0) comes before it, where H_aa > 0
    H = slice_hessian(axon, dpi_max, a=a_max)
    assert abs(H[0, 0]) < 1e-5 * abs(H).max()


def test_slice_hessian_at_no_step_is_the_closed_axons_long_wave_hessian():
    for axon in (AXON.replace(mu=13.7), Axon(rho=0.63, lambda_a=0.77, poisson=0.17, mu=7.3, gamma=0.9)):
        H = slice_hessian(axon, 0.0)
        assert np.abs(H - long_wave_hessian(axon, axon.mu, axon.gamma)).max() < 1e-8 * np.abs(H).max()


def test_swelling_history_transform():
    """``u(rho, t)`` by Talbot against de Hoog's inversion; its limits; the slowest time against the decay of the tail."""
    mp = pytest.importorskip("mpmath")
    axon = AXON.replace(mu=9.3)
    Lam, ks, rho = lame_lambda(axon.poisson), swelling_stiffness(axon), axon.rho
    u = osmotic_swelling([1e-4, 0.3, 50.0], rho, Lam, ks, 1.3, 0.7, 1e-3)
    assert abs(u[0]) < 1e-3 * rho * 1e-3 / ks and u[2] == pytest.approx(rho * 1e-3 / ks, rel=1e-12)
    M, beta = Lam + 2, 2 * (Lam + 2) - ks

    def transform(s):
        q = mp.sqrt(s / (1.3 * M))
        x = q * rho
        r = mp.besseli(1, x) / x
        return 1e-3 * 0.7 * rho * r / (s * (0.7 * (M * mp.besseli(0, x) - beta * r) + 1.3 * M * q * mp.besseli(1, x)))

    with mp.workdps(30):
        assert u[1] == pytest.approx(float(mp.invertlaplace(transform, 0.3, method="dehoog")), rel=1e-10)
    # the tail decays at the slowest rate (the pole nearest 0); a slow membrane sets it alone
    tail = rho * 1e-3 / ks - osmotic_swelling([2.0, 2.5], rho, Lam, ks, 1.3, 0.7, 1e-3)
    rate = math.log(tail[0] / tail[1]) / 0.5
    assert rate * osmotic_swelling_time(rho, Lam, ks, 1.3, 0.7) == pytest.approx(1.0, abs=1e-6)
    assert osmotic_swelling_time(rho, Lam, ks, 1.3, 1e-6) * 1e-6 * ks / rho == pytest.approx(1.0, rel=1e-5)


def _cell(axon, k, h, **kw):
    from axonbeading.fem.forms import Discretisation
    from axonbeading.fem.geometry import Domain
    from axonbeading.fem.poro import PoroProblem

    disc = Discretisation(h=h, imperfection=0.0, quadrature_degree=8, cortex_cells=kw.pop("cortex_cells", 4))
    return PoroProblem.cell(axon, Domain.cell(Mode(k)), disc, kw.pop("kappa", 1.0), bath=kw.pop("bath", 0.0), **kw)


def test_fem_swelling_in_time_and_its_equilibrium():
    """A small step: the FEM's interface (Richardson in the step) against the transform; a large one: the drained
    equilibrium against the exact swollen state, and the water taken up."""
    pytest.importorskip("mpmath")
    from axonbeading.continuation.timestep import TimeSettings, march
    from axonbeading.workflows.poro import swell

    axon, times = AXON.replace(mu=9.3), (0.05, 0.2, 0.6)
    exact = osmotic_swelling(times, axon.rho, lame_lambda(axon.poisson), swelling_stiffness(axon), 1.3, 0.7, 1e-5)
    runs = []
    for dt in (0.01, 0.005):
        problem, u = _cell(axon, 0.83, 0.3, kappa=1.3, bath=1e-5, membrane=0.7), []

        def record(t, prob, _):
            if any(abs(t - x) < 1e-9 for x in times):
                u.append(float(np.mean(prob.curve("interface")[:, 1])) - axon.rho)

        march(problem, TimeSettings(t_end=times[-1], dt=dt, grow=1.0, dt_max=dt, land_on=times), callback=record)
        runs.append(np.array(u))
    assert np.abs(runs[1] / exact - 1).max() < 1e-2  # backward Euler: first order in the step
    assert np.abs((2 * runs[1] - runs[0]) / exact - 1).max() < 1.5e-3  # Richardson: the space error's level
    problem = _cell(axon, 0.83, 0.3, membrane=0.7)
    swell(problem, 0.9)
    radii = swollen_radii(axon, 0.9)
    a = float(np.mean(problem.curve("interface")[:, 1])) / axon.rho
    assert abs((a - radii["a"]) / (radii["a"] - 1)) < 1e-5
    assert problem.observables()["water"] / problem.period == pytest.approx(radii["water"], rel=1e-5)


def test_swell_with_a_slow_membrane():
    """The drained equilibrium does not depend on the membrane's conductance: ``swell`` reaches it at a realistic one."""
    from axonbeading.workflows.poro import swell

    axon = AXON.replace(mu=9.3)
    problem = _cell(axon, 0.83, 0.4, membrane=5e-6)
    swell(problem, 0.5)
    a = float(np.mean(problem.curve("interface")[:, 1])) / axon.rho
    assert abs((a - swollen_stretch(axon, 0.5)) / (swollen_stretch(axon, 0.5) - 1)) < 1e-5


def test_osmotic_threshold_collocation_against_the_fem():
    """The step that beads the cell below its drained threshold: the collocation's zero of its determinant against the
    zero of the FEM's leading growth rate of the swollen straight cell (h = 0.3, 8 cells across the cortex:
    4.5e-5; 3.2e-5 with 12, and on 4 cells 2.9e-3, 2.0e-4 at h = 0.3, 0.1); at no step, the drained threshold."""
    from axonbeading.workflows.poro import swell

    k = 0.74
    mu_d = marginal_mu(AXON, Mode(k))
    assert swollen_neutral_values(AXON, Mode(k), "mu", (10.0, 30.0), 11, dpi=0.0)[0] == pytest.approx(mu_d, rel=1e-8)
    axon = AXON.replace(mu=0.8 * mu_d)
    (dpi_c,) = swollen_neutral_values(axon, Mode(k), "dpi", (0.0, 1.0), 21)
    assert dpi_c == pytest.approx(0.14471563, rel=1e-6)  # converged: the same with 28/48 and 36/64 points
    rates = []
    for f in (0.998, 1.002):
        problem = _cell(axon, k, 0.3, cortex_cells=8)
        swell(problem, f * dpi_c)
        rates.append(problem.leading_growth_rate())
    assert rates[0] < 0 < rates[1]
    assert abs(0.998 + 0.004 * rates[0] / (rates[0] - rates[1]) - 1) < 1.5e-4


def test_collocation_tends_to_the_long_wave_step():
    """A passive axon (no contraction) beads by swelling alone; its neutral steps tend to the slice Hessian's as k^2."""
    axon = Axon(rho=0.8, lambda_a=1.0, poisson=0.3, mu=10.0)
    lw = long_wave_step(axon)
    assert lw == pytest.approx(3.12665206, rel=1e-7)
    assert lw < osmotic_maximum(axon)[1]
    d = [swollen_neutral_values(axon, Mode(k), "dpi", (3.0, 3.3), 7)[0] - lw for k in (0.05, 0.1)]
    assert 0 < d[0] < 3e-4 and d[1] / d[0] == pytest.approx(4.0, rel=0.05)


def test_osmotic_command_line(capsys, tmp_path):
    code = main(["osmotic", "--rho", "0.8", "--lambda-a", "1", "--mu", "10", "--k", "1", "--osmotic", "1", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["neutral_steps"][0] == pytest.approx(3.21199069, rel=1e-7)
    assert out["swollen"]["a"] == pytest.approx(swollen_stretch(Axon(rho=0.8, lambda_a=1, poisson=0.3, mu=10.0), 1.0))
    assert main(["osmotic", "--rho", "0.8", "--lambda-a", "1", "--mu", "10", "--osmotic", "5"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "osmotic must be at most 3.44497" in err
    assert main(["poro", "--rho", "0.8", "--lambda-a", "0.5", "--membrane", "2", "--out", str(tmp_path / "never")]) == 2
    assert "give --osmotic" in capsys.readouterr().err
    assert main(["osmotic", "--rho", "0.8", "--lambda-a", "0.5", "--mu", "30", "--k", "0.6915", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["unstable_without_step"] is True  # above its drained critical mu (15.05)
    assert main(["poro", "--rho", "0.8", "--lambda-a", "0.5", "--mu", "20", "--osmotic", "-2000", "--out",
                 str(tmp_path / "never")]) == 2
    assert "osmotic must be in [-1000, 1000]" in capsys.readouterr().err


def test_poro_osmotic_run(capsys, tmp_path):
    """An active cell below its drained threshold beads after a hypo-osmotic step (beyond its neutral step)."""
    assert main(["poro", "--rho", "0.8", "--lambda-a", "0.5", "--mu", "20", "--osmotic", "0.5", "--k", "0.6915", "--h", "0.4",
                 "--frames", "0", "--out", str(tmp_path / "bath"), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["osmotic_neutral"] == pytest.approx(0.2048974, rel=1e-6) and s["swollen_growth_rate"] > 0
    assert s["swelling_fem_straight"] == pytest.approx(s["swelling_equilibrium"], rel=1e-5)
    assert s["onset_time"] is not None and s["delta_r_final"] >= 1.0 and s["error"] is None  # stopped at Delta r = 1
    assert s["water_final"] > 0
    # a resume must keep the bath: without --osmotic it is refused, naming it
    assert main(["poro", "--rho", "0.8", "--lambda-a", "0.5", "--mu", "20", "--k", "0.6915", "--h", "0.4", "--frames", "0",
                 "--out", str(tmp_path / "bath"), "--resume"]) == 2
    assert "osmotic (0.5 in the folder, None now)" in capsys.readouterr().err
