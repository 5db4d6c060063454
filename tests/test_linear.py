"""The linear stability engine: Riccati method against Chebyshev collocation, the general path against the
fast path, per-point failures, limit cases, the paper's statements."""

import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import minimize_scalar

from axonbeading import Axon, Mode, ParameterError
from axonbeading.basestate import BaseState
from axonbeading.linear import collocation
from axonbeading.linear.axoplasm import axoplasm_solutions
from axonbeading.linear.condition import determinant_coefficients, pencil, real_roots
from axonbeading.linear.impedance import cortex_impedance
from axonbeading.linear import (BelowMuMinError, RiccatiSettings, critical_map, critical_point, critical_points, k_max,
                                marginal_curve, marginal_mu, marginal_slope, mode_shape, neutral_mus, neutral_values,
                                printed_marginal_mu)


def unit(rho, la):
    return BaseState.of(Axon(rho, la), mu=1.0)

# parameters that appear nowhere in the paper
OFF_PAPER = [(0.63, 0.37), (0.77, 0.29), (0.86, 0.55), (0.93, 0.41), (0.45, 0.45)]


@pytest.mark.parametrize("rho, la", OFF_PAPER)
def test_critical_point_agrees_with_collocation_to_8_digits(rho, la):
    """mu_cr from the Riccati method and from minimising the collocation mu(k) (no shared code)."""
    axon = Axon(rho, la)
    cp = critical_point(axon)
    res = minimize_scalar(
        lambda k: collocation.marginal_mu(axon, Mode(k)), bracket=(0.9 * cp.k_cr, cp.k_cr, 1.1 * cp.k_cr), tol=1e-9
    )
    assert abs(res.fun / cp.mu_cr - 1) < 1e-8
    assert abs(res.x / cp.k_cr - 1) < 1e-4  # k_cr is a flat minimum: only ~sqrt(eps) by value search
    # and the marginal value at the Riccati k_cr, which is insensitive to k at the minimum
    assert abs(collocation.marginal_mu(axon, cp.mode) / cp.mu_cr - 1) < 1e-9


@pytest.mark.parametrize("rho, la, k", [(0.71, 0.23, 1.1), (0.5, 0.5, 0.25), (0.88, 0.6, 0.6), (0.2, 0.33, 0.5)])
def test_marginal_mu_agrees_with_collocation(rho, la, k):
    mu = marginal_mu(Axon(rho, la), Mode(k))
    assert abs(collocation.marginal_mu(Axon(rho, la), Mode(k), n_core=24, n_cortex=40) / mu - 1) < 1e-9


# anisotropic active strain (hoop-dominated, axial-dominated), off the paper's parameters
ANISOTROPIC = [(0.8, 0.4, 0.7), (0.75, 0.6, 0.35), (0.9, 0.3, 0.5)]


@pytest.mark.parametrize("rho, lt, lz", ANISOTROPIC)
def test_anisotropic_critical_point_agrees_with_collocation_to_8_digits(rho, lt, lz):
    axon = Axon(rho, lambda_theta=lt, lambda_z=lz)
    cp = critical_point(axon)
    assert cp.k_cr is not None
    assert abs(collocation.marginal_mu(axon, cp.mode, n_core=24) / cp.mu_cr - 1) < 1e-9
    for k in (0.7 * cp.k_cr, 1.2 * cp.k_cr):  # and off the minimum, where mu depends on k at first order
        assert abs(collocation.marginal_mu(axon, Mode(k), n_core=24) / marginal_mu(axon, Mode(k)) - 1) < 1e-9


def test_isotropic_limit_of_the_anisotropic_model():
    """lambda_theta = lambda_z reproduces the paper's model exactly; the two stretches enter differently."""
    iso = critical_point(Axon(0.8, 0.5))
    same = critical_point(Axon(0.8, lambda_theta=0.5, lambda_z=0.5))
    assert (same.k_cr, same.mu_cr) == (iso.k_cr, iso.mu_cr)
    hoop, axial = critical_point(Axon(0.8, lambda_theta=0.45, lambda_z=0.55)), critical_point(Axon(0.8, lambda_theta=0.55, lambda_z=0.45))
    assert abs(hoop.mu_cr / axial.mu_cr - 1) > 1e-3


