"""Deflated continuation: every branch of solutions over a list of parameter values, those not connected to the start
included (Farrell, Beentjes and Birkisson, arXiv:1603.00809, 2016; the ``defcon`` algorithm), on the engine's protocol.

At each value ``v_j`` of the list:

1. **continuation**: each branch alive at ``v_{j-1}`` is continued by Newton from its last state (a secant predictor
   from its last two, then the last state itself); a result that another branch already holds at ``v_j`` is refused
   and Newton is run again deflated against the solutions found there, so that two branches cannot merge; a branch
   whose Newton fails ends there (typically at a fold);
2. **search**: from every solution at ``v_{j-1}``, deflated Newton (``deflation.deflated_newton``) again and again with
   every solution found at ``v_j`` deflated; each new solution starts a new branch at ``v_j``.  A solution with
   unstable directions is also a source displaced by ``+- seed`` along each of them (the problem's optional
   ``unstable_modes(n)``, else its critical mode ``Stability.mode``; scaled to unit arclength norm): a branch that
   bifurcates from it leaves along one of them, and a solution that is the same at every value (a trivial branch)
   would otherwise be the start of every search, where ``M`` is infinite.

With ``teams`` (a ``Teams``: a map onto workers, each with its own copy of the problem), the continuations of step 1 and
the searches of step 2 run in parallel, one task per branch and per source.  A team's searches deflate the solutions
known at the start of the search and its own finds; the finds are then merged in the order of the sources, a find that
an earlier one (or a continued branch) holds being dropped.  So the branches found do not depend on the number of
workers (one gives the same as two), though they may differ from a run without teams, whose searches deflate every
earlier find.

Each solution gets the problem's observables and its number of unstable directions (``stability()`` at its
factorisation).  ``deflated_continuation`` writes ``branches.csv`` (one row per solution: branch, parameter,
observables, ``n_unstable``) after every value, atomically, and a checkpoint of the states at the last value
(``defcon.npz``): ``resume=True`` continues an interrupted run from it and gives the same branches.
"""

from __future__ import annotations

import json
import threading
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io import save_npz, write_csv
from .deflation import Deflation, deflated_newton
from .newton import Correctors, NewtonSettings
from .protocol import ConvergenceError, weighted_dot

__all__ = ["DeflatedBranches", "Teams", "deflated_continuation"]

CSV, CHECKPOINT = "branches.csv", "defcon.npz"


@dataclass
class DeflatedBranches:
    """The result: ``rows`` (dicts: ``branch``, the parameter, the observables, ``n_unstable``), per parameter value
    in order, the parameter's name, and ``final_states`` (each branch's state at the last value reached); ``count(value)``: the solutions at a value; ``branch(i)``: one branch's rows."""

    parameter: str
    rows: list = field(default_factory=list)
    final_states: dict = field(default_factory=dict)  # branch -> its state at the last value reached

    def count(self, value: float) -> int:
        return sum(1 for r in self.rows if r[self.parameter] == value)

    def branch(self, index: int) -> list:
        return [r for r in self.rows if r["branch"] == index]

    @property
    def branches(self) -> int:
        return 1 + max((r["branch"] for r in self.rows), default=-1)


@dataclass(frozen=True)
class Teams:
    """Where the tasks of a deflated continuation run: ``map(function, argument_tuples) -> results`` in order (on Dask
    workers ``lambda f, args: client.gather(client.map(f, *map(list, zip(*args)), pure=False))``; a map of calls runs
    them here), and ``factory``, a picklable callable that builds the problem on a worker (once per worker process or
    thread, kept under ``key``, which names the problem)."""

    map: object
    factory: object
    key: str
    share: object = None  # share(value) -> what the tasks receive for a value common to many of them (Dask: scattered once)

    def run(self, function, arguments: list) -> list:
        """``function(key, factory, *a)`` for each tuple ``a`` of ``arguments``, on the workers (none: no call)."""
        return list(self.map(function, [(self.key, self.factory, *a) for a in arguments])) if arguments else []


_WORKER = threading.local()  # the problem this worker (process or thread) built, and its key


def _worker_problem(key: str, factory):
    if getattr(_WORKER, "key", None) != key:
        _WORKER.problem, _WORKER.key = factory(), key
    return _WORKER.problem


