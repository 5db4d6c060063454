"""The normal form at the onset of one cell on the finite elements (issue 21): the pairing of a residual with a state
increment is the energy's derivative; the amplitude coefficient C of Delta r ~ C sqrt(mu/mu_c - 1) from the normal
form against the bifurcated FEM branch near the onset, on the same mesh; the `criticality` command."""

import json

import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")

from axonbeading import Axon  # noqa: E402
from axonbeading.continuation import NewtonSettings  # noqa: E402
from axonbeading.continuation.newton import Correctors  # noqa: E402
from axonbeading.fem.forms import Discretisation  # noqa: E402
from axonbeading.fem.geometry import Domain  # noqa: E402
from axonbeading.fem.problem import AxonProblem  # noqa: E402
from axonbeading.linear import critical_point  # noqa: E402
from axonbeading.workflows.onset import perfect_axon_branch  # noqa: E402


def test_the_pairing_is_the_derivative_of_the_energy():
    """``pairing(F, dx) = d/dt Pi(x + t dx)`` (``Pi`` the Lagrangian, whose derivative the residual is) at a state off
    equilibrium, for increments that satisfy the periodic constraints: the critical eigenvector and a Newton
    correction (central differences of the assembled Lagrangian, 1e-6)."""
    from axonbeading.fem.observables import assemble_energy

    axon = Axon(0.8, 0.5)
    mode = critical_point(axon).mode
    p = AxonProblem(axon, Domain.cell(mode), Discretisation(h=0.4, imperfection=0.0))
    Correctors(p, p.parameter, NewtonSettings()).natural(300.0)
    p.factorize(300.0)
    p.stability()
    x0 = p.get_state()
    x = x0 + 0.05 * p.eigenvector  # off equilibrium: F != 0
    p.set_state(x)
    p.factorize(300.0)
    for dx in (p.eigenvector, p.solve(p.residual(300.0))):
        p.set_state(x)
        paired = p.pairing(p.residual(300.0), dx)
        t = 1e-4
        energies = []
        for sign in (1.0, -1.0):
            p.set_state(x + sign * t * dx)
            p.value.value = 300.0
            energies.append(assemble_energy(p.forms.lagrangian, p.comm))
        assert paired == pytest.approx((energies[0] - energies[1]) / (2 * t), rel=1e-6)


def test_the_amplitude_coefficient_is_that_of_the_fem_branch(capsys, tmp_path):
    """`axonbeading criticality` at rho 0.8, lambda_a 0.5, k_cr, h = 0.3: supercritical (as the paper finds at
    Gamma = 0); its C against the branch switched onto at the onset, same mesh: Delta r^2 = C^2 eps + D eps^2 fitted
    over eps = mu/mu_c - 1 in [1e-3, 1e-2] (measured 0.12 %); the quadratic coefficient vanishes by the cell's symmetry
    but for the mesh's asymmetry (|c| < 1e-3 b).  Bad input: one line."""
    from axonbeading.cli import main

    assert main(["criticality", "--rho", "0.8", "--lambda-a", "0.5", "--h", "0.3", "--json"]) == 0
    nf = json.loads(capsys.readouterr().out)
    assert nf["criticality"] == "supercritical" and nf["coefficient"] == nf["b"] > 0 > nf["a"] and abs(nf["c"]) < 1e-3 * nf["b"]
    assert nf["mu_c"] == pytest.approx(nf["linear_mu"], rel=5e-3)
    axon, mode = Axon(0.8, 0.5), critical_point(Axon(0.8, 0.5)).mode
    branch = perfect_axon_branch(axon, mode, Discretisation(h=0.3), tmp_path / "branch", (0.998 * nf["mu_c"], 1.011 * nf["mu_c"]),
                                 0.002, method="arclength", switch_amplitude=2e-3, warm_start=0.9 * nf["linear_mu"])
    pts = np.array([(r["mu"] / nf["mu_c"] - 1, r["delta_r"]) for r in branch.points if r["mu"] > nf["mu_c"] and r["delta_r"] > 1e-6])
    fit = pts[(pts[:, 0] > 1e-3) & (pts[:, 0] < 1e-2)]
    assert len(fit) >= 8
    c2, _ = np.linalg.lstsq(np.c_[fit[:, 0], fit[:, 0] ** 2], fit[:, 1] ** 2, rcond=None)[0]
    assert np.sqrt(c2) == pytest.approx(nf["amplitude_coefficient"], rel=5e-3)
    # the sweep's criticality task: the same cell's onset by the augmented system's Newton (no continuation), its normal form
    from axonbeading.workflows.sweep import SweepSpec, expand, run_task

    spec = SweepSpec("criticality", {"rho": [0.8], "lambda_a": [0.5], "h": [0.3]})
    ((_, params),) = expand(spec)
    record = run_task(spec.to_dict(), params, str(tmp_path / "task"))
    assert record["status"] == "ok"
    record = record["numbers"]
    assert record["criticality"] == "supercritical"
    assert record["mu_c"] == pytest.approx(nf["mu_c"], rel=1e-9) and record["k"] == pytest.approx(nf["k"], rel=1e-12)
    assert record["coefficient"] == pytest.approx(nf["b"], rel=1e-5)
    assert record["amplitude_coefficient"] == pytest.approx(nf["amplitude_coefficient"], rel=1e-5)
    assert main(["criticality", "--rho", "0.8", "--lambda-a", "0.5", "--h", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "h must be" in err
