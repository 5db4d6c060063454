"""The fold of the localised capillary bulge against the Maxwell picture (issue 21): tethered axons of growing length.

rho 0.9, lambda_a 0.9, mu 2 (a weakly contracted cortex: the capillary regime), h = 0.3: ``run_capillary`` at
L = 20, 40, 80 Ro, its located fold, the linear onset of the tethered axon, and the Maxwell tension Gamma_M (the binodal
through the straight axon, ``stretch.maxwell_tension``), which the fold approaches like 1/L; Richardson extrapolation
in 1/L from the two longest axons.  Then the fold continued in mu (``--fold-mu``, ``FoldCurve``) at L = 40 beside
Gamma_M(mu).

Run: .venv/bin/python validation/capillary_fold.py   (about 1 min)
Prints markdown tables.
"""

from __future__ import annotations

import tempfile

import dolfinx_solver  # noqa: F401  (before dolfinx)
from axonbeading import Axon
from axonbeading.stretch import maxwell_tension
from axonbeading.workflows.capillary import run_capillary


def main():
    axon = Axon(0.9, 0.9, mu=2.0)
    g_m = maxwell_tension(axon)
    print(f"Maxwell tension Gamma_M = {g_m:.8f}\n")
    print("| L | fold Gamma | linear onset | fold - Gamma_M |")
    print("|---|---|---|---|")
    folds = {}
    for length in (20.0, 40.0, 80.0):
        with tempfile.TemporaryDirectory() as d:
            s = run_capillary(axon, d, length, 8.0, h=0.3, fold_mus=(2.5, 3.0) if length == 40.0 else ())
        folds[length] = s["fold_gamma"]
        print(f"| {length:g} | {s['fold_gamma']:.8f} | {s['linear_onset_gamma']:.8f} | {s['fold_gamma'] - g_m:.4e} |", flush=True)
        if length == 40.0:
            curve = s["fold_curve"]
    extrapolated = 2 * folds[80.0] - folds[40.0]
    print(f"| Richardson in 1/L (40, 80) | {extrapolated:.8f} | | {extrapolated - g_m:+.4e} ({extrapolated / g_m - 1:+.1e}) |\n")
    print("| mu (L = 40) | fold Gamma | linear onset | Gamma_M |")
    print("|---|---|---|---|")
    for mu, fold, lin, maxwell in curve:
        print(f"| {mu:g} | {fold:.8f} | {lin:.8f} | {maxwell:.8f} |")


if __name__ == "__main__":
    main()
