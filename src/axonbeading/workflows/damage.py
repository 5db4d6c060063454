"""A damaged stretch of axon on the finite elements: deepen or advance the damage, record the beads.

A tethered axon of length ``L`` (sliding ends ``u_Z = 0`` at ``Z = 0, L``: its length is fixed, as an
axon held between the soma and the growth cone; there is no phase mode to remove, so no further
constraint) with an axoplasm modulus ``mu_i(Z)`` (``damage.DamageProfile``), continued by the
generic engine in

* ``deepen``: the damaged level ``mu_d`` from ``mu_h`` up to ``stop`` at a fixed profile;
* ``advance``: the front position ``Z_f`` from its start towards ``Z = 0`` (``stop``) at fixed levels.

The straight axon is exact, so the run carries no imperfection: the onset is the located zero
crossing of the smallest eigenvalue, and the engine switches onto the bifurcated branch along the
critical eigenvector.  Run folder (``runfolder``): ``params.json``, ``branch.csv``, checkpoints (``resume``),
``profiles.npz``, ``beads.csv`` (one row per point and bead: the parameter, the bead's ``z``, radius,
``delta_r``, the spacing to the next bead, whether it is a half-bead at an end), ``summary.json``.

The linear references (``linear.envelope``): the frozen-coefficient prediction, where the largest local ``mu(Z)``
first reaches ``min_n mu(n pi / L)`` (the homogeneous tethered axon's threshold), and, for a uniform damage, that
threshold itself; the envelope (amplitude-equation) prediction, which adds the cost of confining the critical wave
where ``mu(Z)`` is largest.  ``damage_study`` (the command) adds the kymograph, the spacing figure, the revolved
views and the animation (``plotting.damage``), the run's report (``damage_report``: the onset against the linear
references, the beads at the last point against ``2 pi / k_cr``, the order in which beads appeared,
``bead_history``) and, for several front widths (``width_study``), the width against the mean spacing.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import math
from pathlib import Path

import numpy as np

from ..damage import CONTINUED, DamageProfile, bead_rows, find_beads
from ..linear import critical_point
from ..linear.critical import tethered_threshold
from ..linear.envelope import envelope_prediction, frozen_prediction
from ..model import Axon, ParameterError
from ..runfolder import RunFolder, check_run_options
from .damage_report import mean_spacing, write_report

__all__ = ["DEFAULT_WAVELENGTHS", "default_length", "run_axon", "onset_spacing", "run_damage", "width_study", "run_profiles",
           "view_points", "damage_figures", "damage_study"]

DEFAULT_WAVELENGTHS = 12  # the default axon: this many critical wavelengths of the healthy axon
#: a long axon's stability at every point is its inertia (exact, from the factorisation); its smallest eigenvalues, an
#: eigen solve that costs as much as a Newton iteration, are reported at every this-many-th point (and at every event)
EIGENVALUE_EVERY = 5


def default_length(axon: Axon) -> float:
    """``DEFAULT_WAVELENGTHS x 2 pi / k_cr`` of the homogeneous axon (``ParameterError`` if it has no critical wavelength)."""
    cp = critical_point(axon)
    if not cp.k_cr:
        raise ParameterError("length: this axon has no critical wavelength to default to; give the length")
    return DEFAULT_WAVELENGTHS * 2 * math.pi / cp.k_cr


def run_axon(summary: dict) -> Axon:
    """The homogeneous axon of a run folder's parameters or summary (no ``mu``: the cortex and stretches only)."""
    return Axon.from_parameters({k: summary[k] for k in ("rho", "lambda_a", "lambda_theta", "lambda_z") if k in summary})


def _validate(axon: Axon, profile: DamageProfile, mode: str, stop: float) -> float:
    """Check a damage run's inputs; returns the homogeneous axon's ``k_cr`` (None if it has none)."""
    if mode not in CONTINUED:
        raise ParameterError(f"continue must be one of {', '.join(CONTINUED)}, got {mode!r}")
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
    cp = critical_point(axon.replace(mu=None))
    if cp.k_cr and profile.length < 2 * math.pi / cp.k_cr:
        raise ParameterError(f"the axon ({profile.length:g} Ro) is shorter than a critical wavelength ({2 * math.pi / cp.k_cr:.4g} Ro)")
    return cp.k_cr


