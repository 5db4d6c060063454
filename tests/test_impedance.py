"""The Riccati integrator against scipy's stiff solver, and the mu-scaling of the impedance."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from axonbeading.impedance import cortex_impedance, riccati_rhs
from axonbeading.stroh import cortex_moduli, stroh_blocks


def radau_impedance(k, m, rho, la, mu=1.0):
    """Reference: eq. (A8) with the mu-dependent blocks, integrated by Radau (rtol 1e-13)."""
    n = 2 if m == 0 else 3

    def f(s, y):
        Z = y.reshape(n, n)
        R = math.exp(s)
        N1, N2, N3 = stroh_blocks(R, k, m, *cortex_moduli(R, la, mu))
        return (N3 - N1.T @ Z - Z @ N1 - Z @ N2 @ Z).ravel()

    sol = solve_ivp(f, (0.0, math.log(rho)), np.zeros(n * n), method="Radau", rtol=1e-13, atol=1e-13 * mu)
    return sol.y[:, -1].reshape(n, n)


@pytest.mark.parametrize("rho, la, m, k", [(0.8, 0.5, 0, 0.7), (0.9, 0.2, 0, 2.0), (0.3, 0.7, 0, 0.2), (0.8, 0.5, 1, 0.7), (0.6, 0.4, 2, 1.5)])
def test_gbs_matches_radau_and_mu_scaling(rho, la, m, k):
    Zhat = cortex_impedance(np.array([k]), m, rho, la)[0]
    ref = radau_impedance(k, m, rho, la)
    np.testing.assert_allclose(Zhat, ref, rtol=0, atol=1e-10 * np.abs(ref).max())
    np.testing.assert_allclose(Zhat, Zhat.T, rtol=1e-12)
    # Z(mu) = mu Zhat: integrating the mu-dependent equation gives the same
    ref37 = radau_impedance(k, m, rho, la, mu=37.0)
    np.testing.assert_allclose(37.0 * Zhat, ref37, rtol=0, atol=1e-10 * np.abs(ref37).max())


def test_axisymmetric_fast_path_equals_general_rhs():
    """The written-out m = 0 right-hand side equals N3 - N1^T Z - Z N1 - Z N2 Z from the Stroh blocks."""
    from axonbeading.impedance import _axisymmetric_rhs

    k = np.array([0.4, 1.1])
    rho = np.array([0.9, 0.6])
    t = np.array([0.0, 0.37, 1.0])
    fast = _axisymmetric_rhs(t, k, rho, 0.5)
    Y = np.array([[1.0, -2.0], [0.3, 0.7], [2.0, 5.0]])  # (z1, z2, z3) per k
    Z = np.stack([np.stack([Y[0], Y[1]], -1), np.stack([Y[1], Y[2]], -1)], -2)
    L = np.log(rho)
    for j, tj in enumerate(t):
        general = riccati_rhs(tj * L, Z, k, 0.5, 0) * L[:, None, None]
        got = fast(j, Y)
        np.testing.assert_allclose(got, [general[:, 0, 0], general[:, 0, 1], general[:, 1, 1]], rtol=1e-13)
        np.testing.assert_allclose(general[:, 0, 1], general[:, 1, 0], rtol=1e-13)


def test_batch_equals_single():
    k = np.array([0.3, 0.7, 1.4])
    rho = np.array([0.7, 0.8, 0.9])
    batch = cortex_impedance(k, 0, rho, 0.4)
    for j in range(3):
        single = cortex_impedance(k[j : j + 1], 0, rho[j], 0.4, steps=None)[0]
        np.testing.assert_allclose(batch[j], single, rtol=1e-9)
