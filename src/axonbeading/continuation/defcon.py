"""Deflated continuation: every branch of solutions over a list of parameter values, those not connected to the start
included (Farrell, Beentjes and Birkisson, arXiv:1603.00809, 2016; the ``defcon`` algorithm), on the engine's protocol.

At each value ``v_j`` of the list:

1. **continuation**: each branch alive at ``v_{j-1}`` is continued by Newton from its last state (the tangent
   predictor on its last factorisation, the secant from its last two, then the last state itself, then the step in 2,
   4, 8 substeps); a result that another branch already holds at ``v_j`` is refused and Newton is run again deflated
   against the solutions found there, so that two branches cannot merge; a branch whose Newton fails ends there
   (typically at a fold);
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

``search="changes"`` searches only where a branch's number of unstable directions changes (and from branches that
end): far fewer searches, the branches that bifurcate from known ones still met.  ``seeds`` adds states found
elsewhere (e.g. by an arclength continuation round a fold).  A ``Follower`` follows every branch on a second problem,
the same system on a finer mesh (mesh sequencing: the searches on the coarse mesh, the states on the fine one).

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

__all__ = ["DeflatedBranches", "Follower", "Teams", "deflated_continuation"]

CSV, CHECKPOINT = "branches.csv", "defcon.npz"
SEARCHES = ("every", "changes")  # where new branches are sought: from every state at every value, or where counts change


@dataclass
class DeflatedBranches:
    """The result: ``rows`` (dicts: ``branch``, the parameter, the observables, ``n_unstable``), per parameter value
    in order, the parameter's name, and ``final_states`` (each branch's state at the last value reached); ``count(value)``: the solutions at a value; ``branch(i)``: one branch's rows."""

    parameter: str
    rows: list = field(default_factory=list)
    final_states: dict = field(default_factory=dict)  # branch -> its state at the last value reached
    followed: list = field(default_factory=list)  # the follower's rows (``Follower``), as ``rows``
    followed_states: dict = field(default_factory=dict)  # branch -> its state on the follower at the last value
    seeded: dict = field(default_factory=dict)  # j -> the branch each seed at values[j] is (None: its Newton failed)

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
    scatter: object = None  # scatter(values) -> what the tasks receive for values one task each (Dask: out of the graph)

    def place(self, values: list) -> list:
        """``values`` as the tasks receive them, one each (``scatter``; none: as they are)."""
        return values if self.scatter is None or not values else list(self.scatter(values))

    def run(self, function, arguments: list) -> list:
        """``function(key, factory, *a)`` for each tuple ``a`` of ``arguments``, on the workers (none: no call)."""
        return list(self.map(function, [(self.key, self.factory, *a) for a in arguments])) if arguments else []