def test_negative_neutral_roots_agree_too():
    """Both methods find the same non-physical (mu < 0) root of the condition: the whole pencil is right."""
    rho, la, k = 0.8, 0.5, 0.3
    r = neutral_mus(Axon(rho, la), Mode(np.array([k])))[0]
    A0, A1 = collocation._pencil(Axon(rho, la), k, 0, 20, 32)
    ev = scipy.linalg.eigvals(A0.astype(float), -A1.astype(float))
    assert np.min(np.abs(ev - r[0])) < 1e-6 * abs(r[0])


@pytest.mark.parametrize("m", [1, 2, 3])
@pytest.mark.parametrize("rho, la", [(0.8, 0.5), (0.9, 0.3), (0.7, 0.6)])
def test_non_axisymmetric_modes_are_stable(m, rho, la):
    """No real neutral mu > 0 for m = 1, 2, 3 (Riccati), confirmed by collocation at a few k."""
    k = np.geomspace(0.02, 5.0, 120)
    roots = neutral_mus(Axon(rho, la), Mode(k, m))
    assert np.all(np.isfinite(roots).sum(axis=-1) >= 1)  # real roots exist, all negative: stable, not NaN
    assert not np.any(roots > 0)
    for kk in (0.1, 0.7, 2.0):
        assert collocation.neutral_mus(Axon(rho, la), Mode(kk, m)).size == 0


def test_weak_contraction_is_stable():
    """lambda_a = 1 (no activity) is stable for every mu; so is lambda_a = 0.8 (no neutral mu > 0)."""
    for rho in (0.3, 0.8, 0.95):
        assert not np.any(neutral_mus(Axon(rho, 0.8), Mode(np.geomspace(0.02, 5, 30))) > 0)
        assert np.all(np.isnan(marginal_mu(Axon(rho, 1.0), Mode(np.geomspace(0.01, 10, 50)))))
        assert critical_point(Axon(rho, 1.0)).k_cr is None and critical_point(Axon(rho, 1.0)).status == "stable"


def test_paper_statements_for_figures_3_and_4():
    """k_cr in [0.5, 0.76], wavelength in [8.37, 12.56] Ro, mu_cr falling as lambda_a falls."""
    lams = [0.2, 0.3, 0.4, 0.5, 0.6]
    for rho in (0.8, 0.9):
        cps = [critical_point(Axon(rho, la)) for la in lams]
        for cp in cps:
            assert 0.5 <= cp.k_cr <= 0.76
            assert 8.37 <= cp.wavelength <= 12.56
        mus = [cp.mu_cr for cp in cps]
        assert all(a < b for a, b in zip(mus, mus[1:]))
    # the thinner cortex (rho = 0.9) needs a larger stiffness ratio
    assert critical_point(Axon(0.9, 0.5)).mu_cr > critical_point(Axon(0.8, 0.5)).mu_cr


def test_printed_criterion_differs():
    """det(Sigma - Z Omega) (eq. A12 as printed) is not the interface condition: it moves mu_cr."""
    rho, la = 0.8, 0.5
    axon = Axon(rho, la)
    cp = critical_point(axon)
    k = np.array([cp.k_cr])
    Om, S0, S1, _ = axoplasm_solutions(rho, k, 0)
    q = (la**6 - 1) / la**2 * np.log(rho)
    Zhat = cortex_impedance(unit(rho, la), k, 0)
    printed = real_roots(determinant_coefficients(S0 + S1, q * S1 - Zhat @ Om))[0]
    printed = printed[printed > 1]
    assert printed.size == 0 or abs(printed[0] / cp.mu_cr - 1) > 0.05
    # the library's helper is the same misprinted criterion, built from the pencil
    assert printed_marginal_mu(axon, Mode(k))[0] == pytest.approx(printed[0], rel=1e-10)
    # its minimum over k: k ~ 1.01, mu ~ 117 instead of (0.6915, 361.49)
    kk = np.linspace(0.5, 1.6, 221)
    mp = printed_marginal_mu(axon, Mode(kk))
    assert kk[np.nanargmin(mp)] == pytest.approx(1.01, abs=0.02)
    assert np.nanmin(mp) == pytest.approx(117, rel=0.02)


