"""The 3-D check of the azimuthal analysis on the paper's cell (issue 24; ``fem.solid3d``, ``workflows.check3d``).

rho 0.9, lambda_a 0.5, k = 0.6 (the paper's cell): the straight axon below the onset and beaded states above it,
continued on the axisymmetric cell (h_2d), revolved onto a 3-D mesh of size h (P2/P0 tetrahedra, curved), re-equilibrated
in 3-D; the smallest 3-D eigenvalues at theta = 0, each with the azimuthal number its eigenvector carries, against the
nearest of that family among m = 0, the torsion, m = 1, 2, 3 (each m >= 1 eigenvalue twice in 3-D).  Two 3-D meshes
(h and h / sqrt(2) by default 0.4243 and 0.3) give the 3-D discretisation error of each eigenvalue.

Run: .venv/bin/python validation/check3d.py [--mu 100 900 2000] [--h 0.4243 0.3] [--h-2d 0.0707]
(h = 0.3 on this cell: 214k unknowns, 10-30 min a state on 2 cores; h = 0.4243: 2-4 min).  Prints markdown tables.
"""

from __future__ import annotations

import argparse
import tempfile

import dolfinx_solver  # noqa: F401  (before dolfinx)
from axonbeading import Axon
from axonbeading.fem.forms import Discretisation
from axonbeading.workflows.check3d import run_check3d


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mu", type=float, nargs="+", default=[100.0, 900.0, 2000.0])
    ap.add_argument("--h", type=float, nargs="+", default=[0.4243, 0.3])
    ap.add_argument("--h-2d", type=float, default=0.0707)
    ap.add_argument("--n", type=int, default=10)
    ap.add_argument("--k", type=float, default=0.6)
    a = ap.parse_args()
    for mu in a.mu:
        runs = []
        for h in a.h:
            with tempfile.TemporaryDirectory() as d:
                runs.append(run_check3d(Axon(0.9, 0.5), d, mu=mu, k=a.k, h=h, disc=Discretisation(h=a.h_2d), n=a.n))
        first = runs[0]
        three_d = ", ".join(f"{r['negative_directions_3d']} (h = {r['h']:g}, {r['dofs_3d']} unknowns, {r['seconds_3d']:.0f} s)"
                            for r in runs)
        print(f"\n### mu = {mu:g}, k = {a.k:g}: Delta r = {first['delta_r']:.4g}; negative directions: axisymmetric "
              f"{first['negative_directions_by_m']}, 3-D {three_d}")
        print("\n| " + " | ".join(f"3-D h = {r['h']:g}: eigenvalue, m, relative difference" for r in runs) + " | axisymmetric |")
        print("|" + "---|" * (len(runs) + 1))
        for i in range(min(len(r["pairs"]) for r in runs)):
            cells = [f"{r['pairs'][i]['eigenvalue_3d']:.6g}, {r['pairs'][i]['m']}, {_pct(r['pairs'][i]['relative_difference'])}"
                     for r in runs]
            partner = runs[-1]["pairs"][i]["eigenvalue_axisymmetric"]
            print("| " + " | ".join(cells) + f" | {partner if partner is None else f'{partner:.6g}'} |")
        print("\nagreement (largest relative difference): " + ", ".join(f"h = {r['h']:g}: {_pct(r['agreement'])}" for r in runs))


def _pct(x):
    return "none" if x is None else f"{100 * x:.2f} %"


if __name__ == "__main__":
    main()
