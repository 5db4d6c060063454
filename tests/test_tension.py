"""Surface tension and anisotropic active strain in the linear stability engine (issue 10).

Each number is checked by a route that does not share the code under test: the incremental
surface condition against a symbolic expansion of the area, the impedance route against the
Chebyshev collocation, the long-wave limit against the convexity of the homogeneous-stretch
energy and against Mora et al. (2010), the general path against the pencil at Gamma = 0.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from axonbeading import Axon, Mode
from axonbeading.constitutive import active_metric, strain_energy
from axonbeading.linear import collocation, critical_point, marginal_mu, mode_shape
from axonbeading.linear.general import long_wave_gamma, long_wave_mu, marginal_values, neutral_table
from axonbeading.linear.impedance import surface_matrix


@pytest.mark.parametrize("m", [0, 1, 2, 3])
def test_surface_matrix_is_the_second_variation_of_the_area(m):
    """``M`` from the area |x_T x x_Z| of the displaced unit cylinder, expanded symbolically to second order
    and averaged over a period (the trapezoidal rule is exact for these trigonometric polynomials)."""
    th, Z, eps = sp.symbols("theta Z epsilon", real=True)
    U, V, W = sp.symbols("U V W")
    k = 0.73
    ur, ut, uz = (eps * A * f for A, f in ((U, sp.cos(m * th) * sp.cos(k * Z)), (V, sp.sin(m * th) * sp.cos(k * Z)),
                                           (W, sp.cos(m * th) * sp.sin(k * Z))))
    e_r, e_t, e_z = sp.Matrix([sp.cos(th), sp.sin(th), 0]), sp.Matrix([-sp.sin(th), sp.cos(th), 0]), sp.Matrix([0, 0, 1])
    x = (1 + ur) * e_r + ut * e_t + (Z + uz) * e_z
    n = x.diff(th).cross(x.diff(Z))
    a2 = sp.lambdify((th, Z, U, V, W), sp.diff(sp.sqrt(n.dot(n)), eps, 2).subs(eps, 0) / 2, "numpy")
    T, ZZ = np.meshgrid(2 * np.pi * np.arange(16) / 16, (2 * np.pi / k) * np.arange(16) / 16, indexing="ij")
    Q = lambda u: np.mean(a2(T, ZZ, *u))  # noqa: E731
    idx = [0, 2] if m == 0 else [0, 1, 2]
    E = np.eye(3)[idx]
    H = np.array([[(Q(a + b) - Q(a - b)) / 4 for b in E] for a in E])  # polarisation
    factor = 0.5 if m == 0 else 0.25  # mean of cos^2 (m T) cos^2 (k Z)
    assert np.abs(2 * H / factor - surface_matrix(k, m)).max() < 1e-13


def test_long_wave_limit_is_the_convexity_of_the_stretch_energy():
    """``e''(1) = 0`` of ``e(l) = rho^2/2 W_i + (1 - rho^2)/2 W_o + Gamma l^(1/2)`` (F = diag(l^-1/2, l^-1/2, l)), symbolically."""
    lam, mu, gamma, rho = sp.symbols("lambda mu Gamma rho", positive=True)
    F = sp.diag(lam ** sp.Rational(-1, 2), lam ** sp.Rational(-1, 2), lam)
    lt, lz = sp.Rational(1, 2), sp.Rational(7, 10)
    e = rho**2 / 2 * strain_energy(F, (1, 1, 1), 1) + (1 - rho**2) / 2 * strain_energy(F, active_metric(lt, lz), mu) \
        + gamma * sp.sqrt(lam)
    g = sp.solve(sp.diff(e, lam, 2).subs(lam, 1), gamma)[0]
    axon = Axon(0.8, lambda_theta=0.5, lambda_z=0.7, mu=37.0)
    assert float(g.subs({rho: 0.8, mu: 37.0})) == pytest.approx(long_wave_gamma(axon), rel=1e-14)
    assert long_wave_mu(axon.replace(mu=None, gamma=long_wave_gamma(axon))) == pytest.approx(37.0, rel=1e-14)


def test_mora_threshold_of_the_homogeneous_cylinder():
    """lambda_a = 1, mu = 1: a homogeneous neo-Hookean cylinder, unstable at long waves for Gamma > 6 (Mora et al. 2010),
    with a marginal Gamma(k) rising with k; both methods agree with the limit and with each other."""
    cyl = Axon(0.6, 1.0, mu=1.0)
    assert long_wave_gamma(cyl) == pytest.approx(6.0, rel=1e-15)
    k = np.array([1e-3, 0.1, 0.3, 0.6, 0.9])
    g = marginal_values(cyl, Mode(k), "gamma")
    assert g[0] == pytest.approx(6.0, rel=1e-5)
    assert np.all(np.diff(g) > 0)
    for kk, gg in zip(k[1:], g[1:]):
        assert collocation.neutral_values(cyl, Mode(float(kk)), "gamma", n_core=24, n_cortex=40)[0] == pytest.approx(gg, rel=1e-9)
    cp = critical_point(cyl, solve_for="gamma")
    assert (cp.k_cr, cp.gamma_cr, cp.regime, cp.wavelength) == (0.0, pytest.approx(6.0, rel=1e-15), "long-wave", math.inf)
    assert cp.to_dict()["wavelength"] is None


@pytest.mark.parametrize("axon,k", [(Axon(0.9, 0.5, gamma=10.0), 0.5), (Axon(0.8, 0.6, gamma=3.0), 0.7),
                                    (Axon(0.85, lambda_theta=0.45, lambda_z=0.7, gamma=20.0), 1.1),
                                    (Axon(0.7, lambda_theta=0.5, lambda_z=0.8, gamma=1.5), 1.4)])
def test_neutral_mu_with_tension_impedance_against_collocation(axon, k):
    """Every neutral mu (the capillary one below mu_long_wave and the active one) by both routes, 1e-9."""
    a = neutral_table(axon, Mode(k), "mu", (1e-2, 1e8))[0]
    a = a[np.isfinite(a)]
    b = collocation.neutral_values(axon, Mode(k), n_core=24, n_cortex=40)
    b = b[b > 1e-2]
    assert a.size == b.size >= 1
    np.testing.assert_allclose(a, b, rtol=1e-9)


@pytest.mark.parametrize("axon,k", [(Axon(0.9, 0.5, mu=300.0), 0.5), (Axon(0.7, 0.8, mu=20.0), 0.2),
                                    (Axon(0.8, lambda_theta=0.6, lambda_z=0.4, mu=15.0), 0.8)])
def test_neutral_gamma_impedance_against_collocation(axon, k):
    a = marginal_values(axon, Mode(np.array([k])), "gamma")[0]
    b = collocation.neutral_values(axon, Mode(k), "gamma", n_core=24, n_cortex=40, v_max=1e5)
    assert a == pytest.approx(b[0], rel=1e-9)


def test_long_wave_limit_of_the_impedance_route():
    """The k -> 0 limit of the neutral Gamma and of the capillary neutral mu is the closed form (O(k^2) off at k = 1e-3)."""
    axon = Axon(0.9, 0.5, mu=300.0)
    assert marginal_values(axon, Mode(np.array([1e-3])), "gamma")[0] == pytest.approx(long_wave_gamma(axon), rel=2e-5)
    tense = Axon(0.9, 0.5, gamma=50.0)
    low = neutral_table(tense, Mode(1e-3), "mu", (1e-1, 1e3))[0]
    assert low[0] == pytest.approx(long_wave_mu(tense), rel=2e-5)


def test_tension_free_general_path_equals_the_pencil():
    """The general path (scan, Illinois, Newton on D = D_k = 0) reproduces the fast path at Gamma = 0."""
    from axonbeading.linear.critical import general_critical_point

    axon = Axon(0.85, 0.55)
    fast, gen = critical_point(axon), general_critical_point(axon)
    assert gen.k_cr == pytest.approx(fast.k_cr, rel=1e-11)
    assert gen.mu_cr == pytest.approx(fast.mu_cr, rel=1e-12)
    k = np.linspace(0.2, 1.2, 7)
    np.testing.assert_allclose(marginal_values(axon, Mode(k)), marginal_mu(axon, Mode(k)), rtol=1e-12)


def test_critical_point_with_tension_is_a_minimum_by_collocation():
    """mu_cr at Gamma > 0 (general path) is the collocation's neutral mu at k_cr, and a minimum of it."""
    axon = Axon(0.8, lambda_theta=0.5, lambda_z=0.7, gamma=5.0)
    cp = critical_point(axon)
    assert cp.regime == "finite-wavelength" and cp.mu_long_wave == pytest.approx(long_wave_mu(axon))
    col = lambda k: collocation.marginal_mu(axon, Mode(k), 1.0, n_core=24, n_cortex=40)  # noqa: E731
    assert col(cp.k_cr) == pytest.approx(cp.mu_cr, rel=1e-9)
    assert col(cp.k_cr * 0.99) > cp.mu_cr and col(cp.k_cr * 1.01) > cp.mu_cr


