"""Whole post-buckling continuation mu = 1 -> 2000 on the paper's mesh: wall time and peak memory.

Runs ``axonbeading postbuckle`` in a child process for each set-up and prints one markdown table:
pseudo-arclength with chord iterations (the default), optionally the same under ``mpirun -n 2``
(``--mpi``) and natural continuation as the baseline (``--baseline``).
Targets (issue 3): <= 5 min, <= 2 GB.

Run: .venv/bin/python benchmarks/bench_continuation.py [rho] [--mpi] [--baseline]   (4-25 min)
"""

from __future__ import annotations

import csv
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def run(rho: float, method: str, np_: int = 1):
    exe = Path(sys.executable).with_name("axonbeading")
    prefix = [str(Path(sys.executable).with_name("mpirun")), "-n", str(np_)] if np_ > 1 else []
    with tempfile.TemporaryDirectory() as d:
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        t = time.perf_counter()
        p = subprocess.run([*prefix, str(exe), "postbuckle", "--rho", str(rho), "--lambda-a", "0.5", "--method", method, "--out", d, "--json"],
                           capture_output=True, text=True)
        wall = time.perf_counter() - t
        if p.returncode:
            raise SystemExit(p.stderr.strip())
        summary = json.loads(p.stdout.strip().splitlines()[-1])
        with open(Path(d) / "branch.csv") as f:
            unstable = sum(r["stable"] != "True" for r in csv.DictReader(f))
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024  # largest child so far (per process)
    return wall, peak if peak > before / 1024 else float("nan"), summary, unstable


def main():
    rho = float(next((a for a in sys.argv[1:] if not a.startswith("--")), 0.9))
    setups = [("arclength", 1)] + ([("arclength", 2)] if "--mpi" in sys.argv else []) + \
             ([("natural", 1)] if "--baseline" in sys.argv else [])
    print(f"rho = {rho}, lambda_a = 0.5, h = 0.0354, mu = 1 -> 2000\n")
    print("| set-up | points | unstable points | wall time | peak RSS (largest process) | onset_mu | linear_mu | Delta r(2000) | <= 5 min |")
    print("|---|---|---|---|---|---|---|---|---|")
    for method, np_ in setups:
        wall, peak, s, unstable = run(rho, method, np_)
        name = method + (f", mpirun -n {np_}" if np_ > 1 else ", serial")
        print(f"| {name} | {s['points']} | {unstable} | {wall / 60:.2f} min | {peak:.0f} MB | {s['onset_mu']:.6f} | {s['linear_mu']:.6f} | "
              f"{s['delta_r_final']:.6f} | {'yes' if wall <= 300 else 'NO'} |", flush=True)


if __name__ == "__main__":
    main()
