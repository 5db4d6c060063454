"""Speed of the linear stability engine against the paper's procedure, side by side.

Baseline (the procedure of the paper, App. A): for every trial mu, integrate the
mu-dependent Riccati equation (A8) from R = 1 to rho with scipy's stiff solver
(Radau, rtol 1e-11), evaluate det(rho Sigma - Z Omega), step mu up from 1 until
the sign changes and refine the root with Brent's method (xtol 1e-10 relative);
the critical point minimises this mu(k) with Brent's method on k.

Fast engine: one Riccati integration per k for mu = 1 (every cortex stress scales
with mu_o, so Z(mu) = mu Zhat), a polynomial det(M0 + mu M1) in mu, all k of a
curve integrated at once, and complex-step d mu/dk for the critical point.

Run: .venv/bin/python benchmarks/bench_linear.py   (prints a markdown table)
"""

from __future__ import annotations

import math
import statistics
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

from axonbeading import Axon, Mode
from axonbeading.basestate import BaseState
from axonbeading.linear import critical_map, critical_point, marginal_curve
from axonbeading.linear.axoplasm import axoplasm_solutions
from axonbeading.linear.stroh import stroh_blocks

RHO, LA = 0.8, 0.5
AXON = Axon(RHO, LA)


def baseline_det(k, mu, rho=RHO, la=LA):
    state = BaseState.of(Axon(rho, la), mu=mu)

    def f(s, y):
        Z = y.reshape(2, 2)
        R = math.exp(s)
        N1, N2, N3 = stroh_blocks(R, k, 0, state.cortex_moduli(R))
        return (N3 - N1.T @ Z - Z @ N1 - Z @ N2 @ Z).ravel()

    Z = solve_ivp(f, (0.0, math.log(rho)), np.zeros(4), method="Radau", rtol=1e-11, atol=1e-11 * mu).y[:, -1].reshape(2, 2)
    Om, S0, S1, _ = axoplasm_solutions(rho, k, 0)
    return np.linalg.det(rho * (S0 + state.axoplasm_pressure() * S1) - Z @ Om)


def baseline_marginal(k, mu_max=1e5):
    a, fa = 1.0, baseline_det(k, 1.0)
    while a < mu_max:
        b = a * 1.25
        fb = baseline_det(k, b)
        if np.sign(fb) != np.sign(fa):
            return brentq(lambda mu: baseline_det(k, mu), a, b, xtol=1e-10 * a, rtol=1e-12)
        a, fa = b, fb
    return float("nan")


def baseline_critical():
    res = minimize_scalar(lambda k: baseline_marginal(k), bracket=(0.5, 0.7, 0.9), tol=1e-8)
    return res.x, res.fun


def median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def main():
    rows = []
    # one critical point
    t_fast, cp = median_time(lambda: critical_point(AXON), 21)
    t_base, (kb, mub) = median_time(baseline_critical, 1)
    rows.append(("critical point (rho=0.8, lambda_a=0.5)", t_fast, t_base, "measured", abs(cp.mu_cr / mub - 1), 0.020))
    # a 200-point marginal curve
    k = np.linspace(0.05, 0.95, 200)
    t_fast, curve = median_time(lambda: marginal_curve(AXON, Mode(k)), 21)
    sub = k[::20]
    t_sub, mu_b = median_time(lambda: [baseline_marginal(x) for x in sub], 1)
    err = float(np.max(np.abs(curve.mu[::20] / np.array(mu_b) - 1)))
    rows.append(("marginal curve, 200 k", t_fast, t_sub * len(k) / len(sub), f"{len(sub)} of 200 k, scaled", err, 0.050))
    # the 26 x 21 map
    t_fast, cm = median_time(lambda: critical_map(np.linspace(0.7, 0.95, 26), np.linspace(0.2, 0.6, 21)), 3)
    rows.append(("map 26 x 21 (rho 0.7-0.95, lambda_a 0.2-0.6)", t_fast, rows[0][2] * 26 * 21, "546 x critical point", float("nan"), 10.0))

    print("| task | axonbeading | baseline | baseline basis | speed-up | rel. diff. in mu | target | met |")
    print("|---|---|---|---|---|---|---|---|")
    for name, tf, tb, basis, e, target in rows:
        diff = "-" if e != e else f"{e:.1e}"
        print(f"| {name} | {_fmt(tf)} | {_fmt(tb)} | {basis} | {tb / tf:,.0f}x | {diff} | <= {_fmt(target)} | {'yes' if tf <= target else 'NO'} |")
    print(f"\nfast critical point: k_cr = {cp.k_cr:.12g}, mu_cr = {cp.mu_cr:.12g}; baseline: k_cr = {kb:.8g}, mu_cr = {mub:.12g}")


def _fmt(t):
    return f"{t * 1e3:.1f} ms" if t < 1 else f"{t:.2f} s"


if __name__ == "__main__":
    main()
