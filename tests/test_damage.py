"""A damaged stretch of axon (issue 9, the model layer): damage profiles, and the straight axon with an axoplasm
modulus that varies along it, which must stay an exact discrete solution."""

import math

import numpy as np
import pytest

from axonbeading import Axon
from axonbeading.damage import DamageProfile
from axonbeading.model import ParameterError


def test_profiles_and_their_validation():
    front = DamageProfile(60.0, 100.0, 2000.0, "front", position=30.0, width=4.0)
    assert front.mu([0.0, 30.0, 60.0])[0] == pytest.approx(100.0, rel=1e-5)
    assert front.mu(30.0) == pytest.approx(100.0 / (1 - 0.5 * (1 - 100 / 2000)), rel=1e-14)
    assert front.mu(60.0) == pytest.approx(2000.0, rel=1e-5)
    lesion = DamageProfile(60.0, 100.0, 500.0, "lesion", position=20.0, width=3.0)
    assert lesion.mu(20.0) == pytest.approx(500.0, rel=1e-14) and lesion.mu(50.0) == pytest.approx(100.0, rel=1e-12)
    ramp = DamageProfile(60.0, 100.0, 500.0, "ramp", position=10.0, end=20.0)
    assert ramp.mu([5.0, 20.0, 30.0]).tolist() == pytest.approx([100.0, 500.0, 500.0], rel=1e-14)
    assert DamageProfile(10.0, 100.0, 300.0, "uniform").mu(3.0) == pytest.approx(300.0, rel=1e-14)
    custom = DamageProfile(10.0, 100.0, 300.0, shape=lambda z: (np.asarray(z) > 5).astype(float))
    assert custom.mu([1.0, 9.0]).tolist() == pytest.approx([100.0, 300.0])
    for kwargs, word in [(dict(kind="front", position=30.0, width=0.0), "width"), (dict(kind="front", position=70.0, width=2.0), "position"),
                         (dict(kind="lesion", position=-1.0, width=2.0), "position"), (dict(kind="ramp", position=20.0, end=10.0), "end"),
                         (dict(kind="spiral"), "profile"), (dict(kind="front", width=2.0), "position")]:
        with pytest.raises(ParameterError, match=word):
            DamageProfile(60.0, 100.0, 500.0, **kwargs)
    with pytest.raises(ParameterError, match="mu"):
        DamageProfile(60.0, 100.0, float("nan"))
    with pytest.raises(ParameterError, match=r"H\(Z\) must be finite and in \[0, 1\]"):
        DamageProfile(60.0, 100.0, 500.0, shape=lambda z: 2.0 * np.ones_like(z))


def test_a_callable_damage_shape_on_the_finite_elements():
    """A callable H(Z) (the Python API) is interpolated on the mesh: the straight axon stays exact (E_num/E_th = 1 to
    1e-9), and with the tanh front given as a callable the energy of a displaced state is the built-in front's to the
    interpolation error (P2 of a front of width 2 at h = 0.25)."""
    pytest.importorskip("dolfinx_solver")
    from axonbeading.continuation import NewtonSettings
    from axonbeading.continuation.newton import Correctors

    L = 20.0
    front = DamageProfile(L, 100.0, 600.0, "front", position=10.0, width=2.0)
    custom = DamageProfile(L, 100.0, 600.0, shape=lambda z: 0.5 * (1 + np.tanh((np.asarray(z) - 10.0) / 2.0)))
    problems = [_tethered(Axon(0.8, 0.5, mu=100.0), L, p, parameter="mu_damaged") for p in (front, custom)]
    Correctors(problems[1], problems[1].parameter, NewtonSettings()).natural(600.0)
    assert abs(problems[1].energy() / problems[1].reference_energy() - 1.0) < 1e-9 and problems[1].delta_r() < 1e-7
    x = 1e-2 * np.random.default_rng(5).standard_normal(problems[0].get_state().size)
    energies = []
    for p in problems:
        p.set_state(x)
        p.residual(600.0)
        energies.append(p.energy())
    assert energies[1] == pytest.approx(energies[0], rel=1e-4) and energies[1] != energies[0]


