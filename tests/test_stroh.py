"""The Stroh matrix against an independent symbolic derivation from the strain energy (isotropic and anisotropic Fa)."""

import functools

import numpy as np
import pytest
import sympy as sp

from axonbeading import Axon
from axonbeading.basestate import BaseState
from axonbeading.constitutive import active_metric, strain_energy, tangent_moduli
from axonbeading.linear.stroh import stroh_blocks, stroh_matrix


def cortex_moduli(R, lt, lz, mu):
    return BaseState.of(Axon(0.5, lambda_theta=lt, lambda_z=lz, mu=mu)).cortex_moduli(R)


@functools.lru_cache(maxsize=None)
def symbolic_stroh(m: int):
    """Derive R eta' = N eta with sympy from Psi = mu/2 (tr(Fe^T Fe) - 3) - p (det F - 1).

    Nothing here is shared with the package: the nominal stress is the
    derivative of the energy, linearised about F = I, with Fa = diag(1/(lt lz), lt, lz);
    gradient and divergence are the textbook cylindrical formulas.  Returns a function of
    (R, k, mu, lt, lz, p) giving the 6x6 matrix N for eta = [U, V, W, RS_R, RS_T, RS_Z].
    """
    R, k, mu, lt, lz, p, eps, q = sp.symbols("R k mu lambda_theta lambda_z p epsilon q", positive=True)
    th, z = sp.symbols("theta z", real=True)
    Fs = sp.Matrix(3, 3, lambda i, j: sp.Symbol(f"F{i}{j}"))
    Fa = sp.diag(1 / (lt * lz), lt, lz)
    Fe = Fs * Fa.inv()
    psi = mu / 2 * ((Fe.T * Fe).trace() - 3) - p * (Fs.det() - 1)
    Pfun = sp.Matrix(3, 3, lambda i, j: sp.diff(psi, Fs[i, j]))  # first Piola, P_{i alpha}

    U, V, W, Pp = (sp.Function(n)(R) for n in "UVWP")
    sn = sp.sin(m * th) if m else sp.Integer(1)  # m = 0: V is the torsional mode
    cc, sc, cs = sp.cos(m * th) * sp.cos(k * z), sn * sp.cos(k * z), sp.cos(m * th) * sp.sin(k * z)
    ur, ut, uz = U * cc, V * sc, W * cs
    G = sp.Matrix([
        [sp.diff(ur, R), (sp.diff(ur, th) - ut) / R, sp.diff(ur, z)],
        [sp.diff(ut, R), (sp.diff(ut, th) + ur) / R, sp.diff(ut, z)],
        [sp.diff(uz, R), sp.diff(uz, th) / R, sp.diff(uz, z)],
    ])
    subs = {Fs[i, j]: sp.eye(3)[i, j] + eps * G[i, j] for i in range(3) for j in range(3)}
    dP = sp.Matrix(3, 3, lambda i, j: sp.diff(Pfun[i, j].subs(subs).subs(p, p + eps * q * Pp * cc), eps).subs(eps, 0))
    dP = dP.subs(q, 1)

    def div(T):
        return [
            sp.diff(T[0, 0], R) + sp.diff(T[0, 1], th) / R + sp.diff(T[0, 2], z) + (T[0, 0] - T[1, 1]) / R,
            sp.diff(T[1, 0], R) + sp.diff(T[1, 1], th) / R + sp.diff(T[1, 2], z) + (T[0, 1] + T[1, 0]) / R,
            sp.diff(T[2, 0], R) + sp.diff(T[2, 1], th) / R + sp.diff(T[2, 2], z) + T[2, 0] / R,
        ]

    # p is the base pressure at R; its gradient enters only through d/dR of the tractions,
    # which are unknowns of the Stroh system, so p is held as a local constant below.
    pt = {th: sp.Rational(3, 10), z: sp.Rational(7, 10)}
    fac = [cc.subs(pt), sc.subs(pt), cs.subs(pt)]
    S = [sp.simplify(dP[i, 0].subs(pt) / fac[i]) for i in range(3)]  # tractions S_R, S_T, S_Z
    E = [sp.simplify(e.subs(pt) / fac[i]) for i, e in enumerate(div(dP))]
    inc = sp.simplify((G.trace()).subs(pt) / fac[0])

    d = {f: sp.Symbol(f"d{f.func.__name__}") for f in (U, V, W)}
    Ss = sp.symbols("S_R S_T S_Z")
    sol = sp.solve([inc.subs({sp.diff(f, R): d[f] for f in d})] +
                   [Ss[i] - S[i].subs({sp.diff(f, R): d[f] for f in d}) for i in range(3)],
                   [d[U], d[V], d[W], Pp], dict=True)[0]
    # equilibrium: S_i' = -(E_i - dS_i/dR)
    rest = [sp.expand(E[i] - sp.diff(S[i], R)) for i in range(3)]
    back = {sp.diff(f, R): sol[d[f]] for f in d}
    back[Pp] = sol[Pp]
    dS = [sp.simplify(-r.subs(back)) for r in rest]
    dU = [sol[d[U]], sol[d[V]], sol[d[W]]]
    eta = [U, V, W] + [R * s for s in Ss]
    # R eta' with eta' = [dU, d(R S)/dR = S + R dS]
    rhs = [R * x for x in dU] + [R * (Ss[i] + R * dS[i]) for i in range(3)]
    Nsym = sp.Matrix([[sp.diff(r, e if i < 3 else Ss[i - 3]) / (1 if i < 3 else R) for i, e in enumerate(eta)] for r in rhs])
    return sp.lambdify((R, k, mu, lt, lz, p), Nsym.subs({U: 0, V: 0, W: 0}), "numpy")


