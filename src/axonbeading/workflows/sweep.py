"""Parameter sweeps on Dask's distributed scheduler: one task = one run folder of a single-run workflow.

A sweep is the Cartesian product of parameter lists (``expand``) for one task kind (``TASKS``:
``critical``, ``postbuckle``, ``bloch``, ``criticality``, ``damage``).  Each task runs the existing workflow
(``critical_point``, ``run_postbuckle``, ``analyse_branch``, ``bifurcation_point``, ``run_damage``) in its own folder with that workflow's
layout and resume, on one MPI rank (``COMM_SELF``) and one thread, inside a Dask worker.

Sweep folder ``out/``::

    sweep.json       the task kind, the grid, the extra outputs; a resume must match it
    tasks/<id>/      the task's run folder, plus task.json: parameters, status (ok | failed), the
                     summary numbers, the error, seconds, attempts, worker
    sweep.csv        one row per task: its parameters, status, numbers, error (rewritten atomically
                     from the task.json files as tasks finish, so no task is ever counted twice)
    *.png / *.pdf    phase diagrams (``plotting.sweep``)

Robustness: a task that raises is recorded as ``failed`` with its error and the sweep goes on; a
worker that dies has its task rerun on another worker by the scheduler (Dask's
``allowed-failures``), and the rerun resumes from the task's checkpoint; a task already recorded
``ok`` returns its record without running again.  ``resume=True`` skips the ``ok`` tasks and
resumes the others from their checkpoints.

The folder must be visible to every worker (a shared file system on a cluster).
"""

from __future__ import annotations

import itertools
import json
import math
import os
import socket
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..io import write_csv, write_json
from ..model import Axon
from ..parameters import PARAMETERS, PORO_DEFAULTS, ParameterError

__all__ = ["TASKS", "TaskKind", "SweepSpec", "expand", "check_tasks", "run_task", "run_sweep", "read_table", "task_id", "THREAD_VARIABLES"]

#: Thread pools of BLAS / OpenMP (MUMPS) held to one thread in a task (set before the FEM libraries load).
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


#: Parameters that are words, not numbers.
STRINGS = {name for name, spec in PARAMETERS.items() if spec.choices}


def check(name: str, value):
    """A task parameter checked against its description (``parameters``): ``ParameterError`` naming it and its range."""
    return PARAMETERS[name].check(value)


@dataclass(frozen=True)
class TaskKind:
    """One kind of task: its parameters (name -> default; ``None``: not set, ``REQUIRED``: must be given), the
    numbers it reports (the columns of ``sweep.csv`` after the parameters) and ``run(params, folder, resume, spec)``
    returning them."""

    name: str
    parameters: dict
    columns: tuple
    run: Callable
    describe: str
    validate: Callable  # (params) -> None, raising ParameterError: the model objects of one task, built before any work


REQUIRED = "required"
FEM_TASKS = ("postbuckle", "damage", "bloch", "criticality", "poro")  # one per process: PETSc is not thread-safe
_STRAIN = {"rho": REQUIRED, "lambda_a": None, "lambda_theta": None, "lambda_z": None}


def _axon(params, mu=None) -> Axon:
    return Axon.from_parameters(params, mu=mu)


def _check_axon(params) -> None:
    _axon(params)


def _profile(params, length=None):
    from ..damage import DamageProfile

    return DamageProfile.from_parameters(params, length)


def _check_damage(params) -> None:
    _axon(params, params["mu_healthy"])
    if params["length"] is not None:  # else the default length needs the critical point: checked when the task runs
        _profile(params)


def _run_critical(params, folder: Path, resume: bool, spec) -> dict:
    from ..linear import critical_point

    cp = critical_point(_axon(params), params["m"], params["mu_min"])
    numbers = {"k_cr": cp.k_cr, "mu_cr": cp.mu_cr, "wavelength": cp.wavelength, "critical_status": cp.status}
    write_json(folder / "summary.json", {**params, **numbers})
    return numbers


