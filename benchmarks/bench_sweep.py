"""A coarse post-buckling sweep on Dask against the same tasks run one after another (issue 12).

Four `postbuckle` tasks (rho = 0.8, 0.9 x lambda_a = 0.5, 0.55; h = 0.2, mu = 1 -> 2000) are run
1. one after another in this process (``run_task``, no Dask: the serial baseline);
2. by ``run_sweep`` on a ``LocalCluster`` of 2 single-threaded workers (what ``axonbeading sweep`` does).
Prints one markdown table: wall time, the sum of the task times, the speed-up, and the overhead per task
(``(wall x workers - sum of the task times) / tasks``: cluster start-up, imports and form compilation
in each worker, scheduling, the table).

Run: .venv/bin/python benchmarks/bench_sweep.py [h] [mu_max]   (about 3 min at the defaults)
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path

from axonbeading.workflows.sweep import SweepSpec, expand, read_table, run_sweep, run_task


def main():
    h = float(sys.argv[1]) if len(sys.argv) > 1 else 0.2
    mu_max = float(sys.argv[2]) if len(sys.argv) > 2 else 2000.0
    spec = SweepSpec("postbuckle", {"rho": [0.8, 0.9], "lambda_a": [0.5, 0.55], "h": [h], "mu_max": [mu_max]})
    tasks = expand(spec)
    rows = []
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        serial = [run_task(spec.to_dict(), params, str(Path(d) / "serial" / tid)) for tid, params in tasks]
        wall = time.perf_counter() - t
        inside = sum(r["seconds"] for r in serial)
        rows.append(("one after another (no Dask)", 1, wall, inside, all(r["status"] == "ok" for r in serial)))
        t = time.perf_counter()
        summary = run_sweep(spec, Path(d) / "dask", workers=2, figures=False)
        wall = time.perf_counter() - t
        table = read_table(Path(d) / "dask")
        inside = sum(float(r["seconds"]) for r in table)
        rows.append(("sweep, LocalCluster of 2 workers", 2, wall, inside, summary["ok"] == len(tasks)))
        same = all(abs(float(r["delta_r_final"]) - s["numbers"]["delta_r_final"]) <= 1e-9 * abs(s["numbers"]["delta_r_final"])
                   for r, s in zip(table, serial))
    base = rows[0][2]
    print(f"\n### {len(tasks)} postbuckle tasks, h = {h:g}, mu = 1 -> {mu_max:g}\n")
    print("| run | workers | wall time | sum of task times | speed-up | overhead per task | all ok |")
    print("|---|---|---|---|---|---|---|")
    for name, workers, wall, inside, ok in rows:
        print(f"| {name} | {workers} | {wall:.1f} s | {inside:.1f} s | {base / wall:.2f} | {(wall * workers - inside) / len(tasks):.2f} s | {ok} |")
    print(f"\nthe sweep's Delta r at the end equals the serial runs' to 1e-9: {same}")
    print(json.dumps({"h": h, "mu_max": mu_max, "rows": rows}))


if __name__ == "__main__":
    main()
