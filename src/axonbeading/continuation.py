"""Generic continuation (natural or pseudo-arclength) with stability, bifurcation location and restarts.

The engine knows nothing of the physics.  A problem provides::

    solve(lam) -> iterations        Newton from the current state; raises on failure
    get_state() / set_state(x)      the local part of the solution vector
    observables() -> dict           scalar functionals of the current state
    stability() -> (eigs, n_neg)    smallest eigenvalues of the constrained Hessian and the number
                                    of negative ones (``n_neg`` None if unknown)

Optionally, for ``method="arclength"``::

    state_weights() -> array        weights of the state norm (e.g. RMS displacement)
    solve_arclength(x_n, s_n, tau_x, tau_s, delta, s_pred) -> (iterations, s)

The parameter is ``s = log(lam)`` (``lam`` spans decades).  Natural steps use a
secant predictor; arclength steps the quadratic through the last three points (the secant
after a start or a branch switch), parametrised by chord length in the weighted norm.  Steps
shrink on Newton failure or on a silent jump (a stable point followed by an unstable
one over a step longer than ``ds_min``) and grow after easy steps.  A sign change of
the smallest eigenvalue between two accepted points is located by the Illinois
method on the branch; with ``switch_amplitude > 0`` the run then steps onto the
bifurcated branch along ``problem.critical_mode()``.

Run folder: ``branch.csv`` (one row per accepted point), ``checkpoint_rank*.npz`` (the
last three states, step size and table, written atomically after every point, once a
crossing on it is located and switched) and
``run.json`` (settings).  ``resume=True`` continues from the checkpoint and gives
the same branch as an uninterrupted run.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .io import save_npz, write_csv, write_json

__all__ = ["Settings", "ContinuationError", "run_continuation", "load_checkpoint"]


class ContinuationError(RuntimeError):
    """Continuation stopped (step below ``ds_min`` without convergence)."""


@dataclass(frozen=True)
class Settings:
    lam_start: float = 1.0
    lam_max: float = 2000.0
    ds: float = 0.2  # initial step in log(lam)
    ds_min: float = 1e-4
    ds_max: float = 0.25
    grow: float = 1.5
    shrink: float = 0.5
    easy_iterations: int = 3
    max_points: int = 2000
    eigenvalues: bool = True
    locate_tol: float = 1e-6  # relative, on lam, for the zero crossing of the smallest eigenvalue
    zero_tol: float = 1e-6  # |eigenvalue| below this is neutral (e.g. the phase mode of a periodic pattern)
    method: str = "natural"  # or "arclength" (pseudo-arclength; needs problem.solve_arclength, state_weights)
    switch_amplitude: float = 0.0  # > 0: at a crossing, step onto the bifurcated branch along the critical mode
    # (requires problem.critical_mode() and an observable 'delta_r')


@dataclass
class State:
    rows: list = field(default_factory=list)
    x_prev: np.ndarray | None = None
    s_prev: float | None = None
    x_prev2: np.ndarray | None = None  # the point before x_prev (quadratic predictor)
    s_prev2: float | None = None
    x: np.ndarray | None = None
    s: float | None = None
    ds: float = 0.0
    crossings: list = field(default_factory=list)


def _save_checkpoint(path: Path, st: State):
    save_npz(path, x=st.x, s=st.s, ds=st.ds,
             x_prev=st.x if st.x_prev is None else st.x_prev, s_prev=np.nan if st.s_prev is None else st.s_prev,
             x_prev2=st.x if st.x_prev2 is None else st.x_prev2, s_prev2=np.nan if st.s_prev2 is None else st.s_prev2,
             rows=json.dumps(st.rows), crossings=json.dumps(st.crossings))


def load_checkpoint(path: Path) -> State:
    with np.load(path) as d:
        st = State(rows=json.loads(str(d["rows"])), x=d["x"].copy(), s=float(d["s"]), ds=float(d["ds"]),
                   crossings=json.loads(str(d["crossings"])))
        if np.isfinite(d["s_prev"]):
            st.x_prev, st.s_prev = d["x_prev"].copy(), float(d["s_prev"])
        if "s_prev2" in d and np.isfinite(d["s_prev2"]):
            st.x_prev2, st.s_prev2 = d["x_prev2"].copy(), float(d["s_prev2"])
    return st


def _min_eig(ev):
    return float(np.min(ev)) if ev is not None and len(ev) else math.nan


def run_continuation(problem, settings: Settings, run_dir, resume: bool = False, rank: int = 0, columns=None, progress=None):
    """Continue from ``lam_start`` to ``lam_max``; returns the list of branch rows (dicts).

    ``columns`` orders the CSV; ``progress(row)`` is called after each accepted point.
    """
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    ckpt = run_dir / (f"checkpoint_rank{rank}.npz")
    cfg = settings
    if resume and ckpt.exists():
        st = load_checkpoint(ckpt)
        problem.set_state(st.x)
    else:
        st = State(ds=cfg.ds)
        if rank == 0:
            write_json(run_dir / "run.json", {"settings": asdict(cfg)})
        its = problem.solve(cfg.lam_start)
        st.x, st.s = problem.get_state(), math.log(cfg.lam_start)
        _accept(problem, st, cfg, its, run_dir, rank, columns, progress)
        _save_checkpoint(ckpt, st)
    s_end = math.log(cfg.lam_max)
    while st.s < s_end - 1e-12 and len(st.rows) < cfg.max_points:
        ds = st.ds
        arclength = cfg.method == "arclength" and st.x_prev is not None and st.s_prev is not None
        if not arclength:
            ds = min(ds, s_end - st.s)
        s_new = st.s + ds
        try:
            if arclength:
                its, s_new = _arclength_step(problem, st, ds)
                if s_new > s_end:  # overshot the end: land on it by a natural step
                    its = problem.solve(math.exp(s_end))
                    s_new = s_end
            else:
                if st.x_prev is not None and st.s_prev is not None and st.s != st.s_prev:
                    problem.set_state(st.x + (st.x - st.x_prev) * (ds / (st.s - st.s_prev)))
                else:
                    problem.set_state(st.x)
                its = problem.solve(math.exp(s_new))
            ok = True
        except RuntimeError:
            ok = False
        if ok and cfg.eigenvalues:
            stab = problem.stability()
            jumped = st.rows[-1]["stable"] is True and not _is_stable(stab, cfg)
            if jumped and ds > cfg.ds_min * 1.0001:
                ok = False  # a sign change over a long step: refine before accepting
        if not ok:
            if ds <= cfg.ds_min * 1.0001:
                problem.set_state(st.x)
                raise ContinuationError(f"no convergence at mu = {math.exp(s_new):.6g} with the smallest step "
                                        f"(ds = {cfg.ds_min:g}); {len(st.rows)} points kept in {run_dir}")
            st.ds = max(cfg.ds_min, ds * cfg.shrink)
            problem.set_state(st.x)
            continue
        x_old, s_old, old_min = st.x, st.s, st.rows[-1]["min_eigenvalue"]
        st.x_prev2, st.s_prev2 = st.x_prev, st.s_prev
        st.x_prev, st.s_prev, st.x, st.s = st.x, st.s, problem.get_state(), s_new
        st.ds = min(cfg.ds_max, ds * cfg.grow) if its <= cfg.easy_iterations else ds
        row = _accept(problem, st, cfg, its, run_dir, rank, columns, progress, ds=ds, stab=stab if cfg.eigenvalues else None)
        new_min = row["min_eigenvalue"]
        if cfg.eigenvalues and np.isfinite(old_min) and old_min > cfg.zero_tol and new_min < -cfg.zero_tol:
            # the checkpoint is written only once the crossing is handled: an interrupted location
            # (or switch) is redone on resume instead of being skipped
            lam_c = _locate_crossing(problem, x_old, s_old, old_min, st.x, st.s, new_min, cfg)
            st.crossings.append(lam_c)
            if cfg.switch_amplitude > 0:
                # branch switching: from the crossing, along the critical eigenvector (problem.critical_mode)
                x_c = problem.get_state()
                st.x, st.s = _switch_branch(problem, lam_c, cfg)
                st.x_prev, st.s_prev = x_c, math.log(lam_c)
                st.x_prev2 = st.s_prev2 = None  # a corner: no quadratic predictor across it
                st.ds = cfg.ds
                _accept(problem, st, cfg, 0, run_dir, rank, columns, progress, ds=st.s - st.s_prev)
            problem.set_state(st.x)
        _save_checkpoint(ckpt, st)
    return st.rows, st.crossings


def _arclength_step(problem, st, delta):
    """Predictor and the problem's arclength corrector.

    With two previous points the predictor is the quadratic through the last three points,
    parametrised by their chord lengths in the weighted norm, evaluated a distance ``delta``
    beyond the last one, and the tangent is its derivative there; otherwise the secant."""
    w = problem.state_weights()

    def dist(xa, sa, xb, sb):
        d = xb - xa
        return math.sqrt(_allsum(problem, float(np.dot(w * d, d))) + (sb - sa) ** 2)

    a2 = dist(st.x_prev, st.s_prev, st.x, st.s)
    a1 = 0.0 if st.x_prev2 is None or st.s_prev2 is None else dist(st.x_prev2, st.s_prev2, st.x_prev, st.s_prev)
    if a1 > 0 and a2 > 0:
        t0, t1, t2, t = 0.0, a1, a1 + a2, a1 + a2 + delta
        L = ((t - t1) * (t - t2) / ((t0 - t1) * (t0 - t2)), (t - t0) * (t - t2) / ((t1 - t0) * (t1 - t2)),
             (t - t0) * (t - t1) / ((t2 - t0) * (t2 - t1)))
        dL = ((2 * t2 - t1 - t2) / ((t0 - t1) * (t0 - t2)), (2 * t2 - t0 - t2) / ((t1 - t0) * (t1 - t2)),
              (2 * t2 - t0 - t1) / ((t2 - t0) * (t2 - t1)))
        pts = ((st.x_prev2, st.s_prev2), (st.x_prev, st.s_prev), (st.x, st.s))
        x_pred = sum(c * x for c, (x, _) in zip(L, pts))
        s_pred = sum(c * s_ for c, (_, s_) in zip(L, pts))
        tx = sum(c * x for c, (x, _) in zip(dL, pts))
        ts = sum(c * s_ for c, (_, s_) in zip(dL, pts))
    else:
        tx, ts = st.x - st.x_prev, st.s - st.s_prev
        x_pred = s_pred = None
    norm = math.sqrt(_allsum(problem, float(np.dot(w * tx, tx))) + ts * ts)
    tx, ts = tx / norm, ts / norm
    if x_pred is None:
        x_pred, s_pred = st.x + delta * tx, st.s + delta * ts
    problem.set_state(x_pred)
    its, s = problem.solve_arclength(st.x, st.s, tx, ts, delta, s_pred=s_pred)
    return its, s


def _allsum(problem, value):
    comm = getattr(problem, "comm", None)
    return comm.allreduce(value) if comm is not None else value


def _is_stable(stab, cfg):
    ev, n_neg = stab
    if n_neg is not None:
        return n_neg == 0
    return bool(len(ev)) and _min_eig(ev) > -cfg.zero_tol


def _accept(problem, st, cfg, its, run_dir, rank, columns, progress, ds=0.0, stab=None):
    if stab is None and cfg.eigenvalues:
        stab = problem.stability()
    ev, n_neg = stab if stab is not None else (None, None)
    lam = math.exp(st.s)
    row = {"mu": lam, **problem.observables(), "newton_iterations": its, "step": ds,
           "min_eigenvalue": _min_eig(ev), "eigenvalues": " ".join(f"{v:.10g}" for v in (ev if ev is not None else [])),
           "negative_eigenvalues": "" if n_neg is None else n_neg,
           "stable": _is_stable(stab, cfg) if stab is not None else ""}
    st.rows.append(row)
    if rank == 0:
        cols = columns or list(row)
        write_csv(run_dir / "branch.csv", ({c: r.get(c, "") for c in cols} for r in st.rows), cols)
    if progress is not None:  # before the checkpoint: outputs of progress may run one point ahead of it
        progress(row)
    return row


def _switch_branch(problem, lam_c, cfg, offsets=(0.01, 0.03, 0.1)):
    """Step from the crossing onto the bifurcated branch along the critical mode ``phi``.

    With an arclength corrector: the pseudo-arclength step with tangent ``(phi, 0)`` fixes the
    projection of the new state on ``phi``, so Newton cannot fall back onto the trivial branch.
    Otherwise: perturb along ``phi`` and solve a little beyond ``lam_c``."""
    x_c = problem.get_state()
    phi = problem.critical_mode()
    s_c = math.log(lam_c)
    if hasattr(problem, "solve_arclength"):
        w = problem.state_weights()
        tau = phi / math.sqrt(_allsum(problem, float(np.dot(w * phi, phi))))
        for amp in (cfg.switch_amplitude, 0.5 * cfg.switch_amplitude, 0.25 * cfg.switch_amplitude):
            problem.set_state(x_c + amp * tau)
            try:
                _, s = problem.solve_arclength(x_c, s_c, tau, 0.0, amp, s_pred=s_c)
                return problem.get_state(), s
            except RuntimeError:
                continue
    base = problem.observables()
    for off in offsets:
        lam = lam_c * (1.0 + off)
        problem.set_state(x_c + cfg.switch_amplitude * phi)
        try:
            problem.solve(lam)
        except RuntimeError:
            continue
        obs = problem.observables()
        if abs(obs["delta_r"] - base["delta_r"]) > 0.1 * cfg.switch_amplitude * math.sqrt(off):
            return problem.get_state(), math.log(lam)
    problem.set_state(x_c)
    raise ContinuationError(f"branch switching at mu = {lam_c:.8g} fell back onto the trivial branch")


def _locate_crossing(problem, x0, s0, e0, x1, s1, e1, cfg, max_it: int = 30):
    """Secant (regula falsi, Illinois) on the smallest eigenvalue between two branch points."""
    a, fa, b, fb = s0, e0, s1, e1
    xa = x0
    side = 0
    for _ in range(max_it):
        s = (a * fb - b * fa) / (fb - fa)
        problem.set_state(xa + (x1 - x0) * ((s - s0) / (s1 - s0)))
        problem.solve(math.exp(s))
        f = _min_eig(problem.stability()[0])
        if abs(b - a) < cfg.locate_tol or f == 0.0:
            return math.exp(s)
        if f > 0:
            a, fa = s, f
            if side == 1:
                fb *= 0.5
            side = 1
        else:
            b, fb = s, f
            if side == -1:
                fa *= 0.5
            side = -1
        if abs(b - a) < cfg.locate_tol:
            return math.exp(0.5 * (a + b))
    return math.exp(0.5 * (a + b))
