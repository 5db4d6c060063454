"""Every state of a tethered axon at a given stiffness ratio: deflated continuation on the finite elements (issue 22).

``find_states`` follows a tethered axon (sliding ends, length ``L``) in ``mu`` from below its first linear threshold
``min_n mu(n pi / L)`` to ``mu`` with ``continuation.defcon.deflated_continuation``: at each value the known states
are continued and new ones searched by deflated Newton from every state, displaced along each of its unstable
directions (``AxonProblem.unstable_modes``), so that every branch bifurcating from the straight axon below ``mu`` is
met just past its threshold, where it is close to the straight state.  At ``mu`` each state gets its bead count and
mean spacing (``damage.find_beads``), energy, and number of unstable directions; the linear thresholds below ``mu``
(the modes ``n`` with ``mu(n pi / L) < mu``) say how many bifurcating pairs to expect.

Options (``find_states``): where to search (every state at every value, or only where a count of unstable directions
changes); a coarser search mesh whose branches are followed on the fine one (mesh sequencing); a damaged axon (a
``DamageProfile``, continued in its ``mu_d``); in the tension, a seed from the arclength continuation round the
capillary branches' folds (the localised bulge).

Run folder: ``params.json``, ``branches.csv`` and the checkpoint (``--resume``), ``states.csv``, ``summary.json``,
``states.png`` / ``.pdf`` (the outer surface of every state), ``bifurcation_diagram.png`` / ``.pdf`` (every branch's
delta r against mu, stability marked, the lowest energy starred).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ..model import Axon, ParameterError

__all__ = ["find_states"]


def _tethered_problem(axon: Axon, length: float, h: float, parameter: str = "mu", comm=None, profile=None):
    """The tethered axon of ``find_states``, continued in ``parameter`` (with a damage ``profile``: in its
    ``mu_damaged``, the axon's mu the healthy one); without ``comm`` on this process alone (a Dask worker's copy:
    ``continuation.defcon.Teams``)."""
    from ..fem.forms import Discretisation
    from ..fem.geometry import Domain
    from ..fem.problem import AxonProblem
    from .sweep import _fem_on_this_rank

    return AxonProblem(axon, Domain.tethered(length), Discretisation(h=h, imperfection=0.0),
                       _fem_on_this_rank() if comm is None else comm, parameter=parameter, axoplasm_modulus=profile)


def find_states(axon: Axon, length: float, out, h: float = 0.2, steps: int = 12, resume: bool = False, comm=None,
                progress=None, workers: int | None = None, scheduler: str | None = None, parameter: str = "mu",
                seed: float = 0.05, search: str = "every", profile=None, search_h: float | None = None,
                capillary: bool = False) -> dict:
    """Every state found on a tethered axon of ``length`` at the axon's ``mu`` (module docstring), with ``steps``
    values of mu (geometric) from 0.95 x the first linear threshold.  Returns the summary (also ``summary.json``):
    ``states`` (``n_beads``, ``mean_spacing``, ``energy``, ``n_unstable``, ``stable``, ``delta_r``, ``branch``),
    ``thresholds`` (``[[n, mu_n], ...]`` below mu), ``expected_bifurcating`` (two per mode: bead and neck at an end),
    ``beaded_found`` (the states with beads: those bifurcating from the straight axon, and any that a secondary
    bifurcation leads to, so it may exceed the expected count), ``branches`` (over all the values), ``ground_state``
    (``[[mu, branch, delta_r, n_unstable], ...]``: the lowest energy at each value), ``dofs``, ``figures`` (``states``,
    ``bifurcation_diagram``: every branch against mu).

    ``workers`` (a local Dask cluster of that many processes) or ``scheduler`` (a running cluster's address or scheduler
    file): the continuations and searches run there, one copy of the axon per worker (``defcon.Teams``: the states do
    not depend on the number of workers; they may differ from those of a run without workers, whose searches deflate
    every earlier find).

    ``parameter="gamma"``: the same in the surface tension ``Gamma`` at the axon's ``mu``, up to the axon's ``gamma``
    (the capillary regime: the localised bulge beside the periodic states); the thresholds are then in ``Gamma``.

    ``profile`` (a ``damage.DamageProfile`` of this length, its ``mu_healthy`` below ``mu``): the states
    of the damaged axon at the axon's ``mu`` as its damaged ratio ``mu_d`` (continued in ``mu_damaged`` from 0.95 x the
    first threshold of the uniform axon, or from just above ``mu_healthy``).  The thresholds of the uniform axon at
    ``mu_d`` are then only bounds (a healthy stretch stabilises): the count to expect is two per unstable direction of
    the straight axon at ``mu_d`` (``expected_bifurcating``; ``thresholds`` lists those of the uniform axon for
    reference).  Each state also gets its bead positions and ``healthy_beads``, the beads where the damage ``H(Z)``
    is below 0.1 (clear of the front): are there states with beads on the healthy side?

    ``search_h`` (coarser than ``h``): the deflated continuation, and its searches, on that mesh, and every branch it
    finds followed on ``h`` (``defcon.Follower``: mesh sequencing).  The states are then those on ``h`` (each with
    ``energy_search_mesh``, its energy on the search mesh: the discretisation's measure), the bifurcation diagram and the
    ground state those of the search mesh, and ``not_followed`` the branches at mu that Newton did not carry to ``h``
    (or that are one there with another).

    ``capillary`` (with ``parameter="gamma"``): the capillary regime's branches bifurcate subcritically, fold close
    below their threshold and come back at large amplitude (the localised bulge), far from any state the searches start
    from.  An arclength continuation of the tethered axon in ``Gamma`` up to the target (``workflows.capillary``, in
    ``capillary/``; it goes round the fold) then gives its last state as a seed at the target value
    (``deflated_continuation(seeds=...)``); ``seeded`` in the summary names its branch (None: the continuation did not
    reach the target, or Newton failed from its state)."""
    from mpi4py import MPI

    from ..continuation import NewtonSettings
    from ..continuation.defcon import deflated_continuation
    from ..continuation.newton import Correctors
    from ..damage import find_beads
    from ..io import write_csv
    from ..linear.critical import tethered_thresholds
    from ..runfolder import RunFolder

    if axon.mu is None:
        raise ParameterError("states are found at a stiffness ratio: give mu (--mu)")
    if parameter not in ("mu", "gamma"):
        raise ParameterError(f"states are continued in mu or gamma, got {parameter!r}")
    if not (length > 0 and steps >= 2):
        raise ParameterError(f"need length > 0 and steps >= 2, got {length!r}, {steps!r}")
    if parameter == "mu" and axon.gamma:
        raise ParameterError("states in mu at a surface tension are not supported: continue in the tension (parameter='gamma')")
    if profile is not None:
        if parameter != "mu":
            raise ParameterError("states on a damage profile are continued in its mu_damaged (--mu), not in the tension")
        if not abs(profile.length / length - 1.0) < 1e-12:
            raise ParameterError(f"the damage profile's length {profile.length:g} is not the axon's, {length:g}")
        if not profile.mu_healthy < axon.mu:
            raise ParameterError(f"the damaged ratio mu (--mu) must exceed mu_healthy = {profile.mu_healthy:g}, got {axon.mu:g}")
    target = float(getattr(axon, parameter))
    comm = MPI.COMM_WORLD if comm is None else comm
    n, thresholds = tethered_thresholds(axon, length, parameter)
    if not np.isfinite(thresholds).any():
        raise ParameterError(f"no wave of a tethered axon of length {length:g} destabilises {axon.label()}: nothing bifurcates")
    first = float(np.nanmin(thresholds))
    below = [[int(a), float(b)] for a, b in zip(n, thresholds) if np.isfinite(b) and b < target]
    start = 0.95 * first if profile is None else max(0.95 * first, profile.mu_healthy * (1 + 1e-6))
    if not target > start:
        raise ParameterError(f"{parameter} must exceed 0.95 x the first threshold of this axon, {start:.6g}, got {target:g}")
    teams = workers is not None or scheduler is not None
    if teams and comm.size > 1:
        raise ParameterError("states: --workers or --scheduler runs one process per worker, not under mpirun")
    out, folder = Path(out), RunFolder(out, comm)
    if capillary and parameter != "gamma":
        raise ParameterError("capillary seeds the states in the tension: give the tension (--gamma)")
    from ..parameters import PARAMETERS

    PARAMETERS["search"].check(search)
    if search_h is not None:
        PARAMETERS["search_h"].check(search_h)
        if not search_h > h:
            raise ParameterError(f"--search-h (the search mesh) must be coarser than --h = {h:g}, got {search_h:g}")
        if comm.size > 1:
            raise ParameterError("states: --search-h runs on one process, not under mpirun")
    params = {**axon.parameters(include_mu=True), "length": length, "h": h, "steps": steps, "teams": teams,
              "continue": parameter, "seed": seed, "search": search, "search_h": search_h, "capillary": capillary}
    if profile is not None:
        params.update(profile=profile.kind, mu_healthy=profile.mu_healthy, position=profile.position, width=profile.width,
                      end=profile.end)
    if resume:
        folder.check_resume(params, {"teams": False, "continue": "mu", "seed": 0.05, "search": "every", "profile": None,
                                     "mu_healthy": None, "position": None, "width": None, "end": None, "search_h": None,
                                     "capillary": False})
    if profile is None:
        start_axon, start_profile, continued = axon.replace(**{parameter: start}), None, parameter
    else:  # the healthy axon, the damaged ratio continued
        start_axon, continued = axon.replace(mu=profile.mu_healthy), "mu_damaged"
        start_profile = dataclasses.replace(profile, mu_damaged=start)
    searched = h if search_h is None else search_h
    problem = _tethered_problem(start_axon, length, searched, continued, comm, start_profile)
    follower = fine = None
    if search_h is not None:
        from ..continuation.defcon import Follower

        fine = _tethered_problem(start_axon, length, h, continued, comm, start_profile)

        def transfer(x):
            problem.set_state(x)
            fine.interpolate_from(problem)
            return fine.get_state()

        follower = Follower(fine, transfer)
    folder.write_parameters(params, (problem if fine is None else fine).dofs)
    Correctors(problem, problem.parameter, NewtonSettings()).natural(start)
    values = np.geomspace(start, target, steps)
    seeds = None
    if capillary:  # the branch round its fold, by arclength continuation: its last state, a seed at the target
        from .capillary import run_capillary

        kept = []
        run_capillary(axon.replace(gamma=0.0), out / "capillary", length, target, gamma_start=start, h=searched,
                      comm=comm, keep_states=kept)  # (a resume runs it again: seconds, and its states are not kept)
        seeds = {steps - 1: [x for g, x in kept[-1:] if abs(g / target - 1) < 1e-9]}
    client = None
    try:
        if teams:
            import functools
            import json

            from ..continuation.defcon import Teams
            from .sweep import _client

            client = _client(scheduler, workers or 2, 1, 10.0)
            factory = functools.partial(_tethered_problem, start_axon, length, searched, continued, None, start_profile)
            teams = Teams(lambda f, args: client.gather(client.map(f, *map(list, zip(*args)), pure=False)), factory,
                          json.dumps(params, sort_keys=True), share=lambda value: client.scatter([value], broadcast=True)[0],
                          scatter=client.scatter)
        res = deflated_continuation(problem, values, [problem.get_state()], out=out, resume=resume, progress=progress,
                                    teams=teams or None, seed=seed, search=search, follower=follower, seeds=seeds)
    finally:
        if client is not None:
            from .sweep import _close

            _close(client)
    at_mu = [r for r in res.rows if r[continued] == values[-1]]
    searched_energy = {}
    for r in at_mu:
        problem.set_state(res.final_states[r["branch"]])
        searched_energy[r["branch"]] = problem.energy()
    final = res.final_states if fine is None else res.followed_states
    reported = at_mu if fine is None else [r for r in res.followed if r[continued] == values[-1]]
    if not reported:
        raise ParameterError(f"no state was carried to --h = {h:g} from the search mesh {search_h:g}: try a finer --search-h")
    state_problem = problem if fine is None else fine
    rows = []  # the states at mu: their beads
    for r in reported:
        state_problem.set_state(final[r["branch"]])
        curve = state_problem.curve("outer")
        beads = find_beads(curve[:, 0], curve[:, 1])
        straight = r["delta_r"] < 1e-6
        rows.append({"branch": r["branch"], "n_beads": 0 if straight else beads.count,
                     "mean_spacing": None if straight or not len(beads.spacings) else float(np.mean(beads.spacings)),
                     "energy": state_problem.energy(), "n_unstable": r["n_unstable"], "stable": r["n_unstable"] == 0,
                     "delta_r": r["delta_r"], "curve": curve})
        if fine is not None:
            rows[-1]["energy_search_mesh"] = searched_energy[r["branch"]]
        if profile is not None:
            at = np.asarray([] if straight else beads.positions, dtype=float)
            rows[-1].update(bead_positions=[round(float(z), 6) for z in at],
                            healthy_beads=int(np.sum(np.asarray(profile.damage(at)) < 0.1)) if at.size else 0)
    rows.sort(key=lambda s: s["energy"])
    ground = []  # the branch of lowest energy at each value of mu (energy_ratio: the same reference at one mu)
    for v in values:
        at = [r for r in res.rows if r[continued] == v]
        best = min(at, key=lambda r: r["energy_ratio"])
        ground.append([float(v), best["branch"], best["delta_r"], best["n_unstable"]])
    straight_unstable = [r["n_unstable"] for r in rows if r["n_beads"] == 0 and r["delta_r"] < 1e-6]
    expected = 2 * len(below) if profile is None else 2 * (straight_unstable[0] if straight_unstable else 0)
    summary = {**params, "dofs": state_problem.dofs, "thresholds": below, "expected_bifurcating": expected,
               "beaded_found": sum(1 for s in rows if s["n_beads"] > 0),
               "states": [{k: v for k, v in s.items() if k != "curve"} for s in rows],
               "branches": res.branches, "ground_state": ground}
    if capillary:  # the branch the seed is (new, or one the searches had found)
        summary["seeded"] = (res.seeded.get(steps - 1) or [None])[0]
    if fine is not None:
        summary["not_followed"] = sorted(set(searched_energy) - {r["branch"] for r in reported})
    if folder.rank == 0:
        write_csv(out / "states.csv", summary["states"], list(summary["states"][0]))
        from ..plotting.postbuckling import plot_bifurcation_diagram, plot_states
        from .figures import _save

        figures = {"states": plot_states(rows, target, parameter),
                   "bifurcation_diagram": plot_bifurcation_diagram(res.rows, continued)}
        summary["figures"] = [str(f) for f in _save(figures, out)]
    folder.write_summary(summary)
    return summary