class TaskStopped(RuntimeError):
    """A task whose run stopped (a continuation that could not go on): its message, and the numbers it has."""

    def __init__(self, message: str, numbers: dict):
        super().__init__(message)
        self.numbers = numbers


def _fem_on_this_rank():
    """``MPI.COMM_SELF``, with PETSc initialised on it: the workers of ``dask-mpi`` are ranks of one MPI job, and
    PETSc's initialisation, collective over its world (``COMM_WORLD`` by default), would wait forever for the other
    ranks (the scheduler, workers busy elsewhere).  A no-op if PETSc is already initialised in this process."""
    import dolfinx_solver  # noqa: F401  (orders the bundled MPI first)
    import petsc4py
    from mpi4py import MPI

    petsc4py.init(comm=MPI.COMM_SELF)
    return MPI.COMM_SELF


def _run_postbuckle(params, folder: Path, resume: bool, spec) -> dict:
    comm = _fem_on_this_rank()

    from ..fem.forms import Discretisation
    from .postbuckle import delta_r_at, run_postbuckle

    axon = _axon(params)
    disc = Discretisation(h=params["h"], imperfection=params["imperfection"])
    s = run_postbuckle(axon, folder, k=params["k"], disc=disc, mu_max=params["mu_max"], mu_min=params["mu_min"], resume=resume,
                       ds=params["ds"], comm=comm, land_on=spec.delta_r_at)
    numbers = {key: s[key] for key in ("k", "onset_mu", "linear_mu", "relative_difference", "mu_reached", "delta_r_final",
                                       "points", "dofs")}
    numbers["bead_spacing"] = 2 * math.pi / s["k"]
    if s["points"]:
        from ..runfolder import RunFolder

        branch = RunFolder(folder).columns()
        numbers["stable_all"] = bool(np.all(branch["stable"]))
        for mu in spec.delta_r_at:
            numbers[f"delta_r_at_{mu:g}"] = delta_r_at(branch["mu"], branch["delta_r"], mu)
    return _reported(numbers, s["error"], f"continuation stopped at mu = {s['mu_reached']}")


def _run_bloch(params, folder: Path, resume: bool, spec) -> dict:
    """One wave number of the stability balloon (``balloon.analyse_branch``): the branch and its states' Bloch
    stability; the stable range of mu and the stability at the band's mu (1000 and 2000, when reached)."""
    comm = _fem_on_this_rank()

    from ..fem.forms import Discretisation
    from .balloon import BAND_AT, analyse_branch

    axon = _axon(params)
    k = params["k"] if params["k"] is not None else _critical_k(axon)
    res = analyse_branch(axon, k, folder, params["mu_max"], Discretisation(h=params["h"]), states=int(params["states"]),
                         resume=resume, comm=comm)
    rows = res["rows"]
    stable = [float(r["mu"]) for r in rows if str(r["stable"]) == "True"]
    unstable = [float(r["mu"]) for r in rows if str(r["stable"]) != "True"]
    numbers = {"k": k, "bead_spacing": 2 * math.pi / k, "onset_mu": res["onset_mu"], "states": len(rows),
               "first_unstable_mu": min(unstable) if unstable else None,
               "stable_mu_min": min(stable) if stable else None, "stable_mu_max": max(stable) if stable else None}
    for mu in BAND_AT:
        at = [r for r in rows if abs(float(r["mu"]) / mu - 1) < 1e-9]
        numbers[f"stable_at_{mu:g}"] = (str(at[0]["stable"]) == "True") if at else None
    return _reported(numbers, res["error"], "the branch stopped")


def _run_criticality(params, folder: Path, resume: bool, spec) -> dict:
    """The FEM onset of one cell (k, default k_cr) and the normal form there (``onset.bifurcation_point``): no
    continuation, so nothing to resume."""
    comm = _fem_on_this_rank()

    from ..fem.forms import Discretisation
    from .onset import bifurcation_point

    numbers = bifurcation_point(_axon(params, params["mu"]), "critical" if params["k"] is None else params["k"],
                                Discretisation(h=params["h"]), comm, normal_form=True, solve_for=params["solve_for"])
    write_json(folder / "summary.json", {**params, **numbers})
    return {key: numbers.get(key) for key in TASKS["criticality"].columns}


