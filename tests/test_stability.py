"""Thresholds: Riccati method against Chebyshev collocation, limit cases, the paper's statements."""

import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import minimize_scalar

from axonbeading import collocation
from axonbeading.axoplasm import axoplasm_solutions
from axonbeading.impedance import cortex_impedance
from axonbeading.model import ParameterError
from axonbeading.stability import (
    printed_marginal_mu,
    _real_roots,
    critical_map,
    critical_point,
    determinant_coefficients,
    k_max,
    marginal_curve,
    marginal_mu,
    marginal_slope,
    mode_shape,
    neutral_mus,
    pencil,
)

# parameters that appear nowhere in the paper
OFF_PAPER = [(0.63, 0.37), (0.77, 0.29), (0.86, 0.55), (0.93, 0.41), (0.45, 0.45)]


@pytest.mark.parametrize("rho, la", OFF_PAPER)
def test_critical_point_agrees_with_collocation_to_8_digits(rho, la):
    """mu_cr from the Riccati method and from minimising the collocation mu(k) (no shared code)."""
    cp = critical_point(rho, la)
    res = minimize_scalar(
        lambda k: collocation.marginal_mu(k, 0, rho, la), bracket=(0.9 * cp.k_cr, cp.k_cr, 1.1 * cp.k_cr), tol=1e-9
    )
    assert abs(res.fun / cp.mu_cr - 1) < 1e-8
    assert abs(res.x / cp.k_cr - 1) < 1e-4  # k_cr is a flat minimum: only ~sqrt(eps) by value search
    # and the marginal value at the Riccati k_cr, which is insensitive to k at the minimum
    assert abs(collocation.marginal_mu(cp.k_cr, 0, rho, la) / cp.mu_cr - 1) < 1e-9


@pytest.mark.parametrize("rho, la, k", [(0.71, 0.23, 1.1), (0.5, 0.5, 0.25), (0.88, 0.6, 0.6), (0.2, 0.33, 0.5)])
def test_marginal_mu_agrees_with_collocation(rho, la, k):
    mu = marginal_mu([k], rho, la)[0]
    assert abs(collocation.marginal_mu(k, 0, rho, la, n_core=24, n_cortex=40) / mu - 1) < 1e-9


def test_negative_neutral_roots_agree_too():
    """Both methods find the same non-physical (mu < 0) root of the condition: the whole pencil is right."""
    rho, la, k = 0.8, 0.5, 0.3
    r = neutral_mus(np.array([k]), rho, la)[0]
    A0, A1 = collocation._pencil(k, 0, rho, la, 20, 32)
    ev = scipy.linalg.eigvals(A0.astype(float), -A1.astype(float))
    assert np.min(np.abs(ev - r[0])) < 1e-6 * abs(r[0])


@pytest.mark.parametrize("m", [1, 2, 3])
@pytest.mark.parametrize("rho, la", [(0.8, 0.5), (0.9, 0.3), (0.7, 0.6)])
def test_non_axisymmetric_modes_are_stable(m, rho, la):
    """No real neutral mu > 0 for m = 1, 2, 3 (Riccati), confirmed by collocation at a few k."""
    k = np.geomspace(0.02, 5.0, 120)
    roots = neutral_mus(k, rho, la, m)
    assert np.all(np.isfinite(roots).sum(axis=-1) >= 1)  # real roots exist, all negative: stable, not NaN
    assert not np.any(roots > 0)
    for kk in (0.1, 0.7, 2.0):
        assert collocation.neutral_mus(kk, m, rho, la).size == 0


def test_weak_contraction_is_stable():
    """lambda_a = 1 (no activity) is stable for every mu; so is lambda_a = 0.8 (no neutral mu > 0)."""
    for rho in (0.3, 0.8, 0.95):
        assert not np.any(neutral_mus(np.geomspace(0.02, 5, 30), rho, 0.8) > 0)
        assert np.all(np.isnan(marginal_mu(np.geomspace(0.01, 10, 50), rho, 1.0)))
        assert critical_point(rho, 1.0).k_cr is None


