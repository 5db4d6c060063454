"""The generic continuation engine on problems with exact solutions (no physics of the axon).

Pitchfork normal form F(x, lam) = [(1 - lam/lam_c) x1 + x1^3 - eps,  x2 - x1^2/10]: for eps = 0 the
trivial branch loses stability at lam_c and the bifurcated branch is x1 = sqrt(lam/lam_c - 1).
The Bratu fold is the example docs/examples/bratu_fold.py (run by test_examples.py).
"""

import math

import numpy as np
import pytest
from _examples import example

from axonbeading.continuation import (ContinuationError, ConvergenceError, NewtonSettings, Parameter, Settings, Stability,
                                      continuation, read_rows)

LAM_C = 7.0
EXACT = NewtonSettings(atol=1e-13, rtol=0.0, constraint_tol=1e-13)


class Pitchfork:
    parameter = Parameter("lam", scale="log")

    def __init__(self, eps=0.0):
        self.eps, self.x = eps, np.zeros(2)

    def F(self, x, lam):
        return np.array([(1 - lam / LAM_C) * x[0] + x[0] ** 3 - self.eps, x[1] - x[0] ** 2 / 10])

    def J(self, x, lam):
        return np.array([[1 - lam / LAM_C + 3 * x[0] ** 2, 0.0], [-x[0] / 5, 1.0]])

    def get_state(self):
        return self.x.copy()

    def set_state(self, x):
        self.x = np.array(x, dtype=float)

    def weights(self):
        return np.ones(2)

    def residual(self, lam):
        return self.F(self.x, lam)

    def norm(self, r):
        return float(np.linalg.norm(r))

    def factorize(self, lam):
        self._J = self.J(self.x, lam)

    def solve(self, r):
        return np.linalg.solve(self._J, r)

    def parameter_derivative(self, lam):
        return np.array([-self.x[0] / LAM_C, 0.0])

    def observables(self):
        return {"amplitude": abs(self.x[0])}

    def stability(self):
        ev = np.sort(np.linalg.eigvals(self._J).real)
        return Stability(ev, int(np.sum(ev < -1e-12)), mode=np.array([1.0, 0.0]))


def settings(**kw):
    return Settings(**{"start": 1.0, "stop": 20.0, "ds": 0.2, "ds_max": 0.2, "newton": EXACT, **kw})


def test_the_protocol_is_what_the_problems_implement():
    from axonbeading.continuation import ContinuationProblem

    assert isinstance(Pitchfork(), ContinuationProblem)


@pytest.mark.parametrize("rule", ["bracket", "refine"])
@pytest.mark.parametrize("method", ["natural", "arclength"])
def test_bifurcation_located_at_the_exact_point(method, rule, tmp_path):
    branch = continuation(Pitchfork(), settings(method=method, locate_tol=1e-12, event_location=rule), tmp_path)
    assert [e.kind for e in branch.events] == ["bifurcation"] and branch.events[0].n_unstable == (0, 1)
    assert branch.bifurcations[0] == pytest.approx(LAM_C, rel=1e-10)
    last = branch.points[-1]
    assert last["lam"] == pytest.approx(20.0) and last["stable"] is False and last["negative_eigenvalues"] == 1  # the trivial branch
    i = branch.events[0].index
    if rule == "refine":  # the stability changes only once the step is refined to ds_min: those two points are ds_min apart
        assert math.log(branch.points[i]["lam"] / branch.points[i - 1]["lam"]) == pytest.approx(1e-4, rel=1e-6)
    else:  # located over the whole step; the point past it is ds_min past the located value (here the arclength is log lam)
        assert math.log(branch.points[i - 1]["lam"] / LAM_C) < -0.01
        assert math.log(branch.points[i]["lam"] / branch.bifurcations[0]) == pytest.approx(1e-4, rel=1e-6)


def _bratu():
    return example("bratu_fold")