@pytest.mark.xdist_group("stroh")  # one worker: the symbolic matrix of each m is derived once for both strains
@pytest.mark.parametrize("m", [0, 1, 2, 3])
@pytest.mark.parametrize("isotropic", [True, False])
def test_stroh_matrix_matches_symbolic_derivation(m, isotropic):
    N_sym = symbolic_stroh(m)
    rng = np.random.default_rng(m + 10 * isotropic)
    for _ in range(4):
        R, k, mu, lt = rng.uniform(0.5, 1.0), rng.uniform(0.1, 3.0), rng.uniform(1, 500), rng.uniform(0.2, 1.0)
        lz = lt if isotropic else rng.uniform(0.2, 1.0)
        moduli = cortex_moduli(R, lt, lz, mu)
        ref = np.array(N_sym(R, k, mu, lt, lz, moduli[3]), dtype=float)
        N = stroh_matrix(R, k, m, moduli, full=True)
        np.testing.assert_allclose(N, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


def test_one_constitutive_source():
    """The package's energy, evaluated symbolically, is the textbook active-strain neo-Hookean energy,
    and its Hessian at F = I is the tangent of the incremental problem."""
    mu, lt, lz = sp.symbols("mu lambda_theta lambda_z", positive=True)
    F = sp.Matrix(3, 3, lambda i, j: sp.Symbol(f"F{i}{j}"))
    Fe = F * sp.diag(1 / (lt * lz), lt, lz).inv()
    textbook = mu / 2 * ((Fe.T * Fe).trace() - 3)
    B = active_metric(lt, lz)
    assert sp.simplify(strain_energy(F, B, mu) - textbook) == 0
    H = sp.hessian(strain_energy(F, B, mu), list(F))
    at_identity = H.subs({F[i, j]: int(i == j) for i in range(3) for j in range(3)})
    diagonal = [sp.simplify(at_identity[3 * i + a, 3 * i + a]) for i in range(3) for a in range(3)]
    expected = [t for i in range(3) for t in tangent_moduli(B, mu)]
    assert all(sp.simplify(a - b) == 0 for a, b in zip(diagonal, expected))
    assert sp.simplify(at_identity - sp.diag(*diagonal)) == sp.zeros(9, 9)


def test_hamiltonian_structure_and_printed_axisymmetric_matrix():
    R, k, mu, la = 0.9, 0.7, 300.0, 0.5
    moduli = cortex_moduli(R, la, la, mu)
    p = moduli[3]
    N1, N2, N3 = stroh_blocks(R, k, 0, moduli)
    np.testing.assert_array_equal(N2, N2.T)
    np.testing.assert_array_equal(N3, N3.T)
    # the printed N1, N2, N3 of App. A (Ro = 1) are correct
    a1 = p * (2 - k**2 * R**2 * p / (la**4 * mu)) + mu * (k**2 * R**2 + la**6 + 1) / la**2
    a2 = k * R * (la**4 * mu + p)
    a3 = k**2 * R**2 * (la**6 * mu + mu + 2 * la**2 * p) / la**2
    np.testing.assert_allclose(N1, [[-1, -k * R], [k * R * p / (la**4 * mu), 0]], rtol=1e-14)
    np.testing.assert_allclose(N2, [[0, 0], [0, 1 / (la**4 * mu)]], rtol=1e-14)
    np.testing.assert_allclose(N3, [[a1, a2], [a2, a3]], rtol=1e-14)
    # J N is symmetric for the symplectic J (Hamiltonian matrix)
    N = stroh_matrix(R, k, 2, cortex_moduli(R, 0.4, 0.7, mu))
    J = np.block([[np.zeros((3, 3)), np.eye(3)], [-np.eye(3), np.zeros((3, 3))]])
    np.testing.assert_allclose(J @ N, (J @ N).T, atol=1e-12 * np.abs(N).max())


def test_cortex_moduli_scale_with_mu():
    """Every cortex modulus is proportional to mu, so N1 is mu-independent, N2 ~ 1/mu, N3 ~ mu."""
    R, k = 0.85, 0.6
    b1 = stroh_blocks(R, k, 1, cortex_moduli(R, 0.4, 0.6, 1.0))
    b7 = stroh_blocks(R, k, 1, cortex_moduli(R, 0.4, 0.6, 7.0))
    np.testing.assert_allclose(b7[0], b1[0], rtol=1e-14)
    np.testing.assert_allclose(b7[1], b1[1] / 7.0, rtol=1e-14)
    np.testing.assert_allclose(b7[2], b1[2] * 7.0, rtol=1e-13)
    assert BaseState.of(Axon(0.8, 0.5, mu=10.0)).axoplasm_moduli()[:3] == (1.0, 1.0, 1.0)