def _tethered(axon, length, profile, h=0.25, **kw):
    from axonbeading.fem.forms import Discretisation
    from axonbeading.fem.geometry import Domain
    from axonbeading.fem.problem import AxonProblem

    return AxonProblem(axon, Domain.tethered(length), Discretisation(h=h, imperfection=0.0), axoplasm_modulus=profile, **kw)


def test_damaged_straight_axon_is_an_exact_discrete_solution():
    """A tanh front of damage along a tethered axon: with p = mu_i(Z) + mu_h A log(rho), the straight axon is exact
    (E_num/E_th = 1 to 1e-9; Delta r, the discretisation of the cortex's base state, < 1e-8: measured 2.7e-10, 5e-9)."""
    pytest.importorskip("dolfinx_solver")
    from axonbeading.continuation import NewtonSettings
    from axonbeading.continuation.newton import Correctors

    L = 20.0
    for h in (0.25, 0.5):  # at least two cells across the cortex: with one (h = 0.3 before), E_num/E_th - 1 = 1.5e-8
        problem = _tethered(Axon(0.8, 0.5), L, DamageProfile(L, 100.0, 600.0, "front", position=10.0, width=2.0), h=h)
        Correctors(problem, problem.parameter, NewtonSettings()).natural(100.0)
        assert abs(problem.energy() / problem.reference_energy() - 1.0) < 1e-9 and problem.delta_r() < 1e-8


def test_uniform_damage_is_the_homogeneous_axon_rescaled():
    """Uniform damage (cortex mu_h, axoplasm mu_h/mu_d) is the homogeneous axon at mu = mu_d with every modulus
    scaled by s = mu_h/mu_d: the constrained Hessian's eigenvalues scale by s (an independent route: the scaling)."""
    pytest.importorskip("dolfinx_solver")
    L, mu_h, mu_d = 2 * 2 * math.pi / 0.6915435833, 100.0, 350.0
    damaged = _tethered(Axon(0.8, 0.5), L, DamageProfile(L, mu_h, mu_d, "uniform"))
    homogeneous = _tethered(Axon(0.8, 0.5), L, None)
    damaged.factorize(mu_h)
    homogeneous.factorize(mu_d)
    ev_d, ev_h = damaged.stability().eigenvalues, homogeneous.stability().eigenvalues
    np.testing.assert_allclose(np.sort(ev_d), (mu_h / mu_d) * np.sort(ev_h), rtol=1e-8)
    assert damaged.stability().n_unstable == homogeneous.stability().n_unstable


def test_deepening_a_uniform_damage_reaches_the_linear_onset(tmp_path):
    """Continuation in the damaged level mu_d (the `deepen` run) of a uniform damage on a tethered axon with sliding ends:
    the first bifurcation is the linear threshold of its admissible waves, min_n mu(n pi / L) (L = 2 critical wavelengths)."""
    pytest.importorskip("dolfinx_solver")
    from axonbeading.continuation import Settings, continuation
    from axonbeading.linear import critical_point, marginal_mu

    from axonbeading import Mode

    axon = Axon(0.8, 0.5, mu=100.0)
    cp = critical_point(axon.replace(mu=None))
    L = 2 * 2 * math.pi / cp.k_cr
    n = np.arange(1, 9)
    linear = float(np.nanmin(marginal_mu(axon.replace(mu=None), Mode(n * math.pi / L))))
    problem = _tethered(axon, L, DamageProfile(L, 100.0, 0.97 * linear, "uniform"), h=0.2, parameter="mu_damaged")
    assert problem.columns[0] == "mu_damaged" and problem.parameter.scale == "log"
    branch = continuation(problem, Settings(start=0.97 * linear, stop=1.03 * linear, ds=0.01, ds_max=0.01), tmp_path)
    assert len(branch.bifurcations) == 1 and abs(branch.bifurcations[0] / linear - 1) < 5e-3


