"""Riccati/impedance method against Chebyshev collocation: critical points, digit by digit.

For each (rho, lambda_a) -- none of them used in the paper -- the critical point
of the Riccati method, the collocation's own minimum of mu(k) (Brent's method on
k, no shared code), and the number of agreeing significant digits of mu_cr.
Run: .venv/bin/python validation/compare_methods.py   (about a minute)
"""

import math

from scipy.optimize import minimize_scalar

from axonbeading import Axon, Mode
from axonbeading.linear import collocation, critical_point

CASES = [(0.63, 0.37), (0.77, 0.29), (0.86, 0.55), (0.93, 0.41), (0.45, 0.45), (0.71, 0.23), (0.97, 0.33), (0.3, 0.5), (0.15, 0.25)]


def main():
    print("| rho | lambda_a | k_cr (Riccati) | mu_cr (Riccati) | mu_cr (collocation) | k_cr (collocation) | digits of mu_cr |")
    print("|---|---|---|---|---|---|---|")
    worst = math.inf
    for rho, la in CASES:
        axon = Axon(rho, la)
        cp = critical_point(axon)
        res = minimize_scalar(lambda k: collocation.marginal_mu(axon, Mode(k), n_core=24),
                              bracket=(0.9 * cp.k_cr, cp.k_cr, 1.1 * cp.k_cr), tol=1e-10)
        rel = abs(res.fun / cp.mu_cr - 1)
        digits = -math.log10(max(rel, 1e-16))
        worst = min(worst, digits)
        print(f"| {rho} | {la} | {cp.k_cr:.10f} | {cp.mu_cr:.10f} | {res.fun:.10f} | {res.x:.7f} | {digits:.1f} |")
    print(f"\nworst agreement: {worst:.1f} significant digits")


if __name__ == "__main__":
    main()
