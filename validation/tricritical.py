"""Where the onset of beading turns abrupt (issue 21): the tricritical tension under mesh refinement, and the FEM states
on both sides of it.

For rho = 0.9 and each lambda_a, at each h (each next one h/sqrt(2)): ``tricritical_tension`` (the tension Gamma_t
where the cubic coefficient b of the cell's normal form at k_cr vanishes, located by Brent's method on b(Gamma), and
the tension Gamma_end past which no cell has a threshold); the change from the coarser mesh is the discretisation
error.  Then on the finest mesh, at Gamma_t - 3 and Gamma_t + (Gamma_end - Gamma_t)/2: the FEM states at fixed
amplitudes A = 0.01, 0.02 along the critical mode (``fixed_amplitude_states``), whose log(mu/mu_c)/A^2 extrapolated to
A = 0 is -b/a of the normal form (the independent route): above mu_c on the continuous side, below it on the abrupt
side.

Run: .venv/bin/python validation/tricritical.py [--hs 0.2 0.1414 0.1] [--lambda-a 0.4 0.45 0.5]   (about 10 min)
Prints markdown tables.
"""

from __future__ import annotations

import argparse

import numpy as np

import dolfinx_solver  # noqa: F401  (before dolfinx)
from axonbeading import Axon
from axonbeading.fem.forms import Discretisation
from axonbeading.workflows.onset import fixed_amplitude_states, tricritical_tension


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hs", type=float, nargs="+", default=[0.2, 0.1414, 0.1])
    ap.add_argument("--lambda-a", dest="lambda_a", type=float, nargs="+", default=[0.4, 0.45, 0.5])
    ap.add_argument("--rho", type=float, default=0.9)
    a = ap.parse_args()
    gammas = np.arange(0.0, 400.0, 20.0)
    print("| lambda_a | h | Gamma_t | change from the coarser mesh | mu_c there | k_cr there | Gamma_end |")
    print("|---|---|---|---|---|---|---|")
    finest = {}
    for la in a.lambda_a:
        previous = None
        for h in a.hs:
            r = tricritical_tension(Axon(a.rho, la), gammas, disc=Discretisation(h=h))
            change = "" if previous is None or r["gamma_t"] is None else f"{r['gamma_t'] / previous - 1:+.2e}"
            if r["gamma_t"] is None:
                print(f"| {la:g} | {h:g} | none (b > 0 up to the end) | | | | {r['gamma_end']} |", flush=True)
            else:
                print(f"| {la:g} | {h:g} | {r['gamma_t']:.7g} | {change} | {r['mu_t']:.7g} | {r['k_t']:.6g} | {r['gamma_end']:.6g} |",
                      flush=True)
            previous = r["gamma_t"]
            finest[la] = (h, r)
    print("\n| lambda_a | h | Gamma | b | mu_c | -b/a (normal form) | log(mu/mu_c)/A^2 at A -> 0 (FEM states) | difference |")
    print("|---|---|---|---|---|---|---|---|")
    for la, (h, r) in finest.items():
        if r["gamma_t"] is None:
            continue
        for gamma in (r["gamma_t"] - 3.0, r["gamma_t"] + 0.5 * (r["gamma_end"] - r["gamma_t"])):
            s = fixed_amplitude_states(Axon(a.rho, la, gamma=gamma), "critical", Discretisation(h=h), [0.01, 0.02])
            print(f"| {la:g} | {h:g} | {gamma:.6g} | {s['b']:.5g} | {s['mu_c']:.8g} | {s['predicted']:.6g} | {s['extrapolated']:.6g} "
                  f"| {s['extrapolated'] / s['predicted'] - 1:+.1e} |", flush=True)


if __name__ == "__main__":
    main()