def _check_criticality(params) -> None:
    _check_axon(params)
    if params["solve_for"] == "gamma" and params["mu"] is None:
        raise ParameterError("the onset in the tension (--solve-for gamma) is at a fixed stiffness ratio: give --mu")


def _run_damage(params, folder: Path, resume: bool, spec) -> dict:
    comm = _fem_on_this_rank()

    from .damage import default_length, mean_spacing, run_damage

    length = params["length"] if params["length"] is not None else default_length(_axon(params))
    mode = params["continue"]
    stop = params["mu_damaged"] if mode == "deepen" else params["front_stop"]
    s = run_damage(_axon(params, params["mu_healthy"]), _profile(params, length), folder, mode, stop, params["h"], params["ds"],
                   resume, comm=comm)
    spacing = mean_spacing(s)
    numbers = {"onset": s["onset"], "onset_position": s.get("onset_position"), "linear_onset": s["linear_onset"],
               "envelope_onset": s["envelope_onset"], "n_beads": s.get("n_beads"), "length": length, "mean_spacing": spacing,
               "spacing_ratio": spacing * s["k_cr"] / (2 * math.pi) if spacing and s["k_cr"] else None, "points": s["points"]}
    return _reported(numbers, s["error"], "continuation stopped")


def _run_poro(params, folder: Path, resume: bool, spec) -> dict:
    """One poroelastic cell in time (``workflows.poro.run_poro``), its network depolymerising by the task's law; a
    resume continues the march from its checkpoint."""
    _fem_on_this_rank()

    from ..damage import Depolymerisation
    from .poro import run_poro

    s = run_poro(_axon(params, params["mu"]), folder, params["k"], params["t_end"], params["kappa"], params["h"],
                 params["imperfection"], onset_delta_r=params["onset_delta_r"],
                 depolymerisation=Depolymerisation.from_parameters(params), resume=resume, frames=params["frames"],
                 length=params["length"])
    return _reported({key: s.get(key) for key in TASKS["poro"].columns}, s["error"], "march stopped")


def _check_poro(params) -> None:
    from ..damage import Depolymerisation

    if params["poisson"] is None:
        raise ParameterError("the poro task needs the network's Poisson ratio (poisson)")
    _axon(params, params["mu"])
    Depolymerisation.from_parameters(params)


def _reported(numbers: dict, error, what: str) -> dict:
    """A task's numbers, or ``TaskStopped`` carrying them if its run stopped (``error``: why)."""
    if error:
        raise TaskStopped(f"{what}: {error}", numbers)
    return numbers


def _defaults(*names, **values) -> dict:
    """Task parameters with the defaults of their descriptions (``parameters``), and ``values`` given here."""
    return {**{name: PARAMETERS[name].default for name in names}, **values}


def _critical_k(axon):
    from ..linear import critical_point

    return critical_point(axon).k_cr


