"""Bloch-Floquet and azimuthal stability (fem.bloch, workflows.bloch): each result against a second route."""

import math

import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")

import scipy.linalg as sl  # noqa: E402

from axonbeading.fem.bloch import BlochProblem, replicate_state  # noqa: E402
from axonbeading.fem.forms import Discretisation  # noqa: E402
from axonbeading.fem.geometry import Domain  # noqa: E402
from axonbeading.fem.problem import AxonProblem  # noqa: E402
from axonbeading.linear import critical_point, marginal_mu  # noqa: E402
from axonbeading.model import Axon, Mode  # noqa: E402
from axonbeading.workflows.bloch import bloch_neutral_mu, cell_state, linear_bloch_neutral, straight_state  # noqa: E402

pytestmark = pytest.mark.xdist_group("bloch")  # one worker: the module shares its expensive fixtures


AXON = Axon(0.9, 0.5)
COARSE = Discretisation(h=0.5, imperfection=0.0)


@pytest.fixture(scope="module")
def beaded(tmp_path_factory):
    """A beaded cell at mu = 900 (Delta r ~ 0.4) on the coarsest mesh, from the perfect axon's switched branch."""
    problem = cell_state(AXON, 900.0, tmp_path_factory.mktemp("beaded"), disc=COARSE)
    assert problem.delta_r() > 0.3
    return problem


def _dense_spectrum(bp, theta=0.0):
    """The eigenvalues of the reduced Hessian on the discrete incompressible subspace, dense (null space of the
    pressure rows, LAPACK): no bordering, no SLEPc, no MUMPS."""
    Pr, Pi = bp.prolongation(theta)
    assert abs(Pi).sum() == 0
    A, M = (Pr.T @ bp.K @ Pr).toarray(), (Pr.T @ bp.M @ Pr).toarray()
    p = np.isin(bp.free, bp.pressure)
    u = ~p
    assert np.abs(A[np.ix_(p, p)]).max() == 0.0  # P0 pressure: no pressure-pressure block
    Z = sl.null_space(A[np.ix_(p, u)])
    return sl.eigh(Z.T @ A[np.ix_(u, u)] @ Z, Z.T @ M[np.ix_(u, u)] @ Z, eigvals_only=True)


def test_theta_zero_is_the_periodic_spectrum_less_the_phase_mode(beaded):
    """theta = 0 without the mirror section: the dense spectrum of the periodic cell has the exact zero of the rigid
    translation and the phase mode; the Bloch spectrum is the rest, and its phase mode is the dense one."""
    bp = BlochProblem(beaded, 0).assemble()
    spec = bp.spectrum(0.0, n=6, tol=1e-13)
    dense = _dense_spectrum(bp)
    scale = np.abs(dense).max()
    rigid = int(np.argmin(np.abs(dense)))
    assert abs(dense[rigid]) < 1e-9 * scale
    rest = np.delete(dense, rigid)
    phase = int(np.argmin(np.abs(rest)))  # the near-zero mode of the periodic cell: the translation of the pattern
    assert spec.phase_eigenvalue == pytest.approx(rest[phase], rel=1e-8, abs=1e-10 * scale) and spec.phase_overlap > 0.9
    assert abs(spec.phase_eigenvalue) < 1e-2 * abs(np.delete(rest, phase)).min()
    np.testing.assert_allclose(spec.eigenvalues, np.delete(rest, phase)[:6], rtol=1e-8)
    assert spec.negative_directions == int((np.delete(rest, phase) < 0).sum()) == 0


