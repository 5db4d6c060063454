"""The drained (long-time) linear stability of a poroelastic axoplasm (issue 23; docs/derivations.md, "The drained axoplasm").

Route 1 (Bessel solutions of the compressible core + the cortex impedance) against route 2 (collocation in U, V, W),
the undrained limit nu -> 1/2, the exact long-wave limit k -> 0, the core's solutions against the Navier equations
written in Cartesian coordinates (sympy), and the parameter's description.
"""

import numpy as np
import pytest
from scipy.integrate import quad

from axonbeading.basestate import BaseState
from axonbeading.constitutive import active_metric
from axonbeading.linear import collocation, general
from axonbeading.linear.axoplasm import axoplasm_solutions
from axonbeading.linear.condition import neutral_mus
from axonbeading.linear.critical import critical_point
from axonbeading.linear.marginal import marginal_mu
from axonbeading.model import Axon, Mode
from axonbeading.parameters import PARAMETERS, ParameterError

#: Parameters that appear nowhere in the paper.
ODD = {"rho": 0.83, "lambda_a": 0.41, "poisson": 0.27}


def test_parameter_described_once():
    assert PARAMETERS["poisson"].range == "in [0, 0.5)"
    assert Axon(0.8, 0.5).poisson is None and "poisson" not in Axon(0.8, 0.5).parameters()
    assert Axon(0.8, 0.5, poisson=0).parameters() == {"rho": 0.8, "lambda_a": 0.5, "poisson": 0.0}
    assert Axon.from_parameters({"rho": 0.8, "lambda_a": 0.5, "poisson": 0.3}).replace(mu=2.0).poisson == 0.3
    for bad in (0.5, -0.1, "x"):
        with pytest.raises(ParameterError, match="poisson must be"):
            Axon(0.8, 0.5, poisson=bad)
    assert BaseState.of(Axon(0.8, 0.5, poisson=0.25), mu=3.0).axoplasm_lame == (1.0, 1.0)  # Lambda = 2 nu/(1 - 2 nu)


def test_network_linearisation():
    """dP of W_net - p' (J - 1) at F = I is Gamma + Gamma^T + Lambda tr(Gamma) I - p' (tr(Gamma) I - Gamma^T), and the
    network is stress-free at F = I (sympy, a generic displacement gradient)."""
    sp = pytest.importorskip("sympy")
    G = sp.Matrix(3, 3, sp.symbols("g:9"))
    t, mu_i, lam, p = sp.symbols("t mu_i Lambda p")
    F = sp.eye(3) + t * G
    Fsym = sp.Matrix(3, 3, sp.symbols("F:9"))
    Wf = mu_i / 2 * ((Fsym.T * Fsym).trace() - 3 - 2 * sp.log(Fsym.det())) + lam / 2 * sp.log(Fsym.det()) ** 2 - p * (Fsym.det() - 1)
    P = sp.Matrix(3, 3, lambda i, a: sp.diff(Wf, Fsym[i, a]))
    at = lambda e: e.subs(dict(zip(Fsym, F)))
    assert sp.simplify(at(P).subs(t, 0) + p * sp.eye(3)) == sp.zeros(3, 3)  # only the pore pressure at F = I
    dP = sp.diff(at(P), t).subs(t, 0)
    expected = mu_i * (G + G.T) + lam * G.trace() * sp.eye(3) - p * (G.trace() * sp.eye(3) - G.T)
    assert sp.simplify(dP - expected) == sp.zeros(3, 3)


