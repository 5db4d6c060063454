"""A damaged stretch on a long axon: the 12-wavelength run of issue 9, its cost against the one-cell run, and the
mesh convergence of the bead positions.

Runs ``axonbeading damage`` (rho = 0.9, lambda_a = 0.5, a tanh front at mid-length of width 10, mu_h = 100,
mu_d deepened to 2000, L = 12 critical wavelengths, about 115 Ro) and, for the cost per dof, ``axonbeading
postbuckle`` on one cell (mu 1 -> 2000), each in a child process.  Prints one markdown table: dofs, points, Newton
iterations, wall time, time per point, time per Newton iteration per dof, peak RSS.  With ``--convergence`` the
damage run is repeated at 2 h and sqrt(2) h, and a second table gives, for each mesh against the next finer one (h
against h / sqrt(2)), the bead count and the largest shift of a bead position relative to the mean spacing
(target: <= 1 %).

Targets (issue 9): <= 15 min and <= 4 GB at h = 0.1.

Run: .venv/bin/python benchmarks/bench_damage.py [h] [--convergence] [--mpi]   (15-60 min)
"""

from __future__ import annotations

import csv
import json
import math
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from axonbeading import Axon
from axonbeading.linear import critical_point

RHO, LAMBDA_A, MU_H, MU_D, WIDTH, WAVELENGTHS = 0.9, 0.5, 100.0, 2000.0, 10.0, 12


def _child(args, out: Path, np_: int = 1):
    exe = Path(sys.executable).with_name("axonbeading")
    prefix = [str(Path(sys.executable).with_name("mpirun")), "-n", str(np_)] if np_ > 1 else []
    t = time.perf_counter()
    p = subprocess.run([*prefix, str(exe), *args, "--out", str(out), "--json"], capture_output=True, text=True)
    wall = time.perf_counter() - t
    if p.returncode:
        raise SystemExit(p.stderr.strip())
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024  # the largest child so far (one process)
    with open(out / "branch.csv") as f:
        iterations = sum(int(r["newton_iterations"] or 0) for r in csv.DictReader(f))
    return json.loads(p.stdout.strip().splitlines()[-1]), wall, iterations, peak


def damage(length: float, h: float, out: Path, np_: int = 1):
    return _child(["damage", "--rho", str(RHO), "--lambda-a", str(LAMBDA_A), "--profile", "front", "--mu-healthy", str(MU_H),
                   "--mu-damaged", str(MU_D), "--front", f"{length / 2:.6f}", "--width", str(WIDTH), "--length", f"{length:.6f}",
                   "--h", str(h)], out, np_)


def one_cell(h: float, out: Path):
    return _child(["postbuckle", "--rho", str(RHO), "--lambda-a", str(LAMBDA_A), "--h", str(h)], out)


def main():
    h = float(next((a for a in sys.argv[1:] if not a.startswith("--")), 0.1))
    np_ = 2 if "--mpi" in sys.argv else 1
    k_cr = critical_point(Axon(RHO, LAMBDA_A)).k_cr
    length = WAVELENGTHS * 2 * math.pi / k_cr
    print(f"rho = {RHO}, lambda_a = {LAMBDA_A}, front at L/2 of width {WIDTH}, mu_h = {MU_H:g} -> mu_d = {MU_D:g}, "
          f"L = {WAVELENGTHS} x 2 pi / k_cr = {length:.2f} Ro, h = {h}, {'mpirun -n 2' if np_ > 1 else 'serial'}\n")
    rows, runs = [], {}
    with tempfile.TemporaryDirectory() as d:
        for name, job in ((f"damage, {WAVELENGTHS} wavelengths", lambda o: damage(length, h, o, np_)), ("one cell (postbuckle)", lambda o: one_cell(h, o))):
            o = Path(d) / name.split(",")[0].split()[0]
            o.mkdir()
            s, wall, its, peak = job(o)
            runs[name] = s
            rows.append((name, s["dofs"], s["points"], its, wall, peak))
        print("| run | dofs | points | Newton iterations | wall time | per point | per Newton iteration per dof | peak RSS | <= 15 min, <= 4 GB |")
        print("|---|---|---|---|---|---|---|---|---|")
        for name, dofs, points, its, wall, peak in rows:
            ok = "yes" if wall <= 900 and peak <= 4096 else "NO"
            print(f"| {name} | {dofs} | {points} | {its} | {wall / 60:.2f} min | {wall / points:.2f} s | {wall / its / dofs * 1e6:.2f} us | "
                  f"{peak:.0f} MB | {ok if name.startswith('damage') else ''} |", flush=True)
        s = runs[f"damage, {WAVELENGTHS} wavelengths"]
        print(f"\nonset mu_d = {s['onset']}, frozen-coefficient prediction {s['linear_onset']}; "
              f"{s['n_beads']} beads at mu_d = {MU_D:g}, first at Z = {s['onset_position']}")
        if "--convergence" in sys.argv:
            meshes = {h: s}
            for hc in (h * 2.0, h * math.sqrt(2.0)):  # coarser meshes: h against h / sqrt(2) twice
                o = Path(d) / f"h{hc:.4f}"
                o.mkdir()
                meshes[hc] = damage(length, hc, o, np_)[0]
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
