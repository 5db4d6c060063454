"""A damaged stretch on a long axon (issue 20): the cost against the length, today's engine beside the engine before issue 20,
and the mesh convergence of the bead positions.

Runs ``axonbeading damage`` (rho = 0.9, lambda_a = 0.5, a tanh front at mid-length of width 10, mu_h = 100, mu_d
deepened to 2000) on axons of 2, 4, 8 and 12 critical wavelengths (L = n 2 pi / k_cr; 12: about 115 Ro) and
``axonbeading postbuckle`` on one periodic cell (mu 1 -> 2000), each in a child process, with two engines:

* ``new``: this tree;
* ``old``: the engine before issue 20 (``--old REF``, default ``OLD_REF``), the package of that commit exported by
  ``git archive`` into a temporary folder and put first on the child's ``PYTHONPATH``.

Prints one markdown table, the two engines side by side: dofs, points, Newton iterations (the ``newton_iterations``
column of branch.csv), iterations per point, wall time, wall time per wavelength, peak RSS (of the child; under MPI the
sum over its processes), the onset; then, per length, the comparison of the two branches: the onset (relative), the
bead positions at the end (largest difference, in Ro), the bead sequence (the counts along the run and where each new
bead appeared, ``workflows.damage.bead_history``, to 1e-3 Ro) and the events (kind, counts, located value).  The
targets (issue 20): 12 wavelengths in <= 12 min, <= 3.5 iterations per point, the same branch (onset to 1e-6, beads to
1e-3 Ro), <= 4 GB; the wall per wavelength growing by at most 1.5x from 2 to 12 wavelengths.

``--mpi``: the largest length again with the new engine under ``mpirun -n 2`` (the speed-up and the same branch).
``--convergence``: the 12-wavelength run with the new engine at 2 h and sqrt(2) h, and for each mesh against the next
finer one the bead count and the largest shift of a bead position relative to the mean spacing (target: <= 1 %).
``--wavelengths 2,4``: other lengths; ``--new-only``: no old runs; ``--keep DIR``: the run folders are kept there.

A run that stops early (the engine before issue 20 does at mu_d = 1768 on the 12-wavelength axon at h = 0.1: no
convergence with the smallest step) keeps its row, with the reason; the branches are then compared at its last point
only if the other run has one there.

Run: .venv/bin/python benchmarks/bench_damage.py [h] [--wavelengths 2,4,8,12] [--mpi] [--convergence] [--old REF] [--keep DIR]
     (the full table: about 1.5 h on 2 cores, most of it the old engine's 12 and 8 wavelengths; at h = 0.2: 20 min)
"""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

from axonbeading import Axon
from axonbeading.linear import critical_point

RHO, LAMBDA_A, MU_H, MU_D, WIDTH = 0.9, 0.5, 100.0, 2000.0, 10.0
WAVELENGTHS = (2, 4, 8, 12)
OLD_REF = "da0f74c"  # main before issue 20: the "silent jump" refinement, growth after easy steps, chord iterations
REPO = Path(__file__).resolve().parents[1]
_RUNNER = ("import resource, sys\n"
           "from axonbeading.cli import main\n"
           "code = main(sys.argv[1:])\n"
           "print('PEAK_RSS_KB', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr)\n"
           "sys.exit(code)\n")


def export_old(ref: str, into: Path) -> Path:
    """The package of commit ``ref`` (``src/``) exported into ``into``; returns the folder to put on PYTHONPATH."""
    archive = into / "old.tar"
    subprocess.run(["git", "-C", str(REPO), "archive", "--format=tar", "-o", str(archive), ref, "src"], check=True)
    with tarfile.open(archive) as t:
        t.extractall(into, filter="data")
    return into / "src"


def _child(args, out: Path, engine_path: Path | None, np_: int = 1) -> dict:
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    if engine_path is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(engine_path), *filter(None, [env.get("PYTHONPATH")])])
    prefix = [str(Path(sys.executable).with_name("mpirun")), "-n", str(np_)] if np_ > 1 else []
    t = time.perf_counter()
    p = subprocess.run([*prefix, sys.executable, "-c", _RUNNER, *args, "--out", str(out), "--json"], capture_output=True,
                       text=True, env=env, cwd=out)
    wall = time.perf_counter() - t
    summary = None
    for line in reversed(p.stdout.strip().splitlines()):  # a continuation that stopped early still printed its summary
        if line.startswith("{"):
            summary = json.loads(line)
            break
    if p.returncode and not (summary and summary.get("error")):
        raise SystemExit(f"{' '.join(args[:1])} failed:\n{p.stderr.strip()[-3000:]}")
    peaks = [int(line.split()[1]) for line in p.stderr.splitlines() if line.startswith("PEAK_RSS_KB")]
    with open(out / "branch.csv") as f:
        rows = list(csv.DictReader(f))
    with np.load(out / "checkpoint_rank0.npz") as d:
        events = json.loads(str(d["events"]))
    return {"summary": summary, "wall": wall, "iterations": sum(int(r["newton_iterations"] or 0) for r in rows),
            "points": len(rows), "peak_mb": sum(peaks) / 1024, "events": events, "out": out}


