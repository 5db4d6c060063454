"""Onsets in two parameters: ``continuation.branchpoint`` (the generic system, on the quintic pitchfork of
docs/examples/pitchfork_curve.py) and the FEM onset of a cell along a second parameter (``workflows.onset.onset_curve``,
``axonbeading track``) against the engine's located onsets, the normal form at them, and the linear thresholds."""

import json
import math

import numpy as np
import pytest
from _examples import example

from axonbeading.continuation import BranchPointCurve
from axonbeading.model import Axon, Mode
from axonbeading.parameters import ParameterError


def _example():
    return example("pitchfork_curve")


def test_the_branch_point_solve_inverts_the_jacobian_of_the_unfolded_system():
    """``BranchPointCurve.solve`` (elimination with the null direction kept apart) against the Jacobian of
    ``G = (F + xi b, g, c . x - kappa)`` by central differences of its own residual, near the pitchfork, off the
    trivial state (so that every block of the Jacobian is exercised); Newton on ``G`` converges quadratically to
    ``lambda_1 (1 + mu^2)``, ``x = 0``, ``xi = 0``."""
    ex = _example()
    n, mu = 40, 0.3
    q = ex.Quintic(n, mu)
    rng = np.random.default_rng(3)
    q.set_state(1e-3 * rng.standard_normal(n - 1))
    curve = BranchPointCurve(q, 1.02 * ex.lambda_1(n) * (1 + mu * mu), mu, np.sin(math.pi * np.arange(1, n) / n))
    curve.xi, curve.kappa = 1e-4, 0.0  # kappa = c . x on the trivial branch (the random start has another)
    X = curve.get_state()
    for _ in range(3):
        e = rng.standard_normal(X.size)
        t = 1e-6
        curve.set_state(X + t * e)
        rp = curve.residual(mu)
        curve.set_state(X - t * e)
        rm = curve.residual(mu)
        curve.set_state(X)
        curve.factorize(mu)
        back = curve.solve(tuple((a - b) / (2 * t) for a, b in zip(rp, rm)))
        assert np.linalg.norm(back - e) < 1e-5 * np.linalg.norm(e)
    norms = []
    for _ in range(6):
        curve.set_state(X)
        R = curve.residual(mu)
        norms.append(curve.norm(R))
        curve.factorize(mu)
        X = X - curve.solve(R)
    curve.set_state(X)
    assert curve.norm(curve.residual(mu)) < 1e-11 and norms[2] < 1e-2 * norms[1] ** 1.5  # quadratic, not linear
    assert curve.lam == pytest.approx(ex.lambda_1(n) * (1 + mu * mu), rel=1e-12) and abs(curve.xi) < 1e-12
    assert np.abs(q.get_state()).max() < 1e-12


@pytest.fixture(scope="session")
def lambda_a_curve(tmp_path_factory):
    """The onset of the cell of k_cr(0.9, 0.5) continued in lambda_a from 0.5 down to 0.45 (h = 0.1), the normal form at
    each value; and the onset of the same cell at 0.5 by the other route: an event of the engine's one-parameter
    continuation of the straight branch, located to 1e-10 (``fem_onset``)."""
    pytest.importorskip("dolfinx_solver")
    from axonbeading.fem.forms import Discretisation
    from axonbeading.linear import critical_point
    from axonbeading.workflows.onset import fem_onset, onset_curve

    out = tmp_path_factory.mktemp("track")
    axon = Axon(0.9, 0.5)
    mode = critical_point(axon).mode
    summary = onset_curve(axon, "lambda_a", [0.5, 0.475, 0.45], out / "curve", k=mode.k, disc=Discretisation(h=0.1),
                          normal_form=True)
    return summary, fem_onset(axon, mode, Discretisation(h=0.1), out / "located"), out / "curve"


def test_the_continued_onset_is_the_located_onset_and_the_linear_threshold(lambda_a_curve):
    """At lambda_a = 0.5 the continued onset equals the one the engine locates on the straight branch to 1e-9, and its
    C is that of ``validation/criticality.py`` at h = 0.1 (0.740188: the normal form at the located onset, within 3e-4 of
    the FEM branch's fit); along the curve the FEM onset is the linear threshold to 1e-4 (h = 0.1: 2e-5 and less),
    supercritical, lower for a less contracted cortex."""
    summary, located, folder = lambda_a_curve
    (v0, mu0), *_ = summary["onset_curve"]
    assert v0 == 0.5 and mu0 == pytest.approx(located, rel=1e-9)
    assert summary["amplitude_coefficient"][0][1] == pytest.approx(0.740188, rel=1e-5)
    assert [v for v, _ in summary["onset_curve"]] == [0.5, 0.475, 0.45]
    assert all(abs(d) < 1e-4 for d in summary["relative_difference"]) and summary["criticality"] == ["supercritical"] * 3
    assert [m for _, m in summary["onset_curve"]] == sorted(m for _, m in summary["onset_curve"])[::-1]
    assert summary["tricritical"] == []
    rows = (folder / "onset_curve.csv").read_text().splitlines()
    assert rows[0].startswith("lambda_a,k,mu_c,linear_mu") and len(rows) == 4
    assert json.loads((folder / "summary.json").read_text())["onset_curve"] == summary["onset_curve"]