def test_capillary_threshold_regimes():
    """Solving for Gamma: weak activity is long-wave (the closed form, k_cr = 0); strong activity has a finite k_cr
    whose threshold lies below the long-wave one; above the tension-free mu_cr, Gamma_cr = 0."""
    weak = critical_point(Axon(0.9, 0.5, mu=5.0), solve_for="gamma")
    assert (weak.k_cr, weak.regime) == (0.0, "long-wave")
    assert weak.gamma_cr == pytest.approx(6 * 0.81 + 2 * 0.19 * 5.0 * (1 / 16 + 8), rel=1e-14)
    strong = critical_point(Axon(0.9, 0.5, mu=300.0), solve_for="gamma")
    assert strong.regime == "finite-wavelength" and strong.gamma_cr < long_wave_gamma(Axon(0.9, 0.5, mu=300.0))
    col = collocation.neutral_values(Axon(0.9, 0.5, mu=300.0), Mode(strong.k_cr), "gamma", n_core=24, n_cortex=40)
    assert col[0] == pytest.approx(strong.gamma_cr, rel=1e-9)
    mu_cr0 = critical_point(Axon(0.9, 0.5)).mu_cr
    above = critical_point(Axon(0.9, 0.5, mu=1.01 * mu_cr0), solve_for="gamma")
    assert (above.status, above.gamma_cr) == ("unstable_without_tension", 0.0)