def damage(n: float, h: float, out: Path, engine_path, np_: int = 1) -> dict:
    length = n * 2 * math.pi / critical_point(Axon(RHO, LAMBDA_A)).k_cr
    return _child(["damage", "--rho", str(RHO), "--lambda-a", str(LAMBDA_A), "--profile", "front", "--mu-healthy", str(MU_H),
                   "--mu-damaged", str(MU_D), "--front", f"{length / 2:.6f}", "--width", str(WIDTH), "--length", f"{length:.6f}",
                   "--h", str(h)], out, engine_path, np_)


def one_cell(h: float, out: Path, engine_path) -> dict:
    return _child(["postbuckle", "--rho", str(RHO), "--lambda-a", str(LAMBDA_A), "--h", str(h)], out, engine_path)


def beads_of(run: dict, end: float):
    """The bead history of a damage run up to ``mu_d = end`` (count changes with the new beads' positions) and the bead
    positions at its point at ``end`` (None if it has none there), both by this tree's bead rule (the runs of another
    engine may have written their summary by another)."""
    from axonbeading.damage import bead_history, find_beads

    with np.load(Path(run["out"]) / "profiles.npz") as d:
        mu, outer = d["mu_damaged"], d["outer"]
    keep = mu <= end * (1 + 1e-9)
    history = bead_history(mu[keep], outer[keep], "mu_damaged")
    at = np.flatnonzero(np.abs(mu / end - 1) <= 1e-9)
    return history, (find_beads(outer[at[-1]][:, 0], outer[at[-1]][:, 1]).positions if at.size else None)


def _end(run: dict) -> float:
    with np.load(Path(run["out"]) / "profiles.npz") as d:
        return float(d["mu_damaged"][-1])


def compare(new: dict, old: dict) -> dict:
    """The differences between two damage runs of the same axon up to the end of the shorter: onset (relative), bead
    positions there (Ro; nan when the longer run has no point there), bead sequence, events."""
    a, b = new["summary"], old["summary"]
    onset = abs(a["onset"] / b["onset"] - 1) if a.get("onset") and b.get("onset") else (0.0 if a.get("onset") == b.get("onset") else math.inf)
    end = min(_end(new), _end(old))
    (ha, pa), (hb, pb) = beads_of(new, end), beads_of(old, end)
    if pa is None or pb is None:
        beads = math.nan
    else:
        beads = float(np.abs(pa - pb).max()) if pa.size == pb.size and pa.size else (0.0 if pa.size == pb.size else math.inf)
    counts = [(e["count_before"], e["count"]) for e in ha] == [(e["count_before"], e["count"]) for e in hb]
    new_beads = counts and all(len(x["new_beads"]) == len(y["new_beads"]) and np.allclose(x["new_beads"], y["new_beads"], atol=1e-3)
                               for x, y in zip(ha, hb))
    events = ([(e["kind"], tuple(e["n_unstable"]), e["located"]) for e in new["events"]]
              == [(e["kind"], tuple(e["n_unstable"]), e["located"]) for e in old["events"]]
              and all(abs(x["value"] / y["value"] - 1) <= 1e-6 for x, y in zip(new["events"], old["events"])))
    return {"onset": onset, "beads": beads, "sequence": counts and new_beads, "events": events, "end": end,
            "history": [(e["count_before"], e["count"]) for e in ha]}


def _row(name, engine, r, n=None):
    s = r["summary"]
    per_wl = f"{r['wall'] / n:.1f} s" if n else ""
    onset = s.get("onset", s.get("onset_mu"))
    end = "" if not s.get("error") else f" (stopped: {s['error'].split(';')[0]})"
    return (f"| {name} | {engine} | {s['dofs']} | {r['points']} | {r['iterations']} | {r['iterations'] / r['points']:.2f} | "
            f"{r['wall'] / 60:.2f} min | {r['wall'] / r['points']:.2f} s | {per_wl} | {r['peak_mb']:.0f} MB | "
            f"{onset if onset is None else f'{onset:.10g}'}{end} |")


