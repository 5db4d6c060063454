"""The Riccati integrator against scipy's stiff solver, and the mu-scaling of the impedance."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from axonbeading import Axon
from axonbeading.basestate import BaseState
from axonbeading.linear.impedance import RiccatiSettings, StiffnessError, cortex_impedance, default_steps, riccati_rhs
from axonbeading.linear.stroh import stroh_blocks


def state(rho, lt, lz, mu=1.0):
    return BaseState.of(Axon(rho, lambda_theta=lt, lambda_z=lz), mu=mu)


def radau_impedance(k, m, st):
    """Reference: eq. (A8) with the mu-dependent blocks, integrated by Radau (rtol 1e-13)."""
    n = 2 if m == 0 else 3

    def f(s, y):
        Z = y.reshape(n, n)
        R = math.exp(s)
        N1, N2, N3 = stroh_blocks(R, k, m, st.cortex_moduli(R))
        return (N3 - N1.T @ Z - Z @ N1 - Z @ N2 @ Z).ravel()

    sol = solve_ivp(f, (0.0, math.log(st.rho)), np.zeros(n * n), method="Radau", rtol=1e-13, atol=1e-13 * st.mu)
    return sol.y[:, -1].reshape(n, n)


@pytest.mark.parametrize("rho, lt, lz, m, k", [(0.8, 0.5, 0.5, 0, 0.7), (0.9, 0.2, 0.2, 0, 2.0), (0.3, 0.7, 0.7, 0, 0.2),
                                               (0.8, 0.5, 0.5, 1, 0.7), (0.6, 0.4, 0.4, 2, 1.5), (0.8, 0.35, 0.7, 0, 0.9),
                                               (0.7, 0.8, 0.45, 1, 0.6)])
def test_gbs_matches_radau_and_mu_scaling(rho, lt, lz, m, k):
    Zhat = cortex_impedance(state(rho, lt, lz), np.array([k]), m)[0]
    ref = radau_impedance(k, m, state(rho, lt, lz))
    np.testing.assert_allclose(Zhat, ref, rtol=0, atol=1e-10 * np.abs(ref).max())
    np.testing.assert_allclose(Zhat, Zhat.T, rtol=1e-12)
    # Z(mu) = mu Zhat: integrating the mu-dependent equation gives the same
    ref37 = radau_impedance(k, m, state(rho, lt, lz, 37.0))
    np.testing.assert_allclose(37.0 * Zhat, ref37, rtol=0, atol=1e-10 * np.abs(ref37).max())
    np.testing.assert_allclose(cortex_impedance(state(rho, lt, lz, 37.0), np.array([k]), m)[0], 37.0 * Zhat,
                               rtol=0, atol=1e-12 * np.abs(ref37).max())


@pytest.mark.parametrize("lt, lz", [(0.5, 0.5), (0.3, 0.8)])
def test_axisymmetric_fast_path_equals_general_rhs(lt, lz):
    """The written-out m = 0 right-hand side equals N3 - N1^T Z - Z N1 - Z N2 Z from the Stroh blocks."""
    from axonbeading.linear.impedance import _axisymmetric_rhs

    k = np.array([0.4, 1.1])
    st = BaseState(np.array([0.9, 0.6]), state(0.5, lt, lz).metric, 1.0)
    t = np.array([0.0, 0.37, 1.0])
    fast = _axisymmetric_rhs(st, t, k)
    Y = np.array([[1.0, -2.0], [0.3, 0.7], [2.0, 5.0]])  # (z1, z2, z3) per k
    Z = np.stack([np.stack([Y[0], Y[1]], -1), np.stack([Y[1], Y[2]], -1)], -2)
    L = np.log(st.rho)
    for j, tj in enumerate(t):
        general = riccati_rhs(st, k, 0, tj * L, Z) * L[:, None, None]
        got = fast(j, Y)
        np.testing.assert_allclose(got, [general[:, 0, 0], general[:, 0, 1], general[:, 1, 1]], rtol=1e-13)
        np.testing.assert_allclose(general[:, 0, 1], general[:, 1, 0], rtol=1e-13)


def test_batch_equals_single():
    k = np.array([0.3, 0.7, 1.4])
    st = BaseState(np.array([0.7, 0.8, 0.9]), state(0.5, 0.4, 0.4).metric, 1.0)
    batch = cortex_impedance(st, k, 0)
    for j in range(3):
        single = cortex_impedance(st.with_rho(st.rho[j]), k[j : j + 1], 0)[0]
        np.testing.assert_allclose(batch[j], single, rtol=1e-9)


def test_integrator_settings_are_an_argument_not_a_global():
    st, k = state(0.8, 0.5, 0.5), np.array([0.7])
    tight = RiccatiSettings(max_steps=2)
    with pytest.raises(StiffnessError, match="more than 2 steps"):
        default_steps(st, k, 0, tight)
    coarse = cortex_impedance(st, k, 0, RiccatiSettings(levels=3, step_scale=2.0))
    default = cortex_impedance(st, k, 0)
    assert 1e-12 < np.abs(coarse - default).max() / np.abs(default).max() < 1e-4  # a different integration...
    np.testing.assert_array_equal(cortex_impedance(st, k, 0), default)  # ...that left the default untouched