def test_front_parameter_derivatives_are_the_derivatives_of_the_residual():
    """dF/dmu_d and dF/dZ_f (ufl.diff on the profile's constants) against central differences, on a displaced state."""
    pytest.importorskip("dolfinx_solver")
    L = 20.0
    profile = DamageProfile(L, 100.0, 600.0, "front", position=10.0, width=2.0)
    for name, value, h in (("mu_damaged", 600.0, 1e-2), ("front", 10.0, 1e-4)):
        problem = _tethered(Axon(0.8, 0.5, mu=100.0), L, profile, parameter=name)
        problem.set_state(1e-3 * np.random.default_rng(2).standard_normal(problem.get_state().size))
        exact = problem.parameter_derivative(value).getArray().copy()
        fd = (problem.residual(value + h).getArray() - problem.residual(value - h).getArray()) / (2 * h)
        assert np.abs(exact - fd).max() < 1e-6 * np.abs(exact).max()


def test_find_beads_on_synthetic_surfaces():
    from axonbeading.damage import find_beads

    z = np.linspace(0.0, 60.0, 3001)
    b = find_beads(z, 1.0 + 0.2 * np.cos(2 * np.pi * z / 10.0))  # beads at 0, 10, ..., 60 (the ends are symmetry planes)
    assert b.count == 7 and np.allclose(b.positions, np.arange(0, 61, 10), atol=0.03)
    assert np.allclose(b.spacings, 10.0, atol=0.05) and np.allclose(b.delta_r, 0.4, atol=1e-3)
    assert np.allclose(b.necks, np.arange(5, 60, 10), atol=0.03) and np.allclose(b.neck_radii, 0.8, atol=1e-6)
    # beads only where the damage is (a front at z = 30), below-threshold ripples ignored
    r = 1.0 + 0.1 * np.cos(2 * np.pi * z / 8.0) * (z > 30) + 1e-5 * np.cos(2 * np.pi * z / 3.0)
    b = find_beads(z, r)
    assert b.count >= 3 and np.all(b.positions > 30.0) and np.allclose(b.spacings, 8.0, atol=0.05)
    assert find_beads(z, np.ones_like(z) + 1e-6 * np.sin(z)).count == 0
    # a uniform train on a tethered axon: the beads at the ends are halves (the ends are symmetry planes)
    b = find_beads(z, 1.0 + 0.2 * np.cos(2 * np.pi * z / 10.0))
    assert b.half.tolist() == [True] + [False] * 5 + [True] and b.full == 5
    b = find_beads(z, 1.0 - 0.2 * np.cos(2 * np.pi * z / 12.0))  # necks at the ends, beads at 6, 18, ..., 54: none a half
    assert b.count == b.full == 5 and np.allclose(b.necks[[0, -1]], [0.0, 60.0], atol=0.03)


@pytest.mark.xdist_group("damage")  # on the worker that ran the README example
def test_damage_command_json_and_beads_csv(readme_damage):
    """`axonbeading damage ... --json`: the keys scripts rely on, beads.csv beside branch.csv, the figures and the report."""
    import csv

    out, d = readme_damage
    assert {"onset", "onset_position", "linear_onset", "n_beads", "bead_positions", "bead_spacings", "end_beads", "branch_csv",
            "beads_csv"} <= set(d)
    assert d["linear_onset"] < d["onset"] < 450 and d["n_beads"] == len(d["bead_positions"]) >= 2
    assert d["onset_position"] > 18.0
    for stem in ("kymograph", "spacing", "revolved"):
        assert (out / f"{stem}.png").stat().st_size > 5000 and (out / f"{stem}.pdf").exists()
    assert (out / "animation.gif").read_bytes()[:6] == b"GIF89a"
    report = (out / "report.md").read_text()
    assert f"| {d['onset']:.8g} |" in report and f"{d['n_beads']} beads (1 of them half a bead at a sliding end" in report
    assert "![revolved](revolved.png)" in report and (out / "report.html").read_text().count("data:image/") >= 4
    rows = list(csv.DictReader(open(d["beads_csv"])))
    assert rows and list(rows[0]) == ["point", "mu_damaged", "bead", "z", "r", "delta_r", "spacing", "half"]
    assert max(int(r["point"]) for r in rows) < len(list(csv.DictReader(open(d["branch_csv"]))))


