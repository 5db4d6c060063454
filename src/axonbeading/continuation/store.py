"""The run folder of a continuation: an append-only branch table and restartable checkpoints.

* ``branch.csv``: one row per accepted point, appended (O(1) per point) by rank 0, floats
  written by ``repr`` so that a resume reads back exactly what was computed;
* ``events.json``: the events located so far (rewritten with every checkpoint), so that a branch can be read back
  by itself (``Branch.load``);
* ``run.json``: the settings of the run; a resume with other settings is refused (``check_settings``);
* ``checkpoint_rank<r>.npz``: per process, written atomically after every accepted point
  (once an event on it is handled): the last three states, the step, the cap below a step given up, the Taylor
  coefficients of the next predictor (they come from the corrector's last factorisation, which a resume does not
  have), the number of rows it covers and the events: a resumed run is the uninterrupted one to the last bit.  A
  resume truncates ``branch.csv`` to those rows, so a crash between the two writes loses nothing and duplicates
  nothing.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io import append_text, atomic_write_text, csv_text, save_npz, write_json

__all__ = ["Cursor", "BranchStore", "checkpoint_path", "has_checkpoint", "checkpointed_rows", "read_rows", "read_events",
           "write_rows"]

BRANCH = "branch.csv"
EVENTS = "events.json"
SETTINGS = "run.json"

#: Types of the engine's own columns (the parameter and the observables are floats).
_ENGINE_TYPES = {"newton_iterations": int, "step": float, "min_eigenvalue": float, "eigenvalues": str,
                 "negative_eigenvalues": int, "stable": bool}


def checkpoint_path(run_dir, rank: int = 0) -> Path:
    """The checkpoint of process ``rank`` in ``run_dir``."""
    return Path(run_dir) / f"checkpoint_rank{rank}.npz"


def has_checkpoint(run_dir) -> bool:
    """Whether ``run_dir`` holds a run that can be resumed."""
    return checkpoint_path(run_dir, 0).exists()


def checkpointed_rows(run_dir, rank: int = 0) -> list:
    """The rows a resume of ``run_dir`` keeps (those its checkpoint covers); [] without a checkpoint."""
    ckpt = checkpoint_path(run_dir, rank)
    if not ckpt.exists():
        return []
    with np.load(ckpt) as d:
        n = _n_rows(d, ckpt)
    return read_rows(Path(run_dir) / BRANCH, n)


def _n_rows(d, path) -> int:
    if "n_rows" not in d:
        raise ValueError(f"{path} was written by an older version of axonbeading: start the run afresh (without --resume) "
                         "or in another folder")
    return int(d["n_rows"])


@dataclass
class Cursor:
    """Where the engine is on the branch: the last three points, the step, what has been seen."""

    x: np.ndarray | None = None
    s: float | None = None
    x_prev: np.ndarray | None = None
    s_prev: float | None = None
    x_prev2: np.ndarray | None = None
    s_prev2: float | None = None
    ds: float = 0.0
    cap: float | None = None  # 0.8 times the last step the corrector gave up on (relaxed by CAP_RELAX a point)
    jet: tuple | None = None  # the Taylor coefficients (tx, ts, kx, ks) of the branch at x, when the predictor uses them
    n_unstable: int | None = None
    events: list = field(default_factory=list)
    finished: bool = False


def _parse(column: str, text: str):
    if text == "":
        return math.nan if _ENGINE_TYPES.get(column, float) is float else ""
    kind = _ENGINE_TYPES.get(column, float)
    if kind is bool:
        return text == "True"
    try:
        return kind(text)
    except ValueError:
        return text


def read_rows(path, limit: int | None = None) -> list[dict]:
    """The rows of a ``branch.csv`` with their types (at most ``limit``; an incomplete last line is ignored)."""
    lines = Path(path).read_text().splitlines(keepends=True)
    if lines and not lines[-1].endswith("\n"):
        lines = lines[:-1]
    return _rows(lines if limit is None else lines[: limit + 1])


def _rows(lines) -> list[dict]:
    return [{k: _parse(k, v) for k, v in r.items()} for r in csv.DictReader(lines)]


def write_rows(path, rows: list[dict], columns=None) -> None:
    """A whole ``branch.csv`` (atomic): the ``columns`` first (default: the first row's keys), then any other key."""
    header = list(columns or [])
    for row in rows:
        header += [c for c in row if c not in header]
    atomic_write_text(path, csv_text([{c: row.get(c, "") for c in header} for row in rows], header))


def read_events(run_dir) -> list[dict]:
    """The events of a run folder: ``events.json``, else (folders before it) the last checkpoint's; [] if neither."""
    path, ckpt = Path(run_dir) / EVENTS, checkpoint_path(run_dir, 0)
    if path.exists():
        return json.loads(path.read_text())["events"]
    if ckpt.exists():
        with np.load(ckpt) as d:
            return json.loads(str(d["events"]))
    return []


class BranchStore:
    """The files of one continuation run (module docstring); every process holds one, rank 0 writes the shared files."""

    def __init__(self, run_dir, rank: int = 0, columns=None):
        self.dir = Path(run_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.rank = rank
        self.columns = list(columns) if columns else None
        self.branch = self.dir / BRANCH
        self.checkpoint = checkpoint_path(self.dir, rank)
        self._header = None

    def start(self, settings: dict) -> None:
        """A fresh run: write the settings, forget an older run's checkpoint; the branch table starts with the first row."""
        self.checkpoint.unlink(missing_ok=True)
        if self.rank == 0:
            write_json(self.dir / SETTINGS, {"settings": settings})
            self.branch.unlink(missing_ok=True)
            (self.dir / EVENTS).unlink(missing_ok=True)
        self._header = None

    def check_settings(self, settings: dict, defaults: dict | None = None, free=("stop", "max_points", "eigenvalue_every")) -> None:
        """Refuse (``ValueError``, one line naming them) to resume with ``settings`` other than the folder's ``run.json``;
        ``defaults``: the values of settings that older folders do not record; ``free``: the settings a resume may change
        (where to end, the budget of points, which points report eigenvalues: they do not shape the branch)."""
        path = self.dir / SETTINGS
        if not path.exists():
            return
        saved = json.loads(json.dumps({**(defaults or {}), **json.loads(path.read_text())["settings"]}))
        mine = json.loads(json.dumps(settings))  # tuples as lists, as in the file
        diff = [key for key in mine if key in saved and key not in free and saved[key] != mine[key]]
        if diff:
            what = ", ".join(f"{key} ({_short(saved[key])} in the folder, {_short(mine[key])} now)" for key in diff)
            raise ValueError(f"--resume with continuation settings different from the run in {self.dir}: {what}")

    def append(self, row: dict) -> None:
        """Add one accepted point to ``branch.csv``."""
        if self.rank != 0:
            return
        if self._header is None:
            self._header = (self.columns or []) + [c for c in row if c not in (self.columns or [])]
            atomic_write_text(self.branch, csv_text([self._row(row)], self._header))
        else:
            append_text(self.branch, csv_text([self._row(row)], self._header, header=False))

    def _row(self, row):
        return {c: row.get(c, "") for c in self._header}

    def save(self, cursor: Cursor, n_rows: int, processes: int = 1) -> None:
        """Checkpoint this process's cursor, covering the first ``n_rows`` rows (``processes``: the size of the run)."""
        c = cursor
        save_npz(self.checkpoint, x=c.x, s=c.s, ds=c.ds, cap=np.nan if c.cap is None else c.cap, processes=processes,
                 x_prev=c.x if c.x_prev is None else c.x_prev, s_prev=np.nan if c.s_prev is None else c.s_prev,
                 x_prev2=c.x if c.x_prev2 is None else c.x_prev2, s_prev2=np.nan if c.s_prev2 is None else c.s_prev2,
                 n_rows=n_rows, n_unstable=-1 if c.n_unstable is None else c.n_unstable, finished=c.finished,
                 events=json.dumps(c.events),
                 **({} if c.jet is None else dict(zip(("jet_tx", "jet_ts", "jet_kx", "jet_ks"), c.jet))))
        if self.rank == 0:
            write_json(self.dir / EVENTS, {"events": c.events})

    def load(self):
        """``(cursor, rows, processes)`` of the last checkpoint (``branch.csv`` truncated to its rows), or None."""
        if not self.checkpoint.exists():
            return None
        with np.load(self.checkpoint) as d:
            n_rows = _n_rows(d, self.checkpoint)
            cur = Cursor(x=d["x"].copy(), s=float(d["s"]), ds=float(d["ds"]), events=json.loads(str(d["events"])),
                         finished=bool(d["finished"]), n_unstable=None if int(d["n_unstable"]) < 0 else int(d["n_unstable"]))
            if "jet_tx" in d:
                cur.jet = (d["jet_tx"].copy(), float(d["jet_ts"]), d["jet_kx"].copy(), float(d["jet_ks"]))
            if "cap" in d and np.isfinite(d["cap"]):
                cur.cap = float(d["cap"])
            if np.isfinite(d["s_prev"]):
                cur.x_prev, cur.s_prev = d["x_prev"].copy(), float(d["s_prev"])
            if np.isfinite(d["s_prev2"]):
                cur.x_prev2, cur.s_prev2 = d["x_prev2"].copy(), float(d["s_prev2"])
            processes = int(d["processes"]) if "processes" in d else 1
        lines = self.branch.read_text().splitlines(keepends=True) if self.branch.exists() else []
        if len(lines) < n_rows + 1 or (lines and not lines[n_rows].endswith("\n")):
            raise ValueError(f"{self.branch} holds fewer rows than its checkpoint ({n_rows}): the run folder is damaged")
        self._header = next(csv.reader(lines[:1]))
        if self.rank == 0 and len(lines) != n_rows + 1:
            atomic_write_text(self.branch, "".join(lines[: n_rows + 1]))
        return cur, _rows(lines[: n_rows + 1]), processes


def _short(value) -> str:
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."