def main():
    import argparse

    ap = argparse.ArgumentParser(description="the damaged long axon, the engine of this tree beside the one before issue 20")
    ap.add_argument("h", nargs="?", type=float, default=0.1)
    ap.add_argument("--wavelengths", default=",".join(map(str, WAVELENGTHS)))
    ap.add_argument("--old", default=OLD_REF, help="the commit of the engine to compare with")
    ap.add_argument("--new-only", action="store_true")
    ap.add_argument("--mpi", action="store_true")
    ap.add_argument("--convergence", action="store_true")
    ap.add_argument("--keep", metavar="DIR", help="keep the run folders in DIR (default: a temporary folder)")
    args = ap.parse_args()
    h, lengths, ref, with_old = args.h, [float(v) for v in args.wavelengths.split(",")], args.old, not args.new_only
    print(f"rho = {RHO}, lambda_a = {LAMBDA_A}, front at L/2 of width {WIDTH}, mu_h = {MU_H:g} -> mu_d = {MU_D:g}, "
          f"L = n x 2 pi / k_cr, h = {h}; old engine: {ref if with_old else '-'}\n", flush=True)
    results = {}
    with tempfile.TemporaryDirectory() as d:
        d = Path(args.keep or d)
        d.mkdir(parents=True, exist_ok=True)
        engines = {"new": None}
        if with_old:
            engines["old"] = export_old(ref, d)
        for n in sorted(lengths, reverse=True):  # the longest first: its new run is the one to watch
            for engine, path in engines.items():
                o = d / f"{engine}_{n:g}"
                o.mkdir(exist_ok=True)
                results[(n, engine)] = damage(n, h, o, path)
                print(f"  {n:g} wavelengths, {engine}: {results[(n, engine)]['wall']:.0f} s", file=sys.stderr, flush=True)
        for engine, path in engines.items():
            o = d / f"{engine}_cell"
            o.mkdir(exist_ok=True)
            results[("cell", engine)] = one_cell(h, o, path)
        if args.mpi:
            o = d / "new_mpi"
            o.mkdir(exist_ok=True)
            results[("mpi", "new")] = damage(max(lengths), h, o, None, 2)
        print("| run | engine | dofs | points | Newton iterations | per point | wall time | per point | per wavelength | peak RSS | onset |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for n in lengths:
            for engine in engines:
                print(_row(f"damage, {n:g} wavelengths", engine, results[(n, engine)], n))
        if ("mpi", "new") in results:
            print(_row(f"damage, {max(lengths):g} wavelengths, mpirun -n 2", "new", results[("mpi", "new")], max(lengths)))
        for engine in engines:
            print(_row("one periodic cell (postbuckle)", engine, results[("cell", engine)]))
        big = max(lengths)
        new = results[(big, "new")]
        print(f"\ntargets at {big:g} wavelengths (new engine): wall {new['wall'] / 60:.2f} min (<= 12), "
              f"{new['iterations'] / new['points']:.2f} iterations per point (<= 3.5), peak RSS {new['peak_mb']:.0f} MB (<= 4096)")
        for engine in engines:
            small = min(lengths)
            growth = (results[(big, engine)]["wall"] / big) / (results[(small, engine)]["wall"] / small)
            print(f"{engine}: the wall per wavelength grows {growth:.2f}x from {small:g} to {big:g} wavelengths (target <= 1.5)")
        if with_old:
            print("\n| wavelengths | onset, new / old - 1 | bead positions at the common end, largest difference | bead sequence | events | "
                  "speed-up |")
            print("|---|---|---|---|---|---|")
            for n in lengths:
                c = compare(results[(n, "new")], results[(n, "old")])
                print(f"| {n:g} | {c['onset']:.1e} | {c['beads']:.1e} Ro at mu_d = {c['end']:.6g} | {'same' if c['sequence'] else 'DIFFERENT'} "
                      f"{c['history']} | {'same' if c['events'] else 'DIFFERENT'} | "
                      f"{results[(n, 'old')]['wall'] / results[(n, 'new')]['wall']:.2f}x |")
            a, b = results[("cell", "new")]["summary"], results[("cell", "old")]["summary"]
            print(f"\none cell: onset {a['onset_mu']!r} (new) against {b['onset_mu']!r} (old); Delta r at the end "
                  f"{a['delta_r_final']!r} against {b['delta_r_final']!r}")
        if ("mpi", "new") in results:
            m, s = results[("mpi", "new")], results[(big, "new")]
            c = compare(m, s)
            print(f"\nmpirun -n 2, {big:g} wavelengths: {s['wall'] / m['wall']:.2f}x faster than one process; onset "
                  f"{c['onset']:.1e}, beads {c['beads']:.1e} Ro, sequence {'same' if c['sequence'] else 'DIFFERENT'}, "
                  f"events {'same' if c['events'] else 'DIFFERENT'}")
        if args.convergence:
            meshes = {h: results[(big, "new")]["summary"]}
            for hc in (h * 2.0, h * math.sqrt(2.0)):  # coarser meshes: h against h / sqrt(2) twice
                o = d / f"h{hc:.4f}"
                o.mkdir(exist_ok=True)
                meshes[hc] = damage(big, hc, o, None)["summary"]
            print("\n| h | dofs | onset mu_d | beads | mean spacing | largest bead shift against h / sqrt(2), / mean spacing |")
            print("|---|---|---|---|---|---|")
            hs = sorted(meshes, reverse=True)
            for coarse, fine in zip(hs, hs[1:] + [None]):
                a = meshes[coarse]
                spacing = sum(a["bead_spacings"]) / max(1, len(a["bead_spacings"]))
                shift = "-"
                if fine is not None and meshes[fine]["n_beads"] == a["n_beads"]:
                    shift = f"{max(abs(x - y) for x, y in zip(a['bead_positions'], meshes[fine]['bead_positions'])) / spacing * 100:.3f} %"
                elif fine is not None:
                    shift = f"bead count differs: {a['n_beads']} against {meshes[fine]['n_beads']}"
                print(f"| {coarse:.4f} | {a['dofs']} | {a['onset']:.6f} | {a['n_beads']} | {spacing:.4f} | {shift} |")


if __name__ == "__main__":
    main()