def _continue(problem, correct, v, guesses):
    """``(i, x)``: the first of ``guesses``, ``i``, from which Newton converges at ``v`` (plain, undeflated), and its
    solution; ``(len(guesses), None)`` if none."""
    for i, guess in enumerate(guesses):
        problem.set_state(guess)
        try:
            correct.natural(v)
        except ConvergenceError:
            continue
        return i, problem.get_state()
    return len(guesses), None


def _search(problem, v, source, deflation, settings, max_iterations, stagnation) -> list:
    """Deflated Newton from ``source`` again and again, each find deflated (appended to ``deflation.known``); the finds."""
    found = []
    while True:
        problem.set_state(source)
        try:
            with np.errstate(over="ignore", invalid="ignore"):  # a diverging search is a failed one
                deflated_newton(problem, v, deflation, settings, max_iterations, stagnation=stagnation)
        except ConvergenceError:
            return found
        found.append(problem.get_state())
        deflation.known.append(found[-1])


def _team_continue(key, factory, v, guesses, settings):
    problem = _worker_problem(key, factory)
    return _continue(problem, Correctors(problem, problem.parameter, settings), v, guesses)


def _team_search(key, factory, v, source, known, power, shift, settings, max_iterations, stagnation):
    problem = _worker_problem(key, factory)
    return _search(problem, v, source, Deflation(problem, list(known), power, shift), settings, max_iterations, stagnation)


def _point(problem, value: float, branch: int, name: str) -> tuple:
    """The row of the current state at ``value`` and its unstable modes (``unstable_modes`` or ``Stability.mode``;
    none where it is stable)."""
    problem.factorize(value)
    stab = problem.stability()
    n = stab.n_unstable if stab.n_unstable is not None else int(np.sum(np.asarray(stab.eigenvalues) < 0))
    obs = {k: v for k, v in problem.observables().items() if isinstance(v, (int, float, np.integer, np.floating))}
    row = {"branch": branch, name: float(value), **{k: float(v) for k, v in obs.items()}, "n_unstable": int(n)}
    if n == 0:
        return row, []
    if hasattr(problem, "unstable_modes"):  # optional: every unstable direction
        return row, [np.asarray(m, dtype=float) for m in problem.unstable_modes(n)]
    return row, [] if stab.mode is None else [np.asarray(stab.mode, dtype=float)]