def test_an_onset_on_its_own_mesh_is_the_located_onset(tmp_path):
    """Along rho each value has its own mesh: the Newton solve of the augmented system from the linear threshold
    (``bifurcation_point``) equals the engine's located onset (``fem_onset``) on that mesh to 1e-9 (h = 0.3)."""
    pytest.importorskip("dolfinx_solver")
    from axonbeading.fem.forms import Discretisation
    from axonbeading.workflows.onset import fem_onset, onset_curve

    k = 0.7
    summary = onset_curve(Axon(0.85, 0.5), "rho", [0.85, 0.8], tmp_path / "rho", k=k, disc=Discretisation(h=0.3))
    located = fem_onset(Axon(0.8, 0.5), Mode(k), Discretisation(h=0.3), tmp_path / "located")
    assert summary["onset_curve"][1] == [0.8, pytest.approx(located, rel=1e-9)]
    assert summary["wave_numbers"] == [k, k] and all(abs(d) < 3e-3 for d in summary["relative_difference"])


def test_track_refuses_bad_ranges_in_one_line(tmp_path, capsys):
    """``track``: two ranges, none, or a range past the cell's threshold; ``tricritical``: one tension, or an active
    strain without a threshold: one line naming the parameter, exit 2, before any FEM."""
    from axonbeading.cli import main
    from axonbeading.workflows.onset import onset_curve

    for argv, words in ((["--lambda-a", "0.4:0.5:3", "--gamma", "0:1:2"], "exactly one of"),
                        (["--lambda-a", "0.5"], "exactly one of"),
                        (["--lambda-a", "0.5:0.7:3", "--k", "0.6587"], "lambda_a = 0.7"),
                        (["--lambda-a", "0.4:0.5:3", "--k", "0.6", "--critical-k"], "--critical-k")):
        assert main(["track", "--rho", "0.9", *argv, "--out", str(tmp_path / "t")]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and words in err
    for argv, words in ((["--lambda-a", "0.5", "--gamma", "100"], "--gamma needs a range"),
                        (["--lambda-a", "0.5:1:2", "--gamma", "0:100:3"], "lambda_a = 1")):
        assert main(["tricritical", "--rho", "0.9", *argv, "--out", str(tmp_path / "t")]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and words in err
    with pytest.raises(ParameterError, match="rho = 0.9, lambda_a = 0.7.*k = 0.6587"):
        onset_curve(Axon(0.9, 0.5), "lambda_a", [0.5, 0.7], tmp_path / "u", k=0.6587)
    assert not (tmp_path / "t").exists() and not (tmp_path / "u").exists()


def test_the_onset_turns_abrupt_at_a_tricritical_tension(tmp_path):
    """rho 0.9, lambda_a 0.5, the cell of k = 0.6587, h = 0.3: continued in Gamma from 130 to 135 with the normal form,
    the cubic coefficient changes sign (the engine locates the tricritical tension, 134.21 on this mesh; 134.01 at
    h = 0.2).  The independent route on both sides: the FEM states at fixed amplitudes +-A along the critical mode
    (``fixed_amplitude_states``) lie above mu_c at Gamma = 130 and below it at 135, with
    ``log(mu/mu_c) / A^2 -> -b/a`` to 2e-3 (measured 1e-4 at h = 0.2)."""
    pytest.importorskip("dolfinx_solver")
    from axonbeading.fem.forms import Discretisation
    from axonbeading.workflows.onset import fixed_amplitude_states, onset_curve

    disc = Discretisation(h=0.3)
    summary = onset_curve(Axon(0.9, 0.5), "gamma", [130.0, 135.0], tmp_path, k=0.6587, disc=disc, normal_form=True)
    assert summary["criticality"] == ["supercritical", "subcritical"]
    ((gamma_t, mu_t),) = summary["tricritical"]
    assert 134.0 < gamma_t < 134.5 and summary["onset_curve"][1][1] < mu_t < summary["onset_curve"][0][1]
    for gamma, sign in ((130.0, 1), (135.0, -1)):
        states = fixed_amplitude_states(Axon(0.9, 0.5, gamma=gamma), 0.6587, disc, [0.01, 0.02])
        assert all(sign * (r["mu"] - states["mu_c"]) > 0 for r in states["rows"])
        assert states["extrapolated"] == pytest.approx(states["predicted"], rel=2e-3)


def test_the_onset_in_the_tension_at_the_onset_stiffness_is_the_same_point():
    """A bifurcation point crossed in mu (at Gamma = 130) and in Gamma (at that mu_c) is one point of the (mu, Gamma)
    plane: the onset in the tension at fixed mu returns Gamma = 130 to 1e-9 (h = 0.3, k = 0.6587), with the same cubic
    coefficient (it does not depend on the parameter crossing the point: 2.4e-4 measured, the difference steps' error)."""
    pytest.importorskip("dolfinx_solver")
    from axonbeading.fem.forms import Discretisation
    from axonbeading.workflows.onset import bifurcation_point

    disc = Discretisation(h=0.3)
    in_mu = bifurcation_point(Axon(0.9, 0.5, gamma=130.0), 0.6587, disc, normal_form=True)
    in_gamma = bifurcation_point(Axon(0.9, 0.5, mu=in_mu["mu_c"]), 0.6587, disc, normal_form=True, solve_for="gamma")
    assert in_gamma["gamma_c"] == pytest.approx(130.0, rel=1e-9) and abs(in_gamma["relative_difference"]) < 2e-3
    assert in_gamma["coefficient"] == pytest.approx(in_mu["coefficient"], rel=1e-3) and in_gamma["criticality"] == "supercritical"