@pytest.mark.parametrize("method", ["natural", "arclength"])
def test_an_event_located_at_once_is_the_one_located_after_refining(method, tmp_path):
    """The "bracket" rule (locate a change of stability over the step that shows it) and the "refine" rule (shrink that
    step to ds_min first, the rule before issue 20) locate the same events, with fewer points: the pitchfork normal form
    (with the switch onto its bifurcated branch) and the fold of the Bratu problem."""
    class Counted(Pitchfork):
        calls = {}

        def stability(self):  # one per step tried (accepted or not) and per evaluation of a location
            Counted.calls[self.rule] = Counted.calls.get(self.rule, 0) + 1
            return super().stability()

    runs = {}
    for rule in ("bracket", "refine"):
        kw = dict(stop=30.0, ds=0.1, ds_max=0.1, method=method, locate_tol=1e-10, event_location=rule)
        if method == "arclength":
            kw["switch_amplitude"] = 0.05
        problem = Counted()
        problem.rule = rule
        runs[rule] = continuation(problem, settings(**kw), tmp_path / f"pitchfork_{rule}")
    a, b = runs["bracket"], runs["refine"]
    assert [(e.kind, e.n_unstable, e.located) for e in a.events] == [(e.kind, e.n_unstable, e.located) for e in b.events]
    assert a.bifurcations == pytest.approx(b.bifurcations, rel=1e-10) and a.bifurcations[0] == pytest.approx(LAM_C, rel=1e-10)
    assert len(a.points) < len(b.points) and Counted.calls["bracket"] < Counted.calls["refine"]
    if method == "arclength":  # both on the bifurcated branch x1 = sqrt(lam/lam_c - 1) at the end
        for r in (a.points[-1], b.points[-1]):
            assert r["amplitude"] == pytest.approx(math.sqrt(r["lam"] / LAM_C - 1), rel=1e-10)
        return
    bratu = _bratu()
    folds = {}
    for rule in ("bracket", "refine"):
        branch = continuation(bratu.Bratu(), Settings(start=1.0, stop=4.0, ds=0.05, ds_max=0.25, method="arclength", locate_tol=1e-10,
                                                      event_location=rule), tmp_path / f"bratu_{rule}")
        assert [(e.kind, e.n_unstable, e.located) for e in branch.events] == [("fold", (0, 1), True)]
        folds[rule] = branch
    # the same fold to rounding: at a fold the located parameter carries the residual's error divided by the small
    # <v, dF/dlambda> (here about 1e-9 relative at the residual's rounding, 4e-11, with one polishing Newton iteration)
    assert folds["bracket"].events[0].value == pytest.approx(folds["refine"].events[0].value, rel=1e-8)
    assert folds["bracket"].events[0].value == pytest.approx(bratu.exact_fold(), rel=1e-6)
    assert len(folds["bracket"].points) + 10 < len(folds["refine"].points)


def test_a_step_that_jumps_onto_another_branch_is_refined(tmp_path):
    """Long steps past the imperfect pitchfork's turn: a corrector lands on the unstable branch (one unstable direction,
    the crossing eigenvalue of the other sign), but the chord between the two points crosses no zero of that eigenvalue
    (it jumps): the "bracket" rule then refines the step as the "refine" rule does, and the stable branch is kept."""
    for rule in ("bracket", "refine"):
        branch = continuation(Pitchfork(eps=1e-3), settings(stop=30.0, ds=0.2, ds_max=0.2, method="arclength", event_location=rule),
                              tmp_path / rule)
        assert branch.events == [] and all(r["stable"] for r in branch.points)


def test_the_taylor_predictor_is_the_exact_tangent_and_curvature():
    """``_jet_at`` on the bifurcated pitchfork branch ``c(s) = (x1, x1^2/10, s)``, ``x1 = sqrt(e^s/lam_c - 1)``: the unit
    tangent ``c'/|c'|`` and the curvature ``(c'' - (c''.t) t)/|c'|^2`` (arclength derivative of ``t``), from the exact
    derivatives; the engine's come from one solve for ``t`` and a symmetric difference of the residual for ``k``
    (error O(e^2), e half the step)."""
    from axonbeading.continuation.engine import _Engine
    from axonbeading.continuation.newton import Correctors
    from axonbeading.continuation.store import Cursor

    def curve(s):
        x1 = math.sqrt(math.exp(s) / LAM_C - 1)
        d1 = math.exp(s) / LAM_C / (2 * x1)
        d2 = math.exp(s) / LAM_C / (2 * x1) - d1 * d1 / x1
        return np.array([x1, x1 ** 2 / 10, s]), np.array([d1, x1 * d1 / 5, 1.0]), np.array([d2, (d1 * d1 + x1 * d2) / 5, 0.0])

    s0 = math.log(12.0)
    c, c1, c2 = curve(s0)
    t = c1 / np.linalg.norm(c1)
    k = (c2 - np.dot(c2, t) * t) / np.dot(c1, c1)
    p = Pitchfork()
    eng = _Engine.__new__(_Engine)
    eng.p, eng.par, eng.rows, eng._jet, eng.cfg = p, p.parameter, [], None, settings()
    eng.newton = Correctors(p, p.parameter, EXACT)
    back, _, _ = curve(s0 - 0.01)
    cur = Cursor(x=c[:2].copy(), s=s0, x_prev=back[:2], s_prev=s0 - 0.01, ds=1e-3)
    p.set_state(cur.x)
    tx, ts, kx, ks = eng._jet_at(cur)
    assert np.concatenate([tx, [ts]]) == pytest.approx(t, abs=1e-12)
    assert np.concatenate([kx, [ks]]) == pytest.approx(k, rel=1e-6)
    assert np.linalg.norm(k) > 0.1  # a curved branch: the test can tell
    assert eng._jet_at(cur)[2] is kx  # once a point


