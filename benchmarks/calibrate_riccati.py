"""Accuracy of the marginal mu(k) against the cost of the Riccati integrator.

For each (LEVELS, STEP_SCALE) of the Gragg-Bulirsch-Stoer integrator, the worst
relative error of mu(k) over a set of (rho, lambda_a, k), against a reference
with 8 levels and steps 0.025 of the default scale, and the number of right-hand-side
evaluations per unit of stiffness.  Run: .venv/bin/python benchmarks/calibrate_riccati.py
"""

import itertools
import warnings

import numpy as np

import axonbeading.impedance as imp
from axonbeading.stability import _marginal

warnings.simplefilter("ignore")
CASES = [(rho, la) for rho in (0.95, 0.8, 0.6, 0.3) for la in (0.2, 0.35, 0.5, 0.7, 0.9)]
K = np.geomspace(0.05, 2.5, 12)


def worst_error(ref):
    worst = 0.0
    for c in CASES:
        mu = _marginal(K, 0, c[0], c[1], 1.0)
        ok = np.isfinite(ref[c]) & (ref[c] < 1e4)
        if np.any(~np.isfinite(mu[ok])):
            return np.inf
        worst = max(worst, float(np.max(np.abs(mu[ok] / ref[c][ok] - 1.0), initial=0.0)))
    return worst


def main():
    imp.LEVELS, imp.STEP_SCALE = 8, 0.025
    imp.MAX_STEPS = 10**6  # the reference needs more steps than the production cap
    ref = {c: _marginal(K, 0, c[0], c[1], 1.0) for c in CASES}
    print(f"{'levels':>6} {'scale':>6} {'evals/stiffness':>16} {'worst rel. error':>17}")
    for levels, scale in itertools.product((3, 4, 5, 6), (0.3, 0.6, 1.0, 1.5, 2.0)):
        imp.LEVELS, imp.STEP_SCALE = levels, scale
        evals = len(imp.gbs_nodes(0.0, 1.0, 1, levels)) / scale  # right-hand sides per macro step
        print(f"{levels:>6} {scale:>6} {evals:>16.0f} {worst_error(ref):>17.2e}", flush=True)


if __name__ == "__main__":
    main()
