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


def test_every_branch_searched_on_a_coarse_grid_is_followed_on_the_fine_one(tmp_path):
    """``defcon.Follower`` on a problem that is not the axon: the Gelfand S-curve (eps = 0.2, lambda = 1 ... 5) searched
    on N = 50 and followed on N = 100 (the transfer: linear interpolation) has, at every value, the solutions of the
    deflated continuation run on N = 100 itself: the same counts and u_max to 1e-9.  Killed after 30 values and resumed,
    the follower gives the same rows."""
    from axonbeading.continuation.defcon import Follower, deflated_continuation

    gel = _gelfand()
    values = np.round(np.arange(1.0, 5.01, 0.1), 10)
    coarse, fine = np.linspace(0.0, 1.0, 51)[1:-1], np.linspace(0.0, 1.0, 101)[1:-1]

    def follower():
        return Follower(gel.Gelfand(100, 0.2), lambda x: np.interp(fine, coarse, x))

    res = deflated_continuation(gel.Gelfand(50, 0.2), values, [np.zeros(49)], follower=follower(), out=tmp_path / "f")
    direct = deflated_continuation(gel.Gelfand(100, 0.2), values, [np.zeros(99)])
    for v in values:
        here = sorted(r["u_max"] for r in res.followed if r["lambda"] == v)
        there = sorted(r["u_max"] for r in direct.rows if r["lambda"] == v)
        assert len(here) == len(there) == res.count(v) and np.allclose(here, there, rtol=1e-9, atol=0), v
    assert sorted(r["n_unstable"] for r in res.followed if r["lambda"] == values[-1]) == [0]
    assert all(r["n_unstable"] is None for r in res.followed if r["lambda"] != values[-1])

    def stop_after_30(v, rows, seen=[]):
        seen.append(v)
        if len(seen) == 30:
            raise _Interrupt

    with pytest.raises(_Interrupt):
        deflated_continuation(gel.Gelfand(50, 0.2), values, [np.zeros(49)], follower=follower(), out=tmp_path / "k",
                              progress=stop_after_30)
    again = deflated_continuation(gel.Gelfand(50, 0.2), values, [np.zeros(49)], follower=follower(), out=tmp_path / "k",
                                  resume=True)
    assert again.followed == res.followed


