"""Every state at one mu on a 40-Ro tethered axon (issue 22): ``axonbeading states``' deflated continuation, its wall
time and its count of factorisations (each Newton iteration, deflated or not, is one), on the issue's mesh h = 0.1 and
on h = 0.2, beside the linear thresholds' count of the states that bifurcate below mu.  Target: <= 10 min at h = 0.1.
``--workers N``: each mesh again on teams (``defcon.Teams``) on a local Dask cluster of N workers, side by side (its
factorisations are those of the main process only: the workers' are not counted), and whether it found the same
states (bead counts and energies to 1e-8).

Run: .venv/bin/python benchmarks/bench_states.py [--h 0.1 0.2] [--mu 800] [--steps 16] [--workers 2]   (h = 0.1: about 30 min)
"""

from __future__ import annotations

import argparse
import tempfile
import time

import dolfinx_solver  # noqa: F401  (before dolfinx)
import axonbeading.fem.problem as fem_problem
from axonbeading import Axon
from axonbeading.workflows.states import find_states


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h", type=float, nargs="+", default=[0.2, 0.1])
    ap.add_argument("--mu", type=float, default=800.0)
    ap.add_argument("--steps", type=int, default=16)
    ap.add_argument("--length", type=float, default=40.0)
    ap.add_argument("--workers", type=int, default=0)
    a = ap.parse_args()
    count = {"n": 0}
    original = fem_problem.AxonProblem.factorize

    def counted(self, value):
        count["n"] += 1
        return original(self, value)

    fem_problem.AxonProblem.factorize = counted
    print("| L | h | dofs | values of mu | run | wall (s) | factorisations | states | with beads / expected bifurcating | "
          "same states | target |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for h in a.h:
        first = None
        for workers in [None] + ([a.workers] if a.workers else []):
            count["n"] = 0
            t = time.perf_counter()
            with tempfile.TemporaryDirectory() as d:
                s = find_states(Axon(0.9, 0.5, mu=a.mu), a.length, d, h=h, steps=a.steps, workers=workers)
            wall = time.perf_counter() - t
            found = [(x["n_beads"], x["energy"]) for x in s["states"]]
            same = "" if first is None else ("yes" if len(found) == len(first) and all(
                n == m and abs(e / f - 1) < 1e-8 for (n, e), (m, f) in zip(found, first)) else "no")
            first = found if first is None else first
            run = "one process" if workers is None else f"teams on {workers} workers"
            print(f"| {a.length:g} | {h:g} | {s['dofs']} | {a.steps} | {run} | {wall:.0f} | {count['n']} | {len(s['states'])} | "
                  f"{s['beaded_found']} / {s['expected_bifurcating']} | {same} | {'10 min' if h == 0.1 else ''} |", flush=True)


if __name__ == "__main__":
    main()
