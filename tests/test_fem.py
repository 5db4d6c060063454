"""Finite-element layer on coarse meshes: exact base state, constraints, onset against the linear engine, restarts, MPI."""

import math

import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")

from axonbeading import Axon, Mode  # noqa: E402
from axonbeading.continuation import NewtonSettings, Settings, continuation  # noqa: E402
from axonbeading.continuation.newton import Correctors  # noqa: E402
from axonbeading.fem.constraints import collapse  # noqa: E402
from axonbeading.fem.forms import Discretisation  # noqa: E402
from axonbeading.fem.geometry import Domain  # noqa: E402
from axonbeading.fem.problem import AxonProblem  # noqa: E402
from axonbeading.linear import critical_point, marginal_mu  # noqa: E402
from axonbeading.workflows.onset import fem_onset  # noqa: E402

pytestmark = pytest.mark.xdist_group("fem")  # one worker: the module shares its expensive fixtures


AXON = Axon(0.8, 0.5)


@pytest.fixture(scope="module")
def k_cr():
    return critical_point(AXON).k_cr


@pytest.fixture(scope="module")
def perfect(k_cr):
    return AxonProblem(AXON, Domain.cell(Mode(k_cr)), Discretisation(h=0.1, imperfection=0.0))


def solve(problem, mu):
    return Correctors(problem, problem.parameter, NewtonSettings()).natural(mu)


def test_base_state_is_exact_below_onset(perfect):
    for mu in (1.0, 50.0, 300.0):
        solve(perfect, mu)
        assert abs(perfect.energy() / perfect.reference_energy() - 1.0) < 1e-9
        assert perfect.delta_r() < 1e-10


def test_parameter_derivative_is_the_derivative_of_the_residual(perfect):
    """dF/dmu from ufl.diff of the one Lagrangian against a central difference of the assembled residual."""
    rng = np.random.default_rng(3)
    x0 = perfect.get_state()
    perfect.set_state(1e-3 * rng.standard_normal(x0.size))
    mu, h = 300.0, 1e-3
    exact = perfect.parameter_derivative(mu).getArray().copy()
    fd = (perfect.residual(mu + h).getArray() - perfect.residual(mu - h).getArray()) / (2 * h)
    perfect.set_state(x0)
    assert np.abs(exact - fd).max() < 1e-7 * np.abs(exact).max()


def test_periodic_prolongation(perfect):
    red = perfect.red
    x_r = red.vector()
    x_r.setArray(np.random.default_rng(0).standard_normal(x_r.getLocalSize()))
    full = perfect._dx.duplicate()
    red.expand(x_r, full)
    W, L = perfect.W, perfect.domain.length
    for c in range(2):
        Vc, m = collapse(W.sub(0).sub(c))
        xy = Vc.tabulate_dof_coordinates()
        left = {round(y, 8): m[i] for i, (z, y, _) in enumerate(xy) if abs(z) < 1e-9}
        right = {round(y, 8): m[i] for i, (z, y, _) in enumerate(xy) if abs(z - L) < 1e-9}
        assert left.keys() == right.keys() and len(left) > 10
        a = full.array
        for y in left:
            assert a[left[y]] == a[right[y]]
            if c == 1 and y == 0.0:
                assert a[left[y]] == 0.0  # axis: u_R = 0


def test_periodic_reduction_equals_the_assembled_periodic_operator(k_cr):
    """P^T J P against R^T J R with R built independently from the dof coordinates (scipy): tie each dof on
    Z = L to the dof of its component on Z = 0 at the same R, drop u_R on the axis and u_Z on Z = 0."""
    import scipy.sparse as sps

    problem = AxonProblem(AXON, Domain.cell(Mode(k_cr)), Discretisation(h=0.3, imperfection=0.0))
    problem.set_state(1e-3 * np.random.default_rng(5).standard_normal(problem.get_state().size))
    A_red = _to_scipy(problem.jacobian(300.0))
    A_full = _to_scipy(problem.J)
    n = A_full.shape[0]
    W, L = problem.W, problem.domain.length
    target = np.arange(n)
    fixed = np.zeros(n, dtype=bool)
    for c in range(2):
        V, m = collapse(W.sub(0).sub(c))
        xy = V.tabulate_dof_coordinates()
        left = {round(y, 8): m[i] for i, (z, y, _) in enumerate(xy) if abs(z) < 1e-9}
        for i, (z, y, _) in enumerate(xy):
            if abs(z - L) < 1e-9:
                target[m[i]] = left[round(y, 8)]
        fixed[m[np.isclose(xy[:, 1], 0.0)] if c == 1 else m[np.isclose(xy[:, 0], 0.0)]] = True
    fixed |= fixed[target]
    free = np.flatnonzero((target == np.arange(n)) & ~fixed)
    col = {d: j for j, d in enumerate(free)}
    rows = [i for i in range(n) if not fixed[i] and target[i] in col]
    R = sps.csr_matrix((np.ones(len(rows)), (rows, [col[target[i]] for i in rows])), shape=(n, len(free)))
    ref = (R.T @ A_full @ R).tocsr()
    assert ref.shape == A_red.shape and len(free) < n - 50
    assert abs(A_red - ref).max() < 1e-12 * abs(ref).max()


