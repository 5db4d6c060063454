"""Every state of a tethered axon at a given stiffness ratio: deflated continuation on the finite elements (issue 22).

``find_states`` follows a tethered axon (sliding ends, length ``L``) in ``mu`` from below its first linear threshold
``min_n mu(n pi / L)`` to ``mu`` with ``continuation.defcon.deflated_continuation``: at each value the known states
are continued and new ones searched by deflated Newton from every state, displaced along each of its unstable
directions (``AxonProblem.unstable_modes``), so that every branch bifurcating from the straight axon below ``mu`` is
met just past its threshold, where it is close to the straight state.  At ``mu`` each state gets its bead count and
mean spacing (``damage.find_beads``), energy, and number of unstable directions; the linear thresholds below ``mu``
(the modes ``n`` with ``mu(n pi / L) < mu``) say how many bifurcating pairs to expect.

Run folder: ``params.json``, ``branches.csv`` and the checkpoint (``--resume``), ``states.csv``, ``summary.json``,
``states.png`` / ``.pdf`` (the outer surface of every state), ``bifurcation_diagram.png`` / ``.pdf`` (every branch's
delta r against mu, stability marked, the lowest energy starred).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..model import Axon, ParameterError

__all__ = ["find_states"]


def _tethered_problem(axon: Axon, length: float, h: float, parameter: str = "mu", comm=None):
    """The tethered axon of ``find_states``, continued in ``parameter``; without ``comm`` on this process alone (a Dask
    worker's copy: ``continuation.defcon.Teams``)."""
    from ..fem.forms import Discretisation
    from ..fem.geometry import Domain
    from ..fem.problem import AxonProblem
    from .sweep import _fem_on_this_rank

    return AxonProblem(axon, Domain.tethered(length), Discretisation(h=h, imperfection=0.0),
                       _fem_on_this_rank() if comm is None else comm, parameter=parameter)


def find_states(axon: Axon, length: float, out, h: float = 0.2, steps: int = 12, resume: bool = False, comm=None,
                progress=None, workers: int | None = None, scheduler: str | None = None, parameter: str = "mu",
                seed: float = 0.05) -> dict:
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
    (the capillary regime: the localised bulge beside the periodic states); the thresholds are then in ``Gamma``."""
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
    target = float(getattr(axon, parameter))
    comm = MPI.COMM_WORLD if comm is None else comm
    n, thresholds = tethered_thresholds(axon, length, parameter)
    if not np.isfinite(thresholds).any():
        raise ParameterError(f"no wave of a tethered axon of length {length:g} destabilises {axon.label()}: nothing bifurcates")
    first = float(np.nanmin(thresholds))
    below = [[int(a), float(b)] for a, b in zip(n, thresholds) if np.isfinite(b) and b < target]
    start = 0.95 * first
    if not target > start:
        raise ParameterError(f"{parameter} must exceed 0.95 x the first threshold of this axon, {start:.6g}, got {target:g}")
    teams = workers is not None or scheduler is not None
    if teams and comm.size > 1:
        raise ParameterError("states: --workers or --scheduler runs one process per worker, not under mpirun")
    out, folder = Path(out), RunFolder(out, comm)
    params = {**axon.parameters(include_mu=True), "length": length, "h": h, "steps": steps, "teams": teams,
              "continue": parameter, "seed": seed}
    if resume:
        folder.check_resume(params, {"teams": False, "continue": "mu", "seed": 0.05})
    start_axon = axon.replace(**{parameter: start})
    problem = _tethered_problem(start_axon, length, h, parameter, comm)
    folder.write_parameters(params, problem.dofs)
    Correctors(problem, problem.parameter, NewtonSettings()).natural(start)
    values = np.geomspace(start, target, steps)
    client = None
    try:
        if teams:
            import functools
            import json

            from ..continuation.defcon import Teams
            from .sweep import _client

            client = _client(scheduler, workers or 2, 1, 10.0)
            factory = functools.partial(_tethered_problem, start_axon, length, h, parameter)
            teams = Teams(lambda f, args: client.gather(client.map(f, *map(list, zip(*args)), pure=False)), factory,
                          json.dumps(params, sort_keys=True), share=lambda value: client.scatter([value], broadcast=True)[0])
        res = deflated_continuation(problem, values, [problem.get_state()], out=out, resume=resume, progress=progress,
                                    teams=teams or None, seed=seed)
    finally:
        if client is not None:
            from .sweep import _close

            _close(client)
    rows = []  # the states at mu: their beads
    for r in (r for r in res.rows if r[parameter] == values[-1]):
        problem.set_state(res.final_states[r["branch"]])
        curve = problem.curve("outer")
        beads = find_beads(curve[:, 0], curve[:, 1])
        straight = r["delta_r"] < 1e-6
        rows.append({"branch": r["branch"], "n_beads": 0 if straight else beads.count,
                     "mean_spacing": None if straight or not len(beads.spacings) else float(np.mean(beads.spacings)),
                     "energy": problem.energy(), "n_unstable": r["n_unstable"], "stable": r["n_unstable"] == 0,
                     "delta_r": r["delta_r"], "curve": curve})
    rows.sort(key=lambda s: s["energy"])
    ground = []  # the branch of lowest energy at each value of mu (energy_ratio: the same reference at one mu)
    for v in values:
        at = [r for r in res.rows if r[parameter] == v]
        best = min(at, key=lambda r: r["energy_ratio"])
        ground.append([float(v), best["branch"], best["delta_r"], best["n_unstable"]])
    summary = {**params, "dofs": problem.dofs, "thresholds": below, "expected_bifurcating": 2 * len(below),
               "beaded_found": sum(1 for s in rows if s["n_beads"] > 0),
               "states": [{k: v for k, v in s.items() if k != "curve"} for s in rows],
               "branches": res.branches, "ground_state": ground}
    if folder.rank == 0:
        write_csv(out / "states.csv", summary["states"], list(summary["states"][0]))
        from ..plotting.postbuckling import plot_bifurcation_diagram, plot_states
        from .figures import _save

        figures = {"states": plot_states(rows, target, parameter),
                   "bifurcation_diagram": plot_bifurcation_diagram(res.rows, parameter)}
        summary["figures"] = [str(f) for f in _save(figures, out)]
    folder.write_summary(summary)
    return summary