@pytest.mark.xdist_group("damage")  # on the worker that ran the README example
def test_a_damage_front_beads_the_damaged_side(readme_damage):
    """Deepening a tanh front (Z_f = L/2, w = 2) on a tethered axon of 4 critical wavelengths (the README example): the
    straight axon loses stability later than under a uniform damage (only half of it is damaged), and past onset the
    beads stand on the damaged side, the largest at the growth cone."""
    from axonbeading.damage import find_beads

    out, d = readme_damage
    assert 361.4875317 < d["onset"] < 450.0  # the uniform damage's onset is min_n mu(n pi/L) = mu_cr = 361.4875317
    with np.load(out / "profiles.npz") as f:
        outer = f["outer"][-1]
    beads = find_beads(outer[:, 0], outer[:, 1])
    assert beads.count >= 2 and np.all(beads.positions > 18.0 - 2 * 2.0)
    assert beads.delta_r.max() == pytest.approx(beads.delta_r[-1]) and beads.positions[-1] == pytest.approx(36.0, abs=0.5)


@pytest.mark.xdist_group("damage")  # on the worker that ran the README example
def test_the_shoulder_of_a_front_is_no_bead(readme_damage):
    """The README example at mu_d = 600: the front's shoulder (a local maximum of r near Z = 17.4, just above the healthy
    radius) is not a bead: its prominence within the axon (above the healthy stretch) is below the threshold, which the
    mirror about Z = 0 used to hide by reaching across the healthy stretch to the mirrored neck.  Two beads: one at
    Z = 25.8 and half a bead at the growth-cone end (a sliding end is a symmetry plane)."""
    from scipy.signal import find_peaks, peak_prominences

    from axonbeading.damage import find_beads

    out, d = readme_damage
    with np.load(out / "profiles.npz") as f:
        z, r = f["outer"][-1][:, 0], f["outer"][-1][:, 1]
    b = find_beads(z, r)
    assert b.count == d["n_beads"] == 2 and b.full == 1 and b.half.tolist() == [False, True]
    assert b.positions[0] == pytest.approx(25.84, abs=0.05) and d["end_beads"] == pytest.approx([36.0])
    shoulder = [p for p in find_peaks(r)[0] if 15.0 < z[p] < 20.0]  # the local maximum is there ...
    assert len(shoulder) == 1 and r[shoulder[0]] > r[z < 10].max()
    prominence = peak_prominences(r, shoulder)[0][0]  # ... with a prominence within the axon below the threshold
    mirrored = np.concatenate([r[:0:-1], r])  # the old rule: the profile mirrored about Z = 0
    assert prominence < 0.1 * np.ptp(r) < peak_prominences(mirrored, [shoulder[0] + r.size - 1])[0][0]


@pytest.mark.parametrize("extra, word", [
    (["--profile", "front", "--mu-damaged", "500", "--front", "18", "--width", "0"], "width"),
    (["--profile", "front", "--mu-damaged", "500", "--front", "50", "--width", "2"], "position"),
    (["--profile", "front", "--mu-damaged", "50", "--front", "18", "--width", "2"], "mu_damaged > mu_healthy"),
    (["--profile", "lesion", "--mu-damaged", "500", "--centre", "18", "--width", "nan"], "width"),
    (["--profile", "uniform"], "--mu-damaged"),
    (["--profile", "front", "--mu-damaged", "500", "--front", "18", "--width", "2", "--continue", "advance", "--front-stop", "20"], "advance"),
])
def test_damage_command_bad_input(capsys, tmp_path, extra, word):
    from axonbeading.cli import main

    code = main(["damage", "--rho", "0.8", "--lambda-a", "0.5", "--mu-healthy", "100", "--length", "36", "--out", str(tmp_path), *extra])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and word in err[0], err


def test_damage_shorter_than_a_wavelength_is_refused(capsys, tmp_path):
    from axonbeading.cli import main

    code = main(["damage", "--rho", "0.8", "--lambda-a", "0.5", "--mu-healthy", "100", "--mu-damaged", "500", "--profile", "uniform",
                 "--length", "5", "--out", str(tmp_path)])
    assert code == 2 and "shorter than a critical wavelength" in capsys.readouterr().err