def test_mode_shape_with_tension_against_the_collocation_null_vector():
    """The tense critical mode (impedance route: Riccati from Z(1) = -Gamma M, then R U' = (N1 + N2 Z) U) has the
    surface ratio W(1)/U(1) of the collocation's null vector; the tension changes it."""
    axon = Axon(0.8, 0.6, gamma=3.0)
    cp = critical_point(axon)
    shape = mode_shape(axon, cp.mode, cp.mu_cr)
    n_core, n_cortex = 24, 40
    A = collocation._system(axon, cp.k_cr, 0, cp.mu_cr, axon.gamma, n_core, n_cortex).astype(float)
    x = np.linalg.svd(A)[2][-1]
    cortex = x[3 * n_core:]  # fields U, W, P of the cortex, node 0 at R = 1
    assert shape.U[-1] == pytest.approx(1.0)
    assert shape.W[-1] == pytest.approx(cortex[n_cortex] / cortex[0], rel=1e-6)
    free = mode_shape(axon.replace(gamma=0.0), cp.mode, marginal_mu(axon.replace(gamma=0.0), cp.mode))
    assert abs(shape.W[-1] / free.W[-1] - 1) > 1e-3


def test_stability_between_the_capillary_and_the_active_neutral_values():
    """Gamma = 10, k = 0.5: neutral mu 0.8556 (capillary, restabilising) and 691.3 (active); the parity along Gamma from the
    tension-free pencil says unstable below the first, stable between, unstable above the second."""
    from axonbeading.linear.general import unstable_at

    axon, mode = Axon(0.9, 0.5, gamma=10.0), Mode(np.array([0.5, 0.5, 0.5]))
    assert unstable_at(axon, mode, np.array([0.5, 1.0, 700.0])).tolist() == [True, False, True]


