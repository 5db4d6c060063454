"""The m = 1, m = 2 and torsion spectra of a strongly beaded cell under mesh refinement, m = 1 and the torsion with the
ties on the axis nodes alone and with their axis layers (issue 24; ``fem.bloch``, ``docs/derivations.md`` "Axis
regularity to second order" and "The torsion's axis layer").

rho 0.9, lambda_a 0.5, k = 0.6, the beaded state at mu = 2000 (continued from mu = 1 on each mesh), theta = 0: the number
of negative directions (exact, the inertia of the bordered ``K - sigma M``) and the lowest eigenvalue (shift-and-invert
from a shift below the spectrum), for both axis treatments, and m = 0 for reference.  With the tie on the axis nodes
alone the lowest eigenvalue grows under refinement (a spurious family on the axis at the neck); with the layer it
shrinks and the negative directions are gone by h = 0.0707 (what is left at coarser meshes lies off the axis, under
the cortex: a resolution limit of the state).  The torsion the same way: on the axis nodes alone its lowest eigenvalue
grows under refinement; with its layer the count falls (44, 10, 3 at h = 0.1, 0.0707, 0.05 at mu = 2000).

Run: .venv/bin/python validation/bloch_axis.py [--h 0.2 0.1414 0.1 0.0707] [--mu 2000]   (about 15 min; 0.2 and 0.1414: 2 min)
Prints a markdown table.
"""

from __future__ import annotations

import argparse
import tempfile

import dolfinx_solver  # noqa: F401  (before dolfinx)
from axonbeading import Axon
from axonbeading.fem.bloch import BlochProblem
from axonbeading.fem.forms import Discretisation
from axonbeading.workflows.bloch import cell_state


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h", type=float, nargs="+", default=[0.2, 0.1414, 0.1, 0.0707])
    ap.add_argument("--mu", type=float, default=2000.0)
    a = ap.parse_args()
    families = (("m = 0", {"m": 0}), ("m = 1, axis nodes", {"m": 1, "axis_layer": False}), ("m = 1, axis layer", {"m": 1}),
                ("m = 2", {"m": 2}), ("torsion, axis nodes", {"m": 0, "torsion": True, "axis_layer": False}),
                ("torsion, axis layer", {"m": 0, "torsion": True}))
    print("| h | dofs | " + " | ".join(f"{name}: negative, lowest" for name, _ in families) + " |")
    print("|---|---|" + "---|" * len(families))
    for h in a.h:
        with tempfile.TemporaryDirectory() as d:
            problem = cell_state(Axon(0.9, 0.5), a.mu, d, k=0.6, disc=Discretisation(h=h))
            cells = []
            for _, kwargs in families:
                s = BlochProblem(problem, **kwargs).spectrum(0.0)
                cells.append(f"{s.negative_directions}, {s.min_eigenvalue:.6g}" + ("" if s.complete else " (incomplete)"))
            print(f"| {h:g} | {problem.dofs} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