def _to_scipy(A):
    import scipy.sparse as sps

    indptr, indices, data = A.getValuesCSR()
    return sps.csr_matrix((data, indices, indptr), shape=A.getSize())


def test_onset_on_coarse_mesh_near_linear_threshold(perfect, k_cr, tmp_path):
    """The smallest eigenvalue of the straight branch crosses zero within 1 % of mu(k) (h = 0.1), located as an event."""
    perfect.set_state(np.zeros_like(perfect.get_state()))
    branch = continuation(perfect, Settings(start=340.0, stop=370.0, ds=0.02, ds_max=0.03), tmp_path, columns=perfect.columns)
    linear = marginal_mu(AXON, Mode(k_cr))
    assert len(branch.events) == 1 and branch.events[0].kind == "bifurcation" and branch.events[0].n_unstable == (0, 1)
    assert abs(branch.bifurcations[0] / linear - 1) < 0.01
    assert branch.points[0]["stable"] is True and branch.points[-1]["stable"] is False
    text = (tmp_path / "branch.csv").read_text().splitlines()
    assert len(text) == len(branch.points) + 1 and text[0].startswith("mu,delta_r,energy_ratio")


def perfect_reduction_is_product(problem) -> bool:
    """``Reduction.reduce_matrix`` of the Jacobian against the explicit product ``P^T J P``, entry for entry."""
    A = problem.jacobian(300.0)
    B = problem.J.PtAP(problem.red.P)
    return all(np.array_equal(a, b) for a, b in zip(A.getValuesCSR(), B.getValuesCSR()))


def test_tethered_axon_onset_is_the_linear_threshold_of_its_admissible_waves(k_cr, tmp_path):
    """A straight axon with sliding ends admits u_R ~ cos(n pi Z/L): its FEM onset is min_n mu(n pi/L) of the
    linear engine (here L = 2 wavelengths, so n = 4 is k_cr itself), and it is exact below onset."""
    L = 2 * 2 * math.pi / k_cr
    problem = AxonProblem(AXON, Domain.tethered(L), Discretisation(h=0.2, imperfection=0.0))
    solve(problem, 300.0)
    # without periodic copies the reduction is a submatrix: the same entries as P^T J P, bit for bit
    assert problem.red._free is not None and perfect_reduction_is_product(problem)
    # up to the quadrature error of the base pressure, which near the ends is not uniform in Z
    assert abs(problem.energy() / problem.reference_energy() - 1.0) < 1e-9 and problem.delta_r() < 1e-7
    n = np.arange(1, 9)
    linear = np.nanmin(marginal_mu(AXON, Mode(n * math.pi / L)))
    assert linear == pytest.approx(critical_point(AXON).mu_cr, rel=1e-12)
    branch = continuation(problem, Settings(start=0.97 * linear, stop=1.03 * linear, ds=0.01, ds_max=0.01), tmp_path)
    assert len(branch.bifurcations) == 1 and abs(branch.bifurcations[0] / linear - 1) < 5e-3


def test_supercell_of_two_cells_has_the_onset_of_one(k_cr, tmp_path):
    """Two periodic wavelengths admit k and k/2; mu(k/2) is far above mu(k), so the straight supercell loses
    stability where one cell does (same mesh size), and its straight state is exact."""
    one = AxonProblem(AXON, Domain.cell(Mode(k_cr)), Discretisation(h=0.25, imperfection=0.0))
    two = AxonProblem(AXON, Domain.cell(Mode(k_cr), cells=2), Discretisation(h=0.25, imperfection=0.0))
    assert two.domain.length == pytest.approx(2 * one.domain.length) and marginal_mu(AXON, Mode(k_cr / 2)) > 2 * critical_point(AXON).mu_cr
    onsets = []
    for name, problem in (("one", one), ("two", two)):
        solve(problem, 300.0)
        assert abs(problem.energy() / problem.reference_energy() - 1.0) < 1e-9
        branch = continuation(problem, Settings(start=340.0, stop=380.0, ds=0.02, ds_max=0.02), tmp_path / name)
        onsets.append(branch.bifurcations[0])
    # the same to the discretisation: the cells along Z are rounded separately (3.5e-6 apart at h = 0.25)
    assert onsets[1] == pytest.approx(onsets[0], rel=2e-5)