@pytest.mark.xdist_group("damage")  # on the worker that ran the README example
def test_damage_resume_keeps_the_branch_and_refuses_other_parameters(readme_damage, tmp_path, capsys):
    """A resume of a finished run gives its numbers again; another --width (the profile) or another --ds (the
    continuation settings, run.json) is refused in one line naming it."""
    import json
    import shutil

    from axonbeading.cli import main

    out, first = readme_damage
    folder = tmp_path / "run"
    shutil.copytree(out, folder)
    from conftest import README_DAMAGE

    argv = [*README_DAMAGE, "--out", str(folder)]
    assert main(argv + ["--resume"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["onset"] == first["onset"] and again["bead_positions"] == first["bead_positions"]
    for option, value, word in (("--width", "3", "width"), ("--ds", "0.05", "ds")):
        changed = list(argv)
        if option in changed:
            changed[changed.index(option) + 1] = value
        else:
            changed += [option, value]
        assert main(changed + ["--resume"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "different from the run" in err[0] and word in err[0], err


def test_bead_history_and_view_points():
    """Events of a synthetic run: beads appear one by one at fixed places, then two merge; the default views spread
    past the onset (log-spaced in mu_d), and ``at`` picks the first point at or past each value."""
    from axonbeading.damage import bead_history
    from axonbeading.workflows.damage import view_points

    z = np.linspace(0.0, 40.0, 2001)
    bump = lambda c: 0.1 * np.exp(-((z - c) / 1.5) ** 2)  # noqa: E731
    shapes = [1 + 0 * z, 1 + bump(40), 1 + bump(40), 1 + bump(40) + bump(30), 1 + bump(40) + bump(30.2) + bump(20), 1 + bump(40) + bump(25)]
    outers = np.array([np.c_[z, r] for r in shapes])
    events = bead_history(np.arange(6.0), outers, "mu_damaged")
    assert [(e["count_before"], e["count"]) for e in events] == [(0, 1), (1, 2), (2, 3), (3, 2)]
    assert events[0]["new_beads"] == pytest.approx([40.0], abs=0.02) and events[1]["new_beads"] == pytest.approx([30.0], abs=0.02)
    assert events[2]["largest_move"] == pytest.approx(0.2, abs=0.03)
    values = np.geomspace(100.0, 1000.0, 41)
    assert view_points(values, 100.0, 2) == [20, 40] and view_points(values, None, 1) == [40]
    assert view_points(values, 100.0, at=[150.0, 5000.0]) == [8, 40]
    assert view_points(values[::-1], None, 2, at=[500.0]) == [13]  # 1000 x 10^(-i/40) <= 500 from i = 13


def _front_branch(tmp, amplitude=0.02, sign=1):
    """The README example's branch (``run_damage``'s settings) with another switching amplitude or side."""
    from axonbeading.continuation import NewtonSettings, Settings, continuation
    from axonbeading.continuation.newton import Correctors
    from axonbeading.damage import find_beads

    start = 100.0 * (1 + 1e-6)
    problem = _tethered(Axon(0.8, 0.5, mu=100.0), 36.0, DamageProfile(36.0, 100.0, start, "front", position=18.0, width=2.0),
                        h=0.3, parameter="mu_damaged", mode_sign=sign)
    Correctors(problem, problem.parameter, NewtonSettings()).natural(start)
    branch = continuation(problem, Settings(start=start, stop=600.0, ds=0.1, ds_max=0.1, method="arclength", easy_iterations=5,
                                            switch_amplitude=amplitude, max_points=2000), tmp)
    outer = problem.curve("outer")
    return branch, find_beads(outer[:, 0], outer[:, 1])


@pytest.mark.xdist_group("damage")  # on the worker that ran the README example
def test_the_beads_do_not_depend_on_the_switch_but_on_its_side(readme_damage, tmp_path):
    """The run carries no imperfection; it switches at the located onset along the critical mode.  Its details do not
    matter: another switching amplitude (0.004 against the command's 0.02) gives the same beads (positions within 1 %
    of the spacing).  Its side does: the other half of the branch (a neck where the mode is largest, ``mode_sign =
    -1``) is another stable state, its beads shifted by about half a spacing, with a different energy."""
    from axonbeading.continuation import Branch
    from axonbeading.damage import find_beads

    out, _ = readme_damage
    ref = Branch.load(out)
    with np.load(out / "profiles.npz") as f:
        beads = find_beads(f["outer"][-1][:, 0], f["outer"][-1][:, 1])
    _, small = _front_branch(tmp_path / "b", 0.004)
    spacing = float(np.mean(beads.spacings))
    assert small.count == beads.count == 2 and np.abs(small.positions - beads.positions).max() < 0.01 * spacing
    other, neck = _front_branch(tmp_path / "c", 0.02, sign=-1)
    assert other.points[-1]["stable"] and ref.points[-1]["stable"] and neck.count == 2
    shifts = [np.min(np.abs(beads.positions - z)) for z in neck.positions]
    assert all(0.3 * spacing < d < 0.7 * spacing for d in shifts) and beads.positions[-1] == pytest.approx(36.0, abs=0.1)
    assert other.points[-1]["mu_damaged"] == ref.points[-1]["mu_damaged"] == pytest.approx(600.0)
    assert abs(other.points[-1]["energy_ratio"] / ref.points[-1]["energy_ratio"] - 1) > 1e-6  # the same reference energy


def test_a_wide_lesion_reaches_the_frozen_coefficient_prediction(tmp_path):
    """A Gaussian lesion (mu_h = 300, centre L/2, L = 54): the onset exceeds the frozen-coefficient prediction (the
    largest local mu reaches the tethered threshold) by an amount that falls like 1 / width (the local mu(Z) is a
    parabola of curvature ~ 1/w^2 about its peak: an oscillator's ground state, as in WKB): measured 11.7 % at w = 9
    and 5.3 % at w = 18 (h = 0.3).  The envelope prediction, which keeps that ground state, is within 1 %."""
    pytest.importorskip("dolfinx_solver")
    import csv
    import json

    from axonbeading.workflows.damage import width_study
    from axonbeading.workflows.damage_report import write_report

    rows = width_study(Axon(0.8, 0.5, mu=300.0), DamageProfile(54.0, 300.0, 450.0, "lesion", position=27.0, width=9.0), [9.0, 18.0],
                       tmp_path, h=0.3)
    errors = [r["onset"] / r["frozen_prediction"] - 1 for r in rows]
    for r in rows:
        assert abs(r["onset"] / r["envelope_prediction"] - 1) < 0.01  # the envelope (amplitude-equation) onset: 0.67 %, 0.40 %
        assert r["frozen_prediction"] == pytest.approx(361.61, rel=1e-4) and 0.9 < r["onset_spacing_ratio"] < 1.1
    assert 0 < errors[1] < 0.07 and errors[1] / errors[0] == pytest.approx(0.5, abs=0.1)
    saved = list(csv.DictReader(open(tmp_path / "widths.csv")))
    assert [float(r["width"]) for r in saved] == [9.0, 18.0] and float(saved[1]["onset"]) == pytest.approx(rows[1]["onset"], rel=1e-12)
    summary = json.loads((tmp_path / "width_9" / "summary.json").read_text())
    write_report(tmp_path / "width_9", summary, [], rows)
    report = (tmp_path / "width_9" / "report.md").read_text()
    assert "## Front width against the bead spacing" in report and f"| {rows[1]['onset']:.7g} |" in report


def _damage_cli(*args, mpi=None, **kw):
    import subprocess
    import sys
    from pathlib import Path

    exe = str(Path(sys.executable).with_name("axonbeading"))
    cmd = ([str(Path(sys.executable).with_name("mpirun")), "-n", str(mpi)] if mpi else []) + [exe, "damage", *args]
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


@pytest.mark.xdist_group("damage")  # on the worker that ran the README example
def test_damage_resume_after_sigkill_and_mpi_give_the_same_run(readme_damage, tmp_path):
    """The README example killed (SIGKILL) past the onset and resumed equals the uninterrupted run, point for point (the
    checkpoint keeps the step cap and the Taylor coefficients); `mpirun -n 2` gives the same branch: the same points
    before the onset, the onset within the location's tolerance (``locate_tol`` = 1e-6 on the arclength: another
    rounding can end the regula falsi one iteration earlier), the same end point."""
    import csv
    import json
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    from conftest import README_DAMAGE

    ref_dir, first = readme_damage
    args = README_DAMAGE[1:]

    def rows(folder):
        with open(folder / "branch.csv") as f:
            return [(float(r["mu_damaged"]), float(r["delta_r"]), r["stable"]) for r in csv.DictReader(f)]

    a = rows(ref_dir)
    onset = next(i for i, r in enumerate(a) if r[2] == "False")
    exe = str(Path(sys.executable).with_name("axonbeading"))
    proc = subprocess.Popen([exe, "damage", *args, "--out", str(tmp_path / "killed")], stderr=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
    csv_file = tmp_path / "killed" / "branch.csv"
    t0 = time.time()
    while time.time() - t0 < 120 and (not csv_file.exists() or len(csv_file.read_text().splitlines()) < onset + 4):  # 2 points past it
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    kept = len(csv_file.read_text().splitlines()) - 1
    again = _damage_cli(*args, "--out", str(tmp_path / "killed"), "--resume")
    par = _damage_cli(*args, "--out", str(tmp_path / "mpi"), mpi=2)
    assert again.returncode == 0 and par.returncode == 0, again.stderr + par.stderr
    assert onset + 3 <= kept < len(a)  # killed past the onset, before the end
    assert rows(tmp_path / "killed") == a  # point for point, to the last digit
    b = rows(tmp_path / "mpi")
    assert len(a) == len(b) and [r[2] for r in a] == [r[2] for r in b]
    assert all(m1 == pytest.approx(m2, rel=1e-10) and d1 == pytest.approx(d2, abs=1e-9) for (m1, d1, _), (m2, d2, _) in zip(a[:onset], b[:onset]))
    # past the onset the points follow the located one: mu within the location's tolerance, Delta r ~ sqrt(mu - mu_c) with it
    assert all(m1 == pytest.approx(m2, rel=1e-5) and d1 == pytest.approx(d2, rel=1e-3, abs=1e-9)
               for (m1, d1, _), (m2, d2, _) in zip(a[onset:], b[onset:]))
    assert a[-1][1] == pytest.approx(b[-1][1], rel=1e-6)  # the same end point (landed on mu_d = 600)
    for d in (json.loads(again.stdout), json.loads(par.stdout)):
        assert d["onset"] == pytest.approx(first["onset"], rel=1e-6) and d["n_beads"] == first["n_beads"]
        assert d["bead_positions"] == pytest.approx(first["bead_positions"], abs=1e-6)


def test_envelope_prediction_is_the_oscillator_ground_state_about_a_wide_peak():
    """The amplitude-equation onset about a smooth peak of log mu(Z) (a wide lesion on a long axon) against its
    closed form, the harmonic oscillator's ground state log(mu_d / mu_cr) = sqrt(a b) / 2 with b = (mu_d/mu_h - 1) / w^2
    (the curvature of log mu at the centre, by hand): the ratio of the excesses tends to 1 like 1/w.  The curvature a
    (exact derivatives of the determinant) against central differences of the marginal curve, Richardson-extrapolated."""
    from scipy.optimize import brentq

    from axonbeading import Mode
    from axonbeading.linear import critical_point, marginal_mu
    from axonbeading.linear.general import critical_newton
    from axonbeading.linear.envelope import envelope_prediction, frozen_prediction

    axon = Axon(0.8, 0.5)
    cp = critical_point(axon)
    a = critical_newton(axon, 0, "mu", cp.k_cr, cp.mu_cr)[2]
    fd = [(np.log(float(marginal_mu(axon, Mode(cp.k_cr + d)))) - 2 * np.log(cp.mu_cr) + np.log(float(marginal_mu(axon, Mode(cp.k_cr - d))))) / d ** 2
          for d in (2e-3, 1e-3)]
    assert a == pytest.approx((4 * fd[1] - fd[0]) / 3, rel=1e-7)
    gaps = []
    for w in (100.0, 400.0):
        profile = DamageProfile(16 * w, 300.0, 301.0, "lesion", position=8 * w, width=w)
        env = envelope_prediction(Axon(0.8, 0.5, mu=300.0), profile, n=8000)
        closed = brentq(lambda md: np.log(md / cp.mu_cr) - 0.5 * np.sqrt(a * (md / 300.0 - 1)) / w, cp.mu_cr, 2 * cp.mu_cr)
        gaps.append(np.log(env / cp.mu_cr) / np.log(closed / cp.mu_cr) - 1)
        assert frozen_prediction(profile, cp.mu_cr) == pytest.approx(cp.mu_cr, rel=1e-9) and cp.mu_cr < env
    assert abs(gaps[1]) < 0.006 and gaps[1] / gaps[0] == pytest.approx(0.25, abs=0.03)  # measured -2.0 %, -0.50 %


def test_an_advancing_front_buckles_near_the_envelope_prediction(tmp_path):
    """`advance`: a front (w = 2, mu_d = 500) moves from Z_f = 34 towards the soma; the straight axon buckles at
    Z_f = 28.20 (h = 0.3; 28.23 at h = 0.2), 0.6 Ro behind the envelope prediction (28.78) where the frozen one is
    5.5 Ro off (33.75); two beads form, one of them half a bead at the growth cone, and no other bead appears down to
    Z_f = 20: the bump where the front meets the healthy axon (r 1 % above the healthy radius, a prominence within the
    axon of 0.013 against the threshold 0.033) is the front's shoulder, not a bead."""
    pytest.importorskip("dolfinx_solver")
    from axonbeading.damage import find_beads
    from axonbeading.damage import bead_history
    from axonbeading.workflows.damage import run_damage

    s = run_damage(Axon(0.8, 0.5, mu=100.0), DamageProfile(36.0, 100.0, 500.0, "front", position=34.0, width=2.0), tmp_path,
                   "advance", stop=20.0, h=0.3, ds=0.3)
    assert s["linear_onset"] == pytest.approx(33.7537607, abs=1e-6) and s["envelope_onset"] == pytest.approx(28.7822945, abs=1e-6)
    assert abs(s["onset"] - 28.1986) < 0.01 and abs(s["onset"] - s["envelope_onset"]) < 1.0
    with np.load(tmp_path / "profiles.npz") as d:
        events = bead_history(d["front"], d["outer"], "front")
        z, r = d["outer"][-1][:, 0], d["outer"][-1][:, 1]
    assert [(e["count_before"], e["count"]) for e in events] == [(0, 2)] and events[0]["new_beads"][-1] == pytest.approx(36.0, abs=0.1)
    assert s["n_beads"] == 2 and s["end_beads"] == pytest.approx([36.0]) and 26.0 < s["bead_positions"][0] < 28.5
    shoulder = (z > 17.0) & (z < 20.0)
    assert 0.005 < r[shoulder].max() - r[z < 12.0].max() < 0.02 and find_beads(z, r).count == 2


def test_a_callable_shape_runs_through_the_workflow_report_and_figures(tmp_path):
    """A run with a callable H(Z): its samples and fingerprint go into the run folder; the report and the figures read
    them; a resume with another callable is refused."""
    pytest.importorskip("dolfinx_solver")
    from axonbeading.workflows.damage import damage_figures, run_damage
    from axonbeading.workflows.damage_report import write_report

    axon = Axon(0.8, 0.5, mu=100.0)
    shape = DamageProfile(20.0, 100.0, 200.0, shape=lambda z: np.exp(-((np.asarray(z) - 15.0) / 3.0) ** 2))
    s = run_damage(axon, shape, tmp_path, stop=200.0, h=0.4, ds=0.3)
    assert s["profile"] == "custom" and s["onset"] is None and len(s["shape_fingerprint"]) == 16
    assert s["linear_onset"] == pytest.approx(s["tethered_threshold"], rel=1e-9)  # the shape's peak is 1, at Z = 15
    write_report(tmp_path, s, [])
    assert "given shape H(Z)" in (tmp_path / "report.md").read_text()
    files = damage_figures(tmp_path)
    assert len(files) == 7 and (tmp_path / "spacing.png").exists() and (tmp_path / "animation.gif").stat().st_size > 1000
    other = DamageProfile(20.0, 100.0, 200.0, shape=lambda z: np.exp(-((np.asarray(z) - 10.0) / 3.0) ** 2))
    with pytest.raises(ValueError, match="shape_fingerprint"):
        run_damage(axon, other, tmp_path, stop=200.0, h=0.4, ds=0.3, resume=True)
