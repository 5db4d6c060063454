"""The normal form at the onset of one cell (issue 21) under mesh refinement, against the FEM branch on each mesh.

For each axon and each h (each next one h/sqrt(2)): the FEM onset mu_c, the coefficients a, b, c of
``a log(mu/mu_c) A + c A^2 + b A^3 = 0``, the amplitude coefficient C of ``Delta r ~ C sqrt(mu/mu_c - 1)``
(``workflows.onset.criticality``), and C fitted on the bifurcated FEM branch of the same mesh
(``Delta r^2 = C^2 eps + D eps^2`` over eps = mu/mu_c - 1 in [1e-3, 1e-2]).  The change of C from one mesh to the
next is its discretisation error.

Run: .venv/bin/python validation/criticality.py [--hs 0.2 0.1414 0.1] [--out DIR]   (about 5 min)
Prints a markdown table; run folders in DIR (default validation_runs/criticality).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import dolfinx_solver  # noqa: F401  (before dolfinx)
from axonbeading import Axon
from axonbeading.fem.forms import Discretisation
from axonbeading.linear import critical_point
from axonbeading.workflows.onset import criticality, perfect_axon_branch

AXONS = [(0.8, 0.5, 0.0), (0.9, 0.5, 0.0), (0.9, 0.5, 6.0)]


def branch_coefficient(axon, mode, h, nf, out) -> float:
    branch = perfect_axon_branch(axon, mode, Discretisation(h=h), out, (0.998 * nf["mu_c"], 1.011 * nf["mu_c"]), 0.002,
                                 method="arclength", switch_amplitude=2e-3, warm_start=0.9 * nf["linear_mu"])
    pts = np.array([(r["mu"] / nf["mu_c"] - 1, r["delta_r"]) for r in branch.points if r["mu"] > nf["mu_c"] and r["delta_r"] > 1e-6])
    fit = pts[(pts[:, 0] > 1e-3) & (pts[:, 0] < 1e-2)]
    c2, _ = np.linalg.lstsq(np.c_[fit[:, 0], fit[:, 0] ** 2], fit[:, 1] ** 2, rcond=None)[0]
    return float(np.sqrt(c2))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hs", type=float, nargs="+", default=[0.2, 0.1414, 0.1])
    ap.add_argument("--out", type=Path, default=Path("validation_runs/criticality"))
    a = ap.parse_args()
    print("| rho | lambda_a | Gamma | h | mu_c (FEM) | a | b | c / b | C (normal form) | C (FEM branch) | difference | C change from the coarser mesh |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for rho, la, gamma in AXONS:
        axon = Axon(rho, la, gamma=gamma)
        mode = critical_point(axon).mode
        previous = None
        for h in a.hs:
            folder = a.out / f"rho{rho:g}_la{la:g}_g{gamma:g}_h{h:g}"
            nf = criticality(axon, mode, Discretisation(h=h), folder / "nf")
            fit = branch_coefficient(axon, mode, h, nf, folder / "branch")
            C = nf["amplitude_coefficient"]
            change = "" if previous is None else f"{C / previous - 1:+.2e}"
            print(f"| {rho:g} | {la:g} | {gamma:g} | {h:g} | {nf['mu_c']:.8g} | {nf['a']:.6g} | {nf['b']:.6g} | "
                  f"{nf['c'] / nf['b']:+.1e} | {C:.6f} | {fit:.6f} | {fit / C - 1:+.2e} | {change} |", flush=True)
            previous = C


if __name__ == "__main__":
    main()