def test_fem_onset_recipe(k_cr, tmp_path):
    onset = fem_onset(AXON, Mode(k_cr), Discretisation(h=0.2), tmp_path, window=(0.98, 1.02))
    assert onset is not None and abs(onset / critical_point(AXON).mu_cr - 1) < 5e-3
    assert fem_onset(AXON, Mode(k_cr), Discretisation(h=0.2), tmp_path / "far", window=(0.5, 0.6)) is None


def test_resume_reproduces_uninterrupted_run(k_cr, tmp_path):
    cfg = Settings(start=100.0, stop=300.0, ds=0.3, ds_max=0.3, eigenvalues=False)

    def problem():
        return AxonProblem(AXON, Domain.cell(Mode(k_cr)), Discretisation(h=0.2))

    full = continuation(problem(), cfg, tmp_path / "full").points
    part = continuation(problem(), Settings(**{**cfg.__dict__, "max_points": 3}), tmp_path / "part").points
    rest = continuation(problem(), cfg, tmp_path / "part", resume=True).points
    assert len(part) == 3 and len(rest) == len(full)
    for r1, r2 in zip(full, rest):
        assert r1["mu"] == pytest.approx(r2["mu"], rel=1e-14)
        assert r1["delta_r"] == pytest.approx(r2["delta_r"], rel=1e-8, abs=1e-14)
    assert math.isclose(full[-1]["mu"], 300.0)


def _cli(*args, mpi=None, **kw):
    import subprocess
    import sys
    from pathlib import Path

    exe = str(Path(sys.executable).with_name("axonbeading"))
    cmd = ([str(Path(sys.executable).with_name("mpirun")), "-n", str(mpi)] if mpi else []) + [exe, *args]
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def _branch(path):
    import csv

    with open(path / "branch.csv") as f:
        return [(float(r["mu"]), float(r["delta_r"]), r["stable"]) for r in csv.DictReader(f)]