TASKS = {
    "critical": TaskKind("critical", {**_STRAIN, **_defaults("gamma", "m", "mu_min")},
                         ("k_cr", "mu_cr", "wavelength", "critical_status"), _run_critical,
                         "critical point of the straight axon (linear stability)", _check_axon),
    "postbuckle": TaskKind("postbuckle", {**_STRAIN, **_defaults("gamma", "k", "h", "mu_max", "mu_min", "imperfection", ds=0.2)},
                           ("k", "bead_spacing", "onset_mu", "linear_mu", "relative_difference", "mu_reached", "delta_r_final",
                            "stable_all", "points", "dofs"), _run_postbuckle,
                           "finite-element post-buckling of one periodic cell, continued in mu", _check_axon),
    "bloch": TaskKind("bloch", {**_STRAIN, **_defaults("gamma", "k", "h", "mu_max", "states")},
                      ("k", "bead_spacing", "onset_mu", "states", "first_unstable_mu", "stable_mu_min", "stable_mu_max",
                       "stable_at_1000", "stable_at_2000"), _run_bloch,
                      "one wave number of the stability balloon: the beaded branch and the Bloch stability of its states",
                      _check_axon),
    "criticality": TaskKind("criticality", {**_STRAIN, **_defaults("gamma", "k", "solve_for", h=0.2, mu=None)},
                            ("k", "mu_c", "linear_mu", "gamma_c", "linear_gamma", "relative_difference", "coefficient",
                             "amplitude_coefficient", "criticality"), _run_criticality,
                            "the FEM onset of one cell (k, default k_cr) in mu, or in gamma at --mu (--solve-for gamma), and its "
                            "normal form: supercritical or subcritical", _check_criticality),
    "damage": TaskKind("damage", {**_STRAIN, **_defaults("profile", "front", "centre", "width", "end", "length", "continue",
                                                         "front_stop", "h", mu_healthy=REQUIRED, mu_damaged=REQUIRED, ds=0.1)},
                       ("onset", "onset_position", "linear_onset", "envelope_onset", "n_beads", "mean_spacing", "spacing_ratio",
                        "length", "points"), _run_damage, "a damaged stretch of a tethered axon (deepen or advance)",
                       _check_damage),
    "poro": TaskKind("poro", {**_STRAIN, **_defaults("k", "kappa", "imperfection", "onset_delta_r", "depolymerisation_rate",
                                                     "modulus_floor", "law", "frames", "length", mu=None, t_end=None,
                                                     **PORO_DEFAULTS)},
                     ("k", "mu", "drained_threshold", "undrained_threshold", "drained_time", "undrained_time", "onset_time",
                      "mu_onset", "delta_r_final", "mu_final", "steps"), _run_poro,
                     "the poroelastic cell in time (its network depolymerising at --rate): the onset time against the times "
                     "at which its drained and undrained thresholds are crossed", _check_poro),
}


@dataclass(frozen=True)
class SweepSpec:
    """A sweep: the task kind, the values of each parameter (a list; one value is fixed, more are a grid axis) and the
    values of mu at which ``postbuckle`` tasks report Delta r (``delta_r_at_<mu>`` columns)."""

    task: str
    grid: dict
    delta_r_at: tuple = ()

    def __post_init__(self):
        if self.task not in TASKS:
            raise ParameterError(f"task must be one of {', '.join(TASKS)}, got {self.task!r}")
        kind = TASKS[self.task]
        unknown = [name for name in self.grid if name not in kind.parameters]
        if unknown:
            raise ParameterError(f"{', '.join(unknown)}: not a parameter of task {self.task} "
                                 f"(its parameters: {', '.join(kind.parameters)})")
        grid = {}
        for name, values in self.grid.items():
            values = [values] if isinstance(values, (str, int, float)) else list(values)
            if not values:
                raise ParameterError(f"{name}: the grid has no points (give start:stop:count with count >= 1, or values)")
            grid[name] = [check(name, v) for v in values]
            twice = sorted({_fmt(v) for v in grid[name] if sum(_fmt(w) == _fmt(v) for w in grid[name]) > 1})
            if twice:  # two tasks would share one run folder
                raise ParameterError(f"{name}: {', '.join(twice)} given twice (to 8 digits; each task has its own folder)")
        missing = [name for name, default in kind.parameters.items() if default == REQUIRED and name not in grid]
        if missing:
            raise ParameterError(f"task {self.task} needs {', '.join(missing)}")
        object.__setattr__(self, "grid", grid)
        if self.delta_r_at and self.task != "postbuckle":
            raise ParameterError("delta_r_at: only the postbuckle task reports Delta r at given mu")
        object.__setattr__(self, "delta_r_at", tuple(sorted({check("delta_r_at", v) for v in self.delta_r_at})))

    @property
    def axes(self) -> list:
        """The parameters with more than one value (the axes of the phase diagrams), in the order given."""
        return [name for name, values in self.grid.items() if len(values) > 1]

    @property
    def columns(self) -> list:
        extra = [f"delta_r_at_{mu:g}" for mu in self.delta_r_at]
        return [*TASKS[self.task].columns, *extra]

    def to_dict(self) -> dict:
        return {"task": self.task, "grid": self.grid, "delta_r_at": list(self.delta_r_at)}