def _shape_record(profile: DamageProfile, folder: RunFolder) -> dict:
    """A callable shape's samples go into the run folder (``damage_shape.npz``: figures, report) and its fingerprint
    into the parameters (the resume check)."""
    if profile.shape is None:
        return {}
    z = np.linspace(0.0, profile.length, 2001)
    samples = np.asarray(profile.damage(z), dtype=float)
    if folder.rank == 0:
        from ..io import save_npz

        save_npz(folder.path / "damage_shape.npz", z=z, H=samples)
    return {"shape_fingerprint": hashlib.sha256(np.round(samples, 12).tobytes()).hexdigest()[:16]}


def _predictions(axon: Axon, profile: DamageProfile, name: str) -> dict:
    """The linear references of a run starting from ``profile`` (module docstring; also beyond the run's end)."""
    threshold, n = tethered_threshold(axon, profile.length)  # the homogeneous tethered axon's min_n mu(n pi / L)
    linear = envelope = None
    if threshold is not None:
        uniform = profile.kind == "uniform" and profile.shape is None
        linear = threshold if uniform else frozen_prediction(profile, threshold, name)
        envelope = None if uniform else envelope_prediction(axon, profile, name)
    return {"linear_onset": linear, "envelope_onset": envelope, "tethered_threshold": threshold, "tethered_mode_n": n}


def run_damage(axon: Axon, profile: DamageProfile, out, mode: str = "deepen", stop: float | None = None, h: float = 0.1,
               ds: float = 0.1, resume: bool = False, progress=None, comm=None, neck_first: bool = False,
               eigenvalue_every: int = EIGENVALUE_EVERY) -> dict:
    """Deepen (``mu_d`` from ``mu_h`` to ``stop``, default the profile's ``mu_damaged``) or advance (the front from its
    position to ``stop``) the damage of a tethered axon; returns the summary (also ``summary.json``).

    At the onset the run switches onto the half of the bifurcated branch with a bead where the critical mode is
    largest (``AxonProblem.stability``); ``neck_first``: the other half, a neck there.  Both halves can be stable
    states with different bead positions (shifted by about half a spacing): a choice, not a detail.
    ``eigenvalue_every``: the smallest eigenvalues at every this-many-th point (``Settings.eigenvalue_every``).

    Returns
    -------
    dict
        The parameters, ``onset`` (the located bifurcation), the linear references (``linear_onset``,
        ``envelope_onset``, ``tethered_threshold``), ``n_beads``, ``bead_positions``, ``bead_spacings`` and
        ``end_beads`` (the half-beads at an end) at the last point, ``onset_position`` (the first bead), ``k_cr``
        of the homogeneous axon, ``points``, ``dofs``, ``error``.
    """
    from mpi4py import MPI

    from ..continuation import Settings
    from ..continuation.newton import Correctors, NewtonSettings
    from ..fem.forms import Discretisation
    from ..fem.geometry import Domain
    from ..fem.problem import AxonProblem

    stop = (profile.mu_damaged if mode == "deepen" else 0.0) if stop is None else float(stop)
    check_run_options(ds)
    k_cr = _validate(axon, profile, mode, stop)
    comm = MPI.COMM_WORLD if comm is None else comm
    out, folder = Path(out), RunFolder(out, comm)
    name = CONTINUED[mode]
    start = profile.mu_healthy * (1 + 1e-6) if mode == "deepen" else float(profile.position)
    start_profile = dataclasses.replace(profile, mu_damaged=start) if mode == "deepen" else profile
    disc = Discretisation(h=h, imperfection=0.0, cortex_cells=folder.mesh_rule(resume, Discretisation(h=h).cortex_cells))
    params = {**axon.parameters(include_mu=True), "profile": "custom" if profile.shape else profile.kind,
              "length": profile.length, "h": h, "cortex_cells": disc.cortex_cells, "continue": mode,
              "first": "neck" if neck_first else "bead",
              "start": start, "stop": stop, "mu_damaged": profile.mu_damaged, "position": profile.position,
              "width": profile.width, "end": profile.end, **_shape_record(profile, folder)}
    if resume:
        folder.check_resume(params, {"first": "bead", "cortex_cells": 2})
    problem = AxonProblem(axon, Domain.tethered(profile.length), disc, comm=comm, parameter=name, axoplasm_modulus=start_profile,
                          mode_sign=-1 if neck_first else 1)
    folder.write_parameters(params, problem.dofs)
    Correctors(problem, problem.parameter, NewtonSettings()).natural(start)
    settings = Settings(start=start, stop=stop, ds=ds, ds_max=ds, method="arclength", easy_iterations=5, switch_amplitude=0.02,
                        max_points=2000, eigenvalue_every=eigenvalue_every)
    branch, error = folder.follow(problem, settings, resume, progress)
    event = next((e for e in branch.events if e.kind == "bifurcation"), None)
    summary = {**params, "dofs": problem.dofs, "onset": None if event is None else event.value,
               "onset_located": None if event is None else event.located, **_predictions(axon, start_profile, name),
               "k_cr": k_cr, "points": len(branch.points), "error": error, "branch_csv": str(out / "branch.csv"),
               "beads_csv": str(out / "beads.csv")}
    if comm.rank == 0 and branch.points:
        summary.update(_bead_summary(folder, name, event))
    folder.write_summary(summary)
    return summary