def test_slope_by_complex_step_matches_finite_differences():
    k = np.array([0.4, 0.6, 0.9])
    axon = Axon(0.8, 0.5)
    mu, dmu = marginal_slope(axon, Mode(k))
    h = 1e-5
    fd = (marginal_mu(axon, Mode(k + h)) - marginal_mu(axon, Mode(k - h))) / (2 * h)
    np.testing.assert_allclose(dmu, fd, rtol=1e-6)
    cp = critical_point(axon)
    assert abs(marginal_slope(axon, Mode([cp.k_cr]))[1][0]) < 1e-6


def test_critical_point_is_minimum_of_curve():
    axon = Axon(0.8, 0.5)
    cp = critical_point(axon)
    curve = marginal_curve(axon, Mode(np.linspace(0.3, 1.2, 400)))
    assert np.nanmin(curve.mu) >= cp.mu_cr * (1 - 1e-12)
    assert abs(curve.k[np.nanargmin(curve.mu)] - cp.k_cr) < 0.01
    kx = k_max(axon)
    assert cp.k_cr < kx < 1.2
    assert np.isfinite(marginal_mu(axon, Mode(kx * (1 - 1e-6))))
    assert np.isnan(marginal_mu(axon, Mode(kx * (1 + 1e-6))))


def test_map_matches_pointwise():
    cm = critical_map([0.75, 0.85], [0.3, 0.5])
    for i, rho in enumerate(cm.rho):
        for j, la in enumerate(cm.lambda_a):
            cp = critical_point(Axon(rho, la))
            assert cm.mu_cr[i, j] == pytest.approx(cp.mu_cr, rel=1e-10)
            assert cm.k_cr[i, j] == pytest.approx(cp.k_cr, rel=1e-8)
    rows = list(cm.rows())
    assert len(rows) == 4 and set(rows[0]) == {"rho", "lambda_a", "k_cr", "mu_cr", "wavelength", "status"}
    assert cm.counts() == {"ok": 4}


def test_one_point_neutral_below_mu_min_does_not_abort_the_map():
    """rho = 0.5, lambda_a = 0.12 is neutral at mu = 0.52 < mu_min = 1: that point gets its status, the others their
    values; rho = 0.8, lambda_a = 0.12 is neutral at mu = 0.990 < 1: its true threshold (mu_min = 0) by the impedance
    route and by collocation."""
    cm = critical_map([0.5, 0.8], [0.12, 0.5])
    assert list(cm.status[:, 0]) == ["below_mu_min", "below_mu_min"] and np.all(np.isnan(cm.mu_cr[:, 0]))
    assert cm.mu_cr[1, 1] == pytest.approx(361.4875317, rel=1e-9) and list(cm.status[:, 1]) == ["ok", "ok"]
    with pytest.raises(BelowMuMinError, match=r"mu = 0\.52"):
        critical_point(Axon(0.5, 0.12))
    below = critical_points([Axon(0.8, 0.12)], mu_min=1.0).below[0]
    true = critical_point(Axon(0.8, 0.12), mu_min=0.0)
    assert true.mu_cr == pytest.approx(0.99000396198, rel=1e-9) and 0 < below < 1
    assert collocation.marginal_mu(Axon(0.8, 0.12), true.mode, mu_min=0.0) == pytest.approx(true.mu_cr, rel=1e-10)


def test_too_stiff_points_fall_back_to_collocation():
    """With a step budget too small for the larger k, marginal_mu takes those k from the collocation method."""
    axon, k = Axon(0.8, 0.5), np.array([0.3, 0.6, 0.9])
    tight = RiccatiSettings(max_steps=3)  # k = 0.3 needs 3 macro steps, k = 0.6 and 0.9 need 4
    got = marginal_mu(axon, Mode(k), settings=tight)
    np.testing.assert_allclose(got, marginal_mu(axon, Mode(k)), rtol=1e-9)
    assert got[0] == marginal_mu(axon, Mode(0.3), settings=tight)  # integrated
    assert list(got[1:]) == [collocation.marginal_mu(axon, Mode(kk)) for kk in (0.6, 0.9)]  # the collocation's values, to the bit