def _fmt(value) -> str:
    return value if isinstance(value, str) else f"{value:.8g}"


def task_id(params: dict, axes) -> str:
    """The folder name of a task: its values of the varying parameters (``rho0.8_lambda_a0.3``), ``task`` if none vary."""
    return "_".join(f"{name}{_fmt(params[name])}" for name in axes) or "task"


def expand(spec: SweepSpec) -> list[tuple[str, dict]]:
    """The tasks of a sweep: ``(id, parameters)`` for every point of the product of the parameter lists (the defaults
    of the task kind for the others), in the order of the grid (the last axis fastest)."""
    kind = TASKS[spec.task]
    names = list(spec.grid)
    tasks = []
    for combo in itertools.product(*(spec.grid[n] for n in names)):
        params = {name: default for name, default in kind.parameters.items()}
        params.update(zip(names, combo))
        tasks.append((task_id(params, spec.axes), params))
    return tasks


def check_tasks(spec: SweepSpec) -> list[tuple[str, dict]]:
    """``expand(spec)``, each task's model objects built once (``TaskKind.validate``): bad input is one
    ``ParameterError`` naming the task before anything runs."""
    tasks = expand(spec)
    for tid, params in tasks:
        try:
            TASKS[spec.task].validate(params)
        except ParameterError as exc:
            raise ParameterError(f"task {tid}: {exc}") from None
    return tasks


def _record(folder: Path) -> dict | None:
    path = folder / "task.json"
    return json.loads(path.read_text()) if path.exists() else None


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or exc.__class__.__name__
    return text if isinstance(exc, (ParameterError, RuntimeError)) else f"{exc.__class__.__name__}: {text}"


def run_task(spec_dict: dict, params: dict, folder: str) -> dict:
    """Run one task in ``folder`` (on a Dask worker): its record (also ``task.json``).

    A record ``ok`` already there is returned as it is (a rerun after a lost result counts nothing twice); otherwise the
    task runs, resuming from the folder's checkpoint if there is one.  Any exception is the record's ``error`` (its
    traceback in ``error.txt``), status ``failed``."""
    for name in THREAD_VARIABLES:  # before the first import of PETSc / MUMPS in this process
        os.environ.setdefault(name, "1")
    spec = SweepSpec(spec_dict["task"], spec_dict["grid"], tuple(spec_dict["delta_r_at"]))
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    previous = _record(folder)
    if previous and previous["status"] == "ok" and previous["parameters"] == params:
        return previous
    holder = _lock(folder)
    if holder is not None:  # another process on this host still runs this task (e.g. after a Ctrl-C and a quick --resume)
        raise RuntimeError(f"task {folder.name} is running in process {holder} on this host: resume once it has finished")
    try:
        return _run_locked(spec, params, folder, previous)
    finally:
        (folder / "task.lock").unlink(missing_ok=True)


def _lock(folder: Path) -> str | None:
    """Take ``task.lock`` (``host:pid``); the holder if a live process on this host has it (a lock left by a dead
    process, or taken on another host, is taken over: a worker of another host that is declared dead is gone)."""
    path, me = folder / "task.lock", f"{socket.gethostname()}:{os.getpid()}"
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            holder = path.read_text().strip() if path.exists() else ""
            host, _, pid = holder.partition(":")
            if host == socket.gethostname() and pid.isdigit() and int(pid) != os.getpid() and _alive(int(pid)):
                return holder
            path.unlink(missing_ok=True)
            continue
        with os.fdopen(fd, "w") as f:
            f.write(me)
        return None
    return None


