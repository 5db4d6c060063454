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

The linear references: the frozen-coefficient prediction, where the largest local ``mu(Z)`` first
reaches ``min_n mu(n pi / L)`` (the homogeneous tethered axon's threshold, ``linear``), and, for a
uniform damage, that threshold itself; the envelope (amplitude-equation) prediction, which adds the cost of
confining the critical wave where ``mu(Z)`` is largest (``envelope_prediction``, docs/derivations.md).  The command adds the kymograph and the spacing figure
(``plotting.damage``) and ``write_report`` the run's report (``report.md``, ``report.html``): the onset against
the linear references, the beads at the last point against ``2 pi / k_cr``, the order in which beads appeared
(``bead_history``) and, for several front widths (``width_study``), the width against the mean spacing.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from pathlib import Path

import numpy as np

from ..damage import DamageProfile, find_beads
from ..model import Axon, ParameterError

__all__ = ["CONTINUATIONS", "PARAMETER", "DEFAULT_WAVELENGTHS", "default_length", "run_axon", "frozen_prediction", "envelope_prediction", "bead_rows", "bead_history", "onset_spacing",
           "run_damage", "width_study", "write_report"]

PARAMETER = {"deepen": "mu_damaged", "advance": "front"}  # the profile parameter each continuation varies
CONTINUATIONS = tuple(PARAMETER)
DEFAULT_WAVELENGTHS = 12  # the default axon: this many critical wavelengths of the healthy axon


def default_length(axon: Axon) -> float:
    """``DEFAULT_WAVELENGTHS x 2 pi / k_cr`` of the homogeneous axon (``ParameterError`` if it has no critical wavelength)."""
    from ..linear import critical_point

    cp = critical_point(axon)
    if not cp.k_cr:
        raise ParameterError("length: this axon has no critical wavelength to default to; give the length")
    return DEFAULT_WAVELENGTHS * 2 * math.pi / cp.k_cr


def run_axon(summary: dict) -> Axon:
    """The homogeneous axon of a run folder's parameters or summary (no ``mu``: the cortex and stretches only)."""
    return Axon(**{k: summary[k] for k in ("rho", "lambda_a", "lambda_theta", "lambda_z") if k in summary})


def _first_root(profile: DamageProfile, name: str, stop: float, g, samples: int = 200) -> float | None:
    """The first value of the profile's parameter ``name`` (``mu_damaged`` or ``front``) from its start (``mu_h``, or
    the front's position) towards ``stop`` where ``g(profile at that value)`` changes sign from negative (a scan,
    logarithmic in ``mu_d``, then ``brentq``); ``None`` if it stays negative."""
    from scipy.optimize import brentq

    field = "mu_damaged" if name == "mu_damaged" else "position"
    start = profile.mu_healthy * (1 + 1e-9) if name == "mu_damaged" else profile.position
    values = np.geomspace(start, stop, samples) if name == "mu_damaged" else np.linspace(start, stop, samples)

    def f(v):
        return g(dataclasses.replace(profile, **{field: float(v)}))

    prev = None
    for v in values:
        fv = f(v)
        if fv >= 0:
            if prev is None:
                return float(v)
            return float(brentq(f, prev, v, xtol=1e-12 * max(abs(prev), abs(v), profile.length), rtol=1e-13))
        prev = v
    return None


def frozen_prediction(profile: DamageProfile, threshold: float, name: str = "mu_damaged", stop: float | None = None) -> float | None:
    """The frozen-coefficient prediction: the value of the continued parameter (``mu_damaged``, up to ``stop``, default
    1e6; or ``front``, down to ``stop``, default 0) at which the largest local ``mu(Z) = mu_h / mu_i(Z)`` first
    reaches ``threshold`` (the homogeneous tethered axon's ``min_n mu(n pi / L)``)."""
    z = np.linspace(0.0, profile.length, 4001)
    stop = (1e6 if name == "mu_damaged" else 0.0) if stop is None else stop
    return _first_root(profile, name, stop, lambda p: float(np.max(p.mu(z))) / threshold - 1.0)


def envelope_prediction(axon: Axon, profile: DamageProfile, name: str = "mu_damaged", stop: float | None = None,
                        n: int = 4000) -> float | None:
    """The amplitude-equation (WKB) prediction of the onset, which keeps what the frozen-coefficient one drops: the
    envelope ``A(Z)`` of the critical wave ``cos(k_cr Z)`` costs ``(1/2) a A''`` where the local threshold rises as
    ``log mu_n(k) = log mu_cr + (a/2) (k - k_cr)^2`` (``a`` the curvature of the homogeneous marginal curve at its
    minimum).  Onset: the largest eigenvalue of ``(a/2) d^2/dZ^2 + log(mu(Z) / mu_cr)`` with ``A' = 0`` at the sliding
    ends (symmetry planes) reaches 0 (second-order differences on ``n`` points, ``scipy.linalg.eigh_tridiagonal``).
    About a parabolic peak ``log mu = log mu_max - (b/2) Z^2`` it is the oscillator ground state,
    ``log(mu_max / mu_cr) = sqrt(a b) / 2``: the excess over the frozen prediction falls like ``1 / width``.
    It is measured against the infinite axon's ``mu_cr``, the frozen one against the tethered ``min_n mu(n pi/L)``
    (higher by at most ``(a/2)(pi/2L)^2`` in ``log mu``): for a nearly flat profile the envelope onset can lie below the
    frozen one by that much.  ``None`` where the root cannot be bracketed."""
    from scipy.linalg import eigh_tridiagonal

    from ..linear import critical_point
    from ..linear.general import critical_newton

    cp = critical_point(axon.replace(mu=None))
    newton = critical_newton(axon.replace(mu=None), 0, "mu", cp.k_cr, cp.mu_cr) if cp.k_cr else None
    if newton is None:
        return None
    a = newton[2]  # d^2 log mu / dk^2 at the minimum (exact derivatives of the determinant)
    z = np.linspace(0.0, profile.length, n)
    c = 0.5 * a / (z[1] - z[0]) ** 2
    off = np.full(n - 1, c)

    def top(p):
        diag = np.log(p.mu(z) / cp.mu_cr) - 2 * c
        diag[[0, -1]] += c  # A' = 0: a ghost value equal to the end value (first order; negligible at n = 4000)
        return float(eigh_tridiagonal(diag, off, select="i", select_range=(n - 1, n - 1), eigvals_only=True)[0])

    stop = (1e6 if name == "mu_damaged" else 0.0) if stop is None else stop
    return _first_root(profile, name, stop, top)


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
               ds: float = 0.1, resume: bool = False, progress=None, comm=None, neck_first: bool = False) -> dict:
    """Deepen (``mu_d`` from ``mu_h`` to ``stop``, default the profile's ``mu_damaged``) or advance (the front from its
    position to ``stop``) the damage of a tethered axon; returns the summary (also ``summary.json``).

    At the onset the run switches onto the half of the bifurcated branch with a bead where the critical mode is
    largest (``AxonProblem.stability``); ``neck_first``: the other half, a neck there.  Both halves can be stable
    states with different bead positions (shifted by about half a spacing): a choice, not a detail."""
    from importlib.metadata import version

    from mpi4py import MPI

    from ..continuation import Settings
    from ..continuation.newton import Correctors, NewtonSettings
    from ..fem.forms import Discretisation
    from ..fem.geometry import Domain
    from ..fem.problem import AxonProblem
    from ..io import write_csv, write_json
    from ..linear.critical import tethered_threshold
    from .postbuckle import check_resume, continue_with_profiles, resumed_cortex_cells

    stop = (profile.mu_damaged if mode == "deepen" else 0.0) if stop is None else float(stop)
    _validate(axon, profile, mode, stop)
    comm = MPI.COMM_WORLD if comm is None else comm
    out = Path(out)
    name = PARAMETER[mode]
    start = profile.mu_healthy * (1 + 1e-6) if mode == "deepen" else float(profile.position)
    start_profile = dataclasses.replace(profile, mu_damaged=start) if mode == "deepen" else profile
    cells = resumed_cortex_cells(out / "params.json", resume, Discretisation(h=h).cortex_cells)
    problem = AxonProblem(axon, Domain.tethered(profile.length), Discretisation(h=h, imperfection=0.0, cortex_cells=cells), comm=comm,
                          parameter=name, axoplasm_modulus=start_profile, mode_sign=-1 if neck_first else 1)
    params = {**axon.parameters(include_mu=True), "profile": "custom" if profile.shape else profile.kind,
              "length": profile.length, "h": h, "cortex_cells": problem.disc.cortex_cells, "continue": mode,
              "first": "neck" if neck_first else "bead",
              "start": start, "stop": stop, "mu_damaged": profile.mu_damaged, "position": profile.position,
              "width": profile.width, "end": profile.end}
    if profile.shape is not None:  # a callable: its samples go into the run folder (figures, report, resume check)
        z = np.linspace(0.0, profile.length, 2001)
        samples = np.asarray(profile.damage(z), dtype=float)
        params["shape_fingerprint"] = hashlib.sha256(np.round(samples, 12).tobytes()).hexdigest()[:16]
        if comm.rank == 0:
            from ..io import save_npz

            save_npz(out / "damage_shape.npz", z=z, H=samples)
    if resume and (out / "params.json").exists():
        check_resume(out / "params.json", params, defaults={"first": "bead", "cortex_cells": 2})
    if comm.rank == 0:
        versions = {n: version(n) for n in ("axonbeading", "dolfinx-solver-real", "numpy", "scipy")}
        write_json(out / "params.json", {"parameters": params, "dofs": problem.dofs, "mpi_processes": comm.size, "versions": versions})
    Correctors(problem, problem.parameter, NewtonSettings()).natural(start)
    settings = Settings(start=start, stop=stop, ds=ds, ds_max=ds, method="arclength", easy_iterations=5, switch_amplitude=0.02,
                        max_points=2000)
    branch, error = continue_with_profiles(problem, settings, out, resume, comm, progress)
    rows = branch.points
    threshold, n = tethered_threshold(axon, profile.length)  # the homogeneous tethered axon's min_n mu(n pi / L)
    linear = envelope = None
    if threshold is not None:
        uniform = profile.kind == "uniform" and profile.shape is None  # (predictions also beyond the run's end)
        linear = threshold if uniform else frozen_prediction(start_profile, threshold, name)
        envelope = None if uniform else envelope_prediction(axon, start_profile, name)
    event = next((e for e in branch.events if e.kind == "bifurcation"), None)
    summary = {**params, "dofs": problem.dofs, "onset": None if event is None else event.value,
               "onset_located": None if event is None else event.located,
               "linear_onset": linear, "envelope_onset": envelope, "tethered_threshold": threshold, "tethered_mode_n": n,
               "points": len(rows),
               "error": error, "branch_csv": str(out / "branch.csv"), "beads_csv": str(out / "beads.csv")}
    if comm.rank == 0 and rows:
        with np.load(out / "profiles.npz") as d:
            values, outers = d[name], d["outer"]
        beads = bead_rows(values, outers, name)
        write_csv(out / "beads.csv", beads, ["point", name, "bead", "z", "r", "delta_r", "spacing"])
        last = find_beads(outers[-1][:, 0], outers[-1][:, 1])
        after = [r for r in beads if event is not None and r["point"] > event.index]  # the points after the switch
        first = max((r for r in after if r["point"] == after[0]["point"]), key=lambda r: r["delta_r"]) if after else None
        summary.update(n_beads=last.count, bead_positions=last.positions.tolist(), bead_spacings=last.spacings.tolist(),
                       onset_position=None if first is None else first["z"])
        write_json(out / "summary.json", summary)
    return summary