@pytest.mark.parametrize("cells", [2, 3])
def test_supercell_spectrum_is_the_union_of_the_cell_bloch_spectra(beaded, cells):
    """N cells at theta = 0 hold exactly the cell's Bloch spectra at theta = 2 pi j / N (j and N - j: one complex pair)."""
    sup = AxonProblem(AXON, Domain.cell(beaded.domain.k and Mode(beaded.domain.k), cells), COARSE)
    replicate_state(beaded, sup)
    ss = BlochProblem(sup, 0).assemble().spectrum(0.0, n=10, tol=1e-13)
    cell = BlochProblem(beaded, 0).assemble()
    union = []
    for j in range(cells // 2 + 1):
        s = cell.spectrum(2 * math.pi * j / cells, n=10, tol=1e-13)
        union += list(s.eigenvalues) * (1 if j == 0 or 2 * j == cells else 2)
    np.testing.assert_allclose(ss.eigenvalues, np.sort(union)[:10], rtol=1e-8)
    # the phase mode's eigenvalue is near 0 (-2.9e-3): its round-off is absolute, 3e-11 between the two assemblies with
    # SciPy 1.18 (1e-12 of the spectrum's scale, the first eigenvalues ~ 10)
    assert ss.phase_eigenvalue == pytest.approx(cell.spectrum(0.0, n=2, tol=1e-13).phase_eigenvalue, rel=1e-8, abs=1e-10)


def test_m0_by_the_three_component_route_is_the_axisymmetric_spectrum(beaded):
    """m = 0 through the 3-D Lagrangian (F_0 + dF_m, det F, |cof F N|) equals the axisymmetric forms' Hessian."""
    a, b = BlochProblem(beaded, 0).assemble(), BlochProblem(beaded, 0, three_d=True).assemble()
    for theta in (0.0, 1.0, math.pi):
        sa, sb = a.spectrum(theta, n=5, tol=1e-13), b.spectrum(theta, n=5, tol=1e-13)
        np.testing.assert_allclose(sb.eigenvalues, sa.eigenvalues, rtol=1e-9)
        assert sa.negative_directions == sb.negative_directions


def test_m1_rigid_transverse_translation_is_an_exact_zero_mode(beaded):
    """U_R = 1, U_Theta = -1, U_Z = 0 (a rigid translation across the axis) satisfies the axis and Bloch constraints
    and is in the kernel of the m = 1 Hessian of a beaded state; the constrained spectrum has no eigenvalue near 0."""
    bp = BlochProblem(beaded, 1).assemble()
    t = bp.rigid
    Pr, _ = bp.prolongation(0.0)
    np.testing.assert_array_equal(Pr @ t[bp.free], t)  # an admissible perturbation
    assert np.abs(bp.K @ t).max() < 1e-11 * np.abs(bp.K).max()
    assert t @ (bp.M @ t) > 0
    spec = bp.spectrum(0.0, n=3, tol=1e-12)
    assert spec.constraints == ("rigid translation",) and np.abs(spec.eigenvalues).min() > 1e-3


@pytest.fixture(scope="module")
def necked(tmp_path_factory):
    """A strongly beaded cell at mu = 2000, k = 0.6, on h = 0.2: on the axis at the neck the axoplasm is stretched
    ~9 times (F_RR ~ 0.33) under a pressure ~800 mu_i."""
    return cell_state(AXON, 2000.0, tmp_path_factory.mktemp("necked"), k=0.6, disc=Discretisation(h=0.2))


def _below(bp, sigma):
    """The number of eigenvalues below ``sigma`` at theta = 0 (Sylvester: the inertia of the bordered ``A - sigma B``
    less one per pressure unknown and per border)."""
    import scipy.sparse as sp
    from mpi4py import MPI
    from petsc4py import PETSc

    from axonbeading.fem.bloch import to_petsc
    from axonbeading.fem.solver import LDLSolver

    Pr, _ = bp.prolongation(0.0)
    A, B = Pr.T @ bp.K @ Pr, Pr.T @ bp.M @ Pr
    C = sp.csr_matrix((B @ bp.rigid[bp.free])[:, None])
    K = to_petsc(sp.bmat([[A - sigma * B, C], [C.T, None]], format="csr"))
    K.setOption(PETSc.Mat.Option.SYMMETRIC, True)
    solver = LDLSolver(MPI.COMM_SELF, "test_below_")
    solver.factorize(K)
    return solver.inertia()[0] - bp.n_free_pressure - 1


def test_m1_axis_layer_removes_the_spurious_axis_modes(necked):
    from axonbeading.fem.bloch import to_petsc

    """Issue 24: with U_Theta = -U_R on the axis nodes alone, U_R + U_Theta = O(R) (a smooth field: O(R^2)) on the
    cells at the axis, and the neck's axis nodes carry negative directions below -1e4 (-3.0e4 at h = 0.2, -8.6e4 at
    h = 0.05); tied on every node of those cells (the default), none is below -5e3 (the rest, off the axis, goes
    with refinement: none at h = 0.0707).  The tie holds on those nodes, the rigid translation stays exact."""
    plain, layer = BlochProblem(necked, 1, axis_layer=False).assemble(), BlochProblem(necked, 1).assemble()
    assert _below(plain, -1e4) >= 3 and _below(layer, -5e3) == 0
    u = layer.prolongation(0.0)[0] @ np.random.default_rng(0).standard_normal(layer.free.size)
    (dr, xr), (dt, xt) = layer.components[1], layer.components[2]
    ir, it = layer._axis_cell_dofs(layer.spaces[1]), layer._axis_cell_dofs(layer.spaces[2])
    ir, it = ir[np.lexsort(xr[ir].T)], it[np.lexsort(xt[it].T)]
    np.testing.assert_allclose(xt[it], xr[ir])
    assert (xr[ir, 1] > 0).sum() > np.isclose(xr[:, 1], 0.0).sum()  # more than the axis nodes
    np.testing.assert_array_equal(u[dt[it]], -u[dr[ir]])
    t = layer.rigid
    np.testing.assert_array_equal(layer.prolongation(0.0)[0] @ t[layer.free], t)
    assert np.abs(layer.K @ t).max() < 1e-11 * np.abs(layer.K).max()
    # the lowest eigenvalues, far below 0 (``spectrum``'s shift-and-invert at 0 finds the nearest, positive ones): from
    # a shift below the spectrum, each bracketed by the inertia of K - sigma M (the full spectrum at this state, all
    # 79 negative ones, takes 35 s: measured once, not repeated here)
    import scipy.sparse as sp

    Pr, _ = layer.prolongation(0.0)
    A, B = Pr.T @ layer.K @ Pr, Pr.T @ layer.M @ Pr
    C = sp.csr_matrix((B @ layer.rigid[layer.free])[:, None])
    A, B = sp.bmat([[A, C], [C.T, None]], format="csr"), sp.bmat([[B, None], [None, sp.csr_matrix((1, 1))]], format="csr")
    low, _ = layer._lowest(A, B, to_petsc(A), to_petsc(B), layer.pressure.size + 1, 3, 1e-10, -1.0, False)
    assert len(low) == 3 and low[0] < -1e3 and np.all(np.diff(low) > 0)
    assert [_below(layer, v * (1 + 1e-7)) for v in low] == [0, 1, 2] and _below(layer, low[2] * (1 - 1e-7)) == 3


def test_torsion_axis_layer_removes_the_spurious_axis_modes(necked):
    """Issue 24: the torsion ``U_Theta = R phi`` with ``U_Theta = 0`` on the axis alone lets ``phi`` be a cone there
    (P2: ``U_Theta ~ R^2``), and the neck's first row of nodes off the axis carries negative directions down to
    -6.7e4 on this mesh (-1.1e5 at h = 0.1).  With ``U_Theta / r`` equal on the first two rows (the default) none is below
    -1.2e4 (the lowest -1.0e4; what is left goes with refinement: 44, 10, 3 negative directions at h = 0.1, 0.0707,
    0.05, ``docs/derivations.md``).  The tie holds on every column, and the rotation of the current configuration
    ``U_Theta = R + u_R`` stays in the space and an exact null vector."""
    plain, layer = (BlochProblem(necked, 0, torsion=True, axis_layer=False).assemble(),
                    BlochProblem(necked, 0, torsion=True).assemble())
    assert _below(plain, -2e4) >= 5 and _below(layer, -1.2e4) == 0
    P = layer.prolongation(0.0)[0]
    u = P @ np.random.default_rng(1).standard_normal(layer.free.size)
    dofs, x = layer.components[2]
    r = layer._current_radius()
    columns = {}
    for i in np.argsort(x[:, 1], kind="stable"):
        columns.setdefault(round(float(x[i, 0]), 9), []).append(i)
    assert len(columns) > 20
    for nodes in columns.values():  # the axis node, then the two rows of the layer
        axis, inner, outer = nodes[:3]
        assert abs(x[axis, 1]) < 1e-12 and x[outer, 1] == pytest.approx(2 * x[inner, 1], rel=1e-2)
        assert u[dofs[inner]] / r[inner] == pytest.approx(u[dofs[outer]] / r[outer], rel=1e-12)
    t = layer.rigid
    np.testing.assert_allclose(P @ t[layer.free], t, rtol=0, atol=1e-14)
    assert np.abs(P.T @ (layer.K @ t)).max() < 1e-10 * np.abs(layer.K).max()


def test_straight_axon_bloch_neutral_mu_is_the_linear_min_over_n():
    """The straight axon on a cell of k = 0.6 at the default mesh: the Bloch neutral mu at theta equals the linear
    engine's min_n mu(|k (n + theta/2 pi)|) within 1e-4 (theta = pi: the subharmonic q = k/2)."""
    problem = straight_state(AXON, 0.6)
    for theta in (math.pi / 2, math.pi):
        linear = linear_bloch_neutral(AXON, 0.6, theta)
        fem = bloch_neutral_mu(problem, theta, guess=linear, rtol=1e-7)
        assert abs(fem / linear - 1) < 1e-4, (theta, fem, linear)
    assert linear_bloch_neutral(AXON, 0.6, math.pi) == pytest.approx(float(marginal_mu(AXON, Mode(0.3))), rel=1e-12)


def test_m1_straight_neutral_with_tension_is_the_linear_one():
    """A strong hoop contraction with surface tension has an m = 1 neutral mu at q = 0.3 (linear engine, 3x3 surface
    matrix); the m = 1 FEM problem (3-D Lagrangian, tension on |cof F N|) finds it on a cell of k = 1.2 at
    theta = pi/2 (q = k/4: a complex Bloch wave, with the axis tie U_Theta = -U_R carried across Z = L)."""
    axon = Axon(0.7, lambda_theta=0.4, lambda_z=1.0, gamma=5.0)
    linear = float(marginal_mu(axon, Mode(0.3, 1)))
    problem = straight_state(axon, 1.2)
    fem = bloch_neutral_mu(problem, math.pi / 2, m=1, guess=linear, rtol=1e-7)
    assert abs(fem / linear - 1) < 2e-4, (fem, linear)
    assert float(problem.mu.value) == 1.0 and not problem.get_state().any()  # restored


def test_negative_directions_are_counted_per_bloch_phase():
    """Just past the theta = pi/2 neutral mu: one unstable direction at theta = pi/2 (one complex mode), two at theta = 0
    past the cell's own (cos and sin of q = k), none at theta = pi below its subharmonic threshold."""
    k = critical_point(AXON).k_cr
    problem = straight_state(AXON, k, COARSE)
    bp = BlochProblem(problem, 0)
    problem.mu.value = 1.05 * linear_bloch_neutral(AXON, k, math.pi / 2)
    bp.assemble()
    assert [bp.spectrum(t).negative_directions for t in (0.0, math.pi / 2, math.pi)] == [2, 1, 0]


@pytest.fixture(scope="module")
def balloon(tmp_path_factory):
    from axonbeading.workflows.balloon import run_balloon

    out = tmp_path_factory.mktemp("balloon")
    summary = run_balloon(AXON, [0.55, 0.7], out, mu_max=900.0, disc=Discretisation(h=0.5), thetas=(0.0, math.pi / 2, math.pi),
                          states=2, band_at=(800.0, 900.0), radius="0.5um")
    return out, summary


def test_balloon_table_bands_and_resume(balloon):
    """Every analysed state is past its branch's FEM onset; the band at mu is the stable k among the states at exactly
    that mu; the um spacings are the Ro ones times the radius; a resume recomputes nothing and keeps the table."""
    import csv

    from axonbeading.workflows.balloon import run_balloon

    out, summary = balloon
    rows = list(csv.DictReader(open(out / "balloon.csv")))
    onsets = {p["k"]: p["onset_mu"] for p in summary["per_k"]}
    assert rows and all(float(r["mu"]) > onsets[float(r["k"])] for r in rows)
    assert {800.0, 900.0} <= {round(float(r["mu"]), 6) for r in rows}
    for key, band in summary["bands"].items():
        at = [r for r in rows if abs(float(r["mu"]) / float(key) - 1) < 1e-9]
        assert sorted(band["k_stable"]) == sorted(float(r["k"]) for r in at if r["stable"] == "True")
        if band["k_min"] is not None:
            assert band["spacing_um"] == pytest.approx([0.5 * band["spacing_min"], 0.5 * band["spacing_max"]], rel=1e-12)
    assert (out / "balloon.png").stat().st_size > 0
    before = (out / "k0.55" / "bloch_states.csv").read_text()
    again = run_balloon(AXON, [0.55, 0.7], out, mu_max=900.0, disc=Discretisation(h=0.5), thetas=(0.0, math.pi / 2, math.pi),
                        states=2, band_at=(800.0, 900.0), resume=True)
    assert (out / "k0.55" / "bloch_states.csv").read_text() == before
    assert again["bands"] == {k: {kk: vv for kk, vv in v.items() if kk != "spacing_um"} for k, v in summary["bands"].items()}
    with pytest.raises(ValueError, match="different from the run in .*: thetas"):  # other Bloch phases: refused, named
        run_balloon(AXON, [0.55], out, mu_max=900.0, disc=Discretisation(h=0.5), thetas=(0.0, math.pi), states=2,
                    band_at=(800.0, 900.0), resume=True)


def test_state_from_a_run_folder_is_the_branch_point(balloon, tmp_path):
    """``bloch --run``: the stored state at a branch point, Newton-corrected there, has the branch's Delta r and the
    Bloch stability the balloon recorded for it."""
    import csv

    out, _ = balloon
    row = next(r for r in csv.DictReader(open(out / "k0.55" / "bloch_states.csv")) if abs(float(r["mu"]) - 900.0) < 1e-6)
    problem = cell_state(AXON, 900.0, tmp_path, run=out / "k0.55")
    assert problem.domain.k == 0.55 and problem.disc.h == 0.5
    assert problem.delta_r() == pytest.approx(float(row["delta_r"]), rel=1e-8)
    bp = BlochProblem(problem, 0).assemble()
    lam = min(bp.spectrum(t, n=2).min_eigenvalue for t in (0.0, math.pi / 2, math.pi))
    assert lam == pytest.approx(float(row["min_eigenvalue"]), rel=1e-6)
    with pytest.raises(ValueError, match="within the run's branch"):
        cell_state(AXON, 5000.0, tmp_path, run=out / "k0.55")


def test_bloch_command_line(tmp_path, capsys):
    """The documented command lines: JSON keys and lengths; bad input is one line and exit code 2."""
    import json

    from axonbeading.cli import main

    assert main(["bloch", "--straight", "--rho", "0.9", "--lambda-a", "0.5", "--k", "0.6", "--theta", "3.14159", "--neutral",
                 "--h", "0.5", "--json", "--out", str(tmp_path / "n")]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["theta"] == [3.14159] and len(d["neutral_mu"]) == 1
    assert d["neutral_mu"][0] == pytest.approx(d["linear_neutral_mu"][0], rel=1e-2)  # the coarsest mesh: 5e-3
    assert main(["bloch", "--straight", "--rho", "0.9", "--lambda-a", "0.5", "--k", "0.6", "--mu", "700", "--theta", "0:3.14159:3",
                 "--m", "0", "2", "--torsion", "--h", "0.5", "--json", "--out", str(tmp_path / "s")]) == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["theta"]) == 3 and set(d["m"]) == {"0", "2", "torsion"} and d["m"]["0"]["negative_directions"][0] == 2
    # the straight axon's torsion: the rigid rotation set apart at theta = 0, the twisting waves positive
    assert d["m"]["torsion"]["negative_directions"] == [0, 0, 0] and min(d["m"]["torsion"]["min_eigenvalue"]) > 0
    assert d["stable"] is False and len(d["min_eigenvalue"]) == 3
    for ms in (["1"], ["0", "0"]):  # text output: one m that is not 0, and a repeated m
        assert main(["bloch", "--straight", "--rho", "0.9", "--lambda-a", "0.5", "--k", "0.6", "--mu", "700", "--theta", "0",
                     "--m", *ms, "--h", "0.5", "--out", str(tmp_path / "t")]) == 0
        lines = [x for x in capsys.readouterr().out.splitlines() if x.startswith("m = ")]
        assert len(lines) == 1 and f"m = {ms[0]}  theta = 0" in lines[0]
    for argv, words in ((["--theta", "7"], "theta must be in [0, 6.28319]"), (["--neutral"], "--neutral is for the straight axon"),
                        (["--straight", "--neutral", "--torsion", "--k", "0.6"], "leave out --torsion"),
                        (["--straight"], "--straight needs --mu"),
                        (["--mu", "700", "--run", str(tmp_path / "none")], "not a postbuckle run folder")):
        assert main(["bloch", "--rho", "0.9", "--lambda-a", "0.5", "--h", "0.5", "--out", str(tmp_path / "e"), *argv]) == 2
        err = capsys.readouterr().err.strip()
        assert words in err and len(err.splitlines()) == 1


def test_bloch_mesh_check_sets_a_resolution_limit_apart(tmp_path, capsys):
    """Issue 24: on h = 0.3 the beaded state at mu = 700 (k_cr) has two torsion directions next to the axis (-48.25),
    none on h = 0.3 / sqrt(2) (lowest +16.06; +16.064 on h = 0.2 too): ``bloch`` solves the flagged family again on the
    finer mesh and calls it a resolution limit (``vanished``), so the state is stable; m = 1 has none on either mesh and
    is not re-solved."""
    import json

    from axonbeading.cli import main

    assert main(["bloch", "--rho", "0.9", "--lambda-a", "0.5", "--mu", "700", "--h", "0.3", "--m", "1", "--torsion",
                 "--theta", "0", "--json", "--out", str(tmp_path / "b")]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["m"]["torsion"]["negative_directions"] == [2] and d["m"]["1"]["negative_directions"] == [0]
    check = d["mesh_check"]
    assert check["h"] == pytest.approx(0.3 / math.sqrt(2)) and list(check["families"]) == ["torsion"]
    assert check["families"]["torsion"]["verdict"] == "vanished" and check["families"]["torsion"]["negative_directions"] == [0]
    assert check["families"]["torsion"]["min_eigenvalue"][0] == pytest.approx(16.06, rel=2e-3)
    assert d["stable_on_mesh"] is False and d["stable"] is True
    assert check["delta_r"] == pytest.approx(d["delta_r"], rel=2e-2)  # the same state on both meshes


def test_the_sweep_bloch_task_checks_its_parameters():
    """``sweep --task bloch``: one k per task (the balloon distributed); a fractional state count or a k <= 0 is one
    ParameterError before anything runs."""
    from axonbeading.model import ParameterError
    from axonbeading.workflows.sweep import SweepSpec, check_tasks

    tasks = check_tasks(SweepSpec("bloch", {"rho": [0.9], "lambda_a": [0.5], "k": [0.5, 0.6], "states": [3]}))
    assert [p["k"] for _, p in tasks] == [0.5, 0.6] and tasks[0][1]["states"] == 3
    for grid, words in (({"states": [2.5]}, "states must be an integer >= 1"), ({"k": [0.0]}, "k must be > 0")):
        with pytest.raises(ParameterError, match=words):
            SweepSpec("bloch", {"rho": [0.9], "lambda_a": [0.5], **grid})


def test_torsion_of_a_homogeneous_cylinder_is_its_exact_spectrum():
    """``torsion=True`` on a passive homogeneous cylinder (lambda_a = 1, mu = 1: no prestress but the pressure p = 1):
    the second variation of u_Theta = U(R) cos(q Z) is int [(U' - U/R)^2 + q^2 U^2] R dR (the ``-p d^2 J`` term turns
    |dF|^2 into the shear's), whose eigenfunctions are U = R (lambda = q^2: the sections turn rigidly) and J_1(alpha R)
    with the traction-free condition U'(1) = U(1), i.e. J_2(alpha) = 0 (lambda = alpha^2 + q^2, alpha = j_{2,1} =
    5.1356223).  On a cell of k = 3 at theta = 0: q = 3 twice (9), alpha^2 (q = 0), alpha^2 + 9 twice, q = 6 twice (36);
    the rigid rotation (q = 0, U = R) is the constrained null vector.  Measured: 6e-5 ... 6.2e-4 off at h = 0.2,
    5e-6 ... 5.2e-5 at h = 0.1."""
    from scipy.special import jn_zeros

    a2 = jn_zeros(2, 1)[0] ** 2
    problem = straight_state(Axon(0.9, 1.0, mu=1.0), 3.0, Discretisation(h=0.2))
    s = BlochProblem(problem, 0, torsion=True).spectrum(0.0, n=8)
    assert s.constraints == ("rigid rotation",) and s.negative_directions == 0
    assert s.eigenvalues[:7] == pytest.approx([9.0, 9.0, a2, a2 + 9, a2 + 9, 36.0, 36.0], rel=1e-3)
