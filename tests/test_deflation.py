"""Deflation on the generic protocol (``continuation.deflation``): the rescaled step is Newton's step on the deflated
residual; on the 1-D Bratu problem at lambda = 2 it finds the two solutions and no third (docs/examples/bratu_deflation.py
checks them against the closed form)."""

import numpy as np
import pytest
from _examples import example

from axonbeading.continuation import ConvergenceError
from axonbeading.continuation.deflation import Deflation, deflated_newton, find_solutions


def _bratu():
    return example("bratu_fold").Bratu


def test_the_deflated_step_is_newtons_step_on_the_deflated_residual():
    """``Deflation.step`` (Sherman-Morrison on the undeflated step) against ``G'^-1 G`` with ``G = M F`` and ``G'`` by
    central differences of ``G`` itself, two known solutions deflated, power 2 and 3, shifts 1 and 0.1."""
    bratu = _bratu()(30)
    rng = np.random.default_rng(7)
    known = [rng.standard_normal(29), rng.standard_normal(29)]
    u = 0.3 * rng.standard_normal(29)
    for power, shift in ((2.0, 1.0), (3.0, 0.1)):
        d = Deflation(bratu, known, power, shift)

        def G(x):
            bratu.set_state(x)
            return d.factor(x) * bratu.residual(2.0)

        jac = np.column_stack([(G(u + 1e-6 * e) - G(u - 1e-6 * e)) / 2e-6 for e in np.eye(29)])
        expected = np.linalg.solve(jac, G(u))
        bratu.set_state(u)
        bratu.factorize(2.0)
        got = d.step(u, bratu.solve(bratu.residual(2.0)))
        assert np.linalg.norm(got - expected) < 1e-7 * np.linalg.norm(expected)


def test_deflation_finds_the_two_bratu_solutions_and_no_third():
    """From the zero guess and from a large one, at lambda = 2 (N = 200): exactly two solutions, the lower (u(1/2) =
    0.3290) and the upper (2.8955); with both deflated, Newton from anywhere fails; undeflated from the upper one's
    neighbourhood it returns there (so the refusal is deflation's doing)."""
    Bratu = _bratu()
    p = Bratu(200)
    found = find_solutions(p, 2.0, [np.zeros(199), 3.0 * np.sin(np.pi * np.arange(1, 200) / 200)])
    mids = sorted(float(u[99]) for u in found)
    assert len(found) == 2 and mids == [pytest.approx(0.32895, abs=2e-4), pytest.approx(2.8955, abs=2e-3)]
    for u in found:
        p.set_state(u)
        assert p.norm(p.residual(2.0)) < 1e-9
    both = Deflation(p, found)
    for guess in (np.zeros(199), np.full(199, 1.5), 5.0 * np.sin(np.pi * np.arange(1, 200) / 200)):
        p.set_state(guess)
        with pytest.raises(ConvergenceError):
            deflated_newton(p, 2.0, both, max_iterations=60)
    upper = max(found, key=lambda u: u[99])
    p.set_state(1.05 * upper)
    deflated_newton(p, 2.0, Deflation(p, []))
    assert np.abs(p.get_state() - upper).max() < 1e-8
    with pytest.raises(ValueError, match="power >= 1"):
        Deflation(p, [], power=0.5)


def _gelfand():
    return example("gelfand_cusp")


class _Interrupt(Exception):
    pass


def test_deflated_continuation_finds_the_branches_not_connected_to_the_start(tmp_path):
    """The Gelfand problem at eps = 0.2 (N = 100) over lambda = 1 ... 5: from the one solution at lambda = 1, deflated
    continuation finds the S-curve's three parts: one solution below its lower fold (3.5099, by the quadrature of the
    first integral), three between the folds (the middle one with one unstable direction, found by the search from the
    lower branch: not connected to it by a continuation in lambda), one above the upper fold (4.6479).  Killed after 30
    values (among the three solutions) and resumed, the run gives the same rows."""
    from axonbeading.continuation.defcon import deflated_continuation

    gel = _gelfand()
    (_, upper_fold), (_, lower_fold) = gel.quadrature_folds(0.2)
    values = np.round(np.arange(1.0, 5.01, 0.1), 10)
    res = deflated_continuation(gel.Gelfand(100, 0.2), values, [np.zeros(99)], out=tmp_path / "full")
    for v in values:
        expected = 3 if lower_fold < v < upper_fold else 1
        assert res.count(v) == expected, v
        assert sorted(r["n_unstable"] for r in res.rows if r["lambda"] == v) == ([0, 0, 1] if expected == 3 else [0])
    assert res.branches == 3 and (tmp_path / "full" / "branches.csv").exists()

    def stop_after(k):
        seen = []

        def progress(v, rows):
            seen.append(v)
            if len(seen) == k:
                raise _Interrupt

        return progress

    with pytest.raises(_Interrupt):
        deflated_continuation(gel.Gelfand(100, 0.2), values, [np.zeros(99)], out=tmp_path / "killed", progress=stop_after(30))
    again = deflated_continuation(gel.Gelfand(100, 0.2), values, [np.zeros(99)], out=tmp_path / "killed", resume=True)
    assert again.rows == res.rows
    with pytest.raises(ValueError, match="other parameter values"):
        deflated_continuation(gel.Gelfand(100, 0.2), values[:-1], [np.zeros(99)], out=tmp_path / "killed", resume=True)


#: the energies (per radian, ascending) of the five states of the run below, uninterrupted (``axonbeading states ...``)
UNINTERRUPTED_ENERGIES = (3651.970861856, 3651.973083809, 3653.995372203, 3654.015576141, 3655.125000015)


