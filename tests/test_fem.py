"""Finite-element layer on coarse meshes: exact base state, periodic constraint, onset."""

import math

import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")

from axonbeading.continuation import Settings, run_continuation  # noqa: E402
from axonbeading.fem.axon import AxonFEM, FEMParams  # noqa: E402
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
        Vc, m = W.sub(0).sub(c).collapse()
        m = np.asarray(m[0] if len(m) == 1 and np.ndim(m[0]) else m)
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
