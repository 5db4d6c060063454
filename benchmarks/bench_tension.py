"""Cost of the linear engine with surface tension and anisotropy, beside the tension-free fast path, side by side.

Gamma = 0 (isotropic or anisotropic): the pencil det(M0 + mu M1), one Riccati integration per k.
Gamma > 0: the general path (the determinant is not polynomial in mu or Gamma): a scan of D along
the solved parameter on the k grid, safeguarded Newton on every bracket, Newton on D = D_k = 0 for
the critical point; the tension's impedance also needs more Riccati steps (tension_rate).

Run: .venv/bin/python benchmarks/bench_tension.py   (prints a markdown table)
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from axonbeading import Axon
from axonbeading.linear import collocation, critical_map, critical_point
from axonbeading.linear.critical import parameter_map
from axonbeading.model import Mode

RHO_GRID, LA_GRID = np.linspace(0.7, 0.95, 26), np.linspace(0.2, 0.6, 21)


def median_time(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def _fmt(t):
    return f"{t * 1e3:.1f} ms" if t < 1 else f"{t:.2f} s"


def main():
    cases = [("Gamma = 0, isotropic (pencil)", Axon(0.8, 0.5), "mu"),
             ("Gamma = 0, lambda_theta = 0.5, lambda_z = 0.7 (pencil)", Axon(0.8, lambda_theta=0.5, lambda_z=0.7), "mu"),
             ("Gamma = 5, isotropic: mu_cr", Axon(0.8, 0.5, gamma=5.0), "mu"),
             ("Gamma = 5, lambda_theta = 0.5, lambda_z = 0.7: mu_cr", Axon(0.8, lambda_theta=0.5, lambda_z=0.7, gamma=5.0), "mu"),
             ("mu = 300: Gamma_cr (finite k_cr)", Axon(0.9, 0.5, mu=300.0), "gamma"),
             ("mu = 5: Gamma_cr (long-wave, k_cr = 0)", Axon(0.9, 0.5, mu=5.0), "gamma")]
    print("| critical point | time (median of 7) | k_cr | threshold | collocation at k_cr, rel. diff. | target |")
    print("|---|---|---|---|---|---|")
    for name, axon, sf in cases:
        t, cp = median_time(lambda: critical_point(axon, solve_for=sf), 7)
        value = cp.mu_cr if sf == "mu" else cp.gamma_cr
        check = "-"
        if cp.k_cr:
            col = collocation.neutral_values(axon, Mode(cp.k_cr), sf, n_core=24, n_cortex=40, v_max=1e6)
            col = col[col > (1.0 if sf == "mu" else 0.0)]
            check = f"{col[0] / value - 1:+.1e}"
        print(f"| {name} | {_fmt(t)} | {cp.k_cr:.10g} | {value:.10g} | {check} | <= 20 ms: {'yes' if t <= 0.02 else 'NO'} |")
    print()
    print("| map (26 x 21 = 546 points, rho 0.7-0.95 x lambda_a 0.2-0.6) | time | points ok | target |")
    print("|---|---|---|---|")
    for name, gamma in (("Gamma = 0 (pencil, vectorised over rho)", 0.0), ("Gamma = 5 (general path, each rho column at once)", 5.0)):
        t, cm = median_time(lambda: critical_map(RHO_GRID, LA_GRID, gamma=gamma), 1)
        ok = cm.counts().get("ok", 0)
        print(f"| {name} | {_fmt(t)} | {ok} | <= 20 s: {'yes' if t <= 20 else 'NO'} |")
    for name, fixed in (("rho x lambda_theta (0.2-0.6) at lambda_z = 0.7, Gamma = 0", {"lambda_z": 0.7}),
                        ("rho x lambda_theta (0.2-0.6) at lambda_z = 0.7, Gamma = 5", {"lambda_z": 0.7, "gamma": 5.0})):
        t, cm = median_time(lambda: parameter_map(("rho", RHO_GRID), ("lambda_theta", LA_GRID), fixed), 1)
        print(f"| {name} | {_fmt(t)} | {cm.counts().get('ok', 0)} | <= 20 s: {'yes' if t <= 20 else 'NO'} |")
    t, cm = median_time(lambda: parameter_map(("lambda_theta", np.linspace(0.3, 1.0, 15)), ("lambda_z", np.linspace(0.3, 1.0, 15)),
                                              {"rho": 0.9}), 1)
    print(f"| lambda_theta x lambda_z 15 x 15 at rho = 0.9, Gamma = 0 | {_fmt(t)} | {cm.counts().get('ok', 0)} | - |")
    t, cm = median_time(lambda: parameter_map(("mu", [2.0, 20.0, 300.0]), ("lambda_a", np.linspace(0.2, 1.0, 17)), {"rho": 0.9},
                                              solve_for="gamma"), 1)
    print(f"| regime map: Gamma_cr over mu (3) x lambda_a (17) at rho = 0.9 | {_fmt(t)} | {cm.counts().get('ok', 0)} | - |")


if __name__ == "__main__":
    main()