class Valley:
    """A smooth branch ``x = (lam, lam^2 / 2)`` in a residual that is far from linear off it:
    ``F = [x1 - lam, phi(x2 - x1^2 / 2)]``, ``phi(u) = u + beta u^3`` (issue 20: the long damaged axon, whose core slides
    through its necks, is such a valley)."""

    parameter = Parameter("lam", scale="linear")

    def __init__(self, beta=1e4):
        self.beta, self.x = beta, np.zeros(2)

    def _u(self, x):
        return x[1] - x[0] ** 2 / 2

    def residual(self, lam):
        u = self._u(self.x)
        return np.array([self.x[0] - lam, u + self.beta * u ** 3])

    def factorize(self, lam):
        d = 1 + 3 * self.beta * self._u(self.x) ** 2
        self._J = np.array([[1.0, 0.0], [-self.x[0] * d, d]])

    def solve(self, r):
        return np.linalg.solve(self._J, r)

    def parameter_derivative(self, lam):
        return np.array([-1.0, 0.0])

    get_state, set_state, weights, norm = Pitchfork.get_state, Pitchfork.set_state, Pitchfork.weights, Pitchfork.norm

    def observables(self):
        return {"x2": self.x[1]}

    def stability(self):
        return Stability(np.array([1.0]), 0)


def test_the_taylor_curvature_of_a_valley(tmp_path):
    """``Settings.curvature`` on ``Valley`` (beta = 1e5): the difference at half the step (0.1) samples the residual where
    its cubic term dominates (an error ~ beta e^4 / 8 of ``F''``); "richardson" (the point's residual subtracted,
    differences at 5 % of the step and half that, extrapolated) gives the branch's curvature
    ``(c'' - (c''.t) t) / |c'|^2``, ``c = (lam, lam^2 / 2, lam)``.  A run with it takes a third fewer points (the predictor
    errs by O(ds^3), not O(ds^2)) and stays on the branch."""
    from axonbeading.continuation.engine import _Engine
    from axonbeading.continuation.newton import Correctors
    from axonbeading.continuation.store import Cursor

    lam = 1.0
    c1, c2 = np.array([1.0, lam, 1.0]), np.array([0.0, 1.0, 0.0])
    t = c1 / np.linalg.norm(c1)
    k = (c2 - np.dot(c2, t) * t) / np.dot(c1, c1)
    points = {}
    for rule, (lo, hi) in (("half-step", (0.1, 1.0)), ("richardson", (0.0, 1e-5))):
        p = Valley(1e5)
        eng = _Engine.__new__(_Engine)
        eng.p, eng.par, eng.rows, eng._jet = p, p.parameter, [], None
        eng.cfg = Settings(start=0.0, stop=3.0, ds=0.2, ds_max=0.2, method="arclength", curvature=rule)
        eng.newton = Correctors(p, p.parameter, EXACT)
        cur = Cursor(x=np.array([lam, lam ** 2 / 2]), s=lam, x_prev=np.array([lam - 0.01, (lam - 0.01) ** 2 / 2]),
                     s_prev=lam - 0.01, ds=0.2)
        p.set_state(cur.x)
        tx, ts, kx, ks = eng._jet_at(cur)
        assert np.concatenate([tx, [ts]]) == pytest.approx(t, abs=1e-12)
        assert lo <= np.linalg.norm(np.concatenate([kx, [ks]]) - k) / np.linalg.norm(k) < hi, rule
        branch = continuation(Valley(1e5), Settings(start=0.0, stop=3.0, ds=0.05, ds_max=1.0, method="arclength",
                                                    eigenvalues=False, newton=EXACT, curvature=rule), tmp_path / rule)
        assert branch.values[-1] == 3.0
        for r in branch.points:
            assert r["x2"] == pytest.approx(r["lam"] ** 2 / 2, abs=1e-9)
        points[rule] = len(branch.points)
    assert points["richardson"] < 0.75 * points["half-step"]


def test_the_contraction_step_control(tmp_path):
    """``step_control="contraction"``: the corrector gives up as soon as it leaves its basin (``abort``), and the next
    step follows the contraction of its first iterations: ``(target / c)^(1/3)`` times this one, within [1/4, grow]."""
    from axonbeading.continuation.engine import _Engine
    from axonbeading.continuation.newton import Correctors

    eng = _Engine.__new__(_Engine)
    eng.cfg = settings(contraction_target=0.2, grow=1.5)
    assert eng._step_factor(None, 1.5) == 1.5 and eng._step_factor(1e-9, 1.5) == 1.5 and eng._step_factor(0.0, 1.5) == 1.5
    assert eng._step_factor(0.2, 1.5) == pytest.approx(2 ** -0.25) and eng._step_factor(100.0, 1.5) == 0.25
    assert eng._step_factor(0.1, 1.5) > eng._step_factor(0.2, 1.5) > eng._step_factor(0.4, 1.5)
    # a predictor far off the branch: without abort the damped Newton gets there, with abort it gives up at once
    p = Pitchfork(eps=1e-3)
    newton = Correctors(p, p.parameter, EXACT)
    lam = math.log(20.0)
    x1 = 0.78  # next to the extremum of x1^3 + (1 - 20/7) x1 (x1 = 0.787): the first Newton step is far too long
    p.set_state([x1, 5.0])
    its, _ = newton.bordered(np.array([x1, 0.1]), lam, np.array([0.0, 0.0]), 1.0, 0.0, lam)
    assert its > 1 and newton.report["iterations"] == its
    p.set_state([x1, 5.0])
    with pytest.raises(ConvergenceError, match="outside its basin"):
        newton.bordered(np.array([x1, 0.1]), lam, np.array([0.0, 0.0]), 1.0, 0.0, lam, abort=True)
    # runs: both step controls and both predictors give the exact bifurcated branch and the same event
    for control, predictor in (("contraction", "taylor"), ("contraction", "lagrange"), ("iterations", "taylor")):
        branch = continuation(Pitchfork(), settings(stop=30.0, ds=0.1, ds_max=0.1, method="arclength", switch_amplitude=0.05,
                                                    locate_tol=1e-12, step_control=control, predictor=predictor),
                              tmp_path / (control + predictor))
        assert branch.bifurcations[0] == pytest.approx(LAM_C, rel=1e-10)
        for r in branch.points[branch.events[0].index + 1:]:
            assert r["amplitude"] == pytest.approx(math.sqrt(r["lam"] / LAM_C - 1), rel=1e-10)


