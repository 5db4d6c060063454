"""A continuation engine that knows no physics: steps, events, branch switching, restarts.

``continuation(problem, settings, run_dir)`` follows the solutions of ``F(x, lambda) = 0`` of
a problem implementing ``protocol.ContinuationProblem`` from ``settings.start`` towards
``settings.stop`` (either direction), in ``s = lambda`` or ``s = log lambda`` as the problem's
``Parameter`` says:

* **natural** steps: secant predictor in ``s``, Newton at fixed ``lambda``;
* **arclength** steps (pseudo-arclength) in the norm ``sqrt(sum w x^2 + s^2)``: the predictor is the
  second-order Taylor polynomial of the branch at the last point (``predictor="taylor"``: the tangent and
  the curvature from the last factorisation, ``_Engine._jet_at``; the curvature's residual differences at half the
  step, or, ``curvature="richardson"``, at small fractions of it, extrapolated), or the quadratic through the last three
  points parametrised by chord length (``"lagrange"``, before issue 20; the secant after a start or a branch
  switch), and the bordered corrector (``newton``); such a run passes folds;
* **step control** (``step_control="contraction"``): the bordered corrector gives up as soon as an
  iteration on a fresh factorisation contracts its merit by less than ``NewtonSettings.max_contraction`` or
  needs its line search (the predictor lies outside Newton's basin: a shorter step is cheaper than a damped
  Newton; only at the first attempt from a point, a retry runs the corrector in full), and the next step is sized from the worse of the corrector's first two Newton contractions ``c``:
  ``0.9 (contraction_target / c)^(1/3)`` times this one, within ``[1/4, grow]`` (no growth after more than
  ``easy_iterations``), and below 0.8 times the last step given up (that cap relaxes by ``CAP_RELAX`` a point: the
  corrector's basin ends abruptly, and its contraction does not announce it); a failed step shrinks by that factor too
  (at most ``shrink``).  ``"iterations"`` is the
  rule before issue 20: shrink on non-convergence, grow after easy steps.  A step that overshoots ``stop`` or a
  ``land_on`` value lands on it by a natural step from the state interpolated there;
* **events**: a change in the number of unstable directions between two accepted points
  (the inertia if the problem knows it, else the sign of the computed eigenvalues).  The
  event is located by the Illinois method on the crossing eigenvalue, along the natural
  parameter (natural runs) or along the chord between the two points with the bordered
  corrector (arclength runs); it is a *fold* if the parameter turns there (the parameter
  component of the tangent changes sign), else a *bifurcation*.  With ``event_location="bracket"`` a step
  over which one direction changes and the crossing eigenvalue changes sign is located at once, over that
  step, and the point past the event is then the branch point ``ds_min`` past the located one; a step over
  which the count changes otherwise (by two, without a sign change, or when the location finds a jump of the
  eigenvalue rather than a zero: the corrector jumped between branches) is shrunk to ``ds_min`` first, which
  is the only rule of ``event_location="refine"`` (before issue 20: about 20 refinement points per event);
* **branch switching** at a primary bifurcation (a stable branch gains one unstable direction;
  ``switch_amplitude > 0``): a bordered step from the located state along the critical
  eigenvector ``Stability.mode``, at fixed projection on it, so that Newton cannot fall back
  onto the old branch (with ``step_control="contraction"`` the first step from there, a secant across the
  corner, is no longer than the switch's own);
* **the store** (``store``): ``branch.csv`` appended point by point, ``checkpoint_rank*.npz``
  after every point (once an event on it is handled); ``resume=True`` continues from the
  checkpoint and gives the branch of an uninterrupted run, point for point (the checkpoint holds the step control's
  state and the next predictor's Taylor coefficients too).

Returns a ``Branch``: the points (dicts: the parameter, the problem's observables, Newton
iterations, step, eigenvalues, number of unstable directions, stability) and the events.
"""

from __future__ import annotations

import math
from dataclasses import MISSING, asdict, dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from .newton import Correctors, NewtonSettings
from .protocol import ConvergenceError, Stability
from .store import BRANCH, EVENTS, BranchStore, Cursor, read_events, read_rows, write_rows

__all__ = ["Settings", "Event", "Branch", "ContinuationError", "continuation", "before_issue_20"]


class ContinuationError(RuntimeError):
    """The continuation stopped before ``settings.stop``; ``branch`` holds every point accepted so far."""

    def __init__(self, message, branch=None):
        super().__init__(message)
        self.branch = branch


