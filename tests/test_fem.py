"""Finite-element layer on coarse meshes: exact base state, periodic constraint, onset."""

import math

import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")

from axonbeading.continuation import Settings, run_continuation  # noqa: E402
from axonbeading.fem.axon import AxonFEM, FEMParams, collapse  # noqa: E402
from axonbeading.stability import critical_point, marginal_mu  # noqa: E402

RHO, LA = 0.8, 0.5


@pytest.fixture(scope="module")
def k_cr():
    return critical_point(RHO, LA).k_cr


@pytest.fixture(scope="module")
def perfect(k_cr):
    return AxonFEM(FEMParams(RHO, LA, k_cr, h=0.1, imperfection=0.0))


def test_base_state_is_exact_below_onset(perfect):
    for mu in (1.0, 50.0, 300.0):
        perfect.solve(mu)
        assert abs(perfect.energy() / perfect.reference_energy() - 1.0) < 1e-9
        assert perfect.delta_r() < 1e-10


def test_periodic_prolongation(perfect):
    red = perfect.red
    x_r = red.vector()
    x_r.setArray(np.random.default_rng(0).standard_normal(x_r.getLocalSize()))
    full = perfect.dx_full.duplicate()
    red.expand(x_r, full)
    W, L = perfect.W, perfect.p.length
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


def test_onset_on_coarse_mesh_near_linear_threshold(perfect, k_cr, tmp_path):
    """The smallest eigenvalue of the straight branch crosses zero within 1 % of mu(k) (h = 0.1)."""
    perfect.set_state(np.zeros_like(perfect.get_state()))
    rows, crossings = run_continuation(perfect, Settings(lam_start=340.0, lam_max=370.0, ds=0.02, ds_max=0.03), tmp_path)
    linear = marginal_mu([k_cr], RHO, LA)[0]
    assert len(crossings) == 1
    assert abs(crossings[0] / linear - 1) < 0.01
    assert rows[0]["stable"] is True and rows[-1]["stable"] is False
    text = (tmp_path / "branch.csv").read_text().splitlines()
    assert len(text) == len(rows) + 1 and text[0].startswith("mu,delta_r,energy_ratio")


def test_resume_reproduces_uninterrupted_run(k_cr, tmp_path):
    cfg = Settings(lam_start=100.0, lam_max=300.0, ds=0.3, ds_max=0.3, eigenvalues=False)
    a = AxonFEM(FEMParams(RHO, LA, k_cr, h=0.2))
    full, _ = run_continuation(a, cfg, tmp_path / "full")
    b = AxonFEM(FEMParams(RHO, LA, k_cr, h=0.2))
    part, _ = run_continuation(b, Settings(**{**cfg.__dict__, "max_points": 3}), tmp_path / "part")
    c = AxonFEM(FEMParams(RHO, LA, k_cr, h=0.2))
    rest, _ = run_continuation(c, cfg, tmp_path / "part", resume=True)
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
    bad = _cli("postbuckle", "--rho", "0.8", "--lambda-a", "0.5", "--h", "0.25", "--mu-max", "50", "--out", str(tmp_path / "r"), "--resume")
    assert bad.returncode == 2 and "different" in bad.stderr and "Traceback" not in bad.stderr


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