def bead_history(values, outers, name: str) -> list[dict]:
    """The points where the number of beads changes along a run: the parameter, the counts before and after, the
    positions of the beads that are new (farther than half a spacing from every bead of the point before) and the
    largest displacement of the beads that persist between the two points (``nan`` if none): do beads appear one
    after another, move, merge or split?"""
    events, before = [], None
    for v, outer in zip(values, outers):
        b = find_beads(outer[:, 0], outer[:, 1])
        if before is not None and b.count != before.count:
            spacings = b.spacings if b.spacings.size else before.spacings
            half = 0.5 * float(np.mean(spacings)) if spacings.size else np.inf
            near = [float(np.min(np.abs(before.positions - z))) if before.count else np.inf for z in b.positions]
            new = [float(z) for z, d in zip(b.positions, near) if not d <= half or not before.count]
            moved = [d for d in near if d <= half and before.count]
            events.append({name: float(v), "count_before": before.count, "count": b.count, "new_beads": new,
                           "largest_move": max(moved) if moved else float("nan")})
        before = b
    return events


def onset_spacing(folder, summary: dict) -> float | None:
    """The mean bead spacing at the first point past the onset that has two beads or more (``beads.csv``)."""
    import csv

    name = PARAMETER[summary["continue"]]
    if summary.get("onset") is None or not (Path(folder) / "beads.csv").exists():
        return None
    past = (lambda v: v > summary["onset"]) if name == "mu_damaged" else (lambda v: v < summary["onset"])
    by_point: dict[int, list] = {}
    with open(Path(folder) / "beads.csv") as f:
        for r in csv.DictReader(f):
            if past(float(r[name])) and r["spacing"] != "":
                by_point.setdefault(int(r["point"]), []).append(float(r["spacing"]))
    return float(np.mean(by_point[min(by_point)])) if by_point else None


