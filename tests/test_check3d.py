"""The 3-D check of the azimuthal analysis (issue 24): a 3-D cell's spectrum against the union of the axisymmetric
families (m = 0, torsion, m = 1, 2, 3), on the straight axon (one command-line run, ~20 s).  The beaded state at mu = 2000 is in
``validation/check3d.py`` (minutes)."""

import json

import numpy as np
import pytest

import dolfinx_solver  # noqa: F401  (MPI before dolfinx)

from axonbeading.cli import main  # noqa: E402
from axonbeading.fem.bloch import to_scipy  # noqa: E402
from axonbeading.fem.forms import Discretisation  # noqa: E402
from axonbeading.fem.solid3d import Cell3D  # noqa: E402
from axonbeading.model import Axon, Mode  # noqa: E402
from axonbeading.workflows.check3d import pair_spectra  # noqa: E402


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    """``check3d`` on the straight axon at mu = 20, k = 4, 3-D h = 0.4 (19k unknowns, 12 s; the axisymmetric mesh h = 0.1)."""
    out = tmp_path_factory.mktemp("check3d")
    assert main(["check3d", "--rho", "0.9", "--lambda-a", "0.5", "--k", "4", "--mu", "20", "--h", "0.4", "--out", str(out),
                 "--json"]) == 0
    return json.loads((out / "check3d.json").read_text())


def test_3d_spectrum_of_the_straight_axon_is_the_union_of_the_azimuthal_ones(straight):
    """Every one of the 12 smallest 3-D eigenvalues is paired with an axisymmetric eigenvalue of the azimuthal number
    its eigenvector carries (above 99 % of it); the Z-uniform modes, the lowest of m = 1 and of m = 0, agree to
    0.5 % (measured 0.17 % and 0.15 %), the waves cos 4Z to 5 % (measured up to 4.1 %: a wavelength is 5.6 layers of
    this mesh; on the paper's cell at h = 0.3 every pair is within 0.1 %, ``validation/check3d.py``); the m = 1 ones
    come in pairs (cos and sin); none is negative in either route."""
    s = straight
    assert s["all_paired"] and s["agreement"] < 0.05, s["pairs"]
    assert s["negative_directions_3d"] == 0 and s["negative_directions_axisymmetric"] == 0
    m = s["m_3d"]
    assert m.count("1") % 2 == 0 and m.count("1") >= 4 and {"0", "2", "torsion"} <= set(m), m
    assert min(s["content_3d"]) > 0.99, s["content_3d"]
    for family in ("1", "0"):
        first = next(p for p in s["pairs"] if p["m"] == family)
        assert first["eigenvalue_axisymmetric"] == s["eigenvalues_by_m"][family][0] and first["relative_difference"] < 5e-3
    assert m[0] == "1" and s["eigenvalues_3d"][0] == min(s["eigenvalues_3d"])  # the lowest: bending, in both routes
    assert min(min(v) for v in s["eigenvalues_by_m"].values()) == s["eigenvalues_by_m"]["1"][0]
    assert s["newton_3d"][-1] <= 1e-9 * 20 and s["phase_eigenvalue_3d"] is None
    assert s["energy_3d_per_radian"] == pytest.approx(s["energy_axisymmetric"], rel=1e-3)


def test_check3d_refuses_a_bad_mesh(tmp_path, capsys):
    assert main(["check3d", "--rho", "0.9", "--lambda-a", "0.5", "--mu", "20", "--h", "0.7", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--h" in err[0] and "0.5" in err[0], err


def test_3d_null_vectors_and_pins():
    """On a passive homogeneous cell (lambda_a = 1, mu = 1) the undeformed state is an exact equilibrium (F = I, p = 1):
    the four null vectors (translations, rotation about the axis) are exact null vectors of its periodic Hessian, and
    the pins pick one displacement dof each."""
    cell = Cell3D(Axon(0.9, 1.0, mu=1.0), Mode(4.0), Discretisation(h=0.5, imperfection=0.0))
    assert cell.residual_norm() < 1e-12
    K = cell.P.T @ to_scipy(cell.forms["J"]) @ cell.P
    T = cell.null_vectors()[cell.free]  # periodic: the values at the free dofs are the reduced vectors
    assert np.abs(K @ T).max() < 1e-10 * abs(K).max()
    pins = cell.pins()
    assert len(set(pins.tolist())) == 4 and (pins >= 0).all()


def test_pairing_is_by_rank_within_each_family_and_takes_each_m_eigenvalue_twice():
    pairs = pair_spectra([1.0, 2.2, 1.01, 2.0, 3.0], ["1", "torsion", "1", "torsion", "5"],
                         {"torsion": [2.3, 2.1], "1": [1.005]})
    assert [p[2] for p in pairs] == [1.005, 2.3, 1.005, 2.1, None]