@dataclass
class Follower:
    """Every branch of a deflated continuation followed on a second ``problem``, the same system on a finer mesh (mesh
    sequencing): the searches, which cost most, run on the first problem, and here each branch is only continued.

    At each value, each branch alive on the first problem is continued here by plain Newton from its own state here at
    the value before (the tangent predictor ``-J^-1 dF/dvalue`` on the factorisation of its converged state, then the
    secant, then that state), or, where it has none (a new branch, or one lost here before) or these fail, from
    ``transfer(x)``: its state on the first problem carried over (a young branch is close to the state it leaves, so the
    transfer lands in Newton's basin).  Where plain Newton fails or lands on a solution another branch holds here,
    deflated Newton is run from the same guess (its line search on the deflated merit carries the young branches of the
    test axon where plain Newton's does not); a branch that still finds none is not here at this value (two branches
    of the first problem that are one here, or one that Newton does not carry over).  (The deflation here has the default
    power, shift and iterations of ``deflated_newton``.)  Rows (the observables; ``n_unstable`` at the last value only,
    from ``stability()``) go into ``DeflatedBranches.followed``."""

    problem: object
    transfer: object  # transfer(x) -> a state of ``problem``, from ``x``, a state of the problem that is searched
    settings: NewtonSettings = NewtonSettings()
    distinct: float = 1e-6
    alive: dict = field(default_factory=dict)  # branch -> (state, state at the value before or None, tangent)

    def step(self, values: list, j: int, here: list, name: str) -> list:
        """Follow the branches ``here`` (``(branch, state)`` on the first problem at ``values[j]``); their rows."""
        problem, v = self.problem, values[j]
        correct = Correctors(problem, problem.parameter, self.settings)
        deflation, alive, rows = Deflation(problem, []), {}, []
        for b, x_first in here:
            tries = []
            if b in self.alive and j > 0:
                x, x_prev, tangent = self.alive[b]
                tries.append(x + tangent * (v - values[j - 1]))
                if x_prev is not None:
                    tries.append(_secant(x, x_prev, values, j))
                tries.append(x)
            tries.append(None)  # the transfer, last (computed once, if needed)
            x_new = carried = None
            for guess, deflated in ((g, d) for g in tries for d in (False, True)):
                if guess is None and carried is None:
                    carried = self.transfer(x_first)
                problem.set_state(carried if guess is None else guess)
                try:  # plain Newton; where it fails or lands on another branch's solution, deflated from the same guess
                    if deflated:
                        deflated_newton(problem, v, deflation, self.settings)
                    else:
                        correct.natural(v)
                except ConvergenceError:
                    continue
                if deflation.distance(problem.get_state()) > self.distinct:
                    x_new = problem.get_state()
                    break
            if x_new is None:
                continue  # not here: lost, or one with another branch
            deflation.known.append(x_new)
            problem.set_state(x_new)
            problem.factorize(v)
            tangent = -problem.solve(problem.parameter_derivative(v))
            n = _unstable_count(problem.stability()) if j == len(values) - 1 else None
            rows.append({"branch": b, name: float(v), **_scalars(problem), "n_unstable": n})
            alive[b] = (x_new, self.alive[b][0] if b in self.alive else None, tangent)
        self.alive = alive
        return rows

    def arrays(self) -> dict:
        """The checkpoint's arrays of the branches alive here."""
        out = {}
        for b, (x, x_prev, tangent) in self.alive.items():
            out.update({f"fx{b}": x, f"ft{b}": tangent, **({} if x_prev is None else {f"fp{b}": x_prev})})
        return out

    def restore(self, data, branches: list) -> None:
        self.alive = {b: (data[f"fx{b}"], data[f"fp{b}"] if f"fp{b}" in data.files else None, data[f"ft{b}"])
                      for b in branches}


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


def _substeps(problem, correct, x, v0: float, v1: float, halvings: int):
    """``x`` (a solution at ``v0``) continued to ``v1`` by plain Newton in 2, 4, ... ``2**halvings`` equal steps of the
    parameter's ``s`` (a secant predictor from the second step, else the last state); the state at ``v1``, or None."""
    par = problem.parameter
    s0, s1 = par.to_s(v0), par.to_s(v1)
    for k in range(1, halvings + 1):
        n, prev = 2 ** k, None
        problem.set_state(x)
        try:
            for i in range(1, n + 1):
                here = problem.get_state()
                value = par.from_s(s0 + (s1 - s0) * i / n)
                try:
                    if prev is not None:
                        problem.set_state(2.0 * here - prev)
                    correct.natural(value)
                except ConvergenceError:
                    if prev is None:
                        raise
                    problem.set_state(here)
                    correct.natural(value)
                prev = here
            return problem.get_state()
        except ConvergenceError:
            continue
    return None


def _secant(x, x_prev, values: list, j: int):
    """The secant predictor at ``values[j]`` from the states at the two values before."""
    return x + (x - x_prev) * ((values[j] - values[j - 1]) / (values[j - 1] - values[j - 2]))


def _unstable_count(stab) -> int:
    """The number of unstable directions of a ``Stability`` (its inertia, else its negative eigenvalues)."""
    return int(stab.n_unstable if stab.n_unstable is not None else np.sum(np.asarray(stab.eigenvalues) < 0))