def test_core_solutions_solve_navier():
    """Each column of the drained core's solutions satisfies Div dP = 0 (sympy on the Cartesian field; the new third
    family, the first two are gradients and curls of harmonic functions) and has the tractions Sigma0 + C1 Sigma1."""
    sp = pytest.importorskip("sympy")
    import scipy.special

    X, Y, Z = sp.symbols("X Y Z", real=True)
    k, nu, C1 = sp.Rational(7, 10), sp.Rational(27, 100), sp.Rational(13, 10)
    lam = 2 * nu / (1 - 2 * nu)
    R = sp.sqrt(X**2 + Y**2)
    c, s = X / R, Y / R
    cos_m, sin_m = {0: 1, 1: c, 2: c * c - s * s}, {0: 0, 1: s, 2: 2 * c * s}
    e_R, e_T, e_Z = sp.Matrix([c, s, 0]), sp.Matrix([-s, c, 0]), sp.Matrix([0, 0, 1])
    point = (0.3, 0.2, 0.1)
    Rn, Tn, Zn = np.hypot(*point[:2]), np.arctan2(point[1], point[0]), point[2]
    for m in (0, 1, 2):
        x = k * R
        I, dI = sp.besseli(m, x), (sp.besseli(m - 1, x) + sp.besseli(m + 1, x)) / 2
        families = [(dI, -m * I / x, -I), (m * I / x, -dI, 0), (R * I, 0, -R * dI - 4 * (1 - nu) * I / k)]
        cols = [0, 2] if m == 0 else [0, 1, 2]
        _, S0, S1, _ = axoplasm_solutions(Rn, 0.7, m, 0.27)
        code = (S0 + 1.3 * S1) * np.exp(0.7 * Rn)  # undo the exponential scaling of ive
        factors = np.array([np.cos(m * Tn) * np.cos(0.7 * Zn), np.sin(m * Tn) * np.cos(0.7 * Zn), np.cos(m * Tn) * np.sin(0.7 * Zn)])
        rows = [0, 2] if m == 0 else [0, 1, 2]
        for j in cols:
            U, V, W = families[j]
            uR, uT, uZ = U * cos_m[m] * sp.cos(k * Z), V * sin_m[m] * sp.cos(k * Z), W * cos_m[m] * sp.sin(k * Z)
            u = uR * e_R + uT * e_T + uZ * e_Z
            G = u.jacobian(sp.Matrix([X, Y, Z]))
            dP = G + G.T + lam * G.trace() * sp.eye(3) - (C1 - 1) * (G.trace() * sp.eye(3) - G.T)
            exprs = [(dP * e_R).dot(e) for e in (e_R, e_T, e_Z)]
            if j == 2:
                exprs += [sum(sp.diff(dP[i, a], v) for a, v in enumerate((X, Y, Z))) for i in range(3)]
            values = np.array(sp.lambdify((X, Y, Z), exprs, cse=True, modules=[{"besseli": scipy.special.iv}, "numpy"])(*point))
            traction = values[:3][rows] / factors[rows]
            assert np.max(np.abs(traction - code[:, cols.index(j)])) <= 1e-13 * np.max(np.abs(code))
            if j == 2:
                assert np.max(np.abs(values[3:])) <= 1e-12


def test_undrained_limit():
    """nu = 1/2 is the undrained core bit for bit; nu -> 1/2 converges to the paper's thresholds linearly in 1/2 - nu."""
    R, k = np.linspace(0.1, 0.9, 5)[:, None], np.geomspace(1e-2, 10.0, 7)
    for m in (0, 1, 3):
        for a, b in zip(axoplasm_solutions(R, k, m), axoplasm_solutions(R, k, m, 0.5)):
            assert np.array_equal(a, b)
    paper, ks = Axon(0.8, 0.5), np.array([0.4, 0.69154358, 0.9])
    for m in (0, 1):
        ref = neutral_mus(paper, Mode(ks, m))
        err = [np.nanmax(np.abs(neutral_mus(paper.replace(poisson=0.5 - d), Mode(ks, m)) / ref - 1)) for d in (1e-10, 1e-12)]
        assert err[1] < 1e-8
        assert err[0] / err[1] == pytest.approx(100.0, rel=1e-2)  # first order in 1/2 - nu
    # the paper's critical point (rho = 0.8, lambda_a = 0.5: 0.6915, 361.49)
    cp, cp_d = critical_point(paper), critical_point(paper.replace(poisson=0.5 - 1e-12))
    assert cp_d.k_cr == pytest.approx(cp.k_cr, rel=1e-8) and cp_d.mu_cr == pytest.approx(cp.mu_cr, rel=1e-8)
    assert cp.mu_cr == pytest.approx(361.48753, rel=1e-7)


def test_routes_agree():
    """Bessel + impedance against collocation in U, V, W at parameters of no paper, every real root, m = 0, 1, 2."""
    axon = Axon(ODD["rho"], ODD["lambda_a"], poisson=ODD["poisson"])
    worst = 0.0
    for m in (0, 1, 2):
        for k in (0.37, 0.9, 1.6):
            route2 = collocation.neutral_values(axon, Mode(k, m), v_max=1e6, v_min=-1e6)
            route1 = neutral_mus(axon, Mode(np.array([k]), m))[0]
            route1 = route1[np.isfinite(route1)]
            assert route1.size == route2.size
            worst = max(worst, np.max(np.abs(route2 / route1 - 1)))
    assert worst < 1e-8
    # the destabilising roots (m = 0), to the digits
    assert marginal_mu(axon, Mode(np.array([0.37, 0.9]))) == pytest.approx([9.57493378, 27.84160822], rel=1e-8)