def test_searching_only_where_counts_change_misses_the_disconnected_branches_that_a_seed_brings(tmp_path):
    """``search="changes"`` on the Gelfand S-curve (eps = 0.2, lambda = 1 ... 5): the stable lower branch never changes
    its count, so the pair born at the lower fold (disconnected from it) is not sought: one solution up to the upper
    fold, none past it (where ``every`` finds the upper branch).  A seed, the middle (unstable) solution at
    lambda = 4.0 from the ``every`` run, is a new branch there (``seeded``) and is continued to the upper fold; on teams
    (a map of calls) the rows are the same."""
    from axonbeading.continuation.defcon import Teams, deflated_continuation

    gel = _gelfand()
    values = np.round(np.arange(1.0, 5.01, 0.1), 10)
    j = 30  # lambda = 4.0
    every = deflated_continuation(gel.Gelfand(100, 0.2), values[:j + 1], [np.zeros(99)])
    middle = [r["branch"] for r in every.rows if r["lambda"] == values[j] and r["n_unstable"] == 1]
    changes = deflated_continuation(gel.Gelfand(100, 0.2), values, [np.zeros(99)], search="changes")
    assert [changes.count(v) for v in values] == [1] * 37 + [0] * 4 and changes.seeded == {}
    seeded = deflated_continuation(gel.Gelfand(100, 0.2), values, [np.zeros(99)], search="changes",
                                   seeds={j: [every.final_states[middle[0]]]})
    assert [seeded.count(v) for v in values] == [1] * 30 + [2] * 7 + [0] * 4 and seeded.seeded == {j: [1]}
    assert [r["n_unstable"] for r in seeded.rows if r["branch"] == 1] == [1] * 7
    teams = deflated_continuation(gel.Gelfand(100, 0.2), values, [np.zeros(99)], search="changes",
                                  seeds={j: [every.final_states[middle[0]]]},
                                  teams=Teams(lambda f, args: [f(*a) for a in args], lambda: gel.Gelfand(100, 0.2), "g"))
    assert teams.rows == seeded.rows
    with pytest.raises(ValueError, match="search must be one of every, changes"):
        deflated_continuation(gel.Gelfand(100, 0.2), values, [np.zeros(99)], search="some")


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
    on this problem they are also the rows of the run without teams.  (On Dask the sources and the guesses are scattered,
    ``Teams.scatter``, not put into the task graph.)"""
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
                                                factory, "gelfand", share=lambda v: client.scatter([v], broadcast=True)[0],
                                                scatter=client.scatter))
    assert one.rows == two.rows
    for v in values:
        assert one.count(v) == (3 if lower_fold < v < upper_fold else 1), v
    assert sorted(r["n_unstable"] for r in one.rows if r["lambda"] == 4.0) == [0, 0, 1] and one.branches == 3
    plain = deflated_continuation(factory(), values, [np.zeros(99)])  # here the teams find what the one process finds
    assert one.rows == plain.rows


def test_the_states_of_a_damaged_axon_and_where_its_straight_state_turns_unstable(tmp_path, capsys):
    """``states --profile front``: rho 0.9, lambda_a 0.5, L = 19, a front at Z = 9.5 of width 2 from mu_h = 300 to
    mu_d = 1000 (h = 0.4), continued in mu_d.  The straight axon gains its one unstable direction between the two values
    of mu_d that bracket the amplitude equation's onset, 694.72 (``linear.envelope``, a second route; the uniform axon's
    first threshold, 594.58, is only a bound); the two states bifurcating there are found (two per unstable direction),
    both stable and lower in energy than the straight axon: one bead in the damaged half, and a pair of beads, one at the
    end of the damaged half and one at the front itself (H = 0.47: not clear of it, so no healthy bead).  Bad input: one
    line."""
    pytest.importorskip("dolfinx_solver")
    import csv
    import json

    from axonbeading import Axon
    from axonbeading.cli import main
    from axonbeading.damage import DamageProfile
    from axonbeading.workflows.damage import _predictions

    args = ["states", "--rho", "0.9", "--lambda-a", "0.5", "--mu", "1000", "--length", "19", "--h", "0.4", "--steps", "10",
            "--profile", "front", "--front", "9.5", "--width", "2", "--mu-healthy", "300"]
    assert main([*args, "--out", str(tmp_path / "f"), "--json"]) == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    states = s["states"]
    assert s["expected_bifurcating"] == s["beaded_found"] == 2 and len(states) == 3
    assert states[-1]["n_beads"] == 0 and states[-1]["n_unstable"] == 1  # the straight axon, highest in energy
    assert all(st["stable"] for st in states[:2]) and sorted(st["n_beads"] for st in states[:2]) == [1, 2]
    pair = next(st for st in states if st["n_beads"] == 2)
    assert pair["bead_positions"][1] == 19.0 and abs(pair["bead_positions"][0] - 9.37) < 0.05
    assert all(st["healthy_beads"] == 0 for st in states) and 14.0 < states[1]["bead_positions"][0] < 14.2
    envelope = _predictions(Axon(0.9, 0.5, mu=300.0), DamageProfile(19.0, 300.0, 1000.0, "front", position=9.5, width=2.0),
                            "mu_damaged")["envelope_onset"]
    assert abs(envelope - 694.72) < 0.01
    with open(tmp_path / "f" / "branches.csv") as fh:
        straight = [(float(r["mu_damaged"]), int(r["n_unstable"])) for r in csv.DictReader(fh) if r["branch"] == "0"]
    turn = next(i for i, (_, n) in enumerate(straight) if n)
    assert straight[turn][1] == 1 and straight[turn - 1][0] < envelope < straight[turn][0]
    for extra, message in ((["--mu-healthy", "1000"], "must exceed mu_healthy = 1000"),):
        assert main([*args, *extra, "--out", str(tmp_path / "bad")]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and message in err, err
    assert main([*args[:-2], "--out", str(tmp_path / "bad")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--mu-healthy" in err
    assert main([*args[:11], "--front", "9.5", "--out", str(tmp_path / "bad")]) == 2  # a profile's option, no --profile
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--front describe a damage profile: give --profile too" in err


#: the five states of the axon above on h = 0.3, deflated continuation on that mesh (``axonbeading states ... --h 0.3
#: --steps 10``, with ``--search every`` and ``changes`` alike, to 1e-15): bead counts, unstable directions, energies
DIRECT_H03 = ((3, 0, 3651.9128406801), (2, 0, 3651.9135390034), (2, 1, 3653.9751939709), (2, 1, 3653.9847144464),
              (0, 2, 3655.1250000139))


def test_states_searched_on_a_coarse_mesh_and_followed_on_the_fine_one_are_the_fine_meshs_states(tmp_path):
    """Mesh sequencing (``find_states(search_h=...)``, ``defcon.Follower``): the axon of the test above (L = 19,
    mu = 800), its branches sought on h = 0.4 (searching only where counts change) and followed on h = 0.3, against
    deflated continuation on h = 0.3 itself (``DIRECT_H03``): the same five states, energies to 1e-9 (relative).  Their
    energies on the search mesh are those of the uninterrupted h = 0.4 run above, which searched from every state
    (``UNINTERRUPTED_ENERGIES``): the two search policies find the same states there."""
    pytest.importorskip("dolfinx_solver")
    from axonbeading import Axon
    from axonbeading.model import ParameterError
    from axonbeading.workflows.states import find_states

    axon = Axon(0.9, 0.5, mu=800.0)
    followed = find_states(axon, 19.0, tmp_path / "seq", h=0.3, steps=10, search="changes", search_h=0.4)
    assert followed["not_followed"] == [] and len(followed["states"]) == 5
    for st, (beads, unstable, energy) in zip(followed["states"], DIRECT_H03):
        assert (st["n_beads"], st["n_unstable"]) == (beads, unstable) and abs(st["energy"] / energy - 1) < 1e-9
    coarse = sorted(st["energy_search_mesh"] for st in followed["states"])
    assert [round(e / u - 1, 9) for e, u in zip(coarse, UNINTERRUPTED_ENERGIES)] == [0.0] * 5
    assert followed["dofs"] == 6690  # the fine mesh's
    with pytest.raises(ParameterError, match="coarser than --h = 0.3"):
        find_states(axon, 19.0, tmp_path / "bad", h=0.3, search_h=0.2)


def test_the_capillary_regimes_localised_bulge_is_the_ground_state(tmp_path, capsys):
    """``states --gamma 8 --capillary`` (rho 0.9, lambda_a 0.9, mu = 2, L = 30, h = 0.4; thresholds n = 1: 7.3138 and
    n = 2: 7.5606): the branches bifurcate subcritically and fold back at large amplitude, where the deflated searches
    do not reach; the arclength continuation in Gamma (``capillary``) seeds the search at Gamma = 8 with its last state.
    The seed is the localised bulge, stable and the ground state, its radii those of the continuation's last state
    (``capillary/summary.json``: the same state), against the n = 2 state (half-bulges at both ends, one unstable
    direction) and the straight axon (two)."""
    pytest.importorskip("dolfinx_solver")
    import json

    from axonbeading.cli import main

    out = tmp_path / "c"
    assert main(["states", "--rho", "0.9", "--lambda-a", "0.9", "--mu", "2", "--gamma", "8", "--length", "30", "--h", "0.4",
                 "--steps", "12", "--capillary", "--seed", "1", "--out", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    bulge, neck, straight = s["states"]
    assert s["seeded"] == bulge["branch"] and bulge["stable"] and bulge["n_beads"] == 1
    assert (neck["n_beads"], neck["n_unstable"], straight["n_beads"], straight["n_unstable"]) == (2, 1, 0, 2)
    assert bulge["energy"] < neck["energy"] < straight["energy"]
    cap = json.loads((out / "capillary" / "summary.json").read_text())
    assert cap["gamma_reached"] == 8.0 and abs(bulge["delta_r"] / (cap["radius_bulge"] - cap["radius_neck"]) - 1) < 1e-6
