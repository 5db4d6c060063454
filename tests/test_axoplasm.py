"""Regular Bessel solutions of the axoplasm against the Stroh system of the core."""

import numpy as np
import pytest
from scipy.special import iv

from axonbeading import Axon
from axonbeading.basestate import BaseState
from axonbeading.linear.axoplasm import axoplasm_solutions
from axonbeading.linear.stroh import stroh_matrix


@pytest.mark.parametrize("m", [0, 1, 2, 3])
@pytest.mark.parametrize("k", [0.3, 1.7])
def test_solutions_satisfy_core_stroh_system(m, k):
    """eta = [Omega c, R (Sigma0 + p Sigma1) c] solves R eta' = N eta with c = d = 1, p = C1."""
    p = BaseState.of(Axon(0.8, 0.5, mu=200.0)).axoplasm_pressure()

    def eta(R):
        Om, S0, S1, _ = axoplasm_solutions(R, k, m)
        return np.exp(k * R) * np.concatenate([Om, R * (S0 + p * S1)], axis=-2)  # undo the ive scale

    for R in (0.2, 0.55, 0.79):
        h = 1e-5
        d_eta = (eta(R + h) - eta(R - h)) / (2 * h)
        N = stroh_matrix(R, k, m, (1.0, 1.0, 1.0, p))
        np.testing.assert_allclose(R * d_eta, N @ eta(R), rtol=1e-7, atol=1e-8 * np.abs(eta(R)).max())


def test_printed_axisymmetric_solutions():
    """For m = 0 the columns are eq. (14) of the paper, up to the common scale exp(-kR)."""
    R, k = 0.6, 0.9
    Om, S0, S1, P = axoplasm_solutions(R, k, 0)
    s = np.exp(-k * R)
    np.testing.assert_allclose(Om[:, 0], s * np.array([iv(1, k * R), -iv(0, k * R)]), rtol=1e-13)
    np.testing.assert_allclose(Om[:, 1], s * np.array([R * iv(0, k * R), -2 / k * iv(0, k * R) - R * iv(1, k * R)]), rtol=1e-13)
    np.testing.assert_allclose(P, s * np.array([0.0, 2 * iv(0, k * R)]), rtol=1e-13)


@pytest.mark.parametrize("m", [1, 2, 3])
def test_regular_at_axis(m):
    """U, V of solutions 1 and 2 vanish like R**(m-1) on the axis (bounded, smooth); W like R**m."""
    a, b = axoplasm_solutions(1e-4, 0.8, m)[0], axoplasm_solutions(1e-3, 0.8, m)[0]
    for row, power in ((0, m - 1), (1, m - 1), (2, m)):
        for col in (0, 1):
            if abs(b[row, col]) > 1e-30:
                assert abs(a[row, col] / b[row, col]) == pytest.approx(10.0 ** -power, rel=1e-3)