def test_one_stiff_axon_does_not_mark_its_whole_batch():
    """The step budget of a batch is set by its stiffest axon (here the thick cortex, rho = 0.5): the batch is
    retried axon by axon, so only that one is 'stiff' and the other keeps its exact critical point."""
    tight = RiccatiSettings(max_steps=10)
    k_cr, mu_cr, status, _ = critical_points([Axon(0.5, 0.5), Axon(0.95, 0.5)], settings=tight)
    assert list(status) == ["stiff", "ok"] and np.isnan(mu_cr[0])
    alone = critical_point(Axon(0.95, 0.5), settings=tight)
    assert (k_cr[1], mu_cr[1]) == (alone.k_cr, alone.mu_cr)
    assert mu_cr[1] == pytest.approx(critical_point(Axon(0.95, 0.5)).mu_cr, rel=1e-9)
    from axonbeading.linear import StiffnessError

    with pytest.raises(StiffnessError, match="more than 10 steps"):
        critical_point(Axon(0.5, 0.5), settings=tight)


def test_blown_up_integration_falls_back_to_collocation():
    """Too few steps for m = 1 at strong contraction make the explicit integration blow up (non-finite impedance):
    that k is reported by neutral_mus and taken from collocation by marginal_mu."""
    axon, mode = Axon(0.6, 0.2), Mode(np.array([0.5]), 1)
    loose = RiccatiSettings(m_step_factor=0.05, step_scale=8.0)
    from axonbeading.linear import RiccatiError

    with pytest.raises(RiccatiError, match="k = 0.5"):
        neutral_mus(axon, mode, settings=loose)
    assert np.isnan(marginal_mu(axon, mode, settings=loose)[0])  # stable for m = 1: collocation finds no mu > 1 either
    assert np.isnan(collocation.marginal_mu(axon, Mode(0.5, 1)))


@pytest.mark.parametrize("rho, la, m, k", [(0.8, 0.5, 0, 0.6), (0.63, 0.37, 0, 1.1), (0.7, 0.4, 1, 0.8)])
def test_general_path_equals_the_affine_fast_path(rho, la, m, k):
    """Scanning det(rho Sigma - Z Omega) in mu (no use of the affine structure) finds the pencil's positive roots."""
    axon = Axon(rho, la)
    fast = neutral_mus(axon, Mode(np.array([k]), m))[0]
    general = neutral_values(axon, Mode(k, m), "mu", bracket=(1e-3, 1e7), samples=120)
    np.testing.assert_allclose(general, np.sort(fast[np.isfinite(fast) & (fast > 1e-3) & (fast < 1e7)]), rtol=1e-10)


def test_general_path_solves_for_the_active_stretch():
    """At mu = 500 the axon of rho = 0.8 is neutral at k = 0.7 for a lambda_a at which the fast path's mu(k) is 500."""
    la = neutral_values(Axon(0.8, 0.5, mu=500.0), Mode(0.7), "lambda_a", bracket=(0.3, 0.9), samples=40)
    assert len(la) >= 1
    for value in la:
        assert float(np.min(np.abs(neutral_mus(Axon(0.8, value), Mode(np.array([0.7])))[0] - 500.0))) < 500.0 * 1e-9
    with pytest.raises(ParameterError, match="Axon.mu"):
        neutral_values(Axon(0.8, 0.5), Mode(0.7), "lambda_a")


