"""Accuracy of the finite-element post-buckling against the linear analysis and under refinement.

1. Onset: perfect axon (no imperfection), the zero crossing of the smallest eigenvalue of the
   straight branch against mu(k) of the linear analysis at the same k, for several h.
2. Supercritical pitchfork: after branch switching, fit Delta r ~ (mu - mu_c)^beta just past onset.
3. Mesh convergence: Delta r / Ro at mu = mu_max for h and h/2 (imperfect axon, as in the paper).

Run: .venv/bin/python validation/postbuckling.py [--quick] [--out DIR]   (full: about 35 min)
Prints markdown tables; run folders are kept in DIR (default validation_runs/).
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path


from axonbeading import Axon
from axonbeading.fem.forms import Discretisation
from axonbeading.linear import critical_point, marginal_mu
from axonbeading.workflows.onset import fem_onset, pitchfork_fit
from axonbeading.workflows.postbuckle import run_postbuckle


def onset_table(rho, la, hs, out):
    axon = Axon(rho, la)
    mode = critical_point(axon).mode
    lin = marginal_mu(axon, mode)
    print(f"\n### Onset, rho = {rho}, lambda_a = {la}, k = {mode.k:.10f}: linear mu(k) = {lin:.8f}\n")
    print("| h | onset mu (FEM) | relative difference |")
    print("|---|---|---|")
    res = []
    for h in hs:
        mu_c = fem_onset(axon, mode, Discretisation(h=h), out / f"onset_rho{rho}_h{h}", linear=lin, window=(0.97, 1.02),
                         ds=0.005, ds_max=0.01)
        mu_c = float("nan") if mu_c is None else mu_c
        res.append((h, mu_c))
        print(f"| {h} | {mu_c:.6f} | {mu_c / lin - 1:+.2e} |", flush=True)
    if len(res) >= 3:
        (h1, m1), (h2, m2), (h3, m3) = res[-3:]
        if (m2 - m1) * (m3 - m2) > 0:
            order = math.log(abs((m2 - m1) / (m3 - m2))) / math.log(h2 / h3)
            print(f"\nobserved order of convergence of the onset in h: {order:.2f}")
    return res


def pitchfork(rho, la, h, out):
    r = pitchfork_fit(Axon(rho, la), h, out / f"pitchfork_rho{rho}_h{h}")
    print(f"\n### Pitchfork, rho = {rho}, h = {h}: mu_c = {r['mu_c']:.6f}; Delta r ~ (mu - mu_c)^beta over "
          f"{r['points']} points with mu/mu_c - 1 in [{r['range'][0]:.1e}, {r['range'][1]:.1e}]: beta = {r['beta']:.4f}")
    return r["beta"]


def convergence(rho, la, hs, mu_max, out):
    print(f"\n### Mesh convergence of Delta r at mu = {mu_max}, rho = {rho}, lambda_a = {la} (imperfection 2.5e-5)\n")
    print("| h | onset mu | Delta r / Ro at mu_max | cortex at bulge / neck | relative change |")
    print("|---|---|---|---|---|")
    prev = None
    for h in hs:
        s = run_postbuckle(Axon(rho, la), out / f"conv_rho{rho}_h{h}", disc=Discretisation(h=h), mu_max=mu_max, resume=True)
        with open(Path(s["branch_csv"])) as f:
            last = list(csv.DictReader(f))[-1]
        dr = float(last["delta_r"])
        change = "" if prev is None else f"{dr / prev - 1:+.2e}"
        print(f"| {h} | {s['onset_mu']:.4f} | {dr:.6f} | {float(last['cortex_bulge']):.4f} / {float(last['cortex_neck']):.4f} | {change} |",
              flush=True)
        prev = dr


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="coarse meshes only (a few minutes)")
    ap.add_argument("--out", type=Path, default=Path("validation_runs"))
    a = ap.parse_args()
    if a.quick:
        onset_table(0.8, 0.5, [0.2, 0.1, 0.05], a.out)
        pitchfork(0.8, 0.5, 0.1, a.out)
        convergence(0.8, 0.5, [0.1, 0.05], 2000.0, a.out)
        return
    for rho in (0.8, 0.9):
        onset_table(rho, 0.5, [0.1, 0.05, 0.0354, 0.025], a.out)
    pitchfork(0.8, 0.5, 0.0354, a.out)
    convergence(0.8, 0.5, [0.0354, 0.0177], 2000.0, a.out)


if __name__ == "__main__":
    main()
