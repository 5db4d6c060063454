"""The Bloch spectrum of one beaded state (issue 11 target: 9 theta values at h = 0.1 in <= 30 s), by parts.

The state: rho = 0.9, lambda_a = 0.5, k = 0.6, mu = 700, continued from mu = 1 on the default mesh (not timed
in the table's spectrum rows).  Rows, side by side in one run: m = 0 at 9 theta (the target), the same with the
balloon's 2 eigenvalues per theta, m = 1 at 9 theta, and the inertia alone (the factorisations, no eigen solve).
Prints one markdown table: wall time, time per theta, the doubled matrix size, the smallest eigenvalue over theta.

Run: .venv/bin/python benchmarks/bench_bloch.py [h]   (about 2 min at h = 0.1)
The balloon (10 wave numbers) is timed by its own run: ``axonbeading balloon ... --out DIR`` writes its wall time to
``DIR/balloon.json`` (``seconds``).
"""

from __future__ import annotations

import sys
import tempfile
import time

import numpy as np

import dolfinx_solver  # noqa: F401  (MPI and PETSc before dolfinx)

from axonbeading.fem.bloch import BlochProblem
from axonbeading.fem.forms import Discretisation
from axonbeading.model import Axon
from axonbeading.workflows.bloch import THETAS, cell_state


def main():
    h = float(sys.argv[1]) if len(sys.argv) > 1 else 0.1
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        problem = cell_state(Axon(0.9, 0.5), 700.0, d, k=0.6, disc=Discretisation(h=h))
        t_state = time.perf_counter() - t
    rows = []
    for label, m, n in (("m = 0, 4 eigenvalues per theta (the bloch command)", 0, 4), ("m = 0, 2 eigenvalues (the balloon)", 0, 2),
                        ("m = 1, 4 eigenvalues", 1, 4)):
        bp = BlochProblem(problem, m)
        t = time.perf_counter()
        bp.assemble()
        specs = [bp.spectrum(th, n=n) for th in THETAS]
        wall = time.perf_counter() - t
        rows.append((label, wall, wall / len(THETAS), min(s.min_eigenvalue for s in specs), sum(s.negative_directions for s in specs)))
    print(f"state: h = {h:g}, {problem.dofs} dofs, continued to mu = 700 in {t_state:.1f} s\n")
    print("| run | wall time (9 theta) | per theta | min over theta of lambda_min | negative directions | target |")
    print("|---|---|---|---|---|---|")
    for label, wall, per, lam, neg in rows:
        target = ("met" if wall <= 30 else "MISSED") + " (<= 30 s)" if label.startswith("m = 0, 4") else ""
        print(f"| {label} | {wall:.1f} s | {per:.2f} s | {lam:.6g} | {neg} | {target} |")
    print(f"\n(machine load matters: run it alone; {np.__name__} {np.__version__})")


if __name__ == "__main__":
    main()
