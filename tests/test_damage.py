"""A damaged stretch of axon (issue 9, the model layer): damage profiles, and the straight axon with an axoplasm
modulus that varies along it, which must stay an exact discrete solution."""

import math

import numpy as np
import pytest

from axonbeading import Axon
from axonbeading.damage import DamageProfile
from axonbeading.model import ParameterError


def test_profiles_and_their_validation():
    front = DamageProfile(60.0, 100.0, 2000.0, "front", position=30.0, width=4.0)
    assert front.mu([0.0, 30.0, 60.0])[0] == pytest.approx(100.0, rel=1e-5)
    assert front.mu(30.0) == pytest.approx(100.0 / (1 - 0.5 * (1 - 100 / 2000)), rel=1e-14)
    assert front.mu(60.0) == pytest.approx(2000.0, rel=1e-5)
    lesion = DamageProfile(60.0, 100.0, 500.0, "lesion", position=20.0, width=3.0)
    assert lesion.mu(20.0) == pytest.approx(500.0, rel=1e-14) and lesion.mu(50.0) == pytest.approx(100.0, rel=1e-12)
    ramp = DamageProfile(60.0, 100.0, 500.0, "ramp", position=10.0, end=20.0)
    assert ramp.mu([5.0, 20.0, 30.0]).tolist() == pytest.approx([100.0, 500.0, 500.0], rel=1e-14)
    assert DamageProfile(10.0, 100.0, 300.0, "uniform").mu(3.0) == pytest.approx(300.0, rel=1e-14)
    custom = DamageProfile(10.0, 100.0, 300.0, shape=lambda z: (np.asarray(z) > 5).astype(float))
    assert custom.mu([1.0, 9.0]).tolist() == pytest.approx([100.0, 300.0])
    for kwargs, word in [(dict(kind="front", position=30.0, width=0.0), "width"), (dict(kind="front", position=70.0, width=2.0), "position"),
                         (dict(kind="lesion", position=-1.0, width=2.0), "position"), (dict(kind="ramp", position=20.0, end=10.0), "end"),
                         (dict(kind="spiral"), "profile"), (dict(kind="front", width=2.0), "position")]:
        with pytest.raises(ParameterError, match=word):
            DamageProfile(60.0, 100.0, 500.0, **kwargs)
    with pytest.raises(ParameterError, match="mu"):
        DamageProfile(60.0, 100.0, float("nan"))


def _tethered(axon, length, profile, h=0.25, **kw):
    from axonbeading.fem.forms import Discretisation
    from axonbeading.fem.geometry import Domain
    from axonbeading.fem.problem import AxonProblem

    return AxonProblem(axon, Domain.tethered(length), Discretisation(h=h, imperfection=0.0), axoplasm_modulus=profile, **kw)


def test_damaged_straight_axon_is_an_exact_discrete_solution():
    """A tanh front of damage along a tethered axon: with p = mu_i(Z) + mu_h A log(rho), the straight axon is exact
    (E_num/E_th = 1 to 1e-9; Delta r at the quadrature level, < 1e-7, as for the homogeneous tethered axon in test_fem)."""
    pytest.importorskip("dolfinx_solver")
    from axonbeading.continuation import NewtonSettings
    from axonbeading.continuation.newton import Correctors

    L = 20.0
    problem = _tethered(Axon(0.8, 0.5), L, DamageProfile(L, 100.0, 600.0, "front", position=10.0, width=2.0))
    Correctors(problem, problem.parameter, NewtonSettings()).natural(100.0)
    assert abs(problem.energy() / problem.reference_energy() - 1.0) < 1e-9 and problem.delta_r() < 1e-7


def test_uniform_damage_is_the_homogeneous_axon_rescaled():
    """Uniform damage (cortex mu_h, axoplasm mu_h/mu_d) is the homogeneous axon at mu = mu_d with every modulus
    scaled by s = mu_h/mu_d: the constrained Hessian's eigenvalues scale by s (an independent route: the scaling)."""
    pytest.importorskip("dolfinx_solver")
    L, mu_h, mu_d = 2 * 2 * math.pi / 0.6915435833, 100.0, 350.0
    damaged = _tethered(Axon(0.8, 0.5), L, DamageProfile(L, mu_h, mu_d, "uniform"))
    homogeneous = _tethered(Axon(0.8, 0.5), L, None)
    damaged.factorize(mu_h)
    homogeneous.factorize(mu_d)
    ev_d, ev_h = damaged.stability().eigenvalues, homogeneous.stability().eigenvalues
    np.testing.assert_allclose(np.sort(ev_d), (mu_h / mu_d) * np.sort(ev_h), rtol=1e-8)
    assert damaged.stability().n_unstable == homogeneous.stability().n_unstable