def _mean_spacing(summary) -> float | None:
    s = summary.get("bead_spacings") or []
    return float(np.mean(s)) if s else None


def width_study(axon: Axon, profile: DamageProfile, widths, out, h: float = 0.1, ds: float = 0.1, resume: bool = False,
                progress=None, comm=None, done: dict | None = None, neck_first: bool = False) -> list[dict]:
    """``deepen`` runs of the same front (or lesion) for each width in ``widths``, into ``out/width_<w>`` (each a run
    folder, resumable); one row per width: the onset, the frozen-coefficient and the envelope predictions, the
    bead count and the mean spacing at the end, absolute and relative to ``2 pi / k_cr`` (also ``widths.csv``).
    ``done``: the summary of the run of ``profile`` itself (in ``out``), used for its own width instead of a new run."""
    from mpi4py import MPI

    from ..io import write_csv
    from ..linear import critical_point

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
        spacing, first = _mean_spacing(s), onset_spacing(folder, s)
        rows.append({"width": float(w), "onset": s["onset"], "frozen_prediction": s["linear_onset"],
                     "envelope_prediction": s.get("envelope_onset"),
                     "onset_spacing_ratio": first / wavelength if first else None,
                     "n_beads": s.get("n_beads"), "mean_spacing": spacing, "critical_wavelength": wavelength,
                     "spacing_ratio": spacing / wavelength if spacing else None, "run": str(folder)})
    if comm.rank == 0:
        write_csv(Path(out) / "widths.csv", rows, list(rows[0]) if rows else ["width"])
    return rows


