"""The stability balloon: periodic beaded branches at several wave numbers k, each with its Bloch spectrum along the
branch, and the band of Bloch-stable bead spacings.

For each ``k``: a ``postbuckle`` run on the cell ``2 pi/k`` (``k<k>/``: its branch, stored
states and FEM onset) and the Bloch spectrum (``fem.bloch``, every ``theta`` of ``thetas``,
each azimuthal number of ``ms``) of its beaded states (``mu`` past the FEM onset: the ``states`` branch points
nearest a log-spaced grid, and always the points at ``band_at``), appended to ``k<k>/bloch_states.csv``
as each is done.  ``balloon.csv`` gathers them (one row per state), ``balloon.json`` the
summary (per k: the onset and the stable ``mu``; per ``band_at`` value: the stable k and the
spacings ``2 pi/k`` in Ro and, given an outer radius, in um, beside Datar et al.'s band),
``balloon.png`` the figure.  ``resume=True`` resumes each run and skips the states already
analysed.

A state is Bloch-stable when no ``(theta, m)`` has a negative direction (the phase mode and the
rigid translations excluded, ``fem.bloch``).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..fem.forms import Discretisation
from ..io import append_text, csv_text, save_figure, write_csv, write_json
from ..linear import marginal_mu
from ..model import Axon, Mode
from ..paper import DATAR_WAVELENGTH
from .bloch import THETAS, bloch_spectra

__all__ = ["run_balloon", "analyse_branch", "stable_band", "COLUMNS", "BAND_AT"]

#: The stiffness ratios of the band of stable spacings (the issue's: 1000 and 2000).
BAND_AT = (1000.0, 2000.0)

#: One row per analysed state.
COLUMNS = ("k", "mu", "delta_r", "stable", "negative_directions", "min_eigenvalue", "theta_min", "phase_eigenvalue")


def _folder(out: Path, k: float) -> Path:
    return out / f"k{k:.6g}"


def analyse_branch(axon: Axon, k: float, folder, mu_max: float = 2000.0, disc: Discretisation = Discretisation(),
                   thetas=THETAS, ms=(0,), states: int = 8, band_at=BAND_AT, resume: bool = False,
                   progress=None, comm=None) -> dict:
    """One wave number: its beaded branch (``run_postbuckle`` into ``folder``, with a point at each ``band_at``) and the
    Bloch spectra of its states; returns ``{"k", "onset_mu", "rows", "error"}``.  ``comm``: one process (default
    ``MPI.COMM_SELF``; the Bloch analysis and the stored states are serial)."""
    from mpi4py import MPI

    from ..fem.geometry import Domain
    from ..fem.problem import AxonProblem
    from ..runfolder import RunFolder
    from .postbuckle import run_postbuckle

    comm = MPI.COMM_SELF if comm is None else comm
    if comm.size > 1:
        raise ValueError("the balloon runs on one process per wave number (distribute the k with sweep --task bloch)")
    folder = Path(folder)
    settings = {"thetas": [float(t) for t in thetas], "ms": [int(m) for m in ms], "band_at": [float(v) for v in band_at]}
    if resume:
        RunFolder(folder).check_resume(settings, file="bloch_params.json")
    land = tuple(v for v in band_at if v <= mu_max)
    summary = run_postbuckle(axon, folder, k=k, disc=disc, mu_max=mu_max, resume=resume and folder.exists(), land_on=land,
                             comm=comm)
    write_json(folder / "bloch_params.json", {"parameters": settings})
    onset = summary["onset_mu"] or summary["linear_mu"]
    table = folder / "bloch_states.csv"
    done = _read(table) if resume and table.exists() else []
    if not resume or not table.exists():
        table.unlink(missing_ok=True)
        append_text(table, csv_text([], _columns(ms)))
    values, stored = RunFolder(folder).states()
    if onset is None:
        return {"k": k, "onset_mu": None, "rows": done, "error": summary["error"]}
    beaded = [i for i in range(len(values)) if values[i] > onset * (1 + 1e-3)]
    chosen = []
    if beaded:
        lv = np.log(values[beaded])
        targets = np.linspace(lv[0], lv[-1], max(1, states))
        chosen = sorted({beaded[int(np.argmin(np.abs(lv - t)))] for t in targets}
                        | {i for i in beaded if any(abs(values[i] / v - 1) < 1e-9 for v in land)})
    seen = {round(float(r["mu"]), 9) for r in done}
    problem = AxonProblem(axon, Domain.cell(Mode(k)), disc, comm=comm)
    rows = list(done)
    for i in chosen:
        mu = float(values[i])
        if round(mu, 9) in seen:
            continue
        problem.set_state(np.array(stored[i]))
        problem.mu.value = mu
        spectra = bloch_spectra(problem, thetas, ms, n=2)
        row = _row(k, mu, problem.delta_r(), spectra)
        append_text(table, csv_text([row], _columns(ms), header=False))
        rows.append(row)
        if progress is not None:
            progress(row)
    rows.sort(key=lambda r: float(r["mu"]))
    return {"k": k, "onset_mu": onset, "rows": rows, "error": summary["error"]}


def _columns(ms):
    return COLUMNS + tuple(f"{name}_m{m}" for m in ms for name in ("stable", "min_eigenvalue", "negative_directions"))


def _row(k, mu, delta_r, spectra) -> dict:
    allspecs = [s for specs in spectra.values() for s in specs]
    worst = min(allspecs, key=lambda s: s.min_eigenvalue)
    phase = next((s.phase_eigenvalue for s in spectra.get(0, []) if s.phase_eigenvalue is not None), None)
    row = {"k": k, "mu": mu, "delta_r": delta_r, "stable": all(s.stable for s in allspecs),
           "negative_directions": max(s.negative_directions for s in allspecs), "min_eigenvalue": worst.min_eigenvalue,
           "theta_min": worst.theta, "phase_eigenvalue": phase}
    for m, specs in spectra.items():
        row[f"stable_m{m}"] = all(s.stable for s in specs)
        row[f"min_eigenvalue_m{m}"] = min(s.min_eigenvalue for s in specs)
        row[f"negative_directions_m{m}"] = max(s.negative_directions for s in specs)
    return row


def _read(path) -> list:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _true(v) -> bool:
    return v in (True, "True", "true", "1", 1)


def stable_band(rows, mu: float) -> tuple:
    """``(k_min, k_max)`` of the wave numbers whose state at ``mu`` (a branch point) is Bloch-stable, or ``(None, None)``;
    the analysed k between them that are unstable are reported by ``run_balloon`` (``gaps``)."""
    ks = sorted(float(r["k"]) for r in rows if abs(float(r["mu"]) / mu - 1) < 1e-9 and _true(r["stable"]))
    return (ks[0], ks[-1]) if ks else (None, None)


def run_balloon(axon: Axon, ks, out, mu_max: float = 2000.0, disc: Discretisation = Discretisation(), thetas=THETAS,
                ms=(0,), states: int = 8, band_at=BAND_AT, resume: bool = False, radius=None, progress=None) -> dict:
    """The balloon over the wave numbers ``ks`` (see the module); ``radius`` (a length, e.g. ``"0.5um"``) gives the
    spacings in um as well.  Returns the summary (also ``balloon.json``)."""
    import time

    from mpi4py import MPI

    if MPI.COMM_WORLD.size > 1:
        raise ValueError("balloon runs on one process (distribute the wave numbers with sweep --task bloch)")
    started = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ks = [float(k) for k in ks]
    if states < 1:
        raise ValueError(f"states must be an integer >= 1, got {states!r}")
    per_k, rows = [], []
    for k in ks:
        res = analyse_branch(axon, k, _folder(out, k), mu_max, disc, thetas, ms, states, band_at, resume, progress)
        stable_mu = [float(r["mu"]) for r in res["rows"] if _true(r["stable"])]
        unstable_mu = [float(r["mu"]) for r in res["rows"] if not _true(r["stable"])]
        per_k.append({"k": k, "spacing": 2 * math.pi / k, "onset_mu": res["onset_mu"], "states": len(res["rows"]),
                      "stable_mu": [min(stable_mu), max(stable_mu)] if stable_mu else None,
                      "first_unstable_mu": min(unstable_mu) if unstable_mu else None, "error": res["error"]})
        rows += [{c: r.get(c) for c in _columns(ms)} for r in res["rows"]]
        write_csv(out / "balloon.csv", rows, _columns(ms))
    scale = None
    if radius is not None:
        from ..units import quantity

        scale = quantity(radius, "length", "radius").to("um").magnitude
    bands = {}
    for mu in band_at:
        k_lo, k_hi = stable_band(rows, mu)
        analysed = sorted(float(r["k"]) for r in rows if abs(float(r["mu"]) / mu - 1) < 1e-9)
        band = {"mu": mu, "k_stable": [float(r["k"]) for r in rows if abs(float(r["mu"]) / mu - 1) < 1e-9 and _true(r["stable"])],
                "k_analysed": analysed, "k_min": k_lo, "k_max": k_hi,
                "spacing_min": 2 * math.pi / k_hi if k_hi else None, "spacing_max": 2 * math.pi / k_lo if k_lo else None}
        if scale is not None and k_lo:
            band["spacing_um"] = [band["spacing_min"] * scale, band["spacing_max"] * scale]
        mean, sd = DATAR_WAVELENGTH
        if k_lo:
            band["datar_inside"] = bool(band["spacing_min"] <= mean - sd and mean + sd <= band["spacing_max"])
            band["datar_overlap"] = bool(band["spacing_min"] <= mean + sd and mean - sd <= band["spacing_max"])
        bands[f"{mu:g}"] = band
    k_fine = np.linspace(min(ks) * 0.8, max(ks) * 1.2, 200)
    marginal = (k_fine, marginal_mu(axon, Mode(k_fine)))
    summary = {**axon.parameters(), "h": disc.h, "mu_max": mu_max, "thetas": [float(t) for t in thetas], "ms": list(ms),
               "states": states, "per_k": per_k, "bands": bands, "datar_wavelength": list(DATAR_WAVELENGTH),
               "radius_um": scale, "balloon_csv": str(out / "balloon.csv"),
               "seconds": time.perf_counter() - started}
    write_json(out / "balloon.json", summary)
    from ..plotting.bloch import balloon_figure

    title = f"{axon.label()}, h = {disc.h:g}: Bloch stability of the beaded states"
    save_figure(balloon_figure(rows, marginal, title, DATAR_WAVELENGTH,
                               {float(b["mu"]): (b["k_min"], b["k_max"]) for b in bands.values()}), out / "balloon.png")
    return summary
