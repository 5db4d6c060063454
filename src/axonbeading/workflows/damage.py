"""A damaged stretch of axon on the finite elements: deepen or advance the damage, record the beads (issue 9, first part).

A tethered axon of length ``L`` (sliding ends ``u_Z = 0`` at ``Z = 0, L``: its length is fixed, as an
axon held between the soma and the growth cone; there is no phase mode to remove, so no further
constraint) with an axoplasm modulus ``mu_i(Z)`` (``damage.DamageProfile``), continued by the
generic engine in

* ``deepen``: the damaged level ``mu_d`` from ``mu_h`` up to ``stop`` at a fixed profile;
* ``advance``: the front position ``Z_f`` from its start towards ``Z = 0`` (``stop``) at fixed levels.

The straight axon is exact, so the run carries no imperfection: the onset is the located zero
crossing of the smallest eigenvalue, and the engine switches onto the bifurcated branch along the
critical eigenvector.  Run folder: ``params.json``, ``branch.csv``, checkpoints (``resume``),
``profiles.npz``, ``beads.csv`` (one row per point and bead: the parameter, the bead's ``z``, radius,
``delta_r``, the spacing to the next bead), ``summary.json``.

The linear reference: the frozen-coefficient prediction, where the largest local ``mu(Z)`` first
reaches ``min_n mu(n pi / L)`` (the homogeneous tethered axon's threshold, ``linear``), and, for a
uniform damage, that threshold itself.  The command adds the kymograph and the spacing figure
(``plotting.damage``).  Not built yet: the report, the front-width table, the revolved view and
animation, the benchmark.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from ..damage import DamageProfile, find_beads
from ..model import Axon, ParameterError

__all__ = ["CONTINUATIONS", "frozen_prediction", "bead_rows", "run_damage"]

CONTINUATIONS = ("deepen", "advance")


def frozen_prediction(profile: DamageProfile, threshold: float) -> float | None:
    """The damaged level ``mu_d`` at which the largest local ``mu(Z) = mu_h / mu_i(Z)`` first reaches ``threshold``
    (``mu_i = 1 - (1 - mu_h/mu_d) H``, largest where ``H`` is largest: ``mu_d = mu_h / (1 - (1 - mu_h/threshold)/H_max)``)."""
    z = np.linspace(0.0, profile.length, 4001)
    h_max = float(np.max(profile.damage(z)))
    denom = 1.0 - (1.0 - profile.mu_healthy / threshold) / h_max
    return profile.mu_healthy / denom if denom > 0 else None


def bead_rows(values, outers, name: str) -> list[dict]:
    """``beads.csv`` rows: one per point and bead (``point``, the parameter, ``bead``, ``z``, ``r``, ``delta_r``, ``spacing``)."""
    rows = []
    for i, (v, outer) in enumerate(zip(values, outers)):
        b = find_beads(outer[:, 0], outer[:, 1])
        for j in range(b.count):
            rows.append({"point": i, name: float(v), "bead": j, "z": float(b.positions[j]), "r": float(b.radii[j]),
                         "delta_r": float(b.delta_r[j]), "spacing": float(b.spacings[j]) if j < b.spacings.size else ""})
    return rows


def _validate(axon: Axon, profile: DamageProfile, mode: str, stop: float):
    if mode not in CONTINUATIONS:
        raise ParameterError(f"continue must be one of {', '.join(CONTINUATIONS)}, got {mode!r}")
    if axon.mu is None or not math.isclose(axon.mu, profile.mu_healthy):
        raise ParameterError("the axon's mu is the healthy stiffness ratio mu_h (the cortex in healthy axoplasm units)")
    if not math.isfinite(stop):
        raise ParameterError(f"the end of the continuation must be finite, got {stop!r}")
    if mode == "deepen" and not stop > profile.mu_healthy:
        raise ParameterError(f"deepen needs mu_damaged > mu_healthy, got {stop:g} <= {profile.mu_healthy:g}")
    if mode == "advance":
        if profile.kind != "front" or profile.shape is not None:
            raise ParameterError("advance moves a front: use --profile front")
        if not 0.0 <= stop < profile.position:
            raise ParameterError(f"advance moves the front towards Z = 0: the end must be in [0, {profile.position:g}), got {stop:g}")
    from ..linear import critical_point

    cp = critical_point(axon.replace(mu=None))
    if cp.k_cr and profile.length < 2 * math.pi / cp.k_cr:
        raise ParameterError(f"the axon ({profile.length:g} Ro) is shorter than a critical wavelength ({2 * math.pi / cp.k_cr:.4g} Ro)")


def run_damage(axon: Axon, profile: DamageProfile, out, mode: str = "deepen", stop: float | None = None, h: float = 0.1,
               ds: float = 0.1, resume: bool = False, progress=None, comm=None) -> dict:
    """Deepen (``mu_d`` from ``mu_h`` to ``stop``, default the profile's ``mu_damaged``) or advance (the front from its
    position to ``stop``) the damage of a tethered axon; returns the summary (also ``summary.json``)."""
    from importlib.metadata import version

    from mpi4py import MPI

    from ..continuation import Settings
    from ..continuation.newton import Correctors, NewtonSettings
    from ..fem.forms import Discretisation
    from ..fem.geometry import Domain
    from ..fem.problem import AxonProblem
    from ..io import write_csv, write_json
    from ..linear.critical import tethered_threshold
    from .postbuckle import check_resume, continue_with_profiles

    stop = (profile.mu_damaged if mode == "deepen" else 0.0) if stop is None else float(stop)
    _validate(axon, profile, mode, stop)
    comm = MPI.COMM_WORLD if comm is None else comm
    out = Path(out)
    name = "mu_damaged" if mode == "deepen" else "front"
    start = profile.mu_healthy * (1 + 1e-6) if mode == "deepen" else float(profile.position)
    start_profile = dataclasses.replace(profile, mu_damaged=start) if mode == "deepen" else profile
    problem = AxonProblem(axon, Domain.tethered(profile.length), Discretisation(h=h, imperfection=0.0), comm=comm,
                          parameter=name, axoplasm_modulus=start_profile)
    params = {**axon.parameters(include_mu=True), "profile": profile.kind, "length": profile.length, "h": h, "continue": mode,
              "start": start, "stop": stop, "mu_damaged": profile.mu_damaged, "position": profile.position,
              "width": profile.width, "end": profile.end}
    if resume and (out / "params.json").exists():
        check_resume(out / "params.json", params)
    if comm.rank == 0:
        versions = {n: version(n) for n in ("axonbeading", "dolfinx-solver-real", "numpy", "scipy")}
        write_json(out / "params.json", {"parameters": params, "dofs": problem.dofs, "mpi_processes": comm.size, "versions": versions})
    Correctors(problem, problem.parameter, NewtonSettings()).natural(start)
    settings = Settings(start=start, stop=stop, ds=ds, ds_max=ds, method="arclength", switch_amplitude=0.02, max_points=2000)
    branch, error = continue_with_profiles(problem, settings, out, resume, comm, progress)
    rows = branch.points
    threshold, n = tethered_threshold(axon, profile.length)  # the homogeneous tethered axon's min_n mu(n pi / L)
    linear = None
    if threshold is not None and mode == "deepen":
        linear = threshold if profile.kind == "uniform" else frozen_prediction(profile, threshold)
    summary = {**params, "dofs": problem.dofs, "onset": branch.bifurcations[0] if branch.bifurcations else None,
               "linear_onset": linear, "tethered_threshold": threshold, "tethered_mode_n": n, "points": len(rows),
               "error": error, "branch_csv": str(out / "branch.csv"), "beads_csv": str(out / "beads.csv")}
    if comm.rank == 0 and rows:
        with np.load(out / "profiles.npz") as d:
            values, outers = d[name], d["outer"]
        beads = bead_rows(values, outers, name)
        write_csv(out / "beads.csv", beads, ["point", name, "bead", "z", "r", "delta_r", "spacing"])
        last = find_beads(outers[-1][:, 0], outers[-1][:, 1])
        after = [r for r in beads if summary["onset"] is not None and
                 (r[name] > summary["onset"] if mode == "deepen" else r[name] < summary["onset"])]
        first = max((r for r in after if r["point"] == after[0]["point"]), key=lambda r: r["delta_r"]) if after else None
        summary.update(n_beads=last.count, bead_positions=last.positions.tolist(), bead_spacings=last.spacings.tolist(),
                       onset_position=None if first is None else first["z"])
        write_json(out / "summary.json", summary)
    return summary