def _scalars(problem) -> dict:
    """The problem's scalar observables, as floats (a row's columns)."""
    return {k: float(v) for k, v in problem.observables().items() if isinstance(v, (int, float, np.integer, np.floating))}


def _displaced(problem, x, modes, seed: float, itself: bool = False) -> list:
    """``x +- seed m`` for each of ``modes`` (scaled to unit norm), after ``x`` itself if ``itself``: a search's sources."""
    out = [x] if itself else []
    for m in modes:
        m = m / np.sqrt(weighted_dot(problem, m, m))
        out += [x + seed * m, x - seed * m]
    return out


def _merge(finds: list, deflation: Deflation, distinct: float) -> list:
    """The teams' ``finds`` (a list per source) in the sources' order, each appended to ``deflation.known`` unless an
    earlier one (or a known solution) holds it."""
    out = []
    for x in (x for team in finds for x in team):
        if deflation.distance(x) > distinct:
            out.append(x)
            deflation.known.append(x)
    return out


def _point(problem, value: float, branch: int, name: str, tangents: dict) -> tuple:
    """The row of the current state at ``value`` and its unstable modes (``unstable_modes`` or ``Stability.mode``;
    none where it is stable); ``tangents[branch]``: ``dx/dvalue = -J^-1 dF/dvalue`` on the same factorisation (the
    next value's first predictor)."""
    problem.factorize(value)
    tangents[branch] = -problem.solve(problem.parameter_derivative(value))
    stab = problem.stability()
    n = _unstable_count(stab)
    row = {"branch": branch, name: float(value), **_scalars(problem), "n_unstable": n}
    if n == 0:
        return row, []
    if hasattr(problem, "unstable_modes"):  # optional: every unstable direction
        return row, [np.asarray(m, dtype=float) for m in problem.unstable_modes(n)]
    return row, [] if stab.mode is None else [np.asarray(stab.mode, dtype=float)]


