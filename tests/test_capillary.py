"""The capillary regime: the homogeneous-stretch energy, its Maxwell construction, and the long tethered axon in FEM."""

import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from axonbeading import Axon
from axonbeading.linear.general import long_wave_gamma
from axonbeading.linear.critical import tethered_threshold
from axonbeading.constitutive import active_metric
from axonbeading.stretch import coexistence, convexity_threshold, stretch_energy, stretch_stiffness, stretch_tension

CYLINDER = Axon(0.8, 1.0, mu=1.0)  # lambda_a = 1, mu = 1: a homogeneous neo-Hookean cylinder
WEAK = Axon(0.9, 0.9, mu=2.0)  # weakly active axon


def test_stretch_energy_derivatives_and_the_long_wave_limit():
    lam, h = np.linspace(0.4, 3.0, 9), 1e-5
    for axon in (CYLINDER.replace(gamma=7.0), WEAK.replace(gamma=8.0)):
        np.testing.assert_allclose((stretch_energy(axon, lam + h) - stretch_energy(axon, lam - h)) / (2 * h),
                                   stretch_tension(axon, lam), rtol=1e-8)
        np.testing.assert_allclose((stretch_tension(axon, lam + h) - stretch_tension(axon, lam - h)) / (2 * h),
                                   stretch_stiffness(axon, lam), rtol=1e-8)
        # the closed forms of the derivatives (derived by hand; the module differentiates the one energy expression)
        B_rr, B_tt, B_zz = active_metric(axon.lambda_theta, axon.lambda_z)
        r2, mu, g = axon.rho**2, axon.mu, axon.gamma
        tension = r2 / 2 * (lam - lam**-2) + (1 - r2) / 2 * mu * (B_zz * lam - (B_rr + B_tt) / (2 * lam**2)) + 0.5 * g / np.sqrt(lam)
        stiffness = r2 / 2 * (1 + 2 / lam**3) + (1 - r2) / 2 * mu * ((B_rr + B_tt) / lam**3 + B_zz) - 0.25 * g * lam**-1.5
        np.testing.assert_allclose(stretch_tension(axon, lam), tension, rtol=1e-13)
        np.testing.assert_allclose(stretch_stiffness(axon, lam), stiffness, rtol=1e-13)
    # e''(1) = 0 exactly at the linear engine's long-wave threshold
    assert stretch_stiffness(WEAK, 1.0, long_wave_gamma(WEAK)) == pytest.approx(0.0, abs=1e-13)


def test_convexity_threshold_of_the_cylinder_is_sqrt_32():
    """Xuan & Biggins (2017): the stretched cylinder's energy loses convexity for Gamma > sqrt(32), first at lambda = 2^(1/3)."""
    g, lam = convexity_threshold(CYLINDER)
    assert g == pytest.approx(math.sqrt(32), rel=1e-12) and lam == pytest.approx(2 ** (1 / 3), rel=1e-5)
    assert coexistence(CYLINDER, 0.99 * math.sqrt(32)) is None


@pytest.mark.parametrize("axon,gamma", [(CYLINDER, 7.0), (WEAK, 8.0)])
def test_maxwell_construction_is_the_lower_convex_envelope(axon, gamma):
    """The common tangent (Brent on the equal-area condition) against the bitangent edge of the convex hull of
    e(lambda) sampled on a fine grid (an independent construction, to the grid's accuracy)."""
    c = coexistence(axon, gamma)
    lam = np.geomspace(0.2, 6.0, 40001)
    pts = np.column_stack([lam, stretch_energy(axon, lam, gamma)])
    hull = ConvexHull(pts)
    # the longest edge of the lower hull (outward normal pointing down) spans the non-convex region
    edges = [(lam[i], lam[j]) for (i, j), eq in zip(hull.simplices, hull.equations) if eq[1] < 0 and abs(i - j) > 1]
    a, b = sorted(max(edges, key=lambda e: abs(e[1] - e[0])))
    assert c.lambda_thick == pytest.approx(a, rel=2e-4) and c.lambda_thin == pytest.approx(b, rel=2e-4)
    assert c.thick_fraction * c.lambda_thick + (1 - c.thick_fraction) * c.lambda_thin == pytest.approx(1.0, rel=1e-12)
    assert c.radius_bulge == pytest.approx(c.lambda_thick ** -0.5) and c.radius_neck < 1 < c.radius_bulge


