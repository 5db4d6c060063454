"""Whole post-buckling continuation mu = 1 -> 2000: the default mesh beside the paper's, wall time, peak memory, accuracy.

Runs ``axonbeading postbuckle`` in a child process for each set-up and prints one markdown table:
the default mesh (h = 0.1) and the paper's (h = 0.0354), pseudo-arclength with chord iterations;
optionally the paper's mesh under ``mpirun -n 2`` (``--mpi``) and natural continuation as the
baseline (``--baseline``).  Accuracy: the largest |Delta r(mu) - Delta r_ref(mu)| over the whole branch
(at every point of the branch) against the finest mesh h = 0.025, continued with steps of 0.02 so that its
branch is dense enough to be interpolated to 1e-4 at the steep rise past the onset (``delta_r_at``; run here,
about 20 min, or ``--reference RUN_DIR`` from an earlier run).
Targets: issue 3, <= 5 min and <= 2 GB on the paper's mesh; issue 12, <= 1 min and within 1e-3 on the default mesh.

Run: .venv/bin/python benchmarks/bench_continuation.py [rho] [--mpi] [--baseline] [--reference DIR]   (3-20 min)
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

import numpy as np

from axonbeading.workflows.postbuckle import delta_r_at


def run(rho: float, method: str, np_: int = 1, h: float = 0.1, keep=None, ds: float = 0.2):
    exe = Path(sys.executable).with_name("axonbeading")
    prefix = [str(Path(sys.executable).with_name("mpirun")), "-n", str(np_)] if np_ > 1 else []
    with tempfile.TemporaryDirectory() as tmp:
        d = keep or tmp
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        t = time.perf_counter()
        p = subprocess.run([*prefix, str(exe), "postbuckle", "--rho", str(rho), "--lambda-a", "0.5", "--method", method, "--h", str(h),
                            "--ds", str(ds), "--out", str(d), "--json"], capture_output=True, text=True)
        wall = time.perf_counter() - t
        if p.returncode:
            raise SystemExit(p.stderr.strip())
        summary = json.loads(p.stdout.strip().splitlines()[-1])
        with open(Path(d) / "branch.csv") as f:
            rows = list(csv.DictReader(f))
        unstable = sum(r["stable"] != "True" for r in rows)
        branch = (np.array([float(r["mu"]) for r in rows]), np.array([float(r["delta_r"]) for r in rows]))
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024  # largest child so far (per process)
    return wall, peak if peak > before / 1024 else float("nan"), summary, unstable, branch


def largest_difference(branch, ref) -> tuple[float, float]:
    """max |Delta r - Delta r_ref(mu)| over the points of ``branch`` (the reference, a dense branch, interpolated at
    their mu by ``delta_r_at``), and the mu where it is largest."""
    mu, dr = branch
    err = np.array([abs(d - delta_r_at(*ref, m)) for m, d in zip(mu, dr)])
    i = int(np.nanargmax(err))
    return float(err[i]), float(mu[i])


def main():
    import argparse

    ap = argparse.ArgumentParser()
    ap.add_argument("rho", type=float, nargs="?", default=0.9)
    ap.add_argument("--mpi", action="store_true")
    ap.add_argument("--baseline", action="store_true")
    ap.add_argument("--reference", type=Path, help="a postbuckle run folder at h = 0.025 (same rho)")
    a = ap.parse_args()
    rho = a.rho
    setups = [("default mesh", "arclength", 1, 0.1), ("paper's mesh", "arclength", 1, 0.0354)]
    setups += [("paper's mesh", "arclength", 2, 0.0354)] if a.mpi else []
    setups += [("paper's mesh", "natural", 1, 0.0354)] if a.baseline else []
    if a.reference:
        with open(a.reference / "branch.csv") as f:
            rows = list(csv.DictReader(f))
        ref = (np.array([float(r["mu"]) for r in rows]), np.array([float(r["delta_r"]) for r in rows]))
    else:
        ref = run(rho, "arclength", 1, 0.025, ds=0.02)[4]
    print(f"rho = {rho}, lambda_a = 0.5, mu = 1 -> 2000; reference Delta r: h = 0.025, steps <= 0.02\n")
    print("| set-up | h | dofs | points | unstable points | wall time | peak RSS (largest process) | onset_mu | Delta r(2000) | "
          "max abs(Delta r - reference) over the branch | targets |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, method, np_, h in setups:
        wall, peak, s, unstable, branch = run(rho, method, np_, h)
        err, at = largest_difference(branch, ref)
        label = f"{name}, {method}" + (f", mpirun -n {np_}" if np_ > 1 else ", serial")
        ok = (wall <= 60 and err <= 1e-3) if h == 0.1 else wall <= 300
        print(f"| {label} | {h:g} | {s['dofs']} | {s['points']} | {unstable} | {wall / 60:.2f} min | {peak:.0f} MB | {s['onset_mu']:.6f} | "
              f"{s['delta_r_final']:.6f} | {err:.1e} (mu = {at:.4g}) | {'met' if ok else 'NOT met'} |", flush=True)


if __name__ == "__main__":
    main()