def test_every_state_of_a_short_tethered_axon_bifurcating_below_mu_is_found(tmp_path, capsys):
    """rho 0.9, lambda_a 0.5, L = 19, mu = 800, h = 0.4 (``axonbeading states``): the linear thresholds below mu are
    n = 4 (594.6) and n = 3 (725.3); deflated continuation finds the straight axon with those two unstable directions
    and the four states bifurcating from it (each mode's two halves), with the modes' spacings L/2 and 2L/3; the
    lowest in energy are the stable n = 4 pair.  The run is killed (SIGKILL) once four values are in its checkpoint and
    resumed: these are the states of an uninterrupted run (its energies to 1e-9 relative).  Bad input: one line."""
    pytest.importorskip("dolfinx_solver")
    import json
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    from axonbeading.cli import main

    args = ["states", "--rho", "0.9", "--lambda-a", "0.5", "--mu", "800", "--length", "19", "--h", "0.4", "--steps", "10",
            "--out", str(tmp_path / "s"), "--json"]
    proc = subprocess.Popen([str(Path(sys.executable).with_name("axonbeading")), *args], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    table, t0 = tmp_path / "s" / "branches.csv", time.time()
    while time.time() - t0 < 120 and proc.poll() is None and (not table.exists() or
                                                               len({line.split(",")[1] for line in table.read_text().splitlines()[1:]}) < 4):
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert main([*args, "--resume"]) == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert [round(st["energy"] / e - 1, 9) for st, e in zip(s["states"], UNINTERRUPTED_ENERGIES)] == [0.0] * 5
    assert [n for n, _ in s["thresholds"]] == [3, 4] and s["expected_bifurcating"] == s["beaded_found"] == 4
    states = s["states"]
    straight = [st for st in states if st["n_beads"] == 0]
    assert len(states) == 5 and len(straight) == 1 and straight[0]["n_unstable"] == 2
    spacings = sorted(round(st["mean_spacing"] / 19.0, 2) for st in states if st["n_beads"])
    assert spacings == [0.5, 0.5, 0.66, 0.66]
    assert [st["stable"] for st in states[:2]] == [True, True] and all(st["n_unstable"] == 1 for st in states[2:4])
    assert states[-1]["n_beads"] == 0  # the straight axon has the highest energy
    assert (tmp_path / "s" / "states.png").exists() and (tmp_path / "s" / "branches.csv").exists()
    assert (tmp_path / "s" / "bifurcation_diagram.png").exists() and s["branches"] == 5
    assert s["ground_state"][0][1] == 0 and s["ground_state"][-1][1] in {st["branch"] for st in states[:2]}
    # the reproduction's section and statement on this run (``reproduce``'s states step, whose tiny plan skips it)
    from axonbeading.workflows.report import _states_check, _states_section

    st = {**s, "run_dir": "s", "files": ["s/bifurcation_diagram.png", "s/states.png"]}
    statement = _states_check(st)
    assert statement.holds is True and "found 4 with beads, and the straight axon with 2 unstable directions" in statement.computed
    md = "\n".join(_states_section(st))
    assert "n = 3: 725.3" in md and "![bifurcation diagram](s/bifurcation_diagram.png)" in md and md.count("\n| ") == 6
    assert main(["states", "--rho", "0.9", "--lambda-a", "0.5", "--mu", "500", "--length", "19", "--out", str(tmp_path / "t")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "mu must exceed" in err
    # with a tension the states are continued in it at the fixed mu, from below its first threshold (7.3138 at L = 30)
    assert main(["states", "--rho", "0.9", "--lambda-a", "0.9", "--mu", "2", "--gamma", "6", "--length", "30",
                 "--out", str(tmp_path / "g")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "gamma must exceed 0.95 x the first threshold of this axon, 6.9481" in err


def test_deflated_continuation_on_teams_does_not_depend_on_the_number_of_workers():
    """The Gelfand run of the test above with ``Teams``: on one worker (the builtin map, here) and on a Dask cluster of two
    workers the rows are the same, bit for bit, and they are the S-curve's (1, 3, 1 solutions, the middle one unstable);
    on this problem they are also the rows of the run without teams."""
    distributed = pytest.importorskip("distributed")
    from functools import partial

    from axonbeading.continuation.defcon import Teams, deflated_continuation

    gel = _gelfand()
    (_, upper_fold), (_, lower_fold) = gel.quadrature_folds(0.2)
    values = np.round(np.arange(3.0, 5.01, 0.1), 10)
    factory = partial(gel.Gelfand, 100, 0.2)
    one = deflated_continuation(factory(), values, [np.zeros(99)], teams=Teams(lambda f, args: [f(*a) for a in args],
                                                                                factory, "gelfand"))
    with distributed.Client(processes=False, n_workers=2, threads_per_worker=1, dashboard_address=None) as client:
        two = deflated_continuation(factory(), values, [np.zeros(99)],
                                    teams=Teams(lambda f, args: client.gather(client.map(f, *map(list, zip(*args)), pure=False)),
                                                factory, "gelfand", share=lambda v: client.scatter([v], broadcast=True)[0]))
    assert one.rows == two.rows
    for v in values:
        assert one.count(v) == (3 if lower_fold < v < upper_fold else 1), v
    assert sorted(r["n_unstable"] for r in one.rows if r["lambda"] == 4.0) == [0, 0, 1] and one.branches == 3
    plain = deflated_continuation(factory(), values, [np.zeros(99)])  # here the teams find what the one process finds
    assert one.rows == plain.rows
