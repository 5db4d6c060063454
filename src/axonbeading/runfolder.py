"""Run folders: every file of a finite-element run, written and read back in one place.

A run folder (``postbuckle``, ``capillary``, ``damage``, the branches of ``balloon`` and of a sweep's tasks) holds::

    params.json             the run's parameters, its size (dofs), processes and software versions (``write_parameters``)
    run.json                the continuation settings            } the engine's store (``continuation.store``):
    branch.csv, events.json the points and the events            } ``Branch.load`` reads them back
    checkpoint_rank<r>.npz  the restart point of each process    }
    profiles.npy/.npz       the outer surface and the interface at every point (``Profiles``; ``profiles()``)
    states.npy              the state at every point (a periodic cell on one process; ``States``; ``states()``)
    summary.json            the run's results (``write_summary``; ``summary()``)

and what its workflow adds (``beads.csv``, ``onset_check/``, fields as XDMF, figures, reports).  ``RunFolder.follow``
runs the engine into the folder with the recorders; a resume continues the run on its own mesh rule
(``mesh_rule``) and refuses other parameters (``check_resume``) or other continuation settings (the store).
``load`` gathers a finished folder into a ``Run``, the data object the figures draw.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path

import numpy as np

from .continuation import Branch, ContinuationError, checkpointed_rows, continuation
from .io import AppendableArray, save_npz, write_json
from .parameters import PARAMETERS

__all__ = ["RunFolder", "Run", "Profiles", "States", "VERSIONED", "check_run_options"]

#: The packages whose versions every params.json records.
VERSIONED = ("axonbeading", "dolfinx-solver-real", "numpy", "scipy")


def check_run_options(ds: float, **ends) -> None:
    """The options every continuation run shares: the largest step ``ds`` in [1e-4, 10] (the smallest step is 1e-4), and
    each end of the continuation (``name=value``) finite and > 0 (``mu_max``: > 1, it starts at mu = 1)."""
    if not 1e-4 <= ds <= 10.0:
        raise ValueError(f"ds must be in [1e-4, 10] (the smallest step is 1e-4), got {ds:g}")
    for name, value in ends.items():
        PARAMETERS[name].check(value, name.replace("_", "-"))


class Profiles:
    """Deformed outer surface and interface at every accepted point.

    Appended to ``profiles.npy`` (one record ``[value, outer, interface]`` per point, O(1) each) and
    exported to ``profiles.npz`` (``name`` (the continued parameter, ``mu`` by default), ``outer``,
    ``interface``) by ``export``.  Appended before the point's checkpoint, so after a crash the store may
    hold one point more than the checkpoint: a resume keeps the first ``keep`` (the checkpointed points)."""

    def __init__(self, out: Path, n_outer: int, n_interface: int, rank: int, keep: int = 0, name: str = "mu"):
        self.out, self.rank, self.n, self.name = Path(out), rank, (n_outer, n_interface), name
        self.store = None
        if rank == 0:
            path = self.out / "profiles.npy"
            if not keep:
                path.unlink(missing_ok=True)
            self.store = AppendableArray(path, (1 + 2 * (n_outer + n_interface),))
            self.store.truncate(keep)

    def add(self, value, outer, interface) -> None:
        if self.store is not None:
            self.store.append(np.concatenate([[value], outer.ravel(), interface.ravel()]))

    def export(self) -> None:
        """Write ``profiles.npz`` from the store."""
        if self.store is None:
            return
        rec = self.store.read()
        n_o, n_i = self.n
        save_npz(self.out / "profiles.npz", **{self.name: rec[:, 0]}, outer=rec[:, 1:1 + 2 * n_o].reshape(-1, n_o, 2),
                 interface=rec[:, 1 + 2 * n_o:].reshape(-1, n_i, 2))


class States:
    """The full state at every accepted point, ``states.npy`` (one record ``[value, w...]`` per point, append-only;
    periodic cells on one process only: under MPI the state is distributed, and a tethered axon has no Bloch
    analysis).  The Bloch analysis of a run's states reads it (``RunFolder.states``); a resume keeps the first
    ``keep`` records, as ``Profiles``."""

    FILE = "states.npy"

    def __init__(self, out: Path, size: int, comm, keep: int = 0, store: bool = True):
        self.store = None
        if comm.size == 1 and store:
            path = Path(out) / self.FILE
            if not keep:
                path.unlink(missing_ok=True)
            self.store = AppendableArray(path, (1 + size,))
            self.store.truncate(keep)

    def add(self, value, state) -> None:
        if self.store is not None:
            self.store.append(np.concatenate([[value], state]))


@dataclass(frozen=True)
class Run:
    """A finished run folder as data: its summary, its branch (``columns``: column name -> array; ``stable`` boolean),
    and the surfaces at every point (``values`` of the continued parameter ``name``, ``outer`` and ``interface``,
    arrays ``(points, vertices, 2)`` of current ``(z, r)``)."""

    path: Path
    summary: dict
    branch: dict
    name: str
    values: np.ndarray
    outer: np.ndarray
    interface: np.ndarray

    @property
    def label(self) -> str:
        return rf"$\rho={self.summary['rho']:g}$"


def _same(a, b) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return math.isclose(a, b)
    return a == b


class RunFolder:
    """The files of one run folder (module docstring); ``comm``: the run's communicator (rank 0 writes)."""

    PARAMS, SUMMARY, PROFILES = "params.json", "summary.json", "profiles.npz"

    def __init__(self, path, comm=None):
        self.path = Path(path)
        self.comm = comm
        self.rank = 0 if comm is None else comm.rank

    # -- parameters -----------------------------------------------------------------------------
    def parameters(self) -> dict:
        """The saved parameters (``params.json``); ``ValueError`` naming the folder if it has none."""
        try:
            return json.loads((self.path / self.PARAMS).read_text())["parameters"]
        except (OSError, ValueError, KeyError) as exc:
            raise ValueError(f"{self.path}: not a run folder (no readable {self.PARAMS})") from exc

    def dofs(self) -> int:
        return int(json.loads((self.path / self.PARAMS).read_text())["dofs"])

    def write_parameters(self, parameters: dict, dofs: int) -> None:
        """``params.json``: the parameters, the size, the number of processes and the software versions (rank 0)."""
        if self.rank == 0:
            write_json(self.path / self.PARAMS, {"parameters": parameters, "dofs": dofs,
                                                 "mpi_processes": 1 if self.comm is None else self.comm.size,
                                                 "versions": {name: version(name) for name in VERSIONED}})

    def mesh_rule(self, resume: bool, default: int) -> int:
        """The cells across the cortex of a run being resumed (2 for runs before issue 11, which had no
        ``cortex_cells``), else ``default``: a resume continues on the run's own mesh."""
        if resume and (self.path / self.PARAMS).exists():
            return int(self.parameters().get("cortex_cells", 2))
        return default

    def check_resume(self, mine: dict, defaults: dict | None = None, file: str = PARAMS) -> dict:
        """The saved parameters; ``ValueError`` (one line naming them) if a resume would change any of ``mine``.
        ``defaults``: the values of keys that older run folders do not have; ``file``: the JSON file of the parameters
        (``{"parameters": ...}``; a workflow's own, e.g. the Bloch settings of a balloon branch).  Without it: ``mine``."""
        if not (self.path / file).exists():
            return dict(mine)
        saved = {**(defaults or {}), **json.loads((self.path / file).read_text())["parameters"]}
        diff = [key for key, v in mine.items() if key not in saved or not _same(saved[key], v)]
        if diff:
            what = ", ".join(f"{key} ({saved.get(key)} in the folder, {mine[key]} now)" for key in diff)
            raise ValueError(f"--resume with parameters different from the run in {self.path}: {what}")
        return saved

    # -- results --------------------------------------------------------------------------------
    def summary(self) -> dict:
        return json.loads((self.path / self.SUMMARY).read_text())

    def write_summary(self, summary: dict) -> None:
        if self.rank == 0:
            write_json(self.path / self.SUMMARY, summary)

    def branch(self) -> Branch:
        """The branch (``continuation.Branch.load``)."""
        return Branch.load(self.path)

    def columns(self, names=("mu", "delta_r", "energy_ratio", "min_eigenvalue", "cortex_bulge", "cortex_neck")) -> dict:
        """``branch.csv`` as column arrays (``names``, empty cells NaN; ``stable`` boolean)."""
        rows = self.branch().points
        out = {key: np.array([r.get(key, np.nan) for r in rows], dtype=float) for key in names}
        out["stable"] = np.array([r.get("stable") is True for r in rows])
        return out

    def profiles(self) -> tuple:
        """``(name, values, outer, interface)`` of ``profiles.npz``: the continued parameter, its values at the points,
        the surfaces ``(points, vertices, 2)``."""
        with np.load(self.path / self.PROFILES) as d:
            name = next(k for k in d.files if k not in ("outer", "interface"))
            return name, d[name], d["outer"], d["interface"]

    def states(self) -> tuple:
        """``(values, states)`` of ``states.npy`` (``ValueError`` if the run stored none)."""
        path = self.path / States.FILE
        if not path.exists():
            raise ValueError(f"{self.path} has no stored states ({States.FILE}): runs before issue 11 and MPI runs have none; "
                             "run postbuckle again (one process) or leave out --run")
        rec = np.load(path, mmap_mode="r")
        return np.array(rec[:, 0]), rec[:, 1:]

    def load(self) -> Run:
        """The folder as a ``Run`` (summary, branch columns, surfaces)."""
        name, values, outer, interface = self.profiles()
        return Run(self.path, self.summary(), self.columns((name, "delta_r", "energy_ratio", "min_eigenvalue", "cortex_bulge",
                                                            "cortex_neck")), name, values, outer, interface)

    # -- a run ----------------------------------------------------------------------------------
    def follow(self, problem, settings, resume: bool, progress=None, extra=None):
        """Run the engine on ``problem`` into the folder, recording the surfaces at every point (``Profiles``, keyed by the
        continued parameter) and the states (``States``, periodic cells); ``extra(row)`` runs at each point before
        ``progress(row)``.  Returns ``(branch, error)``: a ``ContinuationError`` is kept as its message with the points
        accepted so far."""
        comm = problem.comm
        name = problem.parameter.name
        done = checkpointed_rows(self.path, comm.rank) if resume else []
        outer, inner = problem.curve("outer"), problem.curve("interface")
        profiles = Profiles(self.path, len(outer), len(inner), comm.rank, keep=len(done), name=name)
        states = States(self.path, problem.get_state().size, comm, keep=len(done), store=problem.domain.periodic)

        def on_point(row):
            profiles.add(row[name], problem.curve("outer"), problem.curve("interface"))
            states.add(row[name], problem.get_state())
            if extra is not None:
                extra(row)
            if progress is not None:
                progress(row)

        error = None
        try:
            branch = continuation(problem, settings, self.path, resume=resume, rank=comm.rank, columns=problem.columns,
                                  progress=on_point)
        except ContinuationError as exc:
            error, branch = str(exc), exc.branch
        profiles.export()
        return branch, error
