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