@dataclass(frozen=True)
class Settings:
    """Options of a continuation run, checked once.  Steps are in ``s`` (the parameter or its log,
    ``Parameter.scale``) for natural steps, and in the arclength norm for arclength steps."""

    start: float
    stop: float
    ds: float = 0.2
    ds_min: float = 1e-4
    ds_max: float = 0.25
    grow: float = 1.5
    shrink: float = 0.5
    easy_iterations: int = 3
    max_points: int = 2000
    eigenvalues: bool = True
    # the eigenvalues nearest 0 at every this-many-th point (and always in an event's location and switch); the other
    # points get only the number of unstable directions, from the problem's optional ``inertia()``.  1: every point
    eigenvalue_every: int = 1
    locate_tol: float = 1e-6  # on s (natural) or on the arclength along the bracket (arclength)
    zero_tol: float = 1e-6  # |eigenvalue| below this is neutral, when the problem gives no inertia
    method: str = "natural"  # or "arclength"
    switch_amplitude: float = 0.0  # > 0: at a bifurcation, step onto the new branch along the critical mode
    land_on: tuple = ()  # parameter values the branch must have a point at (a step that would cross one ends on it)
    newton: NewtonSettings = field(default_factory=NewtonSettings)
    # arclength steps: "contraction" sizes the next step from the corrector's first Newton contractions (and gives up on a
    # step as soon as the corrector leaves its basin); "iterations": grow after easy steps, keep otherwise (before issue 20)
    step_control: str = "contraction"
    contraction_target: float = 0.2  # the worse merit contraction (after / before) of the corrector's first two iterations, aimed at
    # a change of the number of unstable directions over a step: "bracket" locates it at once when it is one direction and
    # the crossing eigenvalue changes sign (else refines); "refine": the step is shrunk to ds_min first (before issue 20)
    event_location: str = "bracket"
    bracket_cos: float = 0.9  # "bracket" also needs the step's chord within this cosine of the secant before it
    # arclength predictor: "taylor", the second-order Taylor polynomial of the branch at the last point (its tangent and
    # curvature from the last factorisation); "lagrange": the quadratic through the last three points (before issue 20)
    predictor: str = "taylor"
    # the Taylor predictor's curvature, F''[t, t] by differences of residuals along the tangent at distance e:
    # "half-step": e = half the current step; "richardson": the point's residual subtracted, e = curvature_step times the
    # step and e / 2, Richardson-extrapolated (the exact curvature where the residual is far from linear along the tangent:
    # issue 20's long axon, docs/architecture.md)
    curvature: str = "half-step"
    curvature_step: float = 0.05
    # arclength: where a step has failed at ds_min, up to three more (with the Taylor predictor: from the tangent alone),
    # with the full corrector, of 3/4, 1/2 and 1/4 of the longest of the last five accepted steps (between the halvings
    # that failed), before the run stops (issue 20's long axon at mu_d = 1768: from one point steps of 1e-4 and 5e-4
    # fail, 0.005 to 0.022 converge from the tangent, 0.03 fails, and the Taylor polynomial is worse than the tangent);
    # a run that would not have stopped is unchanged
    jump: bool = True

    def __post_init__(self):
        problems = []
        if not (math.isfinite(self.start) and math.isfinite(self.stop)) or self.start == self.stop:
            problems.append(f"start and stop must be finite and different, got {self.start!r}, {self.stop!r}")
        if not 0 < self.ds_min <= self.ds <= self.ds_max:
            problems.append(f"need 0 < ds_min <= ds <= ds_max, got {self.ds_min:g}, {self.ds:g}, {self.ds_max:g}")
        if not (self.grow >= 1 and 0 < self.shrink < 1):
            problems.append(f"need grow >= 1 and 0 < shrink < 1, got {self.grow:g}, {self.shrink:g}")
        if self.method not in ("natural", "arclength"):
            problems.append(f"method must be 'natural' or 'arclength', got {self.method!r}")
        if self.step_control not in ("contraction", "iterations"):
            problems.append(f"step_control must be 'contraction' or 'iterations', got {self.step_control!r}")
        if self.predictor not in ("taylor", "lagrange"):
            problems.append(f"predictor must be 'taylor' or 'lagrange', got {self.predictor!r}")
        if self.curvature not in ("half-step", "richardson") or not 0 < self.curvature_step <= 1:
            problems.append(f"curvature must be 'half-step' or 'richardson' and 0 < curvature_step <= 1, got {self.curvature!r}, "
                            f"{self.curvature_step!r}")
        if self.event_location not in ("bracket", "refine"):
            problems.append(f"event_location must be 'bracket' or 'refine', got {self.event_location!r}")
        if not (0 < self.contraction_target < 1 and -1 <= self.bracket_cos <= 1):
            problems.append(f"need 0 < contraction_target < 1 and -1 <= bracket_cos <= 1, got {self.contraction_target!r}, "
                            f"{self.bracket_cos!r}")
        if self.eigenvalue_every < 1:
            problems.append(f"eigenvalue_every must be an integer >= 1, got {self.eigenvalue_every!r}")
        if self.max_points < 1 or self.locate_tol <= 0 or self.zero_tol < 0 or self.switch_amplitude < 0:
            problems.append("need max_points >= 1, locate_tol > 0, zero_tol >= 0, switch_amplitude >= 0")
        if not all(math.isfinite(v) for v in self.land_on):
            problems.append(f"land_on must be finite values, got {self.land_on!r}")
        if self.switch_amplitude > 0 and not self.eigenvalues:
            problems.append("branch switching (switch_amplitude > 0) needs the stability (eigenvalues=True)")
        if problems:
            raise ValueError("invalid continuation settings: " + "; ".join(problems))


def before_issue_20(settings: Settings) -> Settings:
    """``settings`` with the rules of the engine before issue 20: the quadratic predictor through three points, growth
    after easy steps, events refined before they are located, chord iterations whenever the merit fell by
    ``chord_rate``.  With them a run takes the steps it took then (measured: the reproduction's plain P2/P0 run at
    h = 0.3 ends at the same mu to the last digit, 621.3300457322783): for the runs whose printed numbers are set by the
    step sequence rather than by the branch (where Newton fails on that plain branch)."""
    return replace(settings, predictor="lagrange", step_control="iterations", event_location="refine",
                   newton=replace(settings.newton, chord_finish=False, second_order=False))


@dataclass(frozen=True)
class Event:
    """A change in the number of unstable directions, located on the branch."""

    kind: str  # "bifurcation" or "fold"
    value: float  # the parameter at the located point (at the point past it if not located)
    index: int  # the first point past it (an index into Branch.points)
    n_unstable: tuple  # (before, after)
    located: bool = True  # False: the crossing eigenvalue did not bracket a zero, or the location did not converge
    at: dict = field(default_factory=dict)  # the parameter and the observables at the located point (empty if not located)