def _bead_summary(folder: RunFolder, name: str, event) -> dict:
    """``beads.csv`` from the surfaces, and the beads of the last point and the first bead past the switch."""
    from ..io import write_csv

    _, values, outers, _ = folder.profiles()
    beads = bead_rows(values, outers, name)
    write_csv(folder.path / "beads.csv", beads, ["point", name, "bead", "z", "r", "delta_r", "spacing", "half"])
    last = find_beads(outers[-1][:, 0], outers[-1][:, 1])
    after = [r for r in beads if event is not None and r["point"] > event.index]  # the points after the switch
    first = max((r for r in after if r["point"] == after[0]["point"]), key=lambda r: r["delta_r"]) if after else None
    return {"n_beads": last.count, "bead_positions": last.positions.tolist(), "bead_spacings": last.spacings.tolist(),
            "end_beads": last.positions[last.half].tolist(), "onset_position": None if first is None else first["z"]}


def onset_spacing(folder, summary: dict) -> float | None:
    """The mean bead spacing at the first point past the onset that has two beads or more (``beads.csv``)."""
    name = CONTINUED[summary["continue"]]
    if summary.get("onset") is None or not (Path(folder) / "beads.csv").exists():
        return None
    past = (lambda v: v > summary["onset"]) if name == "mu_damaged" else (lambda v: v < summary["onset"])
    by_point: dict[int, list] = {}
    with open(Path(folder) / "beads.csv") as f:
        for r in csv.DictReader(f):
            if past(float(r[name])) and r["spacing"] != "":
                by_point.setdefault(int(r["point"]), []).append(float(r["spacing"]))
    return float(np.mean(by_point[min(by_point)])) if by_point else None


def width_study(axon: Axon, profile: DamageProfile, widths, out, h: float = 0.1, ds: float = 0.1, resume: bool = False,
                progress=None, comm=None, done: dict | None = None, neck_first: bool = False) -> list[dict]:
    """``deepen`` runs of the same front (or lesion) for each width in ``widths``, into ``out/width_<w>`` (each a run
    folder, resumable); one row per width: the onset, the frozen-coefficient and the envelope predictions, the
    bead count and the mean spacing at the end, absolute and relative to ``2 pi / k_cr`` (also ``widths.csv``).
    ``done``: the summary of the run of ``profile`` itself (in ``out``), used for its own width instead of a new run."""
    from mpi4py import MPI

    from ..io import write_csv

    comm = MPI.COMM_WORLD if comm is None else comm
    if profile.kind not in ("front", "lesion"):
        raise ParameterError(f"widths: a width study needs a front or a lesion profile, got {profile.kind}")
    wavelength = 2 * math.pi / critical_point(axon.replace(mu=None)).k_cr
    rows = []
    for w in widths:
        if done is not None and math.isclose(w, profile.width):
            s, folder = done, Path(out)
        else:
            folder = Path(out) / f"width_{w:g}"
            s = run_damage(axon, dataclasses.replace(profile, width=float(w)), folder, "deepen", profile.mu_damaged, h, ds,
                           resume, progress, comm, neck_first)
        spacing, first = mean_spacing(s), onset_spacing(folder, s)
        rows.append({"width": float(w), "onset": s["onset"], "frozen_prediction": s["linear_onset"],
                     "envelope_prediction": s.get("envelope_onset"),
                     "onset_spacing_ratio": first / wavelength if first else None,
                     "n_beads": s.get("n_beads"), "mean_spacing": spacing, "critical_wavelength": wavelength,
                     "spacing_ratio": spacing / wavelength if spacing else None, "run": str(folder)})
    if comm.rank == 0:
        write_csv(Path(out) / "widths.csv", rows, list(rows[0]) if rows else ["width"])
    return rows


