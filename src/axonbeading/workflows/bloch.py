"""Bloch-Floquet stability of the axon on a long axon (``fem.bloch``): one state's spectrum over the Bloch phase
``theta`` and the azimuthal number ``m``, the straight axon's Bloch neutral ``mu``, and the run folder of ``bloch``.

A state comes from a ``postbuckle`` run folder (its ``states.npy``: the stored point nearest the
asked ``mu``, corrected by Newton at ``mu``) or is continued from ``mu = 1`` on the cell of wave
number ``k`` (``out/branch/``).  Run folder: ``bloch.json`` (the summary, the lists of the
command's JSON), ``bloch.csv`` (one row per ``(m, theta)``: the smallest eigenvalues, the
negative directions, the phase mode's eigenvalue), ``bloch.png`` (``lambda_min(theta)`` per
``m``).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from ..continuation import NewtonSettings, Settings, continuation
from ..continuation.newton import Correctors
from ..fem.bloch import BlochProblem
from ..fem.forms import Discretisation
from ..fem.geometry import Domain
from ..fem.problem import AxonProblem
from ..io import save_figure, write_csv, write_json
from ..linear import critical_point, marginal_mu
from ..model import Axon, Mode
from ..runfolder import RunFolder

__all__ = ["THETAS", "default_k", "cell_state", "state_from_run", "state_at", "straight_state", "bloch_spectra", "spectra_summary", "linear_bloch_neutral",
           "bloch_neutral_mu", "mesh_check", "run_bloch"]

#: The default Bloch phases: 9 values over [0, pi].
THETAS = tuple(np.linspace(0.0, math.pi, 9))

CSV_COLUMNS = ("m", "theta", "min_eigenvalue", "negative_directions", "stable", "phase_eigenvalue", "eigenvalues")


def default_k(axon: Axon, k):
    """``k``, or the critical wave number of ``axon`` (``linear.critical_point``) when ``k`` is None."""
    if k is not None:
        return float(k)
    cp = critical_point(axon)
    if cp.k_cr is None:
        raise ValueError(f"the straight axon is stable for every mu at {axon.label()}: give --k")
    return float(cp.k_cr)


def straight_state(axon: Axon, k: float, disc: Discretisation = Discretisation(), comm=None) -> AxonProblem:
    """The straight axon on the cell of wave number ``k`` (no imperfection: the exact discrete straight state)."""
    return AxonProblem(axon, Domain.cell(Mode(k)), dataclasses.replace(disc, imperfection=0.0), comm=comm)


def cell_state(axon: Axon, mu: float, out, k: float | None = None, disc: Discretisation = Discretisation(), run=None,
               comm=None, progress=None) -> AxonProblem:
    """The beaded state at ``mu`` on one cell: from the ``postbuckle`` run folder ``run`` (its parameters and stored
    states replace ``axon``, ``k`` and ``disc``) or continued from mu = 1 into ``out/branch`` (``run_postbuckle``'s
    settings, without its onset check)."""
    if run is not None:
        return state_from_run(run, mu, comm)
    k = default_k(axon, k)
    problem = AxonProblem(axon, Domain.cell(Mode(k)), disc, comm=comm)
    settings = Settings(start=1.0, stop=float(mu), ds=0.2, ds_max=0.2, method="arclength", easy_iterations=5,
                        switch_amplitude=2e-2 if disc.imperfection == 0 else 0.0)
    continuation(problem, settings, Path(out) / "branch", rank=problem.comm.rank, columns=problem.columns, progress=progress)
    return problem


def state_from_run(run, mu: float, comm=None) -> AxonProblem:
    """The cell problem of a ``postbuckle`` run folder ``run`` (its axon, wave number and mesh rebuilt from its
    parameters) at its stored state nearest ``mu``, Newton-corrected at ``mu`` (``state_at``)."""
    folder = RunFolder(run)
    try:
        params = folder.parameters()
    except ValueError as exc:
        raise ValueError(f"--run {run}: not a postbuckle run folder (no readable params.json)") from exc
    values, states = folder.states()
    if not len(values):
        raise ValueError(f"--run {run}: no stored states")
    if not values.min() * (1 - 1e-9) <= mu <= values.max() * (1 + 1e-9):
        raise ValueError(f"--mu must be within the run's branch, [{values.min():.6g}, {values.max():.6g}], got {mu:g}")
    disc = Discretisation(h=params["h"], imperfection=params["imperfection"], augmentation=params.get("augmentation", 1.0),
                          cortex_cells=params.get("cortex_cells", 2))
    problem = AxonProblem(Axon.from_parameters(params, mu=None), Domain.cell(Mode(params["k"])), disc, comm=comm)
    if states.shape[1] != problem.get_state().size:
        raise ValueError(f"--run {run}: its states do not fit the mesh rebuilt from its parameters")
    return state_at(problem, values, states, mu)


def state_at(problem: AxonProblem, values, states, mu: float) -> AxonProblem:
    """``problem`` at ``mu``: the stored state (``states`` at the branch's ``values``) nearest in log mu, corrected by
    Newton at ``mu``."""
    i = int(np.argmin(np.abs(np.log(values / mu))))
    problem.set_state(np.array(states[i]))
    Correctors(problem, problem.parameter, NewtonSettings()).natural(float(mu))
    problem.mu.value = float(mu)
    return problem


def bloch_spectra(problem: AxonProblem, thetas=THETAS, ms=(0,), n: int = 4, torsion: bool = False) -> dict:
    """``{m: [BlochSpectrum per theta]}`` at the problem's current state, and ``"torsion"`` (``u_Theta(Z, R)`` at
    m = 0) if ``torsion``."""
    out = {}
    families = [(int(m), {"m": int(m)}) for m in ms] + ([("torsion", {"m": 0, "torsion": True})] if torsion else [])
    for key, kwargs in families:
        bp = BlochProblem(problem, **kwargs).assemble()
        out[key] = [bp.spectrum(float(t), n=n) for t in thetas]
    return out


def spectra_summary(spectra: dict) -> dict:
    """The JSON lists: ``theta``, ``min_eigenvalue``, ``negative_directions``, ``stable`` (over every theta and m, the
    phase mode excluded), ``phase_eigenvalue``; per m under ``m<value>`` when there are several, else at the top."""
    per_m = {}
    for m, specs in spectra.items():
        per_m[m] = {"theta": [s.theta for s in specs], "min_eigenvalue": [s.min_eigenvalue for s in specs],
                    "negative_directions": [s.negative_directions for s in specs],
                    "stable": all(s.stable for s in specs),
                    "phase_eigenvalue": next((s.phase_eigenvalue for s in specs if s.phase_eigenvalue is not None), None),
                    "complete": all(s.complete for s in specs)}
    stable = all(v["stable"] for v in per_m.values())
    if list(per_m) == [0]:
        return {**per_m[0], "stable": stable}
    first = next(iter(per_m.values()))
    return {"theta": first["theta"], "stable": stable, "m": {str(m): v for m, v in per_m.items()},
            **({"min_eigenvalue": per_m[0]["min_eigenvalue"], "negative_directions": per_m[0]["negative_directions"],
                "phase_eigenvalue": per_m[0]["phase_eigenvalue"]} if 0 in per_m else {})}


def linear_bloch_neutral(axon: Axon, k: float, theta: float, m: int = 0, n_max: int = 4) -> float:
    """The linear engine's Bloch neutral mu of the straight axon: ``min_n mu(|k (n + theta/2 pi)|)`` (NaN if none)."""
    qs = [abs(k * (n + theta / (2 * math.pi))) for n in range(-n_max, n_max + 1)]
    vals = [marginal_mu(axon, Mode(q, m)) for q in qs if q > 1e-12]
    vals = [v for v in vals if np.isfinite(v)]
    return float(min(vals)) if vals else math.nan