def test_paper_statements_for_figures_3_and_4():
    """k_cr in [0.5, 0.76], wavelength in [8.37, 12.56] Ro, mu_cr falling as lambda_a falls."""
    lams = [0.2, 0.3, 0.4, 0.5, 0.6]
    for rho in (0.8, 0.9):
        cps = [critical_point(rho, la) for la in lams]
        for cp in cps:
            assert 0.5 <= cp.k_cr <= 0.76
            assert 8.37 <= cp.wavelength <= 12.56
        mus = [cp.mu_cr for cp in cps]
        assert all(a < b for a, b in zip(mus, mus[1:]))
    # the thinner cortex (rho = 0.9) needs a larger stiffness ratio
    assert critical_point(0.9, 0.5).mu_cr > critical_point(0.8, 0.5).mu_cr


def test_printed_criterion_differs():
    """det(Sigma - Z Omega) (eq. A12 as printed) is not the interface condition: it moves mu_cr."""
    rho, la = 0.8, 0.5
    cp = critical_point(rho, la)
    k = np.array([cp.k_cr])
    Om, S0, S1, _ = axoplasm_solutions(rho, k, 0)
    q = (la**6 - 1) / la**2 * np.log(rho)
    Zhat = cortex_impedance(k, 0, rho, la)
    printed = _real_roots(determinant_coefficients(S0 + S1, q * S1 - Zhat @ Om))[0]
    printed = printed[printed > 1]
    assert printed.size == 0 or abs(printed[0] / cp.mu_cr - 1) > 0.05
    # the library's helper is the same misprinted criterion, built from the pencil
    assert printed_marginal_mu(k, rho, la)[0] == pytest.approx(printed[0], rel=1e-10)
    # its minimum over k: k ~ 1.01, mu ~ 117 instead of (0.6915, 361.49)
    kk = np.linspace(0.5, 1.6, 221)
    mp = printed_marginal_mu(kk, rho, la)
    assert kk[np.nanargmin(mp)] == pytest.approx(1.01, abs=0.02)
    assert np.nanmin(mp) == pytest.approx(117, rel=0.02)


def test_slope_by_complex_step_matches_finite_differences():
    k = np.array([0.4, 0.6, 0.9])
    mu, dmu = marginal_slope(k, 0.8, 0.5)
    h = 1e-5
    fd = (marginal_mu(k + h, 0.8, 0.5) - marginal_mu(k - h, 0.8, 0.5)) / (2 * h)
    np.testing.assert_allclose(dmu, fd, rtol=1e-6)
    cp = critical_point(0.8, 0.5)
    assert abs(marginal_slope([cp.k_cr], 0.8, 0.5)[1][0]) < 1e-6


def test_critical_point_is_minimum_of_curve():
    cp = critical_point(0.8, 0.5)
    curve = marginal_curve(0.8, 0.5, np.linspace(0.3, 1.2, 400))
    assert np.nanmin(curve.mu) >= cp.mu_cr * (1 - 1e-12)
    assert abs(curve.k[np.nanargmin(curve.mu)] - cp.k_cr) < 0.01
    kx = k_max(0.8, 0.5)
    assert cp.k_cr < kx < 1.2
    assert np.isfinite(marginal_mu([kx * (1 - 1e-6)], 0.8, 0.5)[0])
    assert np.isnan(marginal_mu([kx * (1 + 1e-6)], 0.8, 0.5)[0])


def test_map_matches_pointwise():
    cm = critical_map([0.75, 0.85], [0.3, 0.5])
    for i, rho in enumerate(cm.rho):
        for j, la in enumerate(cm.lambda_a):
            cp = critical_point(rho, la)
            assert cm.mu_cr[i, j] == pytest.approx(cp.mu_cr, rel=1e-10)
            assert cm.k_cr[i, j] == pytest.approx(cp.k_cr, rel=1e-8)
    rows = list(cm.rows())
    assert len(rows) == 4 and set(rows[0]) == {"rho", "lambda_a", "k_cr", "mu_cr", "wavelength"}