def deflated_continuation(problem, values, guesses, out=None, power: float = 2.0, shift: float = 1.0,
                          settings: NewtonSettings = NewtonSettings(), max_iterations: int = 100, resume: bool = False,
                          progress=None, seed: float = 0.05, distinct: float = 1e-6, stagnation: int = 0,
                          teams: Teams | None = None, search: str = "every", substeps: int = 3,
                          follower: Follower | None = None, seeds: dict | None = None) -> DeflatedBranches:
    """Every branch over ``values`` (module docstring) from the solutions that deflated Newton finds from ``guesses``
    (states) at the first value; ``seed``: the displacement of the sources along the unstable modes; ``distinct``: two
    states closer than this (relative, in the norm) are one; ``stagnation``: a search gives up after this many damped
    steps without halving the deflated merit (``deflated_newton``; 0, the default: never; the continuation of a branch
    never does).  Measured on the FEM tethered axon (rho 0.9, lambda_a 0.5, mu = 800): 3 halves the factorisations at
    L = 19, h = 0.4 with the same 4 of 4 states, but at L = 30, h = 0.2 it finds 4 of the 6 (0 finds 5).
    ``out``: a folder for ``branches.csv`` and the checkpoint (None: in memory only); ``progress(value, rows_at_value)``
    after each value; ``teams``: run the continuations and the searches on workers (module docstring); ``substeps``: a
    branch whose Newton fails from its predictors is tried again in 2, 4, ... ``2**substeps`` smaller steps before it
    ends (0: never); ``follower``: every branch also followed on a finer mesh (``Follower``; its rows and states in
    ``followed``, ``followed_states``, its state in the checkpoint); ``seeds``: ``{j: [states]}``, states from elsewhere
    (e.g. an arclength continuation that went round a fold) corrected by plain Newton at ``values[j]``, each a new
    branch where it is not one already known there (``DeflatedBranches.seeded``: the branch each seed is, or None
    where its Newton failed; with ``"changes"`` a new seed with unstable directions is searched from, like any new
    branch).

    ``search="changes"``: search only where a branch's number of unstable directions has changed, at the value where
    the change is seen and at the next (at the first two values: every branch), from that branch's state displaced
    along its unstable modes (its last ones if it has none now), from every new branch with unstable modes in turn,
    until no search finds more, and from the last state of each branch that ends (``SEARCHES``).  A branch that
    bifurcates from a known one is met this way; a branch connected to none (born at a fold away from every known
    state) is not, and a run can be left with no solution past a fold (the Gelfand S-curve): that needs the default,
    ``"every"``, or a seed."""
    if search not in SEARCHES:
        raise ValueError(f"search must be one of {', '.join(SEARCHES)}, got {search!r}")
    name = problem.parameter.name
    values = [float(v) for v in values]
    result = DeflatedBranches(name)
    alive = {}  # branch -> (state at the last value, state at the one before or None)
    modes = {}  # branch -> its unstable modes at the last value
    tangents = {}  # branch -> dx/dvalue at the last value
    last_modes = {}  # branch -> its unstable modes at the last value that had some
    start = 0
    out = None if out is None else Path(out)
    if resume and out is not None and (out / CHECKPOINT).exists():
        data = np.load(out / CHECKPOINT)
        saved = json.loads(str(data["meta"]))
        if saved["values"] != values:
            raise ValueError(f"--resume with other parameter values than the run in {out}")
        result.rows = saved["rows"]
        start = saved["done"]
        if follower is not None:
            if "followed" not in saved:
                raise ValueError(f"--resume with a follower of a run in {out} that had none")
            result.followed = saved["followed"]
            follower.restore(data, saved["followed_alive"])
        for b, prev_ok in zip(saved["alive"], saved["has_previous"]):
            alive[b] = (data[f"x{b}"], data[f"p{b}"] if prev_ok else None)
            modes[b] = [data[key] for key in sorted((k for k in data.files if k.startswith(f"m{b}_")),
                                                    key=lambda k: int(k.split("_")[1]))]
            if f"t{b}" in data.files:
                tangents[b] = data[f"t{b}"]
        for key in sorted((k for k in data.files if k.startswith("l")), key=lambda k: tuple(map(int, k[1:].split("_")))):
            last_modes.setdefault(int(key[1:].split("_")[0]), []).append(data[key])
    correct = Correctors(problem, problem.parameter, settings)
    for j in range(start, len(values)):
        v = values[j]
        here = []  # (branch, state) at v
        deflation = Deflation(problem, [], power, shift)
        if j == 0:
            sources = [np.array(g, dtype=float) for g in guesses]
        else:
            order = sorted(alive)
            tries = {}  # the tangent predictor, the secant, then the last state
            for b in order:
                x, x_prev = alive[b]
                secant = None if x_prev is None else _secant(x, x_prev, values, j)
                tangent = None if b not in tangents else x + tangents[b] * (v - values[j - 1])
                tries[b] = [y for y in (tangent, secant, x) if y is not None]
            plain = {}  # b -> (i, x): the first guess from which a worker's plain Newton converged, and its solution
            if teams is not None:  # every branch's plain Newton on the workers; a merge is then undone here, in order
                plain = dict(zip(order, teams.run(_team_continue, [(v, g, settings) for g in
                                                                   teams.place([tries[b] for b in order])])))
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
                if found is None and substeps:  # the step in smaller ones, each from the last (a young branch grows fast)
                    x = _substeps(problem, correct, alive[b][0], values[j - 1], v, substeps)
                    found = x if x is not None and deflation.distance(x) > distinct else None
                if found is not None:  # (else the branch ends: a fold, or it ran into another)
                    here.append((b, found))
                    deflation.known.append(found)
            sources = [] if search != "every" else [y for b, (x, _) in sorted(alive.items())
                                                     for y in _displaced(problem, x, modes.get(b, []), seed, True)]
        next_branch = result.branches
        for x in (seeds or {}).get(j, []):  # states from elsewhere, before the searches
            problem.set_state(np.asarray(x, dtype=float))
            try:
                correct.natural(v)
            except ConvergenceError:
                result.seeded.setdefault(j, []).append(None)
                continue
            y = problem.get_state()
            if deflation.distance(y) > distinct:
                here.append((next_branch, y))
                deflation.known.append(y)
                next_branch += 1
            result.seeded.setdefault(j, []).append(min(here, key=lambda bx: weighted_dot(problem, bx[1] - y, bx[1] - y))[0])
        continued = {b for b, _ in here if b in alive}
        if search == "changes":  # the first value: from the guesses; then from the branches lost here, and below
            sources = sources if j == 0 else [y for b, (x, _) in sorted(alive.items()) if b not in continued
                                              for y in _displaced(problem, x, modes.get(b, []), seed, True)]
        def searched(sources: list) -> list:
            """The new solutions the searches from ``sources`` find at ``v`` (each deflated from then on): in order,
            each search deflating every earlier find, or one team per source, deflating what was known before the
            search, merged in the sources' order."""
            if teams is None:
                return [x for source in sources for x in _search(problem, v, source, deflation, settings, max_iterations,
                                                                 stagnation)]
            known = list(deflation.known) if teams.share is None else teams.share(list(deflation.known))
            return _merge(teams.run(_team_search, [(v, source, known, power, shift, settings, max_iterations, stagnation)
                                                   for source in teams.place(sources)]), deflation, distinct)

        for x in searched(sources):
            here.append((next_branch, x))
            next_branch += 1
        last_modes.update({b: m for b, m in modes.items() if m})  # each branch's last unstable modes
        rows, modes = [], {}
        for b, x in here:
            problem.set_state(x)
            row, modes[b] = _point(problem, v, b, name, tangents)
            rows.append(row)
        if search == "changes":  # rounds of searches from the branches whose count changed, then from the new ones
            count = {r["branch"]: r["n_unstable"] for r in rows}
            before = [{r["branch"]: r["n_unstable"] for r in result.rows if r[name] == values[i]} for i in (j - 1, j - 2) if i >= 0]
            queue = [b for b, _ in here if len(before) < 2 or any(count[b] != c.get(b, -1) for c in before)]
            state = dict(here)
            while queue:
                new = searched([y for b in queue for y in _displaced(problem, state[b], modes[b] or last_modes.get(b, []),
                                                                    seed)])
                queue = []
                for x in new:
                    problem.set_state(x)
                    row, modes[next_branch] = _point(problem, v, next_branch, name, tangents)
                    rows.append(row)
                    here.append((next_branch, x))
                    state[next_branch] = x
                    queue.append(next_branch)
                    next_branch += 1
        result.rows += rows
        if follower is not None:
            result.followed += follower.step(values, j, here, name)
        alive = {b: (x, alive[b][0] if b in continued else None) for b, x in here}
        if out is not None:
            columns = list(dict.fromkeys(k for r in result.rows for k in r))
            write_csv(out / CSV, result.rows, columns)
            meta = {"values": values, "done": j + 1, "rows": result.rows, "alive": sorted(alive),
                    "has_previous": [alive[b][1] is not None for b in sorted(alive)]}
            arrays = {f"x{b}": x for b, (x, _) in alive.items()}
            arrays.update({f"p{b}": p for b, (_, p) in alive.items() if p is not None})
            arrays.update({f"m{b}_{i}": m for b, ms in modes.items() for i, m in enumerate(ms)})
            arrays.update({f"t{b}": tangents[b] for b in alive})
            arrays.update({f"l{b}_{i}": m for b, ms in last_modes.items() if b in alive for i, m in enumerate(ms)})
            if follower is not None:
                meta.update(followed=result.followed, followed_alive=sorted(follower.alive))
                arrays.update(follower.arrays())
            save_npz(out / CHECKPOINT, meta=np.array(json.dumps(meta)), **arrays)
        if progress is not None:
            progress(v, rows)
    result.final_states = {b: x for b, (x, _) in alive.items()}
    if follower is not None:
        result.followed_states = {b: x for b, (x, _, _) in follower.alive.items()}
    return result