def test_decreasing_parameter_finds_the_same_bifurcation(tmp_path):
    p = Pitchfork()
    branch = continuation(p, settings(start=20.0, stop=1.0, locate_tol=1e-12), tmp_path)
    assert branch.points[0]["stable"] is False and branch.points[-1]["stable"] is True
    assert branch.events[0].n_unstable == (1, 0) and branch.bifurcations[0] == pytest.approx(LAM_C, rel=1e-10)
    assert branch.points[-1]["lam"] == pytest.approx(1.0) and all(np.diff(branch.values) < 0)


def test_branch_switching_follows_the_exact_bifurcated_branch(tmp_path):
    branch = continuation(Pitchfork(), settings(stop=30.0, ds=0.1, ds_max=0.1, method="arclength", switch_amplitude=0.05,
                                                locate_tol=1e-12), tmp_path)
    after = [r for r in branch.points[branch.events[0].index + 1:] if r["lam"] > LAM_C * 1.001]  # past the switch
    assert len(after) > 10 and all(r["stable"] for r in after)
    for r in after:  # the quadratic predictor and the corrector stay on x1 = sqrt(lam/lam_c - 1)
        assert r["amplitude"] == pytest.approx(math.sqrt(r["lam"] / LAM_C - 1), rel=1e-10)
    mu = np.array([r["lam"] for r in after[:5]])
    beta = np.polyfit(np.log(mu / LAM_C - 1), np.log([r["amplitude"] for r in after[:5]]), 1)[0]
    assert beta == pytest.approx(0.5, abs=0.01)


def test_eigenvalues_at_every_nth_point_with_the_inertia_between(tmp_path):
    """``eigenvalue_every = 4`` on a problem that gives ``inertia()``: the eigenvalues at every 4th point only (and in
    the location), the unstable count at every point, the event located and switched as with eigenvalues everywhere."""
    class Counted(Pitchfork):
        solves = 0

        def stability(self):
            Counted.solves += 1
            return super().stability()

        def inertia(self):
            return int(np.sum(np.linalg.eigvals(self._J).real < -1e-12))

    kw = dict(stop=30.0, ds=0.1, ds_max=0.1, method="arclength", switch_amplitude=0.05, locate_tol=1e-12)
    every = continuation(Counted(), settings(**kw), tmp_path / "every")
    full = Counted.solves
    Counted.solves = 0
    sparse = continuation(Counted(), settings(eigenvalue_every=4, **kw), tmp_path / "sparse")
    assert sparse.bifurcations[0] == pytest.approx(every.bifurcations[0], rel=1e-12)
    assert [r["stable"] for r in sparse.points] == [r["stable"] for r in every.points]
    assert [r["amplitude"] for r in sparse.points] == pytest.approx([r["amplitude"] for r in every.points], rel=1e-12)
    with_ev = [math.isfinite(r["min_eigenvalue"]) for r in sparse.points]
    assert all(with_ev[::4]) and sum(with_ev) < 0.5 * len(with_ev) and Counted.solves < 0.5 * full
    with pytest.raises(ValueError, match="eigenvalue_every"):
        settings(eigenvalue_every=0)


