"""Implicit time stepping with adaptive steps: a problem whose backward-Euler step is a nonlinear solve.

Knows no physics.  A problem gives

* ``get_state()``, ``set_state(x)``: the state (numpy array),
* ``residual(dt)``, ``norm(r)``, ``factorize(dt)``, ``solve(r)``, optionally ``residual_scale(dt)``: the nonlinear
  system ``F(x; x_n, dt) = 0`` of one step from the last accepted state ``x_n`` (the protocol of the continuation's
  correctors, the step ``dt`` in the place of the parameter),
* ``accept(dt)``: ``x_n := x`` and the time advanced by ``dt``,
* ``observables()``: scalar functionals recorded at every accepted step.

A march resumes from a ``Trajectory`` it returned (or handed to ``callback``) with the problem put back in its last
state: ``march(problem, settings, resume=trajectory)`` takes the same steps as the march that was not interrupted
(``Trajectory.dt`` is the nominal step it would have taken next).

``march`` steps from the problem's time to ``t_end``: Newton from the last state, the step grown by ``grow`` after a
solve of at most ``easy_iterations`` iterations, halved (``shrink``) and retried on a ``ConvergenceError``, landing
exactly on ``t_end`` and on every time of ``land_on``.  With ``watch`` (an observable's name) the next step is also at
most the one that changes the observable by ``watch_change`` relative to its size (at least ``watch_floor``), at the
last step's rate of change: an exponential growth that accelerates in time is followed at a bounded ``s dt`` without
rejected steps, and the floor keeps a value passing through 0 from stalling the march.  A step's Newton takes at
least one iteration and stops when the residual has fallen by ``rtol`` from its value at ``x_n`` (or below
``atol * residual_scale``, the round-off floor): the residual at ``x_n`` is the step's own change (``dt`` times a
rate), so that a slow evolution of a small perturbation is solved as accurately as a fast one (an absolute tolerance
alone would take ``x_n`` as converged).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .protocol import ConvergenceError

__all__ = ["TimeSettings", "Trajectory", "march", "newton_step"]


@dataclass(frozen=True)
class TimeSettings:
    """``t_end``; the first step ``dt``, its bounds ``dt_min``, ``dt_max``; ``grow`` after an easy step (at most
    ``easy_iterations`` Newton iterations), ``shrink`` on a failure; ``land_on``: times the march steps onto;
    ``max_steps``: accepted steps at most; Newton's ``rtol``, ``atol``, ``max_iterations``, ``line_search_steps``;
    ``watch``, ``watch_change``, ``watch_floor``, ``watch_after``: the observable whose relative change a step may not
    exceed, for the steps that end after ``watch_after`` (see the module; None: none); ``stop_when``:
    ``(name, level)``, the march ends at the first step where that observable reaches ``level`` (None: at ``t_end``)."""

    t_end: float
    dt: float
    dt_min: float = 1e-12
    dt_max: float = np.inf
    grow: float = 1.5
    shrink: float = 0.5
    easy_iterations: int = 4
    land_on: tuple = ()
    max_steps: int = 100000
    rtol: float = 1e-8
    atol: float = 1e-12
    max_iterations: int = 15
    line_search_steps: int = 6
    watch: str | None = None
    watch_change: float = 0.1
    watch_floor: float = 0.0
    watch_after: float = 0.0
    stop_when: tuple | None = None

    def __post_init__(self):
        if not (self.t_end > 0 and 0 < self.dt_min <= self.dt <= self.dt_max and self.grow >= 1 and 0 < self.shrink < 1
                and self.easy_iterations >= 1 and self.max_steps >= 1 and self.watch_change > 0 and self.watch_floor >= 0):
            raise ValueError(f"invalid time settings: {self}")


@dataclass
class Trajectory:
    """The accepted steps: ``times``, the observables (a dict of lists), the Newton ``iterations``, the ``rejected``
    step count and ``dt``, the nominal next step (a resume's first)."""

    times: list = field(default_factory=list)
    observables: dict = field(default_factory=dict)
    iterations: list = field(default_factory=list)
    rejected: int = 0
    dt: float | None = None

    def arrays(self) -> dict:
        """Everything as numpy arrays (a checkpoint's; ``from_arrays`` reads them back)."""
        return {"times": np.asarray(self.times, dtype=float), "iterations": np.asarray(self.iterations, dtype=int),
                "rejected": np.array(self.rejected), "dt": np.array(np.nan if self.dt is None else self.dt),
                **{f"obs_{name}": np.asarray(v, dtype=float) for name, v in self.observables.items()}}

    @classmethod
    def from_arrays(cls, arrays) -> "Trajectory":
        dt = float(arrays["dt"])
        return cls([float(t) for t in arrays["times"]],
                   {name[4:]: [float(v) for v in arrays[name]] for name in arrays if name.startswith("obs_")},
                   [int(i) for i in arrays["iterations"]], int(arrays["rejected"]), None if np.isnan(dt) else dt)

    def record(self, t: float, values: dict, iterations: int) -> None:
        self.times.append(float(t))
        self.iterations.append(int(iterations))
        for name, value in values.items():
            self.observables.setdefault(name, []).append(value)

    def __getitem__(self, name) -> np.ndarray:
        return np.asarray(self.observables[name])


def newton_step(problem, dt: float, settings: TimeSettings) -> int:
    """One step's Newton (at least one iteration, backtracking on the residual norm); the iterations, or
    ``ConvergenceError``."""
    r = problem.residual(dt)
    r0 = rn = problem.norm(r)
    tol = max(settings.rtol * r0, settings.atol * getattr(problem, "residual_scale", lambda dt: 1.0)(dt))
    for iteration in range(1, settings.max_iterations + 1):
        problem.factorize(dt)
        dx = problem.solve(r)
        x_old, step = problem.get_state(), 1.0
        for _ in range(settings.line_search_steps):
            problem.set_state(x_old - step * dx)
            r = problem.residual(dt)
            merit = problem.norm(r)
            if np.isfinite(merit) and (merit < rn or merit <= tol):
                break
            step *= 0.5
        else:
            raise ConvergenceError(f"time step {dt:g}: line search failed (residual {rn:.3e})")
        rn = merit
        if rn <= tol:
            return iteration
    raise ConvergenceError(f"time step {dt:g}: Newton did not converge in {settings.max_iterations} iterations")


def _relative_change(values, floor: float) -> float:
    """``|b - a| / max(|a|, |b|, floor)`` of the last two values ``a, b`` (0 when all three are 0)."""
    a, b = (float(v) for v in values)
    size = max(abs(a), abs(b), floor)
    return abs(b - a) / size if size > 0 else 0.0


def march(problem, settings: TimeSettings, t0: float = 0.0, callback=None, resume: Trajectory | None = None) -> Trajectory:
    """Backward-Euler steps of ``problem`` from ``t0`` to ``settings.t_end`` (see the module); ``callback(t, problem,
    trajectory)`` after every accepted step.  Returns the ``Trajectory`` (the state at ``t0`` first); a
    ``ConvergenceError`` (the step below ``dt_min``, or ``max_steps`` accepted before ``t_end``) carries the one until
    then as ``trajectory``.  ``resume``: a trajectory to continue from its last time (the problem in its last state)."""
    if resume is None:
        out = Trajectory()
        out.record(t0, problem.observables(), 0)
        t, dt = float(t0), float(settings.dt)
    else:
        out = resume
        t, dt = out.times[-1], float(settings.dt if out.dt is None else out.dt)
    stops = sorted({float(s) for s in settings.land_on if t < s < settings.t_end} | {float(settings.t_end)})
    if resume is not None and (t >= settings.t_end or (settings.stop_when is not None
                                                       and out[settings.stop_when[0]][-1] >= settings.stop_when[1])):
        return out  # it had ended
    while stops and len(out.times) <= settings.max_steps:
        target = stops[0]
        step = min(dt, target - t)
        if target - t - step < 1e-9 * max(1.0, target):
            step = target - t
        elif target - t < 2 * step:  # two nearly equal steps rather than a long one and a sliver
            step = 0.5 * (target - t)
        x_n = problem.get_state()
        try:
            iterations = newton_step(problem, step, settings)
        except ConvergenceError:
            problem.set_state(x_n)
            out.rejected += 1
            dt = settings.shrink * step
            if dt < settings.dt_min:
                error = ConvergenceError(f"time step below dt_min = {settings.dt_min:g} at t = {t:g}")
                error.trajectory = out  # the steps accepted until then
                raise error
            continue
        problem.accept(step)
        t += step
        if abs(t - target) <= 1e-12 * max(1.0, target):
            t = target
            stops.pop(0)
        out.record(t, problem.observables(), iterations)
        if iterations <= settings.easy_iterations:  # the nominal step grows (a step cut to land on a time does not shrink it)
            dt = min(settings.dt_max, settings.grow * dt)
        if settings.watch is not None and t > settings.watch_after:
            change = _relative_change(out[settings.watch][-2:], settings.watch_floor)
            if change > 0:  # the step that would change it by watch_change at the last step's rate
                dt = max(settings.dt_min, min(dt, step * settings.watch_change / change))
        out.dt = dt
        if callback is not None:
            callback(t, problem, out)
        if settings.stop_when is not None and out[settings.stop_when[0]][-1] >= settings.stop_when[1]:
            return out
    if stops:
        error = ConvergenceError(f"max_steps = {settings.max_steps} accepted steps reached at t = {t:g}, before t = {stops[-1]:g}")
        error.trajectory = out
        raise error
    return out