def _alive(pid: int) -> bool:
    """Whether the process ``pid`` runs: a zombie (killed, not yet reaped: its parent killed too, e.g. a worker killed
    with its sweep, until the init process reaps it) does not."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rpartition(")")[2].split()[0] != "Z"
    except (OSError, IndexError):
        return True


def _run_locked(spec: SweepSpec, params: dict, folder: Path, previous: dict | None) -> dict:
    from ..continuation.store import has_checkpoint

    attempts = (previous or {}).get("attempts", 0) + 1
    record = {"parameters": params, "status": "running", "attempts": attempts, "worker": f"{socket.gethostname()}:{os.getpid()}",
              "numbers": {}, "error": None, "seconds": None}
    write_json(folder / "task.json", record)
    t0 = time.perf_counter()
    try:
        record["numbers"] = TASKS[spec.task].run(params, folder, has_checkpoint(folder), spec)
        record["status"] = "ok"
    except Exception as exc:  # recorded, never raised: the sweep goes on (a stopped run keeps its numbers)
        record.update(status="failed", error=_one_line(exc), numbers=getattr(exc, "numbers", {}))
        (folder / "error.txt").write_text(traceback.format_exc())
    record["seconds"] = time.perf_counter() - t0
    write_json(folder / "task.json", record)
    return record


def read_table(out) -> list[dict]:
    """The rows of ``sweep.csv`` built from the task records in ``out/tasks`` (one per task of the sweep)."""
    out = Path(out)
    spec = _load_spec(out)
    rows = []
    for tid, params in expand(spec):
        rec = _record(out / "tasks" / tid) or {"status": "pending", "numbers": {}, "error": None, "seconds": None, "attempts": 0}
        rows.append({"task": tid, **params, "status": rec["status"], **{c: rec["numbers"].get(c) for c in spec.columns},
                     "seconds": rec["seconds"], "attempts": rec["attempts"], "error": rec["error"] or ""})
    return rows


def _load_spec(out: Path) -> SweepSpec:
    d = json.loads((out / "sweep.json").read_text())
    return SweepSpec(d["task"], d["grid"], tuple(d["delta_r_at"]))


def write_table(out) -> Path:
    """``sweep.csv`` from the task records (atomic)."""
    out = Path(out)
    rows = read_table(out)
    return write_csv(out / "sweep.csv", [{k: ("" if v is None else v) for k, v in r.items()} for r in rows], list(rows[0]))


def _client(scheduler, workers: int, threads_per_worker: int, timeout: float):
    """A ``distributed.Client``: on the cluster at ``scheduler`` (an address, or a scheduler file as ``dask-mpi`` writes;
    ``OSError`` naming it if unreachable within ``timeout`` seconds), or on a ``LocalCluster`` of ``workers`` processes started here (closed with the client)."""
    from distributed import Client, LocalCluster

    if scheduler:
        is_file = "://" not in scheduler and (scheduler.endswith(".json") or Path(scheduler).is_file())
        if is_file and not Path(scheduler).is_file():
            raise OSError(f"scheduler file {scheduler} does not exist (give an address tcp://host:port or a scheduler file)")
        try:
            if is_file:
                return Client(scheduler_file=scheduler, timeout=f"{timeout}s")
            return Client(scheduler, timeout=f"{timeout}s")
        except Exception as exc:  # unreachable, or a scheduler file that is not one: one line
            raise OSError(f"scheduler {scheduler} is not reachable within {timeout:g} s ({_one_line(exc)})") from None
    env = {name: "1" for name in THREAD_VARIABLES}
    cluster = LocalCluster(n_workers=workers, threads_per_worker=threads_per_worker, processes=True, dashboard_address=None,
                           env=env)
    client = Client(cluster)
    client._axonbeading_cluster = cluster
    return client


def _close(client) -> None:
    cluster = getattr(client, "_axonbeading_cluster", None)
    client.close()
    if cluster is not None:
        cluster.close()


def run_sweep(spec: SweepSpec, out, scheduler: str | None = None, workers: int = 2, threads_per_worker: int = 1,
              resume: bool = False, progress=None, timeout: float = 10.0, figures: bool = True, started=None) -> dict:
    """Run every task of ``spec`` on Dask into ``out`` (layout: module docstring); returns the summary
    (also ``summary.json``): counts of tasks ok / failed / skipped, ``sweep.csv`` and the figures.

    ``scheduler``: the address of a running cluster (``tcp://host:8786``); default a ``LocalCluster`` of ``workers``
    processes with ``threads_per_worker`` threads each.  ``resume``: continue a sweep in ``out`` (the same spec),
    skipping the tasks recorded ``ok``.  ``started(pending, done)`` runs once the cluster is there and the tasks are
    submitted, ``progress(record)`` on every finished task."""
    out = Path(out).resolve()
    tasks = check_tasks(spec)
    if workers < 1 or threads_per_worker < 1:
        raise ParameterError(f"workers and threads-per-worker must be integers >= 1, got {workers}, {threads_per_worker}")
    if threads_per_worker > 1 and spec.task in FEM_TASKS:
        raise ParameterError(f"threads-per-worker must be 1 for the {spec.task} task (two finite-element tasks in one process "
                             "would share PETSc, which is not thread-safe): use more workers")
    spec_file = out / "sweep.json"
    if spec_file.exists():
        if not resume:
            raise ValueError(f"{out} holds a sweep: give --resume to continue it, or another --out")
        saved = _load_spec(out)
        if saved.to_dict() != spec.to_dict() or list(saved.grid) != list(spec.grid):  # the order names the folders
            raise ValueError(f"--resume with a sweep different from the one in {out} (task, grid, its order or delta_r_at)")
    done = {tid for tid, _ in tasks if (_record(out / "tasks" / tid) or {}).get("status") == "ok"}
    pending = [(tid, params) for tid, params in tasks if tid not in done]
    t0 = time.perf_counter()
    client = _client(scheduler, workers, threads_per_worker, timeout) if pending else None  # nothing written before it connects
    out.mkdir(parents=True, exist_ok=True)
    write_json(spec_file, spec.to_dict())
    if client is not None:
        from distributed import as_completed

        try:
            futures = {client.submit(run_task, spec.to_dict(), params, str(out / "tasks" / tid), pure=False,
                                     key=f"{spec.task}-{tid}-{os.getpid()}-{time.time_ns()}"): tid for tid, params in pending}
            if started is not None:
                started(len(pending), len(done))
            for future in as_completed(futures):
                tid = futures[future]
                try:
                    record = future.result()
                except Exception as exc:  # the task never finished (e.g. its workers died too often): recorded failed
                    record = {**(_record(out / "tasks" / tid) or {"parameters": dict(tasks)[tid], "attempts": 0, "numbers": {},
                                                                   "seconds": None}),
                              "status": "failed", "error": _one_line(exc)}
                    write_json(out / "tasks" / tid / "task.json", record)
                write_table(out)
                if progress is not None:
                    progress({"task": tid, **record})
        finally:
            _close(client)
    table = write_table(out)
    rows = read_table(out)
    summary = {"task": spec.task, "tasks": len(rows), "ok": sum(r["status"] == "ok" for r in rows),
               "failed": sum(r["status"] == "failed" for r in rows), "skipped": len(done), "seconds": time.perf_counter() - t0,
               "axes": spec.axes, "sweep_csv": str(table), "failures": {r["task"]: r["error"] for r in rows if r["status"] == "failed"},
               "figures": []}
    write_json(out / "summary.json", summary)
    if figures:
        from ..plotting.sweep import write_phase_diagrams

        summary["figures"] = [str(p) for p in write_phase_diagrams(out, spec, rows)]
        write_json(out / "summary.json", summary)
    return summary