@pytest.mark.parametrize("method", ["natural", "arclength"])
def test_the_branch_lands_on_given_values(method, tmp_path):
    """``land_on``: a step that would cross one of the values ends on it; the branch (the exact x1 = sqrt(lam/lam_c - 1)
    past the switch) and its event are those of the run without."""
    kw = dict(stop=30.0, ds=0.1, ds_max=0.1, method=method, switch_amplitude=0.05, locate_tol=1e-12)
    plain = continuation(Pitchfork(), settings(**kw), tmp_path / "plain")
    landed = continuation(Pitchfork(), settings(land_on=(5.0, 12.345, 25.0), **kw), tmp_path / "landed")
    lams = [r["lam"] for r in landed.points]
    for v in (5.0, 12.345, 25.0):
        assert min(abs(x / v - 1) for x in lams) < 1e-14
    assert landed.bifurcations[0] == pytest.approx(plain.bifurcations[0], rel=1e-12)
    assert len(landed.points) <= len(plain.points) + 6  # a landing cuts one step, not the ones after it
    near = continuation(Pitchfork(), settings(land_on=(1.0 + 1e-7, 3.0), **kw), tmp_path / "near")  # just past the start
    assert len(near.points) <= len(plain.points) + 4
    at = next(r for r in landed.points if abs(r["lam"] / 12.345 - 1) < 1e-14)
    assert at["amplitude"] == pytest.approx(math.sqrt(12.345 / LAM_C - 1), rel=1e-10)


def test_imperfect_branch_has_no_event_and_is_stable(tmp_path):
    branch = continuation(Pitchfork(eps=1e-3), settings(stop=30.0, method="arclength"), tmp_path)
    assert branch.events == [] and all(r["stable"] for r in branch.points)
    last = branch.points[-1]  # x1^3 + (1 - lam/lam_c) x1 = eps on the upper (stable) branch
    x1 = last["amplitude"]
    assert (1 - last["lam"] / LAM_C) * x1 + x1**3 == pytest.approx(1e-3, abs=1e-12)


def test_branch_csv_is_appended_and_read_back_exactly(tmp_path):
    branch = continuation(Pitchfork(eps=1e-3), settings(stop=30.0, method="arclength"), tmp_path)
    rows = read_rows(tmp_path / "branch.csv")
    assert rows == branch.points  # floats by repr: the table is the branch, to the last bit
    assert list(rows[0])[:2] == ["lam", "amplitude"]


class _Interrupt(Exception):
    pass


def test_resume_after_an_interruption_while_locating_the_event(tmp_path):
    cfg = settings(stop=30.0, ds=0.1, ds_max=0.1, method="arclength", switch_amplitude=0.05, locate_tol=1e-12)
    ref = continuation(Pitchfork(), cfg, tmp_path / "ref")

    class Killed(Pitchfork):
        def stability(self):  # once the point past the event is in branch.csv, the next report is asked by the location
            rows = read_rows(tmp_path / "killed" / "branch.csv") if (tmp_path / "killed" / "branch.csv").exists() else []
            if rows and rows[-1]["negative_eigenvalues"] == 1:
                raise _Interrupt
            return super().stability()

    with pytest.raises(_Interrupt):
        continuation(Killed(), cfg, tmp_path / "killed")
    # the point past the event was appended to branch.csv, but its checkpoint was not written
    assert len(read_rows(tmp_path / "killed" / "branch.csv")) > len([r for r in ref.points if r["lam"] < LAM_C])
    branch = continuation(Pitchfork(), cfg, tmp_path / "killed", resume=True)
    assert branch.bifurcations == pytest.approx(ref.bifurcations, rel=1e-12) and len(branch.events) == 1
    assert len(branch.points) == len(ref.points) == len(read_rows(tmp_path / "killed" / "branch.csv"))
    assert branch.points[-1]["amplitude"] == pytest.approx(ref.points[-1]["amplitude"], rel=1e-10)  # on the bifurcated branch


class _Wall(Pitchfork):
    """Newton cannot converge beyond lam = 10 (ConvergenceError), or PETSc-like failures elsewhere."""

    failure = ConvergenceError

    def residual(self, lam):
        if lam > 10.0:
            raise self.failure(f"no solution at {lam}")
        return super().residual(lam)


def test_non_convergence_stops_with_every_point_kept(tmp_path):
    with pytest.raises(ContinuationError, match=r"no convergence at lam = 10\.0.*smallest step") as exc:
        continuation(_Wall(eps=1e-3), settings(stop=30.0), tmp_path)
    branch = exc.value.branch
    assert branch.points and branch.points[-1]["lam"] <= 10.0 and branch.points[-1]["lam"] > 10.0 * math.exp(-2e-4)
    assert len(read_rows(tmp_path / "branch.csv")) == len(branch.points)


class _Window(Pitchfork):
    """From a point with 10 <= lam < 12 a Jacobian is refused (ConvergenceError) at a state between 1e-12 and 0.13 or beyond
    0.19 (in the arclength norm) from it: Newton converges only from predictions in that window, the shape of issue 20's
    long axon at mu_d = 1768, where short steps and long steps fail and middle ones converge.  The point is the state of
    the last ``stability()`` (called at every converged point)."""

    def __init__(self, eps=0.0):
        super().__init__(eps)
        self.lam, self.last = 1.0, None

    def residual(self, lam):
        self.lam = lam
        return super().residual(lam)

    def factorize(self, lam):
        if self.last is not None and 10.0 <= self.last[1] < 12.0:
            d = math.hypot(float(np.linalg.norm(self.x - self.last[0])), math.log(lam / self.last[1]))
            if 1e-12 < d and not 0.13 < d < 0.19:
                raise ConvergenceError(f"outside the window at {lam}")
        super().factorize(lam)

    def stability(self):
        self.last = (self.x.copy(), self.lam)
        return super().stability()


