"""Accuracy of the marginal mu(k) against the cost of the Riccati integrator.

For each (levels, step_scale) of the Gragg-Bulirsch-Stoer integrator (``RiccatiSettings``), the
worst relative error of mu(k) over a set of (rho, lambda_a, k), against a reference with 8
levels and steps 0.025 of the default scale, and the number of right-hand-side evaluations per
unit of stiffness.  Run: .venv/bin/python benchmarks/calibrate_riccati.py
"""

import itertools
import warnings

import numpy as np

from axonbeading import Axon, Mode
from axonbeading.linear import RiccatiSettings, marginal_mu
from axonbeading.linear.impedance import gbs_nodes

warnings.simplefilter("ignore")
CASES = [(rho, la) for rho in (0.95, 0.8, 0.6, 0.3) for la in (0.2, 0.35, 0.5, 0.7, 0.9)]
K = np.geomspace(0.05, 2.5, 12)


def curve(case, settings):
    return marginal_mu(Axon(*case), Mode(K), settings=settings)


def worst_error(ref, settings):
    worst = 0.0
    for c in CASES:
        mu = curve(c, settings)
        ok = np.isfinite(ref[c]) & (ref[c] < 1e4)
        if np.any(~np.isfinite(mu[ok])):
            return np.inf
        worst = max(worst, float(np.max(np.abs(mu[ok] / ref[c][ok] - 1.0), initial=0.0)))
    return worst


def main():
    # the reference needs more steps than the production cap
    reference = RiccatiSettings(levels=8, step_scale=0.025, max_steps=10**6)
    ref = {c: curve(c, reference) for c in CASES}
    print(f"{'levels':>6} {'scale':>6} {'evals/stiffness':>16} {'worst rel. error':>17}")
    for levels, scale in itertools.product((3, 4, 5, 6), (0.3, 0.6, 1.0, 1.5, 2.0)):
        settings = RiccatiSettings(levels=levels, step_scale=scale)
        evals = len(gbs_nodes(0.0, 1.0, 1, levels)) / scale  # right-hand sides per macro step
        print(f"{levels:>6} {scale:>6} {evals:>16.0f} {worst_error(ref, settings):>17.2e}", flush=True)


if __name__ == "__main__":
    main()