def _rel(x, ref) -> str:
    return format(x / ref - 1, "+.3e") if x and ref else "-"


def _g(x, spec=".6g"):
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _report_text(summary: dict, history: list[dict], widths: list[dict] | None, figures: list[str]) -> str:
    from ..linear import critical_point
    from .report import markdown_table

    strain = {k: summary[k] for k in ("lambda_a", "lambda_theta", "lambda_z") if k in summary}
    cp = critical_point(run_axon(summary))
    wavelength = 2 * math.pi / cp.k_cr
    name = PARAMETER[summary["continue"]]
    param = "mu_d" if name == "mu_damaged" else "Z_f"
    kind, where = summary["profile"], summary["position"]
    shape = {"uniform": lambda: "uniformly", "custom": lambda: "by a given shape H(Z) (damage_shape.npz)",
             "ramp": lambda: f"by a linear ramp from Z = {where:g} to {summary['end']:g}",
             "front": lambda: f"by a tanh front at Z_f = {where:g} of width {summary['width']:g}",
             "lesion": lambda: f"by a Gaussian lesion centred at Z_c = {where:g} of width {summary['width']:g}"}[kind]()
    md = [f"# Damaged axon: {summary['profile']} profile, {summary['continue']}", "",
          f"Tethered axon of length L = {summary['length']:g} Ro (sliding ends), rho = {summary['rho']:g}, "
          + ", ".join(f"{k} = {v:g}" for k, v in strain.items())
          + f"; axoplasm softened {shape}: mu(Z) from mu_h = {summary['mu']:g} to mu_d = {summary['mu_damaged']:g} "
          f"({summary['continue']}: {param} from {summary['start']:.6g} to {summary['stop']:g}). Mesh h = {summary['h']:g}, "
          f"{summary['dofs']} unknowns, {summary['points']} points" + (f"; the run stopped early: {summary['error']}" if summary.get("error") else "") + ". "
          "Constrained: u_Z = 0 at both ends (the axon is held between soma and growth cone, its length fixed) and u_R = 0 "
          "on the axis; nothing else (the ends pin the pattern: no phase mode, no mirror plane).  Stability: the inertia of "
          "the constrained Hessian and its eigenvalues nearest 0 at every point.",
          "", "## Onset", "",
          markdown_table([
              ("FEM onset (smallest eigenvalue crosses zero, perfect axon)", _g(summary["onset"], ".8g")),
              ("linear: frozen-coefficient prediction" if summary["profile"] != "uniform" else "linear: min_n mu(n pi / L)",
               _g(summary["linear_onset"], ".8g")),
              ("relative difference", _rel(summary["onset"], summary["linear_onset"])),
              ("linear: amplitude-equation (envelope) prediction", _g(summary.get("envelope_onset"), ".8g")),
              ("relative difference", _rel(summary["onset"], summary.get("envelope_onset"))),
              (f"homogeneous tethered threshold min_n mu(n pi / L) (n = {summary['tethered_mode_n']})", _g(summary["tethered_threshold"], ".8g")),
              ("first bead at Z", _g(summary.get("onset_position"), ".5g"))], ["quantity", "value"]), "",
          f"The frozen-coefficient prediction is the {param} at which the largest local mu(Z) reaches the homogeneous "
          "tethered axon's threshold; its error measures how much the gradient of the damage delays the onset.  The "
          "envelope prediction adds the cost of confining the critical wave where mu(Z) is largest (the amplitude "
          "equation (a/2) A'' + log(mu(Z)/mu_cr) A = 0, a the curvature of the marginal curve; docs/derivations.md): "
          "the excess falls like 1/width about a smooth peak.",
          "", f"## Beads at the last point ({param} = {_g(summary.get('reached'))})", ""]
    spacing = _mean_spacing(summary)
    md.append(f"{summary.get('n_beads', 0)} beads at Z = " + ", ".join(f"{z:.3f}" for z in summary.get("bead_positions", []))
              + ("." if not spacing else f"; mean spacing {spacing:.4f} Ro = {spacing / wavelength:.4f} x 2 pi / k_cr "
                 f"({wavelength:.4f} Ro, k_cr = {cp.k_cr:.8f} of the homogeneous axon), from "
                 f"{min(summary['bead_spacings']) / wavelength:.4f} to {max(summary['bead_spacings']) / wavelength:.4f} x 2 pi / k_cr."))
    md += ["", "## How the beads appeared", ""]
    final = np.asarray(summary.get("bead_positions") or [], dtype=float)

    def now(z):  # where the bead born at z is at the last point (the nearest bead there)
        return f"{final[np.argmin(np.abs(final - z))]:.2f}" if final.size else "-"

    if history:
        md.append(markdown_table([(_g(e[name]), f"{e['count_before']} -> {e['count']}", ", ".join(f"{z:.2f}" for z in e["new_beads"]) or "-",
                                   ", ".join(now(z) for z in e["new_beads"]) or "-", _g(e["largest_move"], ".3g")) for e in history],
                                 [param, "beads", "new beads at Z", "those beads at the last point", "largest move of the others at the event (Ro)"]))
    else:
        md.append("The number of beads did not change along the run.")
    if widths:
        md += ["", "## Front width against the bead spacing", "",
               markdown_table([(_g(r["width"]), _g(r["onset"], ".7g"), _g(r["frozen_prediction"], ".7g"), _rel(r["onset"], r["frozen_prediction"]),
                                _g(r["envelope_prediction"], ".7g"), _rel(r["onset"], r["envelope_prediction"]),
                                _g(r.get("onset_spacing_ratio"), ".4f"), _g(r["n_beads"]), _g(r["mean_spacing"], ".5g"),
                                _g(r["spacing_ratio"], ".4f")) for r in widths],
                              ["width", "onset mu_d", "frozen prediction", "onset / frozen - 1", "envelope prediction",
                               "onset / envelope - 1", "spacing / (2 pi / k_cr) at onset", "beads at the end",
                               "mean spacing at the end (Ro)", "spacing / (2 pi / k_cr) at the end"]),
               "", _wavelength_paragraph(widths)]
    md += ["", "## Figures", ""] + [f"![{Path(f).stem}]({Path(f).name})" for f in figures if f.endswith((".png", ".gif"))]
    md += ["", "Data: `branch.csv` (the continuation, with stability), `beads.csv` (one row per point and bead), "
           "`profiles.npz` (the surfaces), `summary.json`."]
    return "\n".join(md) + "\n"