def test_a_jump_crosses_where_short_steps_fail(tmp_path):
    """The halvings of the step (0.2, 0.1, ...) miss the window and fail down to ``ds_min``; ``Settings.jump`` then tries the
    tangent alone at 3/4 of the longest recent step, which converges, and the run goes on to the end on the branch."""
    kw = dict(stop=14.0, method="arclength", ds=0.2, ds_max=0.2, ds_min=0.004)
    with pytest.raises(ContinuationError, match=r"smallest step"):
        continuation(_Window(eps=1e-3), settings(jump=False, **kw), tmp_path / "off")
    branch = continuation(_Window(eps=1e-3), settings(**kw), tmp_path / "on")
    lam, a, steps = branch.column("lam"), branch.column("amplitude"), branch.column("step")
    assert lam[-1] == pytest.approx(14.0, rel=1e-12)
    assert np.max(np.abs((1 - lam / LAM_C) * a + a ** 3 - 1e-3)) < 1e-10  # every point on the imperfect branch
    i = int(np.argmax(lam >= 10.0)) + 1  # the point after the first one past lam = 10: the jump
    assert steps[i] == pytest.approx(0.75 * 0.2, rel=1e-12)


def test_other_errors_are_not_taken_for_non_convergence(tmp_path):
    class Broken(_Wall):
        failure = RuntimeError  # e.g. petsc4py.PETSc.Error: not a reason to shrink the step

    with pytest.raises(RuntimeError, match="no solution at") as exc:
        continuation(Broken(eps=1e-3), settings(stop=30.0), tmp_path)
    assert not isinstance(exc.value, ContinuationError)


@pytest.mark.parametrize("kw, word", [({"ds": 0.5, "ds_max": 0.25}, "ds_min <= ds <= ds_max"), ({"method": "secant"}, "method"),
                                      ({"stop": 1.0}, "different"), ({"shrink": 1.5}, "shrink")])
def test_settings_are_checked_once(kw, word):
    with pytest.raises(ValueError, match=word):
        settings(**kw)


def test_parameter_scales():
    log, lin = Parameter("mu", scale="log"), Parameter("front")
    assert log.from_s(log.to_s(37.0)) == pytest.approx(37.0) and log.dvalue_ds(log.to_s(37.0)) == pytest.approx(37.0)
    assert lin.to_s(-3.0) == -3.0 and lin.dvalue_ds(5.0) == 1.0
    with pytest.raises(ValueError, match="scale"):
        Parameter("x", scale="sqrt")


def test_an_event_without_a_sign_change_is_recorded_unlocated(tmp_path):
    """The inertia changes but the computed eigenvalues (biased here) do not change sign: no extrapolated
    location outside the step, the event is kept at the point past it."""

    class Biased(Pitchfork):
        def stability(self):
            st = super().stability()
            return Stability(st.eigenvalues + 1.0, st.n_unstable, st.mode)

    branch = continuation(Biased(), settings(), tmp_path)
    (event,) = branch.events
    assert event.located is False and event.value == branch.points[event.index]["lam"]
    assert branch.points[event.index - 1]["lam"] < LAM_C < event.value


def test_a_failed_branch_switch_keeps_the_branch(tmp_path):
    class NoMode(Pitchfork):
        def stability(self):
            st = super().stability()
            return Stability(st.eigenvalues, st.n_unstable)

    with pytest.raises(ContinuationError, match="critical mode") as exc:
        continuation(NoMode(), settings(method="arclength", switch_amplitude=0.05), tmp_path)
    assert exc.value.branch is not None and exc.value.branch.bifurcations == pytest.approx([LAM_C], rel=1e-5)
    with pytest.raises(ValueError, match="needs the stability"):
        settings(switch_amplitude=0.05, eigenvalues=False)


def test_a_fresh_run_forgets_an_old_checkpoint_and_damage_is_reported(tmp_path):
    from axonbeading.continuation import checkpoint_path, checkpointed_rows

    continuation(Pitchfork(eps=1e-3), settings(stop=5.0), tmp_path)
    n = len(read_rows(tmp_path / "branch.csv"))
    assert len(checkpointed_rows(tmp_path)) == n

    class Dies(Pitchfork):
        def residual(self, lam):
            raise _Interrupt

    with pytest.raises(_Interrupt):  # a fresh run in the same folder dies in its first Newton solve
        continuation(Dies(eps=1e-3), settings(stop=5.0), tmp_path)
    assert not checkpoint_path(tmp_path).exists()  # nothing stale to resume from
    continuation(Pitchfork(eps=1e-3), settings(stop=5.0), tmp_path)
    (tmp_path / "branch.csv").write_text("lam,amplitude\n1.0,0.0\n")  # fewer rows than the checkpoint covers
    with pytest.raises(ValueError, match="damaged"):
        continuation(Pitchfork(eps=1e-3), settings(stop=5.0), tmp_path, resume=True)
    np.savez(checkpoint_path(tmp_path), x=np.zeros(2), rows="[]", crossings="[]")  # the format before the redesign
    with pytest.raises(ValueError, match="older version"):
        continuation(Pitchfork(eps=1e-3), settings(stop=5.0), tmp_path, resume=True)