def bloch_neutral_mu(problem: AxonProblem, theta: float, m: int = 0, guess: float | None = None, rtol: float = 1e-9,
                     bloch: BlochProblem | None = None) -> float | None:
    """The mu at which the straight axon's ``lambda_min(theta)`` (azimuthal number ``m``) crosses zero, by Brent's
    method on the smallest eigenvalue, bracketed around ``guess`` (default: ``linear_bloch_neutral``); None if no
    crossing is bracketed within a factor 4 of the guess.  The problem's state and mu are restored."""
    if problem.disc.imperfection:
        raise ValueError("the Bloch neutral mu is for the straight axon: a problem without imperfection (straight_state)")
    axon = problem.axon
    guess = linear_bloch_neutral(axon, problem.domain.k, theta, m) if guess is None else guess
    if not np.isfinite(guess):
        return None
    bp = BlochProblem(problem, m) if bloch is None else bloch
    saved, saved_mu = problem.get_state(), float(problem.mu.value)
    problem.set_state(np.zeros_like(saved))
    try:
        return _neutral(bp, problem, theta, guess, rtol)
    finally:
        problem.set_state(saved)
        problem.mu.value = saved_mu


def _neutral(bp, problem, theta, guess, rtol):
    """Brent's method on ``lambda_min(theta)`` of the straight state (zero displacement) over mu, bracketed from
    ``guess`` outwards."""
    from scipy.optimize import brentq

    def lam(mu):
        problem.mu.value = mu
        bp.assemble()
        return bp.spectrum(theta, n=2).min_eigenvalue

    lo, hi = guess / 1.02, guess * 1.02
    f_lo, f_hi = lam(lo), lam(hi)
    while f_lo < 0 and lo > guess / 4:
        lo, hi, f_hi = lo / 1.2, lo, f_lo
        f_lo = lam(lo)
    while f_hi > 0 and hi < 4 * guess:
        lo, f_lo, hi = hi, f_hi, hi * 1.2
        f_hi = lam(hi)
    if not (f_lo > 0 > f_hi):
        return None
    return float(brentq(lam, lo, hi, xtol=rtol * guess, rtol=rtol))