def deflated_continuation(problem, values, guesses, out=None, power: float = 2.0, shift: float = 1.0,
                          settings: NewtonSettings = NewtonSettings(), max_iterations: int = 100, resume: bool = False,
                          progress=None, seed: float = 0.05, distinct: float = 1e-6, stagnation: int = 0,
                          teams: Teams | None = None) -> DeflatedBranches:
    """Every branch over ``values`` (module docstring) from the solutions that deflated Newton finds from ``guesses``
    (states) at the first value; ``seed``: the displacement of the sources along the unstable modes; ``distinct``: two
    states closer than this (relative, in the norm) are one; ``stagnation``: a search gives up after this many damped
    steps without halving the deflated merit (``deflated_newton``; 0, the default: never; the continuation of a branch
    never does).  Measured on the FEM tethered axon (rho 0.9, lambda_a 0.5, mu = 800): 3 halves the factorisations at
    L = 19, h = 0.4 with the same 4 of 4 states, but at L = 30, h = 0.2 it finds 4 of the 6 (0 finds 5).
    ``out``: a folder for ``branches.csv`` and the checkpoint (None: in memory only); ``progress(value, rows_at_value)``
    after each value; ``teams``: run the continuations and the searches on workers (module docstring)."""
    name = problem.parameter.name
    values = [float(v) for v in values]
    result = DeflatedBranches(name)
    alive = {}  # branch -> (state at the last value, state at the one before or None)
    modes = {}  # branch -> its unstable modes at the last value
    start = 0
    out = None if out is None else Path(out)
    if resume and out is not None and (out / CHECKPOINT).exists():
        data = np.load(out / CHECKPOINT)
        saved = json.loads(str(data["meta"]))
        if saved["values"] != values:
            raise ValueError(f"--resume with other parameter values than the run in {out}")
        result.rows = saved["rows"]
        start = saved["done"]
        for b, prev_ok in zip(saved["alive"], saved["has_previous"]):
            alive[b] = (data[f"x{b}"], data[f"p{b}"] if prev_ok else None)
            modes[b] = [data[key] for key in sorted((k for k in data.files if k.startswith(f"m{b}_")),
                                                    key=lambda k: int(k.split("_")[1]))]
    correct = Correctors(problem, problem.parameter, settings)
    for j in range(start, len(values)):
        v = values[j]
        here = []  # (branch, state) at v
        deflation = Deflation(problem, [], power, shift)
        if j == 0:
            sources = [np.array(g, dtype=float) for g in guesses]
        else:
            order = sorted(alive)
            tries = {}  # the secant predictor, then the last state
            for b in order:
                x, x_prev = alive[b]
                secant = None if x_prev is None else x + (x - x_prev) * ((v - values[j - 1]) / (values[j - 1] - values[j - 2]))
                tries[b] = [x] if secant is None else [secant, x]
            plain = {}  # b -> (i, x): the first guess from which a worker's plain Newton converged, and its solution
            if teams is not None:  # every branch's plain Newton on the workers; a merge is then undone here, in order
                plain = dict(zip(order, teams.run(_team_continue, [(v, tries[b], settings) for b in order])))
            for b in order:
                found = None
                for i, guess in enumerate(tries[b]):  # plain Newton, then deflated: as without teams
                    for deflated in (False, True):
                        if not deflated and b in plain and plain[b][0] >= i:  # a worker ran this plain Newton
                            if plain[b][0] > i:
                                continue  # it failed from this guess
                            problem.set_state(plain[b][1])
                        else:
                            problem.set_state(guess)
                            try:
                                if deflated:
                                    deflated_newton(problem, v, deflation, settings, max_iterations)
                                else:
                                    correct.natural(v)
                            except ConvergenceError:
                                continue
                        if deflation.distance(problem.get_state()) > distinct:  # not a solution another branch holds
                            found = problem.get_state()
                            break
                    if found is not None:
                        break
                if found is not None:  # (else the branch ends: a fold, or it ran into another)
                    here.append((b, found))
                    deflation.known.append(found)
            sources = []
            for b, (x, _) in sorted(alive.items()):
                sources.append(x)
                for m in modes.get(b, []):
                    m = m / np.sqrt(weighted_dot(problem, m, m))
                    sources += [x + seed * m, x - seed * m]
        continued = {b for b, _ in here}
        next_branch = result.branches
        if teams is None:  # the search for new branches, each deflating every earlier find
            for source in sources:
                for x in _search(problem, v, source, deflation, settings, max_iterations, stagnation):
                    here.append((next_branch, x))
                    next_branch += 1
        else:  # one team per source, deflating what was known before the search; merged in the sources' order
            known = list(deflation.known) if teams.share is None else teams.share(list(deflation.known))
            finds = teams.run(_team_search, [(v, source, known, power, shift, settings, max_iterations, stagnation)
                                             for source in sources])
            for x in (x for team in finds for x in team):
                if deflation.distance(x) > distinct:
                    here.append((next_branch, x))
                    deflation.known.append(x)
                    next_branch += 1
        rows, modes = [], {}
        for b, x in here:
            problem.set_state(x)
            row, modes[b] = _point(problem, v, b, name)
            rows.append(row)
        result.rows += rows
        alive = {b: (x, alive[b][0] if b in continued else None) for b, x in here}
        if out is not None:
            columns = list(dict.fromkeys(k for r in result.rows for k in r))
            write_csv(out / CSV, result.rows, columns)
            meta = {"values": values, "done": j + 1, "rows": result.rows, "alive": sorted(alive),
                    "has_previous": [alive[b][1] is not None for b in sorted(alive)]}
            arrays = {f"x{b}": x for b, (x, _) in alive.items()}
            arrays.update({f"p{b}": p for b, (_, p) in alive.items() if p is not None})
            arrays.update({f"m{b}_{i}": m for b, ms in modes.items() for i, m in enumerate(ms)})
            save_npz(out / CHECKPOINT, meta=np.array(json.dumps(meta)), **arrays)
        if progress is not None:
            progress(v, rows)
    result.final_states = {b: x for b, (x, _) in alive.items()}
    return result