def test_linear_onset_of_a_tethered_axon_is_its_longest_wave():
    g, n = tethered_threshold(CYLINDER, 30.0, "gamma")
    assert n == 1 and 6.0 < g < 6.1


@pytest.fixture(scope="module")
def cylinder_run(tmp_path_factory):
    """The tethered cylinder (L = 20, h = 0.3) continued in Gamma to 7, its fold then continued in mu to 1.5."""
    pytest.importorskip("dolfinx_solver")
    from axonbeading.workflows.capillary import run_capillary

    out = tmp_path_factory.mktemp("capillary")
    return out, run_capillary(CYLINDER, out, 20.0, 7.0, h=0.3, fold_mus=(1.5,))


def test_capillary_run_localises_into_the_maxwell_phases(cylinder_run):
    """FEM (h = 0.3, L = 20): the straight axon loses stability at the linear onset of its longest wave, the branch is
    subcritical (a fold below the onset: hysteresis), and at Gamma = 7 it has separated into a neck and a bulge whose
    radii are the Maxwell construction's (h = 0.2, L = 30: 2e-6 and 4e-4 off, measured)."""
    from axonbeading.workflows.capillary import run_capillary

    tmp_path, s = cylinder_run
    assert s["error"] is None and s["linear_mode_n"] == 1
    assert abs(s["relative_difference"]) < 1e-4
    assert s["fold_gamma"] < s["onset_gamma"]
    assert s["gamma_reached"] == pytest.approx(7.0)
    assert abs(s["radius_neck_error"]) < 1e-3 and abs(s["radius_bulge_error"]) < 5e-3
    # a resume continues the same run only: another mesh (params.json) or another step (run.json) is refused, named
    for kwargs, word in ((dict(h=0.25), "h"), (dict(h=0.3, ds=0.04), "ds")):
        with pytest.raises(ValueError, match=rf"different from the run in .*: {word} \("):
            run_capillary(CYLINDER, tmp_path, 20.0, 7.0, resume=True, **kwargs)


def test_the_capillary_fold_continued_in_mu_is_the_fold_of_each_run(cylinder_run, tmp_path):
    """The fold of the localised bulge (L = 20, h = 0.3) continued in mu from 1 to 1.5 by the minimally augmented system
    (``FoldCurve``) equals the fold located by the one-parameter engine on a run at mu = 1.5 to 1e-9; at each mu it lies
    between the Maxwell tension (the binodal through the straight state, where a long axon's first-order transition
    sits) and the linear onset of the tethered axon, and all three rise with the cortex's stiffness."""
    from axonbeading.stretch import coexistence, maxwell_tension
    from axonbeading.workflows.capillary import run_capillary

    _, s = cylinder_run
    (mu0, f0, lin0, m0), (mu1, f1, lin1, m1) = s["fold_curve"]
    assert (mu0, mu1) == (1.0, 1.5) and f0 == pytest.approx(s["fold_gamma"], rel=1e-6)
    other = run_capillary(CYLINDER.replace(mu=1.5), tmp_path / "mu1.5", 20.0, 9.0, h=0.3)
    assert f1 == pytest.approx(other["fold_gamma"], rel=1e-9)
    assert m0 < f0 < lin0 and m1 < f1 < lin1 and m0 < m1 and f0 < f1 and lin0 < lin1
    c = coexistence(CYLINDER, maxwell_tension(CYLINDER))
    assert min(abs(c.lambda_thick - 1), abs(c.lambda_thin - 1)) < 1e-12  # the straight axon is one of the two phases