def run_bloch(axon: Axon, out, mu: float | None = None, k: float | None = None, thetas=THETAS, ms=(0,),
              disc: Discretisation = Discretisation(), run=None, straight: bool = False, neutral: bool = False,
              progress=None, torsion: bool = False, check_mesh: bool = True) -> dict:
    """The ``bloch`` command: the Bloch spectrum of the state at ``mu`` (beaded, or ``straight``) over ``thetas`` and
    ``ms`` (and the torsion if ``torsion``: its results under ``"torsion"``); or with ``neutral`` (straight only) the
    Bloch neutral mu per theta (and per m).  ``check_mesh`` (a beaded state): the families other than m = 0 that have
    negative directions are solved again on the state continued on the mesh ``h / sqrt(2)`` (``mesh_check``), and
    ``stable`` is the verdict of both meshes.  Writes the run folder; returns the summary."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    thetas = [float(t) for t in thetas]
    if neutral and not straight:
        raise ValueError("--neutral is for the straight axon: add --straight")
    if neutral and torsion:
        raise ValueError("--neutral takes the azimuthal numbers only: leave out --torsion")
    if straight:
        k = default_k(axon, k)
        problem = straight_state(axon, k, disc)
    else:
        if mu is None:
            raise ValueError("--mu is needed for a beaded state (or --straight --neutral)")
        problem = cell_state(axon, mu, out, k, disc, run, progress=progress)
    summary = {**problem.axon.parameters(), "k": problem.domain.k, "h": problem.disc.h, "dofs": problem.dofs,
               "state": "straight" if straight else "beaded", "run": None if run is None else str(run)}
    if neutral:
        per_m = {}
        for m in ms:
            bp = BlochProblem(problem, m)
            per_m[int(m)] = {"neutral_mu": [bloch_neutral_mu(problem, t, m, bloch=bp) for t in thetas],
                             "linear_neutral_mu": [_none(linear_bloch_neutral(problem.axon, problem.domain.k, t, m)) for t in thetas]}
        summary.update({"theta": thetas, **(per_m[0] if list(per_m) == [0] else {"m": {str(m): v for m, v in per_m.items()}})})
        write_json(out / "bloch.json", summary)
        return summary
    if mu is not None:
        problem.mu.value = float(mu)
    summary["mu"] = float(problem.mu.value)
    summary["delta_r"] = problem.delta_r()
    spectra = bloch_spectra(problem, thetas, ms, torsion=torsion)
    summary.update(spectra_summary(spectra))
    check = mesh_check(problem, spectra, thetas, out / "refined", progress) if check_mesh and not straight else None
    if check is not None:
        verdicts = [f["verdict"] for f in check["families"].values()]
        others = all(s.stable for key, specs in spectra.items() if str(key) not in check["families"] for s in specs)
        summary["stable_on_mesh"] = summary["stable"]
        summary["stable"] = (False if not others or "confirmed" in verdicts else None if "unresolved" in verdicts else True)
        summary["mesh_check"] = check
    rows = [{"m": m, "theta": s.theta, "min_eigenvalue": s.min_eigenvalue, "negative_directions": s.negative_directions,
             "stable": s.stable, "phase_eigenvalue": s.phase_eigenvalue, "eigenvalues": " ".join(f"{v:.10g}" for v in s.eigenvalues)}
            for m, specs in spectra.items() for s in specs]
    write_csv(out / "bloch.csv", rows, CSV_COLUMNS)
    write_json(out / "bloch.json", summary)
    from ..plotting.bloch import spectrum_figure

    save_figure(spectrum_figure(spectra, summary), out / "bloch.png")
    return summary


def mesh_check(problem: AxonProblem, spectra: dict, thetas, out, progress=None) -> dict | None:
    """The families of ``spectra`` other than m = 0 with negative directions, solved again on the state at the same mu
    continued on the mesh ``h / sqrt(2)`` (into ``out``): per family its negative directions and smallest eigenvalues
    there, and the verdict: ``"vanished"`` (none on the finer mesh: the coarser mesh's were a resolution limit of the
    thin necks, ``docs/derivations.md``), ``"confirmed"`` (as many at every theta, each smallest eigenvalue within 10 %)
    or ``"unresolved"``.  None if no family has negative directions."""
    flagged = [key for key, specs in spectra.items() if key != 0 and any(s.negative_directions for s in specs)]
    if not flagged:
        return None
    disc = dataclasses.replace(problem.disc, h=problem.disc.h / math.sqrt(2.0))
    mu = float(problem.mu.value)
    finer = cell_state(problem.axon, mu, out, problem.domain.k, disc, progress=progress)
    finer.mu.value = mu
    again = bloch_spectra(finer, thetas, [key for key in flagged if key != "torsion"], torsion="torsion" in flagged)
    families = {}
    for key in flagged:
        coarse, fine = spectra[key], again[key]
        negative = [s.negative_directions for s in fine]
        close = all(abs(f.min_eigenvalue / c.min_eigenvalue - 1) < 0.1 for c, f in zip(coarse, fine) if c.negative_directions)
        verdict = ("vanished" if not any(negative) else
                   "confirmed" if negative == [s.negative_directions for s in coarse] and close else "unresolved")
        families[str(key)] = {"negative_directions": negative, "min_eigenvalue": [s.min_eigenvalue for s in fine],
                              "verdict": verdict}
    return {"h": disc.h, "dofs": finer.dofs, "delta_r": finer.delta_r(), "families": families}


def _none(v):
    return None if v is None or not np.isfinite(v) else float(v)