@pytest.mark.parametrize("rho, la", [(0.8, 0.5), (0.7, 0.15), (0.3, 0.2)])
def test_mode_shape_solves_the_stroh_system_and_the_interface(rho, la):
    """In the cortex eta = [U, W, R S_RR, R S_RZ] of the mode satisfies R eta' = N eta (finite
    differences of the returned fields); U, W are continuous at rho; U(0) = 0; finite everywhere."""
    from axonbeading.stroh import cortex_moduli, stroh_matrix

    ms = mode_shape(rho, la, n=2001)
    assert np.all(np.isfinite(ms.U)) and np.all(np.isfinite(ms.W)) and np.all(np.isfinite(ms.P))
    assert ms.U[-1] == pytest.approx(1.0) and abs(ms.U[0]) < 1e-4 * np.abs(ms.U).max()
    R = ms.R
    cortex = R >= rho
    Rc, U, W, P = R[cortex], ms.U[cortex], ms.W[cortex], ms.P[cortex]
    c, _, p = cortex_moduli(Rc, la, ms.mu)
    dU = np.gradient(U, Rc)
    S_RR = (c + p) * dU - P
    S_RZ = c * np.gradient(W, Rc) - p * ms.k * U
    eta = np.array([U, W, Rc * S_RR, Rc * S_RZ])
    d_eta = np.gradient(eta, Rc, axis=1)
    for j in (len(Rc) // 4, len(Rc) // 2, 3 * len(Rc) // 4):
        N = stroh_matrix(Rc[j], ms.k, 0, *cortex_moduli(Rc[j], la, ms.mu))
        resid = Rc[j] * d_eta[:, j] - N @ eta[:, j]
        assert np.abs(resid).max() < 1e-3 * np.abs(N @ eta[:, j]).max() + 1e-6 * np.abs(eta).max()
    assert abs(S_RR[-1]) < 1e-3 * np.abs(S_RR).max() + 1e-8  # free outer surface
    i = np.searchsorted(R, rho)
    assert abs(ms.W[i] - ms.W[i - 1]) < 0.02 * np.abs(ms.W).max()


def test_bad_parameters_raise():
    with pytest.raises(ParameterError):
        critical_point(1.2, 0.5)
    with pytest.raises(ParameterError):
        marginal_mu([0.5], 0.8, -0.1)
    with pytest.raises(ParameterError):
        marginal_mu([0.0], 0.8, 0.5)


def test_pencil_is_affine_in_mu():
    """det(M0 + mu M1) reproduces det(rho Sigma(p(mu)) - mu Zhat Omega) at any mu."""
    k = np.array([0.7])
    M0, M1 = pencil(k, 0, 0.8, 0.5)
    Om, S0, S1, _ = axoplasm_solutions(0.8, k, 0)
    Zhat = cortex_impedance(k, 0, 0.8, 0.5)
    for mu in (3.0, 250.0):
        p = 1 + mu * (0.5**6 - 1) / 0.5**2 * np.log(0.8)
        np.testing.assert_allclose(M0 + mu * M1, 0.8 * (S0 + p * S1) - mu * Zhat @ Om, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("k, m, rho, la", [(0.5, 1, 0.6, 0.2), (0.05, 1, 0.7, 0.2), (0.7, 2, 0.7, 0.2), (0.5, 3, 0.5, 0.3)])
def test_strong_contraction_m_ge_1_is_integrated_and_stable(k, m, rho, la):
    """The m >= 1 Riccati integration at strong contraction is finite, agrees with a 4x finer one,
    and its negative neutral mu match collocation's eigenvalues: stable, and not by a NaN."""
    from axonbeading.impedance import cortex_impedance, default_steps

    Z = cortex_impedance(np.array([k]), m, rho, la)
    Zf = cortex_impedance(np.array([k]), m, rho, la, steps=4 * default_steps(np.array([k]), m, rho, la))
    assert np.all(np.isfinite(Z)) and np.allclose(Z, Zf, rtol=1e-8, atol=1e-8 * np.abs(Zf).max())
    roots = neutral_mus(np.array([k]), rho, la, m)[0]
    assert np.isfinite(roots).sum() >= 1 and np.all(roots[np.isfinite(roots)] < 0)
    assert collocation.neutral_mus(k, m, rho, la).size == 0