def test_a_branch_reads_back_by_itself_and_a_resume_keeps_the_settings(tmp_path):
    """``Branch.load`` of a run folder (``branch.csv``, ``events.json``) is the returned branch, to the bit; ``save`` and
    ``load`` round-trip it.  A resume with a setting that shapes the branch changed is refused, in one line naming it;
    the end and the budget of points may change (a resume may go on further)."""
    from axonbeading.continuation import Branch

    cfg = dict(stop=30.0, ds=0.1, ds_max=0.1, method="arclength", switch_amplitude=0.05)
    branch = continuation(Pitchfork(), settings(**cfg), tmp_path / "run")
    for back in (Branch.load(tmp_path / "run"), Branch.load(branch.save(tmp_path / "copy", ["amplitude"]))):
        assert back.parameter == "lam" and back.events == branch.events and len(back.points) == len(branch.points)
        assert all(a == {k: b[k] for k in a} for a, b in zip(back.points, branch.points))
    with pytest.raises(ValueError, match=r"^--resume with continuation settings different from the run in .*: ds_max "
                                         r"\(0.1 in the folder, 0.2 now\)$"):
        continuation(Pitchfork(), settings(**{**cfg, "ds_max": 0.2}), tmp_path / "run", resume=True)
    longer = continuation(Pitchfork(), settings(**{**cfg, "stop": 40.0, "max_points": 500}), tmp_path / "run", resume=True)
    assert longer.points[:len(branch.points)] == branch.points and longer.points[-1]["lam"] == pytest.approx(40.0)


def test_a_resumed_run_is_the_uninterrupted_one_point_for_point(tmp_path):
    """Interrupted after any point and resumed, an arclength run with the Taylor predictor and the contraction step
    control gives the uninterrupted branch to the last bit: the checkpoint keeps what shapes the next step beside the
    points (the cap below a step given up, the tangent and curvature from the corrector's last factorisation, which a
    fresh factorisation at the point would change at the corrector's tolerance).  The Bratu fold, a loose tolerance, a
    first step too long for the corrector."""
    bratu = _bratu()
    cfg = Settings(start=1.0, stop=4.0, ds=0.3, ds_max=1.0, method="arclength", locate_tol=1e-10,
                   newton=NewtonSettings(atol=1e-6, rtol=0.0, constraint_tol=1e-6))
    ref = continuation(bratu.Bratu(200), cfg, tmp_path / "ref")
    steps = [r["step"] for r in ref.points]
    assert [e.kind for e in ref.events] == ["fold"] and any(b < 0.5 * a for a, b in zip(steps[1:], steps[2:]))  # a step given up

    def stop_after(k):
        def progress(row):
            progress.n += 1
            if progress.n > k:
                raise _Interrupt
        progress.n = 0
        return progress

    for k in (3, 6, 9, 12):  # before, at and past the failed step and the fold
        with pytest.raises(_Interrupt):
            continuation(bratu.Bratu(200), cfg, tmp_path / f"after_{k}", progress=stop_after(k))
        again = continuation(bratu.Bratu(200), cfg, tmp_path / f"after_{k}", resume=True)
        assert again.points == ref.points and [e.value for e in again.events] == [e.value for e in ref.events]


def _gelfand():
    return example("gelfand_cusp")


def test_the_fold_curve_solve_inverts_the_jacobian_of_the_augmented_system(tmp_path):
    """``FoldCurve.solve`` (the elimination that keeps the null direction apart) against the Jacobian of
    ``G = (F, g)`` by central differences of ``FoldCurve.residual`` itself, near a fold of the Gelfand problem; and
    ``g`` vanishes where the smallest eigenvalue of ``J`` does (Newton on ``G`` at fixed eps)."""
    from axonbeading.continuation.fold import FoldCurve

    gel = _gelfand()
    g = gel.Gelfand(60, 0.2)
    states = []
    branch = continuation(g, Settings(start=1.0, stop=4.8, ds=0.05, ds_max=0.05, method="arclength", max_points=90), tmp_path,
                          progress=lambda row: states.append((row["lambda"], g.get_state())))
    lam0, x0 = min(states, key=lambda s: abs(s[0] - branch.events[0].value))
    g.set_state(x0)
    curve = FoldCurve(g, lam0, 0.2)
    X = curve.get_state()
    rng = np.random.default_rng(1)
    for _ in range(3):
        e = rng.standard_normal(X.size)
        t = 1e-6
        curve.set_state(X + t * e)
        rp = curve.residual(0.2)
        curve.set_state(X - t * e)
        rm = curve.residual(0.2)
        curve.set_state(X)
        curve.factorize(0.2)
        back = curve.solve(((rp[0] - rm[0]) / (2 * t), (rp[1] - rm[1]) / (2 * t)))
        assert np.linalg.norm(back - e) < 1e-4 * np.linalg.norm(e)
    for _ in range(8):  # Newton on G at eps = 0.2
        curve.set_state(X)
        R = curve.residual(0.2)
        curve.factorize(0.2)
        X = X - curve.solve(R)
    curve.set_state(X)
    R = curve.residual(0.2)
    assert curve.norm(R) < 1e-11
    g.factorize(X[-1])
    assert abs(g.stability().eigenvalues[0]) < 1e-9 * 2.0 / g.h  # J is singular there (relative to its largest entries)


