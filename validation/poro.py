"""The poroelastic axoplasm in time (issue 23): the consolidation check under refinement, and the axon's two limits.

1. The drained, axially constrained cylinder (nu = 0.3) under a radial pressure P0 = 1e-4 from t = 0
   (``PoroProblem.cylinder``) against the exact Bessel series (``linear.consolidation``): the pore pressure on the
   axis (in units of P0) and the surface displacement (in units of P0) at t = 0.01, 0.03, 0.1, 0.3, for h = 0.1,
   0.05, 0.025 at a fine fixed step (h-convergence), and for dt = 4e-4 ... 5e-5 on the finest mesh (dt-convergence).
2. The cell of rho = 0.8, lambda_a = 0.5, nu = 0.3, k = 0.6915 (the undrained k_cr): the zero of the linearised
   growth rate against the drained linear threshold (h = 0.2, 0.1); the fast step against the undrained P2/P0 axon,
   for both pressure discretisations; below the drained threshold (mu = 20) the march's approach to the drained state
   against the leading rate and against one step of dt = 1e8; between the thresholds (mu = 100) the growth rate of
   Delta r against the leading rate and the saturated bead; the leading rates from one threshold to the other; the
   onset time and the saturated beads of the poro workflow from mu = 30 to 300.

Run: .venv/bin/python validation/poro.py [--quick]   (about 12 min; --quick: the cylinder's ladders shortened)
Prints markdown tables.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import dolfinx_solver  # noqa: F401  (before dolfinx)
from axonbeading import Axon, Mode
from axonbeading.continuation import NewtonSettings
from axonbeading.continuation.newton import Correctors
from axonbeading.continuation.timestep import TimeSettings, march
from axonbeading.fem.forms import Discretisation
from axonbeading.fem.geometry import Domain
from axonbeading.fem.poro import PoroProblem
from axonbeading.fem.problem import AxonProblem
from axonbeading.linear import marginal_mu
from axonbeading.linear.consolidation import cylinder_displacement, cylinder_pressure
from axonbeading.workflows.poro import fem_threshold

TIMES = (0.01, 0.03, 0.1, 0.3)
P0, NU = 1e-4, 0.3
AXON, K = Axon(0.8, 0.5, poisson=NU), 0.6915
K_CR = 0.69154358  # critical_point(Axon(0.8, 0.5)).k_cr, the poro workflow's default


def cylinder_errors(h, dt):
    problem = PoroProblem.cylinder(NU, h, traction=P0)
    surface = {}
    tr = march(problem, TimeSettings(t_end=TIMES[-1], dt=dt, dt_max=dt, land_on=TIMES),
               callback=lambda t, p, _: surface.__setitem__(round(t, 12), p.radial_displacement().mean()))
    T, Lam = np.array(tr.times), problem.Lambda
    p = [tr["p_axis"][int(np.argmin(abs(T - t)))] / P0 - cylinder_pressure(0.0, t, Lam)[0, 0] for t in TIMES]
    u = [surface[round(t, 12)] / P0 - cylinder_displacement(t, Lam)[0] for t in TIMES]
    return p, u


def cylinder(quick):
    print("\n## The drained cylinder: error of p(0, t)/P0 | of u(1, t)/P0 (u_final = -0.2)\n")
    print("| h | dt | " + " | ".join(f"p, t = {t}" for t in TIMES) + " | " + " | ".join(f"u, t = {t}" for t in TIMES) + " |")
    print("|---|---|" + "---|" * 2 * len(TIMES))
    fine = 1e-4 if quick else 2.5e-5
    ladder = [(h, fine) for h in (0.1, 0.05, 0.025)]
    ladder += [(0.025, dt) for dt in ((4e-4, 2e-4, 1e-4) if quick else (4e-4, 2e-4, 1e-4, 5e-5))]
    for h, dt in ladder:
        p, u = cylinder_errors(h, dt)
        print(f"| {h} | {dt:g} | " + " | ".join(f"{e:+.2e}" for e in p) + " | " + " | ".join(f"{e:+.2e}" for e in u) + " |",
              flush=True)


def cell(mu, h=0.2, k=K, **kw):
    imperfection = kw.pop("imperfection", 2.5e-5)
    return PoroProblem.cell(AXON.replace(mu=mu), Domain.cell(Mode(k)), Discretisation(h=h, imperfection=imperfection), **kw)


def thresholds():
    mu_d = float(marginal_mu(AXON, Mode(K)))
    mu_u = float(marginal_mu(AXON.replace(poisson=None), Mode(K)))
    print(f"\n## The cell's thresholds: drained {mu_d:.6f}, undrained {mu_u:.6f} (linear.marginal_mu)\n")
    print("| h | s(0.99 mu_d) | s(1.01 mu_d) | zero of s | relative to mu_d |")
    print("|---|---|---|---|---|")
    for h in (0.2, 0.1):
        zero, s = fem_threshold(AXON, K, h)
        print(f"| {h} | {s[0]:+.6f} | {s[1]:+.6f} | {zero:.5f} | {zero / mu_d - 1:+.1e} |", flush=True)
    return mu_d


def fast_step(mu=100.0, h=0.2):
    print(f"\n## One step of dt = 1e-8 at mu = {mu} (h = {h}) against the undrained P2/P0 axon\n")
    undrained = AxonProblem(Axon(0.8, 0.5, mu=mu), Domain.cell(Mode(K)), Discretisation(h=h))
    Correctors(undrained, undrained.parameter, NewtonSettings()).natural(mu)
    print(f"undrained P2/P0: Delta r = {undrained.delta_r():.6e}\n")
    print("| pressure | Delta r | / undrained | water | RMS(J - 1) axoplasm | RMS(J - 1) cortex |")
    print("|---|---|---|---|---|---|")
    for kind in ("jump", "continuous"):
        o = march(cell(mu, h, pressure=kind), TimeSettings(t_end=1e-8, dt=1e-8)).observables
        print(f"| {kind} | {o['delta_r'][-1]:.6e} | {o['delta_r'][-1] / undrained.delta_r():.4f} | {o['water'][-1]:.1e} | "
              f"{o['dJ_axoplasm'][-1]:.2e} | {o['dJ_cortex'][-1]:.2e} |", flush=True)


def below(mu=20.0, h=0.2, dt=0.01, t_end=30.0):
    print(f"\n## Below the drained threshold: mu = {mu}, h = {h}, dt = {dt}\n")
    drained = cell(mu, h)
    march(drained, TimeSettings(t_end=1e8, dt=1e8))
    d_inf = drained.observables()["delta_r"]
    s = cell(mu, h, imperfection=0.0).growth_rates(4, 0.3)[0].real
    problem = cell(mu, h)
    tr = march(problem, TimeSettings(t_end=t_end, dt=1e-3, grow=1.2, dt_max=dt))
    t, d = np.array(tr.times), tr["delta_r"]
    window = (t > 5) & (t < 0.85 * t_end)
    rate = np.polyfit(t[window], np.log(np.abs(d[window] - d_inf)), 1)[0]
    print(f"leading rate s = {s:.6f}, backward Euler's -log(1 - s dt)/dt = {-np.log(1 - s * dt) / dt:.6f}; "
          f"fitted rate of |Delta r - Delta r_inf| over t in (5, {0.85 * t_end:g}): {rate:.6f}")
    print(f"Delta r: undrained {d[1]:.6e}, t = {t[-1]:g}: {d[-1]:.6e}, drained (one step of 1e8) {d_inf:.6e}")


def between(mu=100.0, h=0.2, dt=0.005, t_end=10.0):
    print(f"\n## Between the thresholds: mu = {mu}, h = {h}, dt <= {dt}\n")
    s = cell(mu, h, imperfection=0.0).growth_rates(4, 0.3)[:2].real
    problem = cell(mu, h)
    start = time.time()
    tr = march(problem, TimeSettings(t_end=t_end, dt=1e-4, grow=1.2, dt_max=dt))
    t, d = np.array(tr.times), tr["delta_r"]
    rate = np.gradient(np.log(d), t)
    print(f"leading rates s = {s[0]:.5f}, {s[1]:.5f}; backward Euler's at dt: {-np.log(1 - s[0] * dt) / dt:.5f}; "
          f"{len(t)} steps, {tr.rejected} rejected, {time.time() - start:.0f} s\n")
    print("| t | Delta r | d log(Delta r)/dt | RMS(J - 1) axoplasm | RMS(J - 1) cortex |")
    print("|---|---|---|---|---|")
    for target in (0.01, 0.1, 0.3, 0.6, 1.0, 1.2, 1.5, 2.0, 3.0, 5.0, t_end):
        i = int(np.argmin(abs(t - target)))
        print(f"| {t[i]:.3f} | {d[i]:.4e} | {rate[i]:.4f} | {tr['dJ_axoplasm'][i]:.3e} | {tr['dJ_cortex'][i]:.2e} |")


def rates(h=0.2):
    print(f"\n## The leading growth rates from one threshold to the other (h = {h}, k = k_cr)\n")
    print("| mu | s_1 | s_2 | largest imaginary part |")
    print("|---|---|---|---|")
    for mu in (20, 30, 50, 100, 200, 300, 340, 355, 360, 361, 365):
        problem = cell(float(mu), h, K_CR, imperfection=0.0)
        s = problem.growth_rates(4, problem.SHIFTS)
        print(f"| {mu} | {s[0].real:.5g} | {s[1].real:.5g} | {np.abs(s.imag).max():.1e} |", flush=True)


def onsets(h=0.2):
    """``run_poro`` (the command) at k = k_cr from mu = 30 to 300, each to 25 e-foldings of its leading rate."""
    import tempfile

    from axonbeading.workflows.poro import run_poro

    print(f"\n## Onset time (Delta r = 0.01) and the saturated beads (the poro workflow, h = {h}, k = k_cr)\n")
    print("| mu | growth rate | onset time | Delta r final | J in the core | steps |")
    print("|---|---|---|---|---|---|")
    for mu, s in ((30, 0.15), (50, 1.09), (100, 4.08), (200, 15.6), (300, 65.2)):
        with tempfile.TemporaryDirectory() as folder:
            r = run_poro(AXON.replace(mu=float(mu)), folder, h=h, t_end=25 / s, frames=0)
        print(f"| {mu} | {r['growth_rate']:.5g} | {r['onset_time']:.5g} | {r['delta_r_final']:.5g} | "
              f"[{r['J_min']:.3f}, {r['J_max']:.3f}] | {r['steps']} |", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    start = time.time()
    thresholds()
    fast_step()
    fast_step(h=0.1)
    rates()
    onsets()
    between()
    below(t_end=15.0 if args.quick else 30.0)
    cylinder(args.quick)
    print(f"\n{time.time() - start:.0f} s")


if __name__ == "__main__":
    main()
