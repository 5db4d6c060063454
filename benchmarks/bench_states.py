"""Every state at one mu on a 40-Ro tethered axon (issue 22): ``axonbeading states``' deflated continuation, its wall
time and its count of factorisations (each Newton iteration, deflated or not, is one), beside the linear thresholds'
count of the states that bifurcate below mu.  Target: <= 10 min at h = 0.1.

The runs, side by side (``--runs``):

* ``every``: the searches from every state at every value (defcon's rule), on the mesh h;
* ``changes``: the searches only where a state's number of unstable directions changes, on the mesh h;
* ``sequenced``: ``changes`` on the search mesh ``--search-h`` (default 0.2), every branch followed on h
  (``defcon.Follower``), with the largest relative difference of a state's energy between the two meshes;
* ``teams``: ``changes`` on a local Dask cluster of ``--workers`` workers (its factorisations are those of the main
  process only: the workers' are not counted); ``sequenced-teams``: ``sequenced`` with its searches on the workers.

"same states" compares each run with the first on the same mesh (bead counts, and energies to 1e-8).

Run: .venv/bin/python benchmarks/bench_states.py [--h 0.2 0.1] [--runs every changes sequenced] [--mu 800] [--steps 16]
     [--workers 2]   (the defaults: h = 0.2 every and changes, h = 0.1 sequenced; about 25 min)
"""

from __future__ import annotations

import argparse
import tempfile
import time

import dolfinx_solver  # noqa: F401  (before dolfinx)
import axonbeading.fem.problem as fem_problem
from axonbeading import Axon
from axonbeading.workflows.states import find_states

RUNS = {"every": dict(search="every"), "changes": dict(search="changes"), "sequenced": dict(search="changes"),
        "teams": dict(search="changes"), "sequenced-teams": dict(search="changes")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h", type=float, nargs="+", default=[0.2, 0.1])
    ap.add_argument("--runs", nargs="+", choices=sorted(RUNS), default=None,
                    help="default: every and changes on h >= 0.2, sequenced below")
    ap.add_argument("--mu", type=float, default=800.0)
    ap.add_argument("--steps", type=int, default=16)
    ap.add_argument("--length", type=float, default=40.0)
    ap.add_argument("--search-h", type=float, default=0.2)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    count = {"n": 0}
    original = fem_problem.AxonProblem.factorize

    def counted(self, value):
        count["n"] += 1
        return original(self, value)

    fem_problem.AxonProblem.factorize = counted
    print("| L | h | dofs | values of mu | run | wall (s) | factorisations | states | with beads / expected bifurcating | "
          "same states | energy: search mesh against h | target |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for h in a.h:
        first = None
        for run in a.runs or (["every", "changes"] if h >= 0.2 else ["sequenced"]):
            count["n"] = 0
            kwargs = dict(RUNS[run])
            if run.startswith("sequenced"):
                kwargs["search_h"] = a.search_h
            if run.endswith("teams"):
                kwargs["workers"] = a.workers
            t = time.perf_counter()
            with tempfile.TemporaryDirectory() as d:
                s = find_states(Axon(0.9, 0.5, mu=a.mu), a.length, d, h=h, steps=a.steps, **kwargs)
            wall = time.perf_counter() - t
            found = [(x["n_beads"], x["energy"]) for x in s["states"]]
            same = "" if first is None else ("yes" if len(found) == len(first) and all(
                n == m and abs(e / f - 1) < 1e-8 for (n, e), (m, f) in zip(found, first)) else "no")
            first = found if first is None else first
            spread = (f"{max(abs(x['energy_search_mesh'] / x['energy'] - 1) for x in s['states']):.1e} "
                      f"(h = {a.search_h:g}); not followed: {len(s['not_followed'])}") if run.startswith("sequenced") else ""
            name = run if not run.endswith("teams") else f"{run} on {a.workers} workers"
            print(f"| {a.length:g} | {h:g} | {s['dofs']} | {a.steps} | {name} | {wall:.0f} | {count['n']} | {len(s['states'])} | "
                  f"{s['beaded_found']} / {s['expected_bifurcating']} | {same} | {spread} | {'10 min' if h == 0.1 else ''} |",
                  flush=True)


if __name__ == "__main__":
    main()