def test_the_gelfand_cusp_converges_to_the_quadrature_of_the_first_integral(tmp_path):
    """The fold curve of the Gelfand problem continued in eps by the engine (``FoldCurve``): from the first fold at
    eps = 0.2 over the cusp (located as the zero of the fold's quadratic coefficient, where the curve turns in eps) back
    to eps = 0.2 on the second fold.  Second-order finite differences on N = 50 and 100 intervals, extrapolated in
    h^2 (Richardson), against the independent route: the quadrature of the first integral, ``lambda = 4 T(m)^2``."""
    gel = _gelfand()
    found = {}
    for n in (50, 100):
        _, locus = gel.fold_curve(n, 0.2, run=str(tmp_path / f"n{n}"))
        assert [(e.kind, e.located) for e in locus.events] == [("fold", True)] and locus.points[-1]["eps"] == 0.2
        found[n] = np.array([locus.events[0].value, locus.points[0]["lambda"], locus.points[-1]["lambda"]])
    extrapolated = (4 * found[100] - found[50]) / 3
    eps_c, _ = gel.quadrature_cusp()
    (_, lam1), (_, lam2) = gel.quadrature_folds(0.2)
    exact = np.array([eps_c, lam1, lam2])
    assert np.all(np.abs(found[100] / exact - 1) < 1.5e-4)  # O(h^2) at N = 100: 1.1e-5, 6.2e-5, 8.0e-5
    assert np.all(np.abs(extrapolated / exact - 1) < 2e-7)  # the h^2 term removed: 5e-8 or less


class GradientPitchfork(Pitchfork):
    """``E = (1 - lam/lam_c) x1^2 / 2 + x1^4 / 4 + x2^2 / 2 + beta x1^2 x2``: on its bifurcated branch ``x2 = -beta x1^2``
    and ``(1 - lam/lam_c) + (1 - 2 beta^2) x1^2 = 0``: supercritical for ``beta^2 < 1/2``, subcritical beyond."""

    def __init__(self, beta):
        super().__init__()
        self.beta = beta

    def F(self, x, lam):
        b = self.beta
        return np.array([(1 - lam / LAM_C) * x[0] + x[0] ** 3 + 2 * b * x[0] * x[1], x[1] + b * x[0] ** 2])

    def J(self, x, lam):
        b = self.beta
        return np.array([[1 - lam / LAM_C + 3 * x[0] ** 2 + 2 * b * x[1], 2 * b * x[0]], [2 * b * x[0], 1.0]])

    def pairing(self, r, dx):
        return float(np.dot(r, dx))


@pytest.mark.parametrize("beta", [0.0, 0.4, 1.0])
def test_the_normal_form_of_a_pitchfork_is_the_exact_one(beta, tmp_path):
    """At lam_c: a = d/ds (1 - lam/lam_c) = -1 (s = log lam), c = 0, b = 1 - 2 beta^2 (the F''[phi, w] term is the
    -2 beta^2 of the slaved x2), so super- or subcritical with beta; at the bifurcation the engine locates, from its
    mode."""
    from axonbeading.continuation.normalform import normal_form

    problem = GradientPitchfork(beta)
    branch = continuation(problem, settings(stop=8.0, method="natural", locate_tol=1e-13), tmp_path)
    lam_c = branch.bifurcations[0]
    assert lam_c == pytest.approx(LAM_C, rel=1e-10)
    problem.set_state(np.zeros(2))
    problem.factorize(lam_c)
    nf = normal_form(problem, lam_c, problem.stability().mode)
    assert nf.a == pytest.approx(-1.0, rel=1e-6) and abs(nf.c) < 1e-8 and nf.b == pytest.approx(1 - 2 * beta**2, abs=1e-6)
    assert nf.criticality == ("supercritical" if beta**2 < 0.5 else "subcritical")
    if beta**2 < 0.5:  # the branch: x1^2 = (lam/lam_c - 1) / (1 - 2 beta^2) ~ log(lam/lam_c) / b to first order
        assert nf.amplitude(1e-4) ** 2 == pytest.approx(1e-4 / (1 - 2 * beta**2), rel=1e-6)
        assert nf.coefficient("amplitude") == pytest.approx(1 / math.sqrt(1 - 2 * beta**2), rel=1e-6)