def test_a_liquid_like_cortex_does_not_hide_the_active_threshold():
    """With a tension a very soft cortex (mu << Gamma) is itself capillary-unstable at finite k; searched from mu = 0
    (as `units` does) the threshold is still the active one, the same as from mu_min = 1."""
    axon = Axon(0.9, 0.5, gamma=2.0)
    a, b = critical_point(axon, mu_min=0.0), critical_point(axon)
    assert a.k_cr == pytest.approx(b.k_cr, rel=1e-12) and a.mu_cr == pytest.approx(b.mu_cr, rel=1e-12)
    col = collocation.neutral_values(axon, Mode(a.k_cr), n_core=24, n_cortex=40)
    assert col[0] < 0.01 and col[-1] == pytest.approx(a.mu_cr, rel=1e-9)  # the film's neutral mu, and the active one


def test_tense_map_vectorised_column_equals_point_by_point():
    """A map with Gamma > 0 runs each rho column at once (Newton from the column's tension-free critical points); it
    equals the single-axon general path without the seed (scan, then Newton) point by point."""
    from axonbeading.linear import critical_map
    from axonbeading.linear.critical import general_critical_point

    cm = critical_map([0.75, 0.9], [0.3, 0.55], gamma=5.0)
    assert cm.counts() == {"ok": 4} and cm.columns[-1] == "regime"
    for i, rho in enumerate(cm.rho):
        for j, la in enumerate(cm.lambda_a):
            cp = general_critical_point(Axon(rho, la, gamma=5.0), seed=False)
            assert cm.mu_cr[i, j] == pytest.approx(cp.mu_cr, rel=1e-11) and cm.k_cr[i, j] == pytest.approx(cp.k_cr, rel=1e-10)


@pytest.mark.parametrize("axon,solve_for,k", [(Axon(0.6, lambda_theta=0.3, lambda_z=0.9, mu=50.0), "gamma", 1.0),
                                              (Axon(0.7, lambda_theta=0.4, lambda_z=1.0, gamma=5.0), "mu", 0.3)])
def test_non_axisymmetric_neutral_values_with_tension_by_both_methods(axon, solve_for, k):
    """m = 1 with the 3x3 surface matrix (U, V, W): a strong hoop contraction has neutral values; both routes agree."""
    a = neutral_table(axon, Mode(np.array([k]), 1), solve_for, (1e-3, 1e6))[0]
    b = collocation.neutral_values(axon, Mode(k, 1), solve_for, n_core=24, n_cortex=40, v_max=1e6)
    a = a[np.isfinite(a)]
    assert a.size == b.size >= 1
    np.testing.assert_allclose(a, b, rtol=1e-9)


def test_axial_force_of_the_straight_axon():
    """N = int P_ZZ R dR + Gamma in closed form against quadrature of the base stresses; isotropic contraction pulls,
    a hoop-dominated one (lambda_z = 1) compresses the tethered axon."""
    from scipy.integrate import quad

    from axonbeading.basestate import BaseState

    for axon, sign in ((Axon(0.8, 0.5, mu=100.0), 1), (Axon(0.7, lambda_theta=0.4, lambda_z=1.0, mu=100.0, gamma=3.0), -1)):
        st = BaseState.of(axon)
        f = lambda R: float(st.nominal_stress(R)[2]) * R  # noqa: E731
        N = quad(f, 0, axon.rho)[0] + quad(f, axon.rho, 1)[0] + axon.gamma
        assert st.axial_force() == pytest.approx(N, rel=1e-12) and np.sign(N) == sign


def test_a_mode_unstable_at_the_start_of_the_search_is_reported():
    """rho = 0.7, lambda_theta = 0.2, lambda_z = 0.7, Gamma = 5: a mode is neutral below mu = 1, so the minimum of the
    destabilising mu above 1 would be 1 itself; the general path says below_mu_min (as the pencil does at Gamma = 0),
    and from mu_min = 0 it finds the threshold, confirmed by collocation."""
    from axonbeading.linear import BelowMuMinError

    axon = Axon(0.7, lambda_theta=0.2, lambda_z=0.7, gamma=5.0)
    with pytest.raises(BelowMuMinError):
        critical_point(axon)
    cp = critical_point(axon, mu_min=0.0)
    assert cp.mu_cr < 1 and collocation.marginal_mu(axon, cp.mode, 0.1, n_core=24, n_cortex=48) == pytest.approx(cp.mu_cr, rel=1e-8)