@dataclass
class Branch:
    """The result of a continuation: the points (dicts) and the events, with the parameter's name.  ``save`` and
    ``load`` write and read it in a folder (``branch.csv``, ``events.json``: the run store's files)."""

    parameter: str
    points: list
    events: list

    def save(self, folder, columns=None) -> Path:
        """``branch.csv`` (the parameter and ``columns`` first) and ``events.json`` in ``folder`` (atomic); returns the folder."""
        from ..io import write_json

        folder = Path(folder)
        write_rows(folder / BRANCH, self.points, [self.parameter, *(c for c in (columns or []) if c != self.parameter)])
        write_json(folder / EVENTS, {"events": [asdict(e) for e in self.events]})
        return folder

    @classmethod
    def load(cls, folder) -> "Branch":
        """The branch of a run folder (its parameter is the first column of ``branch.csv``)."""
        folder = Path(folder)
        with open(folder / BRANCH, newline="") as f:
            parameter = f.readline().strip().split(",")[0]
        events = [Event(e["kind"], e["value"], e["index"], tuple(e["n_unstable"]), e.get("located", True), e.get("at", {}))
                  for e in read_events(folder)]
        return cls(parameter, read_rows(folder / BRANCH), events)

    def column(self, name: str) -> np.ndarray:
        return np.array([p.get(name, np.nan) for p in self.points], dtype=float)

    @property
    def values(self) -> np.ndarray:
        return self.column(self.parameter)

    @property
    def bifurcations(self) -> list:
        """The located parameter values of the bifurcation events."""
        return [e.value for e in self.events if e.kind == "bifurcation"]


def continuation(problem, settings: Settings, run_dir, resume: bool = False, rank: int = 0, columns=None, progress=None) -> Branch:
    """Follow the branch of ``problem`` from ``settings.start`` to ``settings.stop`` (module docstring).

    ``run_dir`` holds the store; ``rank`` is this process's rank (each writes its own
    checkpoint); ``columns`` orders ``branch.csv`` (further keys follow); ``progress(row)`` is
    called after each accepted point, before its checkpoint.  Raises ``ContinuationError``
    (with ``.branch``) if the step falls below ``ds_min`` without convergence.
    """
    return _Engine(problem, settings, BranchStore(run_dir, rank, columns), progress).run(resume)


#: the factor by which the cap below the last step given up relaxes at every accepted point
CAP_RELAX = 2.0 ** 0.25

#: Settings that older run folders do not record in run.json take these values on resume.
_SETTING_DEFAULTS = {f.name: f.default for f in fields(Settings) if f.default is not MISSING}


def _eig_string(ev) -> str:
    return " ".join(f"{v:.10g}" for v in ev)


