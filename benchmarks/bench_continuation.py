"""Whole post-buckling continuation mu = 1 -> 2000 on the paper's mesh: wall time and peak memory.

Runs ``axonbeading postbuckle`` in a child process for each method (pseudo-arclength with chord
iterations, the default; natural continuation as the baseline) and prints one markdown table.
Targets (issue 3): <= 5 min, <= 2 GB.

Run: .venv/bin/python benchmarks/bench_continuation.py [rho] [--baseline]   (5-25 min)
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def run(rho: float, method: str):
    exe = Path(sys.executable).with_name("axonbeading")
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        p = subprocess.run([str(exe), "postbuckle", "--rho", str(rho), "--lambda-a", "0.5", "--method", method, "--out", d, "--json"],
                           capture_output=True, text=True)
        wall = time.perf_counter() - t
        if p.returncode:
            raise SystemExit(p.stderr.strip())
        summary = json.loads(p.stdout)
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    return wall, peak, summary


def main():
    rho = float(next((a for a in sys.argv[1:] if not a.startswith("--")), 0.9))
    methods = ["arclength"] + (["natural"] if "--baseline" in sys.argv else [])
    print("| method | points | wall time | peak RSS (children) | onset_mu | linear_mu | Delta r(2000) | <= 5 min |")
    print("|---|---|---|---|---|---|---|---|")
    for m in methods:
        wall, peak, s = run(rho, m)
        print(f"| {m} | {s['points']} | {wall / 60:.2f} min | {peak:.0f} MB | {s['onset_mu']:.6f} | {s['linear_mu']:.6f} | "
              f"{s['delta_r_final']:.6f} | {'yes' if wall <= 300 else 'NO'} |", flush=True)


if __name__ == "__main__":
    main()