def test_deepening_a_uniform_damage_reaches_the_linear_onset(tmp_path):
    """Continuation in the damaged level mu_d (the `deepen` run) of a uniform damage on a tethered axon with sliding ends:
    the first bifurcation is the linear threshold of its admissible waves, min_n mu(n pi / L) (L = 2 critical wavelengths)."""
    pytest.importorskip("dolfinx_solver")
    from axonbeading.continuation import Settings, continuation
    from axonbeading.linear import critical_point, marginal_mu

    from axonbeading import Mode

    axon = Axon(0.8, 0.5, mu=100.0)
    cp = critical_point(axon.replace(mu=None))
    L = 2 * 2 * math.pi / cp.k_cr
    n = np.arange(1, 9)
    linear = float(np.nanmin(marginal_mu(axon.replace(mu=None), Mode(n * math.pi / L))))
    problem = _tethered(axon, L, DamageProfile(L, 100.0, 0.97 * linear, "uniform"), h=0.2, parameter="mu_damaged")
    assert problem.columns[0] == "mu_damaged" and problem.parameter.scale == "log"
    branch = continuation(problem, Settings(start=0.97 * linear, stop=1.03 * linear, ds=0.01, ds_max=0.01), tmp_path)
    assert len(branch.bifurcations) == 1 and abs(branch.bifurcations[0] / linear - 1) < 5e-3


def test_front_parameter_derivatives_are_the_derivatives_of_the_residual():
    """dF/dmu_d and dF/dZ_f (ufl.diff on the profile's constants) against central differences, on a displaced state."""
    pytest.importorskip("dolfinx_solver")
    L = 20.0
    profile = DamageProfile(L, 100.0, 600.0, "front", position=10.0, width=2.0)
    for name, value, h in (("mu_damaged", 600.0, 1e-2), ("front", 10.0, 1e-4)):
        problem = _tethered(Axon(0.8, 0.5, mu=100.0), L, profile, parameter=name)
        problem.set_state(1e-3 * np.random.default_rng(2).standard_normal(problem.get_state().size))
        exact = problem.parameter_derivative(value).getArray().copy()
        fd = (problem.residual(value + h).getArray() - problem.residual(value - h).getArray()) / (2 * h)
        assert np.abs(exact - fd).max() < 1e-6 * np.abs(exact).max()


def test_find_beads_on_synthetic_surfaces():
    from axonbeading.damage import find_beads

    z = np.linspace(0.0, 60.0, 3001)
    b = find_beads(z, 1.0 + 0.2 * np.cos(2 * np.pi * z / 10.0))  # beads at 0, 10, ..., 60 (the ends are symmetry planes)
    assert b.count == 7 and np.allclose(b.positions, np.arange(0, 61, 10), atol=0.03)
    assert np.allclose(b.spacings, 10.0, atol=0.05) and np.allclose(b.delta_r, 0.4, atol=1e-3)
    assert np.allclose(b.necks, np.arange(5, 60, 10), atol=0.03) and np.allclose(b.neck_radii, 0.8, atol=1e-6)
    # beads only where the damage is (a front at z = 30), below-threshold ripples ignored
    r = 1.0 + 0.1 * np.cos(2 * np.pi * z / 8.0) * (z > 30) + 1e-5 * np.cos(2 * np.pi * z / 3.0)
    b = find_beads(z, r)
    assert b.count >= 3 and np.all(b.positions > 30.0) and np.allclose(b.spacings, 8.0, atol=0.05)
    assert find_beads(z, np.ones_like(z) + 1e-6 * np.sin(z)).count == 0