def _slice_lagrangian(axon: Axon, mu: float, gamma: float, a: float, lam: float) -> float:
    """The long-wave slice: core F = diag(a, a, lam), the incompressible cortex around it, minus p' (J - 1) in the core,
    plus the tension on the current area; by quadrature (independent of ``general.long_wave_hessian``)."""
    B_rr, B_tt, B_zz = active_metric(axon.lambda_theta, axon.lambda_z)
    nu, rho = axon.poisson, axon.rho
    Lam = 2 * nu / (1 - 2 * nu)
    J = a * a * lam
    p = mu * (B_rr - B_tt) * np.log(rho) + gamma
    core = rho**2 / 2 * (0.5 * (2 * a * a + lam * lam - 3 - 2 * np.log(J)) + Lam / 2 * np.log(J) ** 2 - p * (J - 1))

    def cortex(R):
        r = np.sqrt(a * a * rho * rho + (R * R - rho * rho) / lam)
        return mu / 2 * (B_rr * (R / (lam * r)) ** 2 + B_tt * (r / R) ** 2 + B_zz * lam * lam - 3) * R

    outer = np.sqrt(a * a * rho * rho + (1 - rho * rho) / lam)
    return core + quad(cortex, rho, 1.0, epsabs=0, epsrel=1e-13)[0] + gamma * outer * lam


def test_long_wave_limit():
    """k -> 0: the marginal mu(k) tends to the zero of det H (the slice's Hessian), with an O(k^2) error; H is the
    quadrature's; along a = lambda^-1/2 it is the undrained e''(1); the drained critical point is long-wave for
    nu <= 0.45 and finite for nu = 0.49 (rho = 0.9, lambda_a = 0.5)."""
    axon = Axon(ODD["rho"], ODD["lambda_a"], poisson=ODD["poisson"])
    mu, gamma, h = 11.0, 2.0, 1e-4
    L = lambda a, l: _slice_lagrangian(axon, mu, gamma, a, l)
    fd = np.array([[(L(1 + h, 1) - 2 * L(1, 1) + L(1 - h, 1)) / h**2,
                    (L(1 + h, 1 + h) - L(1 + h, 1 - h) - L(1 - h, 1 + h) + L(1 - h, 1 - h)) / (4 * h * h)],
                   [0.0, (L(1, 1 + h) - 2 * L(1, 1) + L(1, 1 - h)) / h**2]])
    fd[1, 0] = fd[0, 1]
    H = general.long_wave_hessian(axon, mu, gamma)
    assert np.max(np.abs(fd - H)) < 1e-6 * np.max(np.abs(H))
    assert (L(1 + h, 1) - L(1 - h, 1)) / (2 * h) == pytest.approx(0.0, abs=1e-6 * np.max(np.abs(H)))  # p' balances the core
    t = np.array([-0.5, 1.0])
    e2 = 1.5 * axon.rho**2 + (1 - axon.rho**2) / 2 * mu * sum(active_metric(axon.lambda_theta, axon.lambda_z)) - gamma / 4
    assert t @ H @ t == pytest.approx(e2, rel=1e-12)

    mu_lw = general.long_wave_active_mu(axon)
    assert mu_lw == pytest.approx(8.68916626, rel=1e-8)
    err = marginal_mu(axon, Mode(np.array([1e-2, 1e-3]))) / mu_lw - 1
    assert 0 < err[1] < 1e-6 and err[0] / err[1] == pytest.approx(100.0, rel=1e-2)  # O(k^2)
    # with a tension, at fixed mu: the general path's Gamma(k -> 0)
    tense = axon.replace(mu=3.0)
    g = general.marginal_values(tense, Mode(np.array([1e-3])), "gamma")[0]
    assert g / general.long_wave_gamma(tense) - 1 == pytest.approx(0.0, abs=2e-6)

    paper = Axon(0.9, 0.5)
    cp = critical_point(paper.replace(poisson=0.3))
    assert cp.regime == "long-wave" and cp.mu_cr == pytest.approx(27.84751879, rel=1e-8)
    cp = critical_point(paper.replace(poisson=0.49))
    assert (cp.k_cr, cp.mu_cr) == pytest.approx((0.57525614, 382.97303316), rel=1e-8)


def test_general_path_and_command_line(capsys):
    """With a vanishing tension the general path meets the pencil (finite k and long-wave); ``--poisson`` reaches the
    linear commands; the finite-element side refuses a drained axon."""
    import json

    from axonbeading.cli import main
    from axonbeading.stretch import stretch_energy

    for nu, ref in ((0.46, (0.22962983, 153.55550496)), (0.3, (0.0, 27.847518788))):
        cp = critical_point(Axon(0.9, 0.5, gamma=1e-9, poisson=nu))
        assert cp.k_cr == pytest.approx(ref[0], rel=1e-7) and cp.mu_cr == pytest.approx(ref[1], rel=1e-7)
    assert main(["critical", "--rho", "0.9", "--lambda-a", "0.5", "--poisson", "0.49", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["poisson"] == 0.49 and out["k_cr"] == pytest.approx(0.57525614, rel=1e-8)
    with pytest.raises(ParameterError, match="undrained"):
        stretch_energy(Axon(0.8, 0.5, mu=2.0, poisson=0.3), 1.0)