# -- the figures and the command ------------------------------------------------------------------
def run_profiles(folder, summary: dict, name: str):
    """``value -> DamageProfile``: the profile of a run folder at a value of its continued parameter ``name`` (a given
    shape from its samples, ``damage_shape.npz``)."""
    params = {**summary, "mu_healthy": summary["mu"]}
    if summary["profile"] == "custom":
        with np.load(Path(folder) / "damage_shape.npz") as d:
            z, H = d["z"], d["H"]

        def at(value):
            mu_d = value if name == "mu_damaged" else summary["mu_damaged"]
            return DamageProfile(summary["length"], summary["mu"], mu_d, shape=lambda x: np.interp(x, z, H))
        return at
    key = "mu_damaged" if name == "mu_damaged" else "position"
    return lambda value: DamageProfile.from_parameters({**params, key: value})


def view_points(values, onset, count: int = 3, at=None) -> list[int]:
    """Indices of the points to draw: the first point at or past each value of ``at``; by default ``count`` points
    evenly spaced in the parameter (logarithmically for ``mu_d``) from the onset (the start if there is none) to the
    last point, the first a ``count``-th of the way: the beads have grown visibly by then."""
    values = np.asarray(values, dtype=float)
    increasing = values[-1] >= values[0]
    if at is None:
        first = values[0] if onset is None else onset
        log = increasing and first > 0
        scale, back = (np.log, np.exp) if log else (lambda x: x, lambda x: x)
        at = back(scale(first) + (scale(values[-1]) - scale(first)) * np.arange(1, count + 1) / count)
    past = [np.flatnonzero(values >= v * (1 - 1e-12) if increasing else values <= v * (1 + 1e-12)) for v in at]
    return sorted({int(p[0]) if p.size else len(values) - 1 for p in past})


def damage_figures(out, views=None) -> list[str]:
    """The figures of a damage run folder ``out``: ``kymograph``, ``spacing``, ``revolved`` (the points at ``views``,
    values of the continued parameter; default 3 past the onset) as PNG and PDF, and ``animation.gif``."""
    import matplotlib.pyplot as plt

    from ..io import save_animation, save_figure
    from ..plotting.damage import animation, plot_kymograph, plot_revolved_points, plot_spacing

    out = Path(out)
    run = RunFolder(out).load()
    summary, name = run.summary, run.name
    profile_at = run_profiles(out, summary, name)
    z = np.linspace(0.0, summary["length"], 600)
    beads = [find_beads(o[:, 0], o[:, 1]) for o in run.outer]
    points = view_points(run.values, summary.get("onset"), 3, views)
    k_cr = summary.get("k_cr") or critical_point(run_axon(summary)).k_cr
    figures = {"kymograph": plot_kymograph(run),
               "spacing": plot_spacing(run, beads[-1], 2 * math.pi / k_cr if k_cr else None, z,
                                       profile_at(float(run.values[-1])).mu(z)),
               "revolved": plot_revolved_points(run, points, [beads[i] for i in points])}
    files = [str(save_figure(fig, out / f"{stem}.{ext}")) for stem, fig in figures.items() for ext in ("png", "pdf")]
    for fig in figures.values():
        plt.close(fig)
    zz = np.linspace(0.0, summary["length"], 400)
    mu = np.array([profile_at(float(v)).mu(zz) for v in run.values])
    files.append(str(save_animation(animation(run, zz, mu), out / "animation.gif", fps=10)))
    return files


def damage_study(axon: Axon, profile: DamageProfile, out, mode: str = "deepen", stop: float | None = None, h: float = 0.1,
                 ds: float = 0.1, resume: bool = False, progress=None, neck_first: bool = False, views=None, widths=None,
                 eigenvalue_every: int = EIGENVALUE_EVERY) -> dict:
    """The ``damage`` command: ``run_damage``, then (rank 0, once the run has points) its figures and report, and with
    ``widths`` a width study (``deepen`` of a front or a lesion) whose table the report adds.  Returns the summary with
    ``figures``, ``report`` and ``widths``."""
    from mpi4py import MPI

    if widths and (mode != "deepen" or profile.kind not in ("front", "lesion")):
        raise ParameterError("--widths: a width study deepens a front or a lesion (--continue deepen, --profile front|lesion)")
    rank0 = MPI.COMM_WORLD.rank == 0
    summary = run_damage(axon, profile, out, mode, stop, h, ds, resume, progress, neck_first=neck_first,
                         eigenvalue_every=eigenvalue_every)
    if rank0 and summary["points"]:  # the run's own outputs first: a failing width run cannot cost them
        summary["figures"] = damage_figures(out, views)
        summary["report"] = [str(p) for p in write_report(out, summary, summary["figures"])]
    if widths and not summary["error"]:
        summary["widths"] = width_study(axon, profile, widths, out, h, ds, resume, progress, done=summary, neck_first=neck_first)
        if rank0 and summary["points"]:
            write_report(out, summary, summary["figures"], summary["widths"])
    return summary