class _Engine:
    def __init__(self, problem, cfg: Settings, store: BranchStore, progress):
        self.p, self.cfg, self.store, self.progress = problem, cfg, store, progress
        self.par = problem.parameter
        self.newton = Correctors(problem, self.par, cfg.newton)
        self.s_start, self.s_stop = self.par.to_s(cfg.start), self.par.to_s(cfg.stop)
        self.dir = 1.0 if self.s_stop > self.s_start else -1.0
        self.rows: list[dict] = []
        self._retry = False  # the last step from the current point failed
        self._jumped = False  # a jump (Settings.jump) is under way from the current point
        self._jumps: list = []  # the lengths of the jumps still to try from it
        self._jet = None  # the Taylor coefficients at the last point: ((row count, s), (tx, ts, kx, ks))

    # -- the run ---------------------------------------------------------------------------
    def run(self, resume: bool) -> Branch:
        cfg, p = self.cfg, self.p
        if resume:
            self.store.check_settings(asdict(cfg), _SETTING_DEFAULTS)
        saved = self.store.load() if resume else None
        self._check_processes(saved, resume)
        if saved is not None:
            cur, self.rows, _ = saved
            p.set_state(cur.x)
            if cur.jet is not None:  # the tangent and curvature the interrupted run had (from its stale factorisation)
                self._jet = ((len(self.rows), cur.s), cur.jet)
        else:
            cur = Cursor(ds=cfg.ds)
            self.store.start(asdict(cfg))
            its = self.newton.natural(cfg.start)
            cur.x, cur.s = p.get_state(), self.s_start
            self._accept(cur, its)
            self._save(cur)
        while not self._done(cur) and len(self.rows) < cfg.max_points:
            self._step(cur)
        return self._branch(cur)

    def _check_processes(self, saved, resume):
        """Under MPI every process must resume from the same point of the same run."""
        allreduce = getattr(self.p, "allreduce", lambda x: x)
        size = round(allreduce(1.0))
        self.processes = size
        if not resume or size == 1 and (saved is None or saved[2] == 1):
            return
        have = round(allreduce(0.0 if saved is None else 1.0))
        if have not in (0, size) or (saved is not None and saved[2] != size):
            raise ValueError(f"the checkpoints in {self.store.dir} are of a run with another number of processes: "
                             f"resume it with the same number (mpirun -n)")
        if saved is not None and round(allreduce(float(len(saved[1])))) != size * len(saved[1]):
            raise ValueError(f"the checkpoints of the {size} processes in {self.store.dir} cover different points "
                             "(interrupted while they were written): start the run afresh")

    def _save(self, cur):
        cur.jet = None
        if self.cfg.predictor == "taylor" and self.cfg.method == "arclength" and cur.x_prev is not None and not self._done(cur):
            # the next step's Taylor coefficients, kept with the checkpoint: they come from the corrector's last
            # factorisation (not the point's own), so that a resumed run predicts exactly as the uninterrupted one
            cur.jet = self._jet_at(cur)
        self.store.save(cur, len(self.rows), self.processes)

    def _branch(self, cur) -> Branch:
        return Branch(self.par.name, self.rows, [Event(e["kind"], e["value"], e["index"], tuple(e["n_unstable"]),
                                                       e.get("located", True), e.get("at", {})) for e in cur.events])

    def _done(self, cur) -> bool:
        return cur.finished or self.dir * (cur.s - self.s_stop) >= -1e-12

    def _outside(self, s) -> float | None:
        """The bound ``s`` has crossed (stop, or start after a fold), or None."""
        if self.dir * (s - self.s_stop) > 0:
            return self.s_stop
        if self.dir * (s - self.s_start) < 0:
            return self.s_start
        return None

    def _landing(self, s_old, s_new) -> float | None:
        """The ``Settings.land_on`` value (in ``s``) nearest ``s_old`` strictly between ``s_old`` and ``s_new``, or None."""
        lo, hi = min(s_old, s_new), max(s_old, s_new)
        inside = [v for v in (self.par.to_s(x) for x in self.cfg.land_on) if lo + 1e-12 < v < hi - 1e-12]
        return min(inside, key=lambda v: abs(v - s_old)) if inside else None

    def _step(self, cur):
        cfg, p = self.cfg, self.p
        ds = uncut = cur.ds
        arclength = cfg.method == "arclength" and cur.x_prev is not None
        if not arclength:
            ds = min(ds, self.dir * (self.s_stop - cur.s))
            landing = self._landing(cur.s, cur.s + self.dir * ds)
            if landing is not None:
                ds = abs(landing - cur.s)  # the step after it goes on from the length before the cut
        s_new = cur.s + self.dir * ds
        stab = None
        try:
            if arclength:
                its, s_new = self._arclength_step(cur, ds)
                contraction = self.newton.report.get("contraction")
                bound = self._outside(s_new)
                if bound is None:
                    bound = self._landing(cur.s, s_new)
                if bound is not None:  # overshot a bound or a land_on value: land on it by a natural step
                    if cfg.step_control == "contraction":  # from the state interpolated there (not from the overshoot)
                        p.set_state(self._interpolate(cur, p.get_state(), s_new, bound))
                        its += self.newton.natural(self.par.from_s(bound))
                    else:
                        its = self.newton.natural(self.par.from_s(bound))
                    s_new = bound
            else:
                if cur.x_prev is not None and cur.s != cur.s_prev:
                    p.set_state(cur.x + (cur.x - cur.x_prev) * ((s_new - cur.s) / (cur.s - cur.s_prev)))
                else:
                    p.set_state(cur.x)
                its = self.newton.natural(self.par.from_s(s_new))
            ok, refine, located = True, False, None
        except ConvergenceError:
            ok, refine, located = False, False, None
        if ok and cfg.eigenvalues:
            stab = self._stability(s_new, full=len(self.rows) % cfg.eigenvalue_every == 0)
            n_new = self._count(stab)
            if n_new != cur.n_unstable and not len(stab.eigenvalues):
                stab = self._stability(s_new)  # a change of stability: the eigenvalues, for the event's location
            if None not in (n_new, cur.n_unstable) and n_new != cur.n_unstable and ds > cfg.ds_min * 1.0001:
                located = None
                f0 = self._bracketed(cur, stab, n_new, s_new)
                if f0 is not None:  # locate it now; the point past it is ds_min past it
                    located, s_new, stab = self._locate_ahead(cur, s_new, stab, n_new, f0)
                if located is None:
                    ok, refine = False, True  # the stability changes over a long step: refine before accepting
                    self._jumps = []  # a jump that converged over it: refined by halving from here, no longer jump
        if not ok:
            if self._jumped and not refine or ds <= cfg.ds_min * 1.0001:
                p.set_state(cur.x)
                if arclength and cfg.jump and not self._jumped:
                    self._jumps = self._jump_lengths()
                if self._jumps:
                    self._jumped = self._retry = True
                    cur.ds = self._jumps.pop(0)
                    return
                tried = " nor with the jumps (Settings.jump)" if self._jumped else ""
                raise ContinuationError(f"no convergence at {self.par.name} = {self.par.from_s(s_new):.6g} with the smallest step "
                                        f"(ds = {cfg.ds_min:g}){tried}; {len(self.rows)} points kept in {self.store.dir}",
                                        self._branch(cur))
            factor = cfg.shrink
            if arclength and not refine and cfg.step_control == "contraction":
                factor = min(cfg.shrink, self._step_factor(self.newton.report.get("contraction"), cfg.shrink))
                cur.cap = 0.8 * ds  # the corrector's basin ends below this step: stay under it, relaxing it slowly
            cur.ds = max(cfg.ds_min, ds * factor)
            self._retry = not refine
            p.set_state(cur.x)
            return
        self._retry = self._jumped = False
        x0, s0, n0 = cur.x, cur.s, cur.n_unstable
        cur.x_prev2, cur.s_prev2 = cur.x_prev, cur.s_prev
        cur.x_prev, cur.s_prev, cur.x, cur.s = cur.x, cur.s, p.get_state(), s_new
        if arclength and cfg.step_control == "contraction":
            factor = self._step_factor(contraction, cfg.grow)
            cur.ds = min(cfg.ds_max, uncut * (min(factor, 1.0) if its > cfg.easy_iterations else factor))
            if cur.cap is not None:
                cur.ds = min(cur.ds, max(cur.cap, uncut))
                cur.cap *= CAP_RELAX
        else:
            cur.ds = min(cfg.ds_max, uncut * cfg.grow) if its <= cfg.easy_iterations else uncut
        self._accept(cur, its, ds=ds, stab=stab)
        if self.dir * (s_new - self.s_start) <= 0:
            cur.finished = True  # back at the start (after a fold)
        if cfg.eigenvalues and n0 is not None and cur.n_unstable is not None and n0 != cur.n_unstable:
            # the checkpoint is written only once the event is handled: an interrupted location
            # (or switch) is redone on resume instead of being skipped
            self._event(cur, x0, s0, n0, located)
        self._save(cur)

    def _step_factor(self, contraction, default: float) -> float:
        """The factor of the next step from the corrector's contraction ``c`` (the worse merit ratio, after / before, of its
        first two Newton iterations; ``Correctors.report``): the predictor's error, and with it ``c``, grows like the step
        cubed (the quadratic predictor), so the step that gives ``contraction_target`` is about ``(target / c)^(1/3)``
        times this one (with a margin 0.9, rounded to a quarter power of 2; in [1/4, grow]; 1/4 after a failed line search).  ``default`` when the
        predictor had converged (no contraction)."""
        if contraction is None:
            return default
        if contraction <= 0:
            return self.cfg.grow
        if not math.isfinite(contraction):
            return 0.25
        factor = 0.9 * (self.cfg.contraction_target / contraction) ** (1.0 / 3.0)
        # on a grid of quarter powers of 2: the steps do not follow the rounding of the contraction (MPI against serial)
        factor = 2.0 ** (round(4.0 * math.log2(factor)) / 4.0)
        return min(self.cfg.grow, max(0.25, factor))

    def _interpolate(self, cur, x_new, s_new: float, s: float):
        """The state at ``s`` between the last point and the new one: the quadratic in ``s`` through the point before
        them too when ``s`` is monotonic over the three, else the straight line (the corrector's start at a landing)."""
        pts = [(cur.x, cur.s), (x_new, s_new)]
        if cur.x_prev is not None and (cur.s - cur.s_prev) * (s_new - cur.s) > 0:
            pts.insert(0, (cur.x_prev, cur.s_prev))
        out = 0.0
        for i, (xi, si) in enumerate(pts):
            out = out + math.prod((s - sj) / (si - sj) for j, (_, sj) in enumerate(pts) if j != i) * xi
        return out

    def _bracketed(self, cur, stab: Stability, n_new: int, s_new: float) -> float | None:
        """The crossing eigenvalue at the last point when a change of the number of unstable directions over this step
        can be located at once (``event_location = "bracket"``): one direction changes, the crossing eigenvalue has
        opposite signs at the two ends, and the step does not turn away from the branch (its chord within
        ``bracket_cos`` of the secant before it); else None."""
        cfg = self.cfg
        if cfg.event_location != "bracket" or abs(n_new - cur.n_unstable) != 1:
            return None
        lower = min(n_new, cur.n_unstable)
        f0, f1 = self._crossing_at_row(self.rows[-1], lower), self._crossing(stab.eigenvalues, lower)
        if not np.isfinite(f0) and cfg.eigenvalue_every > 1:  # the point before had the inertia only
            f0 = self._crossing_at(cur.x, cur.s, lower)
        if not (np.isfinite(f0) and np.isfinite(f1) and f0 * f1 < 0):
            return None
        if cur.x_prev is None:
            return f0
        w, x_new = self.p.weights(), self.p.get_state()
        a, b = (cur.x - cur.x_prev, cur.s - cur.s_prev), (x_new - cur.x, s_new - cur.s)
        dot = lambda u, v: self.newton.dot(w * u[0], v[0]) + u[1] * v[1]  # noqa: E731
        return f0 if dot(a, b) >= cfg.bracket_cos * math.sqrt(dot(a, a) * dot(b, b)) else None

    def _locate_ahead(self, cur, s1: float, stab1: Stability, n1: int, f0: float):
        """The "bracket" rule: locate the event between the last point and the new one (the current state, at ``s1``), then
        replace the new point by the branch point ``ds_min`` past the located one (as the "refine" rule leaves it), so that
        the branch does not run on past the event before a switch (``f0``: the crossing eigenvalue at the last point,
        from ``_bracketed``).  Returns ``(location, s, stability)`` of the point to
        accept (the current state); ``location`` as ``_event`` takes it.  ``location`` is None when the crossing
        eigenvalue has no zero on the chord (the location did not converge, or it closed on a jump of the eigenvalue,
        larger than 1 % of its values at the ends: the step jumped between branches): the step is then refined."""
        cfg, p = self.cfg, self.p
        x1, x0, s0 = p.get_state(), cur.x, cur.s
        lower = min(cur.n_unstable, n1)
        f1 = self._crossing(stab1.eigenvalues, lower)
        location = None
        try:
            locate = self._locate_on_chord if cfg.method == "arclength" else self._locate_natural
            value, stab_c, converged, where = locate(x0, s0, f0, x1, s1, f1, lower)
            f_c = self._crossing(stab_c.eigenvalues, lower) if stab_c is not None else math.nan
            if converged and abs(f_c) <= 0.01 * max(abs(f0), abs(f1)):
                location = {"value": value, "stab": stab_c, "located": True, "x": p.get_state()}
                if cfg.method == "arclength":
                    w = p.weights()
                    chord = self._dist(w, x0, s0, x1, s1)
                    t = where + cfg.ds_min / chord
                    p.set_state(x0 + t * (x1 - x0))
                    _, s_past = self.newton.bordered(x0, s0, (x1 - x0) / chord, (s1 - s0) / chord, t * chord, s0 + t * (s1 - s0))
                else:
                    s_past = where + self.dir * cfg.ds_min
                    p.set_state(x0 + (x1 - x0) * ((s_past - s0) / (s1 - s0)))
                    self.newton.natural(self.par.from_s(s_past))
                stab_past = self._stability(s_past)
                if self._count(stab_past) == n1:
                    return location, s_past, stab_past
        except ConvergenceError:
            pass
        p.set_state(x1)  # the point past the event could not be placed next to it: keep the new point
        self.newton.stale = True
        return location, s1, stab1

    # -- points ----------------------------------------------------------------------------
    def _count(self, stab: Stability):
        return stab.unstable_count(self.cfg.zero_tol)

    def _stability(self, s, full: bool = True) -> Stability:
        """The stability report at the current state, at ``s`` (the last Newton iterate's factorisation, refreshed if stale);
        ``full=False``: only the number of unstable directions, if the problem gives it (``inertia()``)."""
        if self.newton.stale:
            self.p.factorize(self.par.from_s(s))
            self.newton.stale = False
        if not full and hasattr(self.p, "inertia"):
            return Stability(n_unstable=self.p.inertia())
        return self.p.stability()

    def _accept(self, cur, its, ds=0.0, stab=None):
        if stab is None and self.cfg.eigenvalues:
            stab = self._stability(cur.s)
        ev = stab.eigenvalues if stab is not None else []
        n = self._count(stab) if stab is not None else None
        row = {self.par.name: self.par.from_s(cur.s), **self.p.observables(), "newton_iterations": its, "step": ds,
               "min_eigenvalue": stab.min_eigenvalue if stab is not None else math.nan, "eigenvalues": _eig_string(ev),
               "negative_eigenvalues": "" if n is None else n,
               "stable": "" if n is None else n == 0}
        cur.n_unstable = n
        self.rows.append(row)
        self.store.append(row)
        if self.progress is not None:  # before the checkpoint: outputs of progress may run one point ahead of it
            self.progress(row)
        return row

    # -- arclength -------------------------------------------------------------------------
    def _dist(self, w, xa, sa, xb, sb) -> float:
        d = xb - xa
        return math.sqrt(self.newton.dot(w * d, d) + (sb - sa) ** 2)

    def _arclength_step(self, cur, delta):
        """Predictor and bordered corrector.  ``predictor="taylor"``: ``x_n + delta t + delta^2 k / 2`` with the unit
        tangent ``t`` and the curvature ``k`` of the branch at the last point (``_jet``), the constraint along ``t``.
        ``"lagrange"``: with two previous points the quadratic through the last three points, parametrised by their
        chord lengths, evaluated a distance ``delta`` beyond the last one, the constraint along its derivative at the
        last point; otherwise the secant."""
        w = self.p.weights()
        x_pred = s_pred = None
        if self.cfg.predictor == "taylor":
            tx, ts, kx, ks = self._jet_at(cur)
            x_pred, s_pred = cur.x + delta * tx + (0.5 * delta * delta) * kx, cur.s + delta * ts + 0.5 * delta * delta * ks
            if self._jumped:  # a jump (Settings.jump): from the tangent alone
                x_pred, s_pred = cur.x + delta * tx, cur.s + delta * ts
        else:
            a2 = self._dist(w, cur.x_prev, cur.s_prev, cur.x, cur.s)
            a1 = 0.0 if cur.x_prev2 is None else self._dist(w, cur.x_prev2, cur.s_prev2, cur.x_prev, cur.s_prev)
            if a1 > 0 and a2 > 0:
                t0, t1, t2, t = 0.0, a1, a1 + a2, a1 + a2 + delta
                L = ((t - t1) * (t - t2) / ((t0 - t1) * (t0 - t2)), (t - t0) * (t - t2) / ((t1 - t0) * (t1 - t2)),
                     (t - t0) * (t - t1) / ((t2 - t0) * (t2 - t1)))
                dL = ((2 * t2 - t1 - t2) / ((t0 - t1) * (t0 - t2)), (2 * t2 - t0 - t2) / ((t1 - t0) * (t1 - t2)),
                      (2 * t2 - t0 - t1) / ((t2 - t0) * (t2 - t1)))
                pts = ((cur.x_prev2, cur.s_prev2), (cur.x_prev, cur.s_prev), (cur.x, cur.s))
                x_pred = sum(c * x for c, (x, _) in zip(L, pts))
                s_pred = sum(c * s_ for c, (_, s_) in zip(L, pts))
                tx = sum(c * x for c, (x, _) in zip(dL, pts))
                ts = sum(c * s_ for c, (_, s_) in zip(dL, pts))
            else:
                tx, ts = cur.x - cur.x_prev, cur.s - cur.s_prev
            norm = math.sqrt(self.newton.dot(w * tx, tx) + ts * ts)
            tx, ts = tx / norm, ts / norm
            if x_pred is None:
                x_pred, s_pred = cur.x + delta * tx, cur.s + delta * ts
        self.p.set_state(x_pred)
        # the corrector gives up early only at the first attempt from this point: a retry (a shorter step) runs it in full
        abort = self.cfg.step_control == "contraction" and not self._retry
        return self.newton.bordered(cur.x, cur.s, tx, ts, delta, s_pred, abort=abort)

    def _jump_lengths(self) -> list:
        """The steps of the jumps (``Settings.jump``): 3/4, 1/2 and 1/4 of the longest of the last five accepted steps
        (within ``ds_max``), those above ``4 ds_min``."""
        longest = min(self.cfg.ds_max, max((float(r["step"]) for r in self.rows[-5:] if r.get("step")), default=0.0))
        return [longest * f for f in (0.75, 0.5, 0.25) if longest * f > 4.0 * self.cfg.ds_min]

    def _jet_at(self, cur):
        """``(tx, ts, kx, ks)``: the unit tangent ``t`` of the branch at the last point (in the arclength norm, oriented
        along the secant before it) and its curvature ``k = dt/da`` (``a`` the arclength), computed once a point.

        With ``J`` the last factorisation (the corrector's, at the point to its tolerance) and ``b = J^-1 dF/ds``:
        ``t ~ (-b, 1)``, the null vector of ``[J, dF/ds]``.  Differentiating ``F(x(a), s(a)) = 0`` twice,
        ``[J, dF/ds] k = -F''[t, t]``, with ``<t, k> = 0`` (``|t| = 1``); ``F''[t, t] = (F(x + e t) + F(x - e t)) / e^2 +
        O(e^2)`` (``F(x) = 0``; the symmetric difference also cancels the error of a stale ``J`` in ``t``), ``e`` half
        the current step.  Two residuals and three solves on the existing factorisation.

        ``Settings.curvature="richardson"``: ``F''[t, t]`` from ``(F(x + h t) + F(x - h t) - 2 F(x)) / h^2`` at
        ``h = e = curvature_step`` times the step and ``h = e / 2``, extrapolated (``(4 D(e/2) - D(e)) / 3``, error O(e^4)):
        the point's own residual (the tolerance's) no longer limits how small ``e`` may be, and a residual that is far
        from quadratic along the tangent at half a step (issue 20's long axon) no longer spoils the curvature.  Five
        residuals and six solves."""
        key = (len(self.rows), cur.s)
        if self._jet is not None and self._jet[0] == key:
            return self._jet[1]
        p, par, w, dot = self.p, self.par, self.p.weights(), self.newton.dot
        value = par.from_s(cur.s)
        p.set_state(cur.x)
        if self.newton.stale:
            p.factorize(value)
            self.newton.stale = False
        b = p.solve(p.parameter_derivative(value)) * par.dvalue_ds(cur.s)
        norm = math.sqrt(dot(w * b, b) + 1.0)
        tx, ts = -b / norm, 1.0 / norm
        if dot(w * tx, cur.x - cur.x_prev) + ts * (cur.s - cur.s_prev) < 0:
            tx, ts = -tx, -ts
        if self.cfg.curvature == "half-step":
            e = 0.5 * cur.ds
            a = 0.0
            for sign in (1.0, -1.0):  # the residual is opaque to the engine: J^-1 F''[t, t] from the solves
                p.set_state(cur.x + sign * e * tx)
                a = a + p.solve(p.residual(par.from_s(cur.s + sign * e * ts))) / (e * e)
        else:  # "richardson": differences at e and e / 2 less twice the point's own residual, extrapolated (O(e^4))
            e = self.cfg.curvature_step * cur.ds
            a0 = 2.0 * p.solve(p.residual(value))
            diff = []
            for h in (e, 0.5 * e):
                acc = -a0
                for sign in (1.0, -1.0):
                    p.set_state(cur.x + sign * h * tx)
                    acc = acc + p.solve(p.residual(par.from_s(cur.s + sign * h * ts)))
                diff.append(acc / (h * h))
            a = (4.0 * diff[1] - diff[0]) / 3.0
        ks = dot(w * tx, a) / (ts - dot(w * tx, b))
        kx = -(a + ks * b)
        p.set_state(cur.x)
        self._jet = (key, (tx, ts, kx, ks))
        return self._jet[1]

    # -- events ----------------------------------------------------------------------------
    @staticmethod
    def _crossing(eigenvalues, lower: int) -> float:
        """The eigenvalue that changes sign: the smallest when one side is stable, else the one nearest 0."""
        ev = np.asarray(eigenvalues, dtype=float)
        if not len(ev):
            return math.nan
        return float(ev.min()) if lower == 0 else float(ev[np.argmin(np.abs(ev))])

    def _crossing_at(self, x, s, lower: int) -> float:
        """The crossing eigenvalue at the state ``x`` (factorised there; the current state is restored)."""
        x_now = self.p.get_state()
        self.p.set_state(x)
        self.p.factorize(self.par.from_s(s))
        f = self._crossing(self.p.stability().eigenvalues, lower)
        self.newton.stale = True
        self.p.set_state(x_now)
        return f

    def _crossing_at_row(self, row, lower: int) -> float:
        if lower == 0:
            return float(row["min_eigenvalue"])
        return self._crossing([float(v) for v in str(row["eigenvalues"]).split()], lower)

    def _event(self, cur, x0, s0, n0, location=None):
        """Locate (and classify) the event between the last two points; switch branch at a primary bifurcation.

        The crossing eigenvalue must bracket a zero (finite, opposite signs) for the location; otherwise,
        or if a corrector fails on the way, the event is recorded unlocated at the point past it.  ``location``:
        the event was located before the point past it was accepted (``_locate_ahead``)."""
        cfg = self.cfg
        n1 = cur.n_unstable
        if location is not None:
            kind = "bifurcation"
            try:
                if cfg.method == "arclength":
                    kind = "fold" if self._is_fold(x0, s0, cur.x, cur.s) else "bifurcation"
            except ConvergenceError:
                pass
            if location["x"] is not None:
                self.p.set_state(location["x"])
            self._record_and_switch(cur, n0, n1, kind, location["value"], location["located"], location["stab"])
            return
        lower = min(n0, n1)
        f0, f1 = self._crossing_at_row(self.rows[-2], lower), self._crossing_at_row(self.rows[-1], lower)
        if not np.isfinite(f0) and cfg.eigenvalue_every > 1:  # the point before had the inertia only (eigenvalue_every)
            f0 = self._crossing_at(x0, s0, lower)
        kind, value, located, stab_c = "bifurcation", self.par.from_s(cur.s), False, None
        try:
            if cfg.method == "arclength":
                kind = "fold" if self._is_fold(x0, s0, cur.x, cur.s) else "bifurcation"
            if np.isfinite(f0) and np.isfinite(f1) and f0 * f1 < 0:
                locate = self._locate_on_chord if cfg.method == "arclength" else self._locate_natural
                value, stab_c, located, _ = locate(x0, s0, f0, cur.x, cur.s, f1, lower)
        except ConvergenceError:
            located = False
        self._record_and_switch(cur, n0, n1, kind, value, located, stab_c)

    def _record_and_switch(self, cur, n0, n1, kind, value, located, stab_c):
        """Record the event; at a primary bifurcation switch onto the new branch from the located state (the current one)."""
        cfg = self.cfg
        at = {}
        if located:  # the state is the located one; the parameter set to its value (by a residual: the protocol's way)
            self.p.residual(value)
            at = {name: float(v) for name, v in {self.par.name: value, **self.p.observables()}.items()
                  if isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))}
        cur.events.append({"kind": kind, "value": value, "index": len(self.rows) - 1, "n_unstable": [n0, n1], "located": located,
                           "at": at})
        # branch switching at a primary bifurcation (a stable state gains one unstable direction), along its eigenvector
        if kind == "bifurcation" and cfg.switch_amplitude > 0 and (n0, n1) == (0, 1):
            if not located:
                self.p.set_state(cur.x)
                raise ContinuationError(f"the bifurcation past {self.par.name} = {value:.8g} could not be located: no branch "
                                        "switching", self._branch(cur))
            x_c = self.p.get_state()
            try:
                cur.x, cur.s = self._switch(x_c, self.par.to_s(value), stab_c)
            except ContinuationError as exc:
                raise ContinuationError(str(exc), self._branch(cur)) from None
            cur.x_prev, cur.s_prev = x_c, self.par.to_s(value)
            cur.x_prev2 = cur.s_prev2 = None  # a corner: no quadratic predictor across it
            cur.ds = cfg.ds
            if cfg.step_control == "contraction":  # the secant across the corner: first a step no longer than the switch's
                cur.ds = min(cfg.ds, max(cfg.ds_min, self._dist(self.p.weights(), x_c, cur.s_prev, cur.x, cur.s)))
            self._accept(cur, 0, ds=cur.s - cur.s_prev)
        self.p.set_state(cur.x)

    def _is_fold(self, x0, s0, x1, s1) -> bool:
        """Whether the parameter turns between two points: the tangent ``(-b, 1)``, ``J b = dF/ds``,
        oriented along the chord, has parameter components of opposite signs at the two ends (at a
        fold ``b`` grows like 1/eigenvalue and flips; at a branch point it stays bounded).  Costs two
        factorisations per event of an arclength run."""
        w = self.p.weights()
        cx, cs = x1 - x0, s1 - s0
        signs = []
        for x, s in ((x0, s0), (x1, s1)):
            self.p.set_state(x)
            value = self.par.from_s(s)
            self.p.factorize(value)
            b = self.p.solve(self.p.parameter_derivative(value)) * self.par.dvalue_ds(s)
            signs.append(np.sign(cs - self.newton.dot(w * b, cx)))
        self.newton.stale = True
        self.p.set_state(x1)
        return signs[0] != signs[1]

    def _illinois(self, a, fa, b, fb, evaluate, tol, max_it: int = 40):
        """Regula falsi (Illinois) for the zero of ``f`` in ``[a, b]`` (``fa``, ``fb`` of opposite signs);
        ``evaluate(t) -> (f(t), result)``.

        Returns ``(t, result, converged)``: the last evaluated abscissa, or the midpoint once the bracket
        is narrower than ``tol``; the ``result`` of the last evaluation; whether the bracket closed (or ``f``
        vanished) within ``max_it`` evaluations."""
        side, last = 0, None
        for _ in range(max_it):
            t = min(max((a * fb - b * fa) / (fb - fa), min(a, b)), max(a, b))
            f, last = evaluate(t)
            if abs(b - a) < tol or f == 0.0:
                return t, last, True
            if np.sign(f) == np.sign(fa):
                a, fa = t, f
                if side == 1:
                    fb *= 0.5
                side = 1
            else:
                b, fb = t, f
                if side == -1:
                    fa *= 0.5
                side = -1
            if abs(b - a) < tol:
                return 0.5 * (a + b), last, True
        return 0.5 * (a + b), last, False

    def _locate_natural(self, x0, s0, f0, x1, s1, f1, lower):
        """Illinois on the crossing eigenvalue along the natural parameter (predictor: linear interpolation).
        Returns the located value, the stability report of the last evaluation and whether it converged."""

        def evaluate(s):
            self.p.set_state(x0 + (x1 - x0) * ((s - s0) / (s1 - s0)))
            self.newton.natural(self.par.from_s(s))
            stab = self._stability(s)
            return self._crossing(stab.eigenvalues, lower), stab

        s, stab, converged = self._illinois(s0, f0, s1, f1, evaluate, self.cfg.locate_tol)
        return self.par.from_s(s), stab, converged, s

    def _locate_on_chord(self, x0, s0, f0, x1, s1, f1, lower):
        """Illinois on the crossing eigenvalue along the chord from point 0 to point 1: the state at
        fraction t solves the bordered system on the hyperplane orthogonal to the chord at distance
        ``t |chord|`` (well posed at folds and at branch points).  Returns the located parameter value,
        the stability report there, whether the location converged and the located fraction ``t``."""
        w = self.p.weights()
        chord = self._dist(w, x0, s0, x1, s1)
        tx, ts = (x1 - x0) / chord, (s1 - s0) / chord
        found = {}

        def evaluate(t):
            self.p.set_state(x0 + t * (x1 - x0))
            _, s = self.newton.bordered(x0, s0, tx, ts, t * chord, s0 + t * (s1 - s0), polish=True)
            stab = self._stability(s)
            found["s"] = s
            return self._crossing(stab.eigenvalues, lower), stab

        t, stab, converged = self._illinois(0.0, f0, 1.0, f1, evaluate, self.cfg.locate_tol / chord)
        return self.par.from_s(found["s"]), stab, converged, t

    def _switch(self, x_c, s_c, stab: Stability):
        """A bordered step from the located state along the critical mode ``phi``: the constraint
        ``<w phi, x - x_c> = amplitude`` fixes the projection of the new state on ``phi``, so Newton
        cannot fall back onto the old branch.  Tries the amplitude, then a half, a quarter and an eighth of it along
        ``+phi``, then the same along ``-phi`` (the two halves of a transcritical branch differ: one may turn back
        sharply); the problem's sign of ``phi`` is thus kept whenever its half can be reached."""
        if stab is None or stab.mode is None:
            raise ContinuationError(f"branch switching at {self.par.name} = {self.par.from_s(s_c):.8g} needs the critical "
                                    "mode (Stability.mode) from the problem")
        w = self.p.weights()
        phi = stab.mode
        tau = phi / math.sqrt(self.newton.dot(w * phi, phi))
        amp0 = self.cfg.switch_amplitude
        for amp in (sign * f * amp0 for sign in (1.0, -1.0) for f in (1.0, 0.5, 0.25, 0.125)):
            self.p.set_state(x_c + amp * tau)
            try:
                _, s = self.newton.bordered(x_c, s_c, tau, 0.0, amp, s_c)
                return self.p.get_state(), s
            except ConvergenceError:
                continue
        self.p.set_state(x_c)
        raise ContinuationError(f"branch switching at {self.par.name} = {self.par.from_s(s_c):.8g} did not converge")
