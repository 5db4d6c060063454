"""Onsets in two parameters (issue 21): an onset curve of 20 points and a criticality map of 100 points, each beside the
route it replaces, in one table.

1. ``axonbeading track --rho 0.9 --lambda-a 0.4:0.6:20`` on the default cell (h = 0.1, k_cr at 0.4): the onset
   continued in lambda_a (``continuation.branchpoint``), against 20 located onsets of the one-parameter engine
   (``fem_onset``, one straight-branch continuation per value: what a user did before); the largest difference
   between the two and against the linear threshold.  Target: <= 3 min.
2. ``axonbeading sweep --task criticality`` over lambda_a 0.3:0.6:10 x Gamma 0:120:10 at rho 0.9 (h = 0.2, k_cr at
   each point: 100 FEM onsets with their normal form) on 2 Dask workers.  Target: <= 5 min.

Run: .venv/bin/python benchmarks/bench_track.py [--no-baseline]   (about 8 min; 4 without the baseline)
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def cli(*args):
    exe = Path(sys.executable).with_name("axonbeading")
    t = time.perf_counter()
    p = subprocess.run([str(exe), *args], capture_output=True, text=True)
    if p.returncode:
        raise SystemExit(p.stderr.strip())
    return time.perf_counter() - t, p.stdout


def baseline(values, k, h):
    """The located onsets, one ``fem_onset`` per value (in this process; the FEM loaded once)."""
    import dolfinx_solver  # noqa: F401
    from axonbeading import Axon
    from axonbeading.fem.forms import Discretisation
    from axonbeading.model import Mode
    from axonbeading.workflows.onset import fem_onset

    t = time.perf_counter()
    with tempfile.TemporaryDirectory() as d:
        mus = [fem_onset(Axon(0.9, v), Mode(k), Discretisation(h=h), f"{d}/{i}") for i, v in enumerate(values)]
    return time.perf_counter() - t, np.array(mus)


def main():
    rows = []
    with tempfile.TemporaryDirectory() as d:
        wall, out = cli("track", "--rho", "0.9", "--lambda-a", "0.4:0.6:20", "--out", f"{d}/track", "--json")
        s = json.loads(out.strip().splitlines()[-1])
        mus = np.array([m for _, m in s["onset_curve"]])
        lin = max(abs(x) for x in s["relative_difference"])
        rows.append(("onset curve, lambda_a 0.4 -> 0.6, 20 points, h = 0.1 (track)", wall, 20, f"{lin:.1e}", "3 min"))
        if "--no-baseline" not in sys.argv:
            values = [v for v, _ in s["onset_curve"]]
            wall_b, located = baseline(values, s["k"], s["h"])
            rows.append((f"20 located onsets (fem_onset), same cell; largest difference from the curve "
                         f"{np.max(np.abs(mus / located - 1)):.1e}", wall_b, 20, "", ""))
        wall, out = cli("sweep", "--task", "criticality", "--rho", "0.9", "--lambda-a", "0.3:0.6:10", "--gamma", "0:120:10",
                        "--h", "0.2", "--workers", "2", "--out", f"{d}/map", "--no-progress", "--json")
        summary = json.loads(out.strip().splitlines()[-1])
        with open(Path(d) / "map" / "sweep.csv") as f:
            table = [r for r in csv.DictReader(f) if r["status"] == "ok"]
        sub = sum(r["criticality"] == "subcritical" for r in table)
        rel = max(abs(float(r["relative_difference"])) for r in table)
        rows.append((f"criticality map, lambda_a x Gamma 10 x 10, h = 0.2, k_cr (sweep, 2 workers): {summary['ok']} ok, "
                     f"{sub} subcritical", wall, summary["tasks"], f"{rel:.1e}", "5 min"))
    print("| run | wall (s) | points | largest FEM/linear - 1 | target |")
    print("|---|---|---|---|---|")
    for name, wall, n, lin, target in rows:
        print(f"| {name} | {wall:.1f} | {n} | {lin} | {target} |")


if __name__ == "__main__":
    main()
