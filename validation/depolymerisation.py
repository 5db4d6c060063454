"""A network depolymerising in time (issue 23): when the beads appear, against the rate, on two meshes.

The cell of rho = 0.8, lambda_a = 0.5, nu = 0.3 at the undrained k_cr, from mu_0 = 0.8 mu_d (its drained threshold),
its network's modulus falling as exp(-r t) (``damage.Depolymerisation``), marched by ``workflows.poro.run_poro`` until
mu/m(t) reaches 1.5 mu_u, at h = 0.2 and h = 0.2/sqrt(2) (and at h = 0.2 with the steps halved), for r tau = 1e-3 ... 1e3: the onset time (Delta r = 0.01)
against the times at which mu/m(t) crosses the drained and the undrained thresholds, and its mesh error.  Then the two
limits at h = 0.4 (imperfection 1e-3, from mu_d/2; the tests' mesh): slow rates against the drained equilibrium at mu/m(t), fast ones
against the undrained one, each equilibrium from one step of the problem at a fixed modulus.

Run: .venv/bin/python validation/depolymerisation.py [--rates R ...]   (about 7 min; the marches of each
mesh run one after the other in this process)
Prints markdown tables.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

import dolfinx_solver  # noqa: F401  (before dolfinx)
from axonbeading import Axon, Mode
from axonbeading.continuation.timestep import TimeSettings, march
from axonbeading.damage import Depolymerisation
from axonbeading.fem.forms import Discretisation
from axonbeading.fem.geometry import Domain
from axonbeading.fem.poro import PoroProblem
from axonbeading.workflows.poro import poro_thresholds, run_poro

AXON = Axon(0.8, 0.5, poisson=0.3)
HS = (0.2, 0.2 / math.sqrt(2.0))


def onset_table(rates, folder: Path) -> None:
    runs = {(h, r): run_poro(AXON, folder / f"h{h:.4g}_r{r:g}", h=h, depolymerisation=Depolymerisation(r), frames=0) for h in HS
            for r in rates}
    halved = {r: run_poro(AXON, folder / f"dt_r{r:g}", h=HS[0], depolymerisation=Depolymerisation(r), dt_max=0.025 / r, frames=0,
                          watch_change=0.05) for r in rates}  # the time steps halved
    first = runs[(HS[0], rates[0])]
    mu0, drained, undrained = first["mu"], first["drained_threshold"], first["undrained_threshold"]
    print(f"\nmu_0 = {mu0:.6g} = 0.8 mu_d; r t_d = ln(mu_d/mu_0) = {math.log(drained / mu0):.4f}, "
          f"r t_u = ln(mu_u/mu_0) = {math.log(undrained / mu0):.4f}\n")
    print("| r tau | onset time, h = 0.2 | r t_on | mu/m at the onset | / mu_d | h = 0.1414: relative difference "
          "| steps halved: relative difference | steps | wall, h = 0.2 |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rates:
        a, b = runs[(HS[0], r)], runs[(HS[1], r)]
        t1, t2 = a["onset_time"], b["onset_time"]
        mu_on = mu0 * math.exp(r * t1)
        t3 = halved[r]["onset_time"]
        print(f"| {r:g} | {t1:.6g} | {r * t1:.4f} | {mu_on:.5g} | {mu_on / drained:.4f} | {t2 / t1 - 1:+.1e} | {t3 / t1 - 1:+.1e} | "
              f"{a['steps']} | {a['seconds']:.0f} s |")


def limits(h: float = 0.4) -> None:
    k, undrained, drained = poro_thresholds(AXON)
    mu0, disc = 0.5 * drained, Discretisation(h=h, imperfection=1e-3)

    def cell(mu, law=None):
        return PoroProblem.cell(AXON.replace(mu=mu), Domain.cell(Mode(k)), disc, depolymerisation=law)

    print(f"\nthe limits at h = {h:g} (from mu_0 = mu_d/2, imperfection 1e-3): Delta r / its equilibrium at mu/m(t) - 1\n")
    print("| limit | mu/m(t) | equilibrium Delta r | rate r1 | error | rate r2 | error | Richardson | wall |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, rates, targets, dt in (("slow (drained)", (1e-3, 1e-4), (0.8 * drained, 0.9 * drained), 1e6),
                                     ("fast (undrained)", (1e3, 1e4), (0.5 * undrained, 0.8 * undrained), 1e-8)):
        start = time.time()
        values = []
        for r in rates:
            law = Depolymerisation(r)
            times = [law.time_to(mu0, x) for x in targets]
            tr = march(cell(mu0, law), TimeSettings(t_end=times[-1], dt=1e-3 / r, grow=1.5, dt_max=0.05 / r, land_on=tuple(times)))
            values.append([tr["delta_r"][tr.times.index(t)] for t in times])
        exact = [march(cell(x), TimeSettings(t_end=dt, dt=dt))["delta_r"][-1] for x in targets]
        for j, x in enumerate(targets):
            (c, f), e = (v[j] for v in values), exact[j]
            ref = drained if dt > 1 else undrained
            print(f"| {name} | {x / ref:.1f} mu_{'d' if dt > 1 else 'u'} | {e:.6e} | {rates[0]:g} | {c / e - 1:+.2e} | "
                  f"{rates[1]:g} | {f / e - 1:+.2e} | {(f + (f - c) / 9) / e - 1:+.1e} | {time.time() - start:.0f} s |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rates", type=float, nargs="+", default=[1e-3, 1e-2, 1e-1, 1.0, 10.0, 100.0, 1000.0])
    args = parser.parse_args()
    start = time.time()
    with tempfile.TemporaryDirectory() as tmp:
        onset_table(args.rates, Path(tmp))
    limits()
    print(f"\n{time.time() - start:.0f} s in all")


if __name__ == "__main__":
    main()
