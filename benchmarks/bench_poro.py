"""The poroelastic cell in time (issue 23): one cell marched through beading over its whole history, its cost against
the mesh, and the discretisation error of what it reports (h against h/sqrt(2) is ``--h 0.1 0.0707``).

Runs ``axonbeading poro`` (rho = 0.8, lambda_a = 0.5, nu = 0.3, mu = 100 between the cell's drained and undrained
thresholds, k = the undrained k_cr, t_end = 10 tau) in a child process per mesh and prints one markdown table: unknowns,
accepted steps, wall time, peak RSS, the leading growth rate, the onset time (Delta r = 0.01, interpolated), Delta r at
the end and the core's J range, and each quantity's relative difference to the next finer mesh.  Then the same for
the cell whose network depolymerises at ``--rate`` (default 0.1 per tau, from 0.8 times its drained threshold until
mu/m(t) reaches 1.5 times the undrained one: ``poro --rate``).  Target: h = 0.1 in <= 5 min on 2 cores, each.  No
animation (``--frames 0``: the figures' cost is not the march's).

Run: .venv/bin/python benchmarks/bench_poro.py [--h 0.2 0.1] [--mu 100] [--rate 0.1]   (about 4 min)
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_RUNNER = ("import resource, sys\n"
           "from axonbeading.cli import main\n"
           "code = main(sys.argv[1:])\n"
           "print('PEAK_RSS_KB', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr)\n"
           "sys.exit(code)\n")


def run(h: float, options: list, out: Path) -> dict:
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    t = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", _RUNNER, "poro", "--rho", "0.8", "--lambda-a", "0.5", "--poisson", "0.3",
                        *options, "--h", str(h), "--frames", "0", "--out", str(out), "--json"], capture_output=True, text=True,
                       env=env)
    wall = time.perf_counter() - t
    if p.returncode:
        raise SystemExit(f"h = {h}: {p.stderr.strip().splitlines()[-1]}")
    rss = next(int(line.split()[1]) for line in p.stderr.splitlines() if line.startswith("PEAK_RSS_KB"))
    s = json.loads(p.stdout)
    dofs = json.loads((out / "params.json").read_text()).get("dofs")
    return {**s, "wall": wall, "rss_mb": rss / 1024, "dofs": dofs}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h", type=float, nargs="+", default=[0.2, 0.1])
    ap.add_argument("--mu", type=float, default=100.0)
    ap.add_argument("--rate", type=float, default=0.1, help="the depolymerising cell's rate (1/tau; 0: no such cell)")
    a = ap.parse_args()
    cases = [(f"mu = {a.mu:g}", ["--mu", str(a.mu)])]
    if a.rate > 0:
        cases.append((f"the network depolymerising at r = {a.rate:g}/tau from 0.8 mu_d", ["--rate", str(a.rate)]))
    with tempfile.TemporaryDirectory() as tmp:
        for i, (title, options) in enumerate(cases):
            rows = [run(h, options, Path(tmp) / f"case{i}_h{h:g}") for h in sorted(a.h, reverse=True)]
            table(title, rows)


def table(title: str, rows: list) -> None:
    keys = ("growth_rate", "onset_time", "delta_r_final")
    print(f"\nrho = 0.8, lambda_a = 0.5, nu = 0.3, {title}, k = {rows[0]['k']:.6f}, t_end = {rows[0]['t_final']:.5g} tau "
          f"(thresholds: drained {rows[0]['drained_threshold']:.6g}, undrained {rows[0]['undrained_threshold']:.6g})\n")
    print("| h | unknowns | steps | wall | peak RSS | growth rate at t = 0 (1/tau) | onset time (tau) | Delta r at the end | "
          "J in the core | vs the next finer mesh (rate, onset, Delta r) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for i, r in enumerate(rows):
        nxt = rows[i + 1] if i + 1 < len(rows) else None
        diff = ", ".join(f"{r[k] / nxt[k] - 1:+.1e}" for k in keys) if nxt else ""
        print(f"| {r['h']:g} | {r['dofs']} | {r['steps']} | {r['wall'] / 60:.2f} min | {r['rss_mb']:.0f} MB | {r['growth_rate']:.6g} "
              f"| {r['onset_time']:.5f} | {r['delta_r_final']:.6f} | [{r['J_min']:.4f}, {r['J_max']:.4f}] | {diff} |")
    fine = min(rows, key=lambda r: r["h"])
    if abs(fine["h"] - 0.1) < 1e-9:
        print(f"\ntarget: h = 0.1 in {fine['wall'] / 60:.2f} min (<= 5)")


if __name__ == "__main__":
    main()