@pytest.mark.parametrize("rho, la", [(0.8, 0.5), (0.7, 0.15), (0.3, 0.3)])
def test_mode_shape_solves_the_stroh_system_and_the_interface(rho, la):
    """In the cortex eta = [U, W, R S_RR, R S_RZ] of the mode satisfies R eta' = N eta (finite
    differences of the returned fields); U, W are continuous at rho; U(0) = 0; finite everywhere."""
    from axonbeading.linear.stroh import stroh_matrix

    ms = mode_shape(Axon(rho, la), n=2001)
    assert np.all(np.isfinite(ms.U)) and np.all(np.isfinite(ms.W)) and np.all(np.isfinite(ms.P))
    assert ms.U[-1] == pytest.approx(1.0) and abs(ms.U[0]) < 1e-4 * np.abs(ms.U).max()
    R = ms.R
    cortex = R >= rho
    Rc, U, W, P = R[cortex], ms.U[cortex], ms.W[cortex], ms.P[cortex]
    state = BaseState.of(Axon(rho, la), mu=ms.mu)
    c, _, _, p = state.cortex_moduli(Rc)
    dU = np.gradient(U, Rc)
    S_RR = (c + p) * dU - P
    S_RZ = c * np.gradient(W, Rc) - p * ms.mode.k * U
    eta = np.array([U, W, Rc * S_RR, Rc * S_RZ])
    d_eta = np.gradient(eta, Rc, axis=1)
    for j in (len(Rc) // 4, len(Rc) // 2, 3 * len(Rc) // 4):
        N = stroh_matrix(Rc[j], ms.mode.k, 0, state.cortex_moduli(Rc[j]))
        resid = Rc[j] * d_eta[:, j] - N @ eta[:, j]
        assert np.abs(resid).max() < 1e-3 * np.abs(N @ eta[:, j]).max() + 1e-6 * np.abs(eta).max()
    assert abs(S_RR[-1]) < 1e-3 * np.abs(S_RR).max() + 1e-8  # free outer surface
    i = np.searchsorted(R, rho)
    assert abs(ms.W[i] - ms.W[i - 1]) < 0.02 * np.abs(ms.W).max()


def test_bad_parameters_raise():
    with pytest.raises(ParameterError):
        critical_point(Axon(1.2, 0.5))
    with pytest.raises(ParameterError):
        marginal_mu(Axon(0.8, -0.1), Mode(0.5))
    with pytest.raises(ParameterError):
        marginal_mu(Axon(0.8, 0.5), Mode(0.0))
    with pytest.raises(ParameterError, match="gamma must be >= 0"):
        marginal_mu(Axon(0.8, 0.5, gamma=-1.0), Mode(0.5))


def test_pencil_is_affine_in_mu():
    """det(M0 + mu M1) reproduces det(rho Sigma(p(mu)) - mu Zhat Omega) at any mu."""
    k = np.array([0.7])
    M0, M1 = pencil(unit(0.8, 0.5), k, 0)
    Om, S0, S1, _ = axoplasm_solutions(0.8, k, 0)
    Zhat = cortex_impedance(unit(0.8, 0.5), k, 0)
    for mu in (3.0, 250.0):
        p = 1 + mu * (0.5**6 - 1) / 0.5**2 * np.log(0.8)
        np.testing.assert_allclose(M0 + mu * M1, 0.8 * (S0 + p * S1) - mu * Zhat @ Om, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("k, m, rho, la", [(0.5, 1, 0.6, 0.2), (0.05, 1, 0.7, 0.2), (0.7, 2, 0.7, 0.2), (0.5, 3, 0.5, 0.3)])
def test_strong_contraction_m_ge_1_is_integrated_and_stable(k, m, rho, la):
    """The m >= 1 Riccati integration at strong contraction is finite, agrees with a 2x finer one,
    and its negative neutral mu match collocation's eigenvalues: stable, and not by a NaN."""
    from axonbeading.linear.impedance import default_steps

    st = unit(rho, la)
    Z = cortex_impedance(st, np.array([k]), m)
    Zf = cortex_impedance(st, np.array([k]), m, steps=2 * default_steps(st, np.array([k]), m))
    assert np.all(np.isfinite(Z)) and np.allclose(Z, Zf, rtol=1e-8, atol=1e-8 * np.abs(Zf).max())
    roots = neutral_mus(Axon(rho, la), Mode(np.array([k]), m))[0]
    assert np.isfinite(roots).sum() >= 1 and np.all(roots[np.isfinite(roots)] < 0)
    assert collocation.neutral_mus(Axon(rho, la), Mode(k, m)).size == 0
