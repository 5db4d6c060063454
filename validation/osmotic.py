"""The straight axon in an osmotic bath (docs/derivations.md, "An osmotic bath"): the tables of that section.

1. the osmotic step that beads one cell: the collocation (``linear.swollen``) against the zero of the FEM's leading
   growth rate of the swollen straight cell (``workflows.poro.swollen_growth_rate``), on h, h/sqrt(2) and h/2;
2. the osmotic critical points (``linear.swollen.swollen_critical_point``): passive and active axons, drained Poisson
   ratios 0.3 to 0.49, against the largest step the straight axon holds and the long-wave step;
3. the swelling in time after a small step: the FEM (h = 0.2, steps dt and dt/2, Richardson) against the transform;
4. a march through beading after a step (``run_poro``): with and without the cortex's contraction, and a shrinking step.

Run: ``.venv/bin/python validation/osmotic.py`` (about 12 minutes on one core).
"""

import dolfinx_solver  # noqa: F401  (before dolfinx)

import tempfile
import time

import numpy as np

from axonbeading import Axon, Mode
from axonbeading.constitutive import lame_lambda
from axonbeading.continuation.timestep import TimeSettings, march
from axonbeading.fem.forms import Discretisation
from axonbeading.fem.geometry import Domain
from axonbeading.fem.poro import PoroProblem
from axonbeading.linear.consolidation import osmotic_swelling, osmotic_swelling_time
from axonbeading.linear.swollen import swollen_critical_point, swollen_neutral_values
from axonbeading.swelling import osmotic_maximum, swelling_stiffness
from axonbeading.workflows.poro import run_poro, swollen_growth_rate


def fem_zero(axon, k, dpi_c, h, f=0.0005):
    rates = [swollen_growth_rate(axon, k, (1 + e) * dpi_c, h)[0] for e in (-f, f)]
    return dpi_c * (1 - f + 2 * f * rates[0] / (rates[0] - rates[1]))


def thresholds():
    print("1. the step that beads the cell: collocation | FEM (relative to it) on h = 0.2, 0.1414, 0.1")
    cases = [(Axon(rho=0.8, lambda_a=0.5, poisson=0.3, mu=20.0), 0.6915),
             (Axon(rho=0.8, lambda_a=1.0, poisson=0.3, mu=10.0), 1.0),
             (Axon(rho=0.8, lambda_a=0.5, poisson=0.49, mu=150.0), 0.6357)]
    for axon, k in cases:
        (dpi_c,) = swollen_neutral_values(axon, Mode(k), "dpi", (0.0, 0.999 * osmotic_maximum(axon)[1]), 71)[:1]
        row = [f"{(fem_zero(axon, k, dpi_c, h) / dpi_c - 1):+.2e}" for h in (0.2, 0.1414, 0.1)]
        print(f"  lambda_a {axon.lambda_theta:g}, nu {axon.poisson:g}, mu {axon.mu:g}, k {k:g}: dpi_c = {dpi_c:.8f} | "
              + " | ".join(row), flush=True)


def critical_points():
    print("2. osmotic critical points (m = 0)")
    for rho, lam, nu, mu in ((0.8, 1.0, 0.3, 10.0), (0.8, 1.0, 0.3, 100.0), (0.8, 0.5, 0.3, 10.0), (0.8, 0.5, 0.47, 100.0),
                             (0.8, 0.5, 0.49, 150.0), (0.8, 0.5, 0.49, 200.0)):
        cp = swollen_critical_point(Axon(rho=rho, lambda_a=lam, poisson=nu), mu)
        print(f"  rho {rho}, lambda_a {lam}, nu {nu}, mu {mu}: {cp.regime}, k_cr {cp.k_cr:.6g}, dpi_cr {cp.dpi_cr:.8g} "
              f"(a {cp.a_cr:.6f}), long-wave {cp.long_wave}, largest step {cp.dpi_max:.6g} (a {cp.a_max:.4g})", flush=True)


def history():
    print("3. the swelling after a step 1e-5 (h = 0.2): FEM / exact - 1 (dt = 0.005, 0.0025, Richardson)")
    axon, times = Axon(rho=0.8, lambda_a=0.5, poisson=0.3, mu=10.0), (0.02, 0.1, 0.3, 1.0)
    exact = osmotic_swelling(times, 0.8, lame_lambda(0.3), swelling_stiffness(axon), 1.0, 1.0, 1e-5)
    runs = []
    for dt in (0.005, 0.0025):
        problem, u = PoroProblem.cell(axon, Domain.cell(Mode(0.6915)), Discretisation(h=0.2, imperfection=0.0, quadrature_degree=8),
                                      bath=1e-5), []

        def record(t, prob, _):
            if any(abs(t - x) < 1e-9 for x in times):
                u.append(float(np.mean(prob.curve("interface")[:, 1])) - 0.8)

        march(problem, TimeSettings(t_end=times[-1], dt=dt, grow=1.0, dt_max=dt, land_on=times), callback=record)
        runs.append(np.array(u))
    for name, v in (("dt", runs[0]), ("dt/2", runs[1]), ("Richardson", 2 * runs[1] - runs[0])):
        print(f"  {name}: " + ", ".join(f"t = {t:g}: {e:+.1e}" for t, e in zip(times, v / exact - 1)))
    print(f"  swelling time {osmotic_swelling_time(0.8, lame_lambda(0.3), swelling_stiffness(axon)):.6f}")


def marches():
    print("4. marches after a step (cell, h = 0.2, imperfection 2.5e-5)")
    with tempfile.TemporaryDirectory() as tmp:
        for label, axon, k, dpi in (("active, below its drained threshold", Axon(rho=0.8, lambda_a=0.5, poisson=0.3, mu=20.0), 0.6915, 0.5),
                                    ("active, a shrinking step", Axon(rho=0.8, lambda_a=0.5, poisson=0.3, mu=20.0), 0.6915, -0.5),
                                    ("passive (lambda_a = 1)", Axon(rho=0.8, lambda_a=1.0, poisson=0.3, mu=10.0), 1.0, 3.3)):
            start = time.time()
            s = run_poro(axon, f"{tmp}/{len(label)}", k=k, h=0.2, osmotic=dpi, frames=0)
            print(f"  {label}, dpi {dpi:g}: neutral step {s['osmotic_neutral']}, swollen growth rate {s['swollen_growth_rate']:.5g}, "
                  f"onset time {s['onset_time']}, Delta r final {s['delta_r_final']:.4g} at t = {s['t_final']:.4g}, J in "
                  f"[{s['J_min']:.3f}, {s['J_max']:.3f}], water taken up {s['water_final']:.4g}, {time.time() - start:.0f} s", flush=True)


if __name__ == "__main__":
    thresholds()
    critical_points()
    history()
    marches()