def test_postbuckle_cli_json_and_bad_input(tmp_path):
    import json

    p = _cli("postbuckle", "--rho", "0.8", "--lambda-a", "0.5", "--h", "0.3", "--mu-max", "50", "--save-at", "20", "--out", str(tmp_path / "r"),
             "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    import re

    saved = float(re.search(r'Time Value="([^"]+)"', (tmp_path / "r" / "state_mu20.xdmf").read_text()).group(1))
    assert 20 <= saved < 20 * math.exp(0.2) * 1.0001  # the first point at or beyond mu = 20 (steps <= 0.2 in log mu)
    assert {"onset_mu", "linear_mu", "k", "branch_csv"} <= set(d)
    assert d["k"] == pytest.approx(0.6915435833, rel=1e-9) and d["onset_mu"] is None  # mu = 50 is far below onset
    assert (tmp_path / "r" / "final_state.xdmf").exists() and (tmp_path / "r" / "profiles.npz").exists()
    bad = _cli("postbuckle", "--rho", "0.8", "--lambda-a", "0.5", "--h", "0", "--out", str(tmp_path / "x"))
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1 and "h must be" in bad.stderr
    for option, value, word in (("--h", "0.25", "h ("), ("--ds", "0.1", "ds (")):  # the mesh (params.json), the step (run.json)
        bad = _cli("postbuckle", "--rho", "0.8", "--lambda-a", "0.5", "--h", "0.3", "--mu-max", "50", option, value, "--out",
                   str(tmp_path / "r"), "--resume")
        assert bad.returncode == 2 and "different from the run" in bad.stderr and word in bad.stderr, bad.stderr
        assert len(bad.stderr.strip().splitlines()) == 1
    # neutral below mu = 1: the error says --mu-min, and --mu-min 0 runs at the true critical wave number
    bad = _cli("postbuckle", "--rho", "0.8", "--lambda-a", "0.12", "--out", str(tmp_path / "s"))
    assert bad.returncode == 2 and "--mu-min" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
    p = _cli("postbuckle", "--rho", "0.8", "--lambda-a", "0.12", "--mu-min", "0", "--h", "0.3", "--mu-max", "1.5", "--out",
             str(tmp_path / "s"), "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)  # the true threshold (test_linear: by collocation too)
    assert d["k"] == pytest.approx(0.4216623228, rel=1e-8) and d["linear_mu"] == pytest.approx(0.990003962, rel=1e-8)


def test_resume_after_sigkill_and_mpi_give_the_same_branch(tmp_path):
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    args = ["postbuckle", "--rho", "0.8", "--lambda-a", "0.5", "--h", "0.3", "--mu-max", "420", "--ds", "0.25"]
    ref = _cli(*args, "--out", str(tmp_path / "ref"))
    assert ref.returncode == 0, ref.stderr
    exe = str(Path(sys.executable).with_name("axonbeading"))
    proc = subprocess.Popen([exe, *args, "--out", str(tmp_path / "killed")], stderr=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
    csv_file = tmp_path / "killed" / "branch.csv"
    t0 = time.time()
    while time.time() - t0 < 120 and (not csv_file.exists() or len(csv_file.read_text().splitlines()) < 12):
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    again = _cli(*args, "--out", str(tmp_path / "killed"), "--resume")
    assert again.returncode == 0, again.stderr
    a, b = _branch(tmp_path / "ref"), _branch(tmp_path / "killed")
    assert len(a) == len(b)
    for (m1, d1, s1), (m2, d2, s2) in zip(a, b):
        assert m1 == pytest.approx(m2, rel=1e-12) and d1 == pytest.approx(d2, rel=1e-7, abs=1e-12) and s1 == s2
    par = _cli(*args, "--out", str(tmp_path / "mpi"), mpi=2)
    assert par.returncode == 0, par.stderr
    c = _branch(tmp_path / "mpi")
    assert len(c) == len(a)
    for (m1, d1, s1), (m2, d2, s2) in zip(a, c):
        assert m1 == pytest.approx(m2, rel=1e-10) and d1 == pytest.approx(d2, rel=1e-6, abs=1e-10) and s1 == s2


def test_onset_from_branch():
    """The located bifurcation if any; else the vertex of the parabola in log mu through the dip of the
    smallest eigenvalue (exact for a parabolic dip); None without a pronounced dip."""
    from axonbeading.workflows.postbuckle import onset_from_branch

    mu = np.geomspace(300.0, 500.0, 12)
    dip = [{"mu": m, "min_eigenvalue": 0.5 * math.log(m / 400.0) ** 2 + 1e-4} for m in mu]
    assert onset_from_branch(dip, []) == pytest.approx(400.0, rel=1e-10)
    assert onset_from_branch(dip, [401.5, 420.0]) == 401.5
    falling = [{"mu": m, "min_eigenvalue": 1.0 - m / 600.0} for m in mu]  # still falling at the end: onset not reached
    assert onset_from_branch(falling, []) is None
    shallow = [{"mu": m, "min_eigenvalue": 1.0 + 0.01 * math.log(m / 400.0) ** 2} for m in mu]  # no pronounced dip
    assert onset_from_branch(shallow, []) is None
    assert onset_from_branch(dip[:2], []) is None


TENSE = Axon(0.8, lambda_theta=0.5, lambda_z=0.6, gamma=4.0)


@pytest.fixture(scope="module")
def tense():
    cp = critical_point(TENSE)
    return cp, AxonProblem(TENSE, Domain.cell(cp.mode), Discretisation(h=0.1, imperfection=0.0))


def test_tense_anisotropic_straight_axon_is_exact(tense):
    """With the surface energy Gamma int r |F t| dS and the tension in the base pressure, the straight axon is an
    exact discrete solution: E_num/E_th = 1 (elastic + Gamma x area), no radial displacement."""
    cp, problem = tense
    for mu in (1.0, 50.0, 0.9 * cp.mu_cr):
        solve(problem, mu)
        assert abs(problem.energy() / problem.reference_energy() - 1.0) < 1e-9
        assert problem.delta_r() < 1e-10


def test_gamma_derivative_is_the_derivative_of_the_residual(k_cr):
    """dF/dGamma (ufl.diff on the tension) against a central difference, on a displaced state."""
    problem = AxonProblem(TENSE.replace(mu=200.0), Domain.cell(Mode(k_cr)), Discretisation(h=0.2, imperfection=0.0),
                          parameter="gamma")
    assert problem.columns[0] == "gamma" and problem.parameter.scale == "linear"
    problem.set_state(1e-3 * np.random.default_rng(5).standard_normal(problem.get_state().size))
    g, h = 4.0, 1e-3
    exact = problem.parameter_derivative(g).getArray().copy()
    fd = (problem.residual(g + h).getArray() - problem.residual(g - h).getArray()) / (2 * h)
    assert np.abs(exact - fd).max() < 1e-7 * np.abs(exact).max()


def test_tense_anisotropic_onset_against_the_linear_engine(tense, tmp_path):
    """FEM onset at k_cr against the general path's mu_cr within 1e-4 (h = 0.05: -7.9e-5; -4.5e-5 at the default h, measured)."""
    cp, _ = tense
    onset = fem_onset(TENSE, cp.mode, Discretisation(h=0.05), tmp_path, window=(0.98, 1.02))
    assert abs(onset / cp.mu_cr - 1) < 1e-4
