"""The generic continuation engine on a pitchfork normal form with an exact solution.

F(x, lam) = [(1 - lam/lam_c) x1 + x1^3 - eps,  x2 - x1^2/10]: for eps = 0 the trivial branch
loses stability at lam_c and the bifurcated branch is x1 = sqrt(lam/lam_c - 1).
"""

import math

import numpy as np
import pytest

from axonbeading.continuation import Settings, run_continuation

LAM_C = 7.0


class Pitchfork:
    comm = None

    def __init__(self, eps=0.0):
        self.eps, self.x, self.lam = eps, np.zeros(2), 1.0

    def F(self, x, lam):
        return np.array([(1 - lam / LAM_C) * x[0] + x[0] ** 3 - self.eps, x[1] - x[0] ** 2 / 10])

    def J(self, x, lam):
        return np.array([[1 - lam / LAM_C + 3 * x[0] ** 2, 0.0], [-x[0] / 5, 1.0]])

    def solve(self, lam, max_it=30):
        self.lam = lam
        for it in range(max_it):
            r = self.F(self.x, lam)
            if np.linalg.norm(r) < 1e-13:
                return it
            self.x = self.x - np.linalg.solve(self.J(self.x, lam), r)
        raise RuntimeError("no convergence")

    def solve_arclength(self, x_n, s_n, tau_x, tau_s, delta, s_pred=None, max_it=30):
        s = s_pred
        w = self.state_weights()
        for it in range(1, max_it + 1):
            lam = math.exp(s)
            r = np.r_[self.F(self.x, lam), np.dot(w * tau_x, self.x - x_n) + tau_s * (s - s_n) - delta]
            if np.linalg.norm(r) < 1e-13:
                self.lam = lam
                return it, s
            A = np.zeros((3, 3))
            A[:2, :2] = self.J(self.x, lam)
            A[:2, 2] = np.array([-lam / LAM_C * self.x[0], 0.0])  # dF/ds
            A[2, :2], A[2, 2] = w * tau_x, tau_s
            d = np.linalg.solve(A, -r)
            self.x, s = self.x + d[:2], s + d[2]
        raise RuntimeError("no convergence")

    def state_weights(self):
        return np.ones(2)

    def get_state(self):
        return self.x.copy()

    def set_state(self, x):
        self.x = np.array(x, dtype=float)

    def observables(self):
        return {"delta_r": abs(self.x[0])}

    def stability(self):
        ev = np.sort(np.linalg.eigvals(self.J(self.x, self.lam)).real)
        return ev, int(np.sum(ev < -1e-12))

    def critical_mode(self):
        return np.array([1.0, 0.0])


@pytest.mark.parametrize("method", ["natural", "arclength"])
def test_crossing_located_at_the_exact_bifurcation(method, tmp_path):
    rows, crossings = run_continuation(Pitchfork(), Settings(lam_start=1.0, lam_max=20.0, ds=0.2, ds_max=0.2, method=method,
                                                             locate_tol=1e-12), tmp_path)
    assert len(crossings) == 1 and crossings[0] == pytest.approx(LAM_C, rel=1e-10)
    assert rows[-1]["mu"] == pytest.approx(20.0) and rows[-1]["stable"] is False  # the trivial branch


def test_branch_switching_follows_the_exact_bifurcated_branch(tmp_path):
    rows, crossings = run_continuation(Pitchfork(), Settings(lam_start=1.0, lam_max=30.0, ds=0.1, ds_max=0.1, method="arclength",
                                                             switch_amplitude=0.05, locate_tol=1e-12), tmp_path)
    after = [r for r in rows if r["mu"] > LAM_C * 1.001]
    assert len(after) > 10 and all(r["stable"] for r in after)
    for r in after:  # the quadratic predictor and the corrector stay on x1 = sqrt(lam/lam_c - 1)
        assert r["delta_r"] == pytest.approx(math.sqrt(r["mu"] / LAM_C - 1), rel=1e-10)
    mu = np.array([r["mu"] for r in after[:5]])
    beta = np.polyfit(np.log(mu / LAM_C - 1), np.log([r["delta_r"] for r in after[:5]]), 1)[0]
    assert beta == pytest.approx(0.5, abs=0.01)


def test_imperfect_branch_has_no_crossing_and_is_stable(tmp_path):
    rows, crossings = run_continuation(Pitchfork(eps=1e-3), Settings(lam_start=1.0, lam_max=30.0, ds=0.2, ds_max=0.2, method="arclength"),
                                       tmp_path)
    assert crossings == [] and all(r["stable"] for r in rows)
    last = rows[-1]  # x1^3 + (1 - lam/lam_c) x1 = eps on the upper (stable) branch
    x1 = last["delta_r"]
    assert (1 - last["mu"] / LAM_C) * x1 + x1**3 == pytest.approx(1e-3, abs=1e-12)


class _Interrupt(Exception):
    pass


def test_resume_after_an_interruption_while_locating_the_crossing(tmp_path):
    cfg = Settings(lam_start=1.0, lam_max=30.0, ds=0.1, ds_max=0.1, method="arclength", switch_amplitude=0.05, locate_tol=1e-12)
    ref_rows, ref_crossings = run_continuation(Pitchfork(), cfg, tmp_path / "ref")

    class Killed(Pitchfork):
        calls = 0

        def solve(self, lam, max_it=30):  # arclength steps use solve_arclength; solve() starts the run and locates
            Killed.calls += 1
            if Killed.calls == 3:
                raise _Interrupt
            return super().solve(lam, max_it)

    with pytest.raises(_Interrupt):
        run_continuation(Killed(), cfg, tmp_path / "killed")
    rows, crossings = run_continuation(Pitchfork(), cfg, tmp_path / "killed", resume=True)
    assert crossings == pytest.approx(ref_crossings, rel=1e-12) and len(crossings) == 1
    assert len(rows) == len(ref_rows)
    assert rows[-1]["delta_r"] == pytest.approx(ref_rows[-1]["delta_r"], rel=1e-10)  # on the bifurcated branch
