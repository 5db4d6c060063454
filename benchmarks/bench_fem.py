"""Cost of a Newton iteration on the paper's mesh, against a straightforward DOLFINx set-up.

Both solve the same problem (rho = 0.9, lambda_a = 0.5, k = k_cr, h = 0.0354, about
170k unknowns) from the same converged state at mu = 300 (the cost of an iteration does not depend on it).  Columns: dofs, median time of
one Newton iteration split into Jacobian assembly (+ periodic reduction P^T J P),
residual, and the MUMPS solve.

* axonbeading: quadrature degree 4, P^T J P with the symbolic product reused,
  MUMPS reusing its symbolic analysis between iterations (same operator);
* baseline: the quadrature degree UFL estimates for the energy (default),
  a fresh PtAP and a fresh KSP/factorisation at every iteration.

Run: .venv/bin/python benchmarks/bench_fem.py [h]   (prints a markdown table)
"""

from __future__ import annotations

import statistics
import sys
import time


from axonbeading import Axon
from axonbeading.continuation import NewtonSettings
from axonbeading.continuation.newton import Correctors
from axonbeading.fem.forms import Discretisation
from axonbeading.fem.geometry import Domain
from axonbeading.fem.problem import AxonProblem
from axonbeading.linear import critical_point


def newton_iteration_times(problem, fresh: bool, n: int = 5):
    from petsc4py import PETSc

    rows = []
    for _ in range(n):
        t0 = time.perf_counter()
        if fresh:
            problem.red._PtAP.clear()
        A = problem.jacobian(300.0)
        t1 = time.perf_counter()
        r = problem.residual(300.0)
        t2 = time.perf_counter()
        ksp = problem.solver.ksp
        if fresh:
            ksp = PETSc.KSP().create(problem.comm)
            ksp.setType("preonly")
            ksp.getPC().setType("lu")
            ksp.getPC().setFactorSolverType("mumps")
        ksp.setOperators(A)
        dx = problem.red.vector()
        ksp.solve(r, dx)
        t3 = time.perf_counter()
        if fresh:
            ksp.destroy()
        rows.append((t1 - t0, t2 - t1, t3 - t2, t3 - t0))
    return [statistics.median(c) for c in zip(*rows)]


def peak_rss_mb():
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main():
    h = float(sys.argv[1]) if len(sys.argv) > 1 else 0.0354
    axon = Axon(0.9, 0.5)
    domain = Domain.cell(critical_point(axon).mode)
    out = []
    for name, qd, fresh in (("axonbeading", 4, False), ("baseline (default quadrature, fresh factorisation)", None, True)):
        t = time.perf_counter()
        prob = AxonProblem(axon, domain, Discretisation(h=h, quadrature_degree=qd if qd else -1))
        setup = time.perf_counter() - t
        Correctors(prob, prob.parameter, NewtonSettings()).natural(300.0)
        times = newton_iteration_times(prob, fresh)
        out.append((name, prob.dofs, setup, *times))
    print("| set-up | dofs | build (s) | Jacobian + P^T J P | residual | MUMPS solve | Newton iteration |")
    print("|---|---|---|---|---|---|---|")
    for name, dofs, setup, tj, tr, ts, tt in out:
        print(f"| {name} | {dofs} | {setup:.1f} | {tj:.3f} s | {tr:.3f} s | {ts:.3f} s | {tt:.3f} s |")
    print(f"\nspeed-up per Newton iteration: {out[1][-1] / out[0][-1]:.2f}x; peak RSS {peak_rss_mb():.0f} MB")


if __name__ == "__main__":
    main()