def test_a_damage_front_beads_the_damaged_side(tmp_path):
    """Deepening a tanh front (Z_f = L/2, w = 2) on a tethered axon of 4 critical wavelengths (coarse, h = 0.25): the
    straight axon loses stability later than under a uniform damage (only half of it is damaged), and past onset the
    beads stand on the damaged side."""
    pytest.importorskip("dolfinx_solver")
    from axonbeading.continuation import NewtonSettings, Settings, continuation
    from axonbeading.continuation.newton import Correctors
    from axonbeading.damage import find_beads

    L = 36.0
    problem = _tethered(Axon(0.8, 0.5, mu=100.0), L, DamageProfile(L, 100.0, 150.0, "front", position=18.0, width=2.0),
                        parameter="mu_damaged")
    Correctors(problem, problem.parameter, NewtonSettings()).natural(150.0)
    branch = continuation(problem, Settings(start=150.0, stop=600.0, ds=0.1, ds_max=0.1, method="arclength",
                                            switch_amplitude=0.02), tmp_path)
    onset = branch.bifurcations[0]
    assert 361.4875317 < onset < 450.0  # the uniform damage's onset is min_n mu(n pi/L) = mu_cr = 361.4875317
    outer = problem.curve("outer")
    beads = find_beads(outer[:, 0], outer[:, 1])
    assert beads.count >= 2 and np.all(beads.positions > 18.0 - 2 * 2.0)
    assert beads.delta_r.max() == pytest.approx(beads.delta_r[-1]) and beads.positions[-1] == pytest.approx(L, abs=0.5)


def test_damage_command_json_and_beads_csv(tmp_path, capsys):
    """`axonbeading damage ... --json`: the keys scripts rely on, beads.csv beside branch.csv (coarse mesh)."""
    pytest.importorskip("dolfinx_solver")
    import csv
    import json

    from axonbeading.cli import main

    code = main(["damage", "--rho", "0.8", "--lambda-a", "0.5", "--profile", "front", "--mu-healthy", "100", "--mu-damaged", "450",
                 "--front", "18", "--width", "2", "--length", "36", "--h", "0.3", "--out", str(tmp_path), "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and {"onset", "onset_position", "linear_onset", "n_beads", "bead_positions", "bead_spacings", "branch_csv",
                          "beads_csv"} <= set(d)
    assert d["linear_onset"] < d["onset"] < 450 and d["n_beads"] == len(d["bead_positions"]) >= 2
    assert d["onset_position"] > 18.0
    for stem in ("kymograph", "spacing"):
        assert (tmp_path / f"{stem}.png").stat().st_size > 5000 and (tmp_path / f"{stem}.pdf").exists()
    rows = list(csv.DictReader(open(d["beads_csv"])))
    assert rows and list(rows[0]) == ["point", "mu_damaged", "bead", "z", "r", "delta_r", "spacing"]
    assert max(int(r["point"]) for r in rows) < len(list(csv.DictReader(open(d["branch_csv"]))))


@pytest.mark.parametrize("extra, word", [
    (["--profile", "front", "--mu-damaged", "500", "--front", "18", "--width", "0"], "width"),
    (["--profile", "front", "--mu-damaged", "500", "--front", "50", "--width", "2"], "position"),
    (["--profile", "front", "--mu-damaged", "50", "--front", "18", "--width", "2"], "mu_damaged > mu_healthy"),
    (["--profile", "lesion", "--mu-damaged", "500", "--centre", "18", "--width", "nan"], "width"),
    (["--profile", "uniform", "--mu-damaged", "500"], "--mu-max"),
    (["--profile", "front", "--mu-damaged", "500", "--front", "18", "--width", "2", "--continue", "advance", "--front-stop", "20"], "advance"),
])
def test_damage_command_bad_input(capsys, tmp_path, extra, word):
    from axonbeading.cli import main

    code = main(["damage", "--rho", "0.8", "--lambda-a", "0.5", "--mu-healthy", "100", "--length", "36", "--out", str(tmp_path), *extra])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and word in err[0], err


def test_damage_shorter_than_a_wavelength_is_refused(capsys, tmp_path):
    from axonbeading.cli import main

    code = main(["damage", "--rho", "0.8", "--lambda-a", "0.5", "--mu-healthy", "100", "--mu-max", "500", "--profile", "uniform",
                 "--length", "5", "--out", str(tmp_path)])
    assert code == 2 and "shorter than a critical wavelength" in capsys.readouterr().err


def test_damage_resume_keeps_the_branch_and_refuses_other_parameters(tmp_path, capsys):
    pytest.importorskip("dolfinx_solver")
    import json

    from axonbeading.cli import main

    argv = ["damage", "--rho", "0.8", "--lambda-a", "0.5", "--profile", "front", "--mu-healthy", "100", "--mu-damaged", "420",
            "--front", "18", "--width", "2", "--length", "36", "--h", "0.3", "--out", str(tmp_path), "--json"]
    assert main(argv) == 0
    first = json.loads(capsys.readouterr().out)
    assert main(argv + ["--resume"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["onset"] == first["onset"] and again["bead_positions"] == first["bead_positions"]
    assert main([*argv[:14], "3", *argv[15:], "--resume"]) == 2  # another --width
    assert "different from the run" in capsys.readouterr().err