def _wavelength_paragraph(widths: list[dict]) -> str:
    ratios = [(r["width"], r["spacing_ratio"]) for r in widths if r["spacing_ratio"]]
    if not ratios:
        return "No run of the study reached beads."
    lo, hi = min(ratios, key=lambda t: t[1]), max(ratios, key=lambda t: t[1])
    first = [r["onset_spacing_ratio"] for r in widths if r.get("onset_spacing_ratio")]
    text = (f"Longer spacings from an inhomogeneous damage? At the last point the mean spacing of the beaded part is "
            f"{lo[1]:.3f} to {hi[1]:.3f} times the homogeneous critical wavelength (at widths {lo[0]:g} and {hi[0]:g}): "
            f"the widths change it by {100 * (hi[1] - lo[1]):.1f} % of 2 pi / k_cr.")
    if first:
        text += (f" Just past the onset it is {min(first):.3f} to {max(first):.3f} times 2 pi / k_cr: the spacing is set "
                 "near the critical wavelength at onset and lengthens as the damage deepens.")
    return text


def write_report(out, summary: dict, figures=(), widths: list[dict] | None = None) -> list[Path]:
    """``report.md`` and ``report.html`` of a damage run folder ``out`` (with the width table when ``widths`` is given)."""
    from ..io import atomic_write_text
    from .report import html_document

    out = Path(out)
    name = PARAMETER[summary["continue"]]
    with np.load(out / "profiles.npz") as d:
        values, outers = d[name], d["outer"]
    text = _report_text({**summary, "reached": float(values[-1])}, bead_history(values, outers, name), widths, list(figures))
    return [atomic_write_text(out / "report.md", text),
            atomic_write_text(out / "report.html", html_document(text, out, "axonbeading damage report"))]
