"""Reproduce the paper in one call: every figure with data (Figs. 3-8), the animation, the
tables behind them and a report that checks the paper's statements (``report``).

The work is a list of steps; each writes its tables and figures into the output folder and
its results to ``data/<step>.json``.  A finished step is not redone, an interrupted
post-buckling run resumes from its checkpoint: calling ``reproduce`` again on the same
folder continues where it stopped.  ``QUICK`` is a reduced plan (coarse mesh, coarser
grids) that runs in a few minutes; ``FULL`` uses the paper's mesh.
"""

from __future__ import annotations

import json
import math
import platform
import time
from dataclasses import asdict, dataclass
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np

from .. import paper
from ..basestate import BaseState
from ..continuation import has_checkpoint
from ..io import save_figure, write_csv, write_json
from ..linear import critical_map, critical_point, marginal_mu, printed_marginal_mu
from ..model import Axon, Mode
from ..parameters import DEFAULT_H, PORO_DEFAULTS
from ..runfolder import RunFolder
from .figures import azimuthal_k, azimuthal_roots, azimuthal_stem, marginal_panels, mode_figures

__all__ = ["Plan", "QUICK", "FULL", "reproduce", "software_versions"]


@dataclass(frozen=True)
class Plan:
    """What a reproduction computes; ``expected_minutes`` is measured on a 2-core machine."""

    name: str
    h: float  # FEM mesh of the post-buckling runs
    pitchfork_h: float  # FEM mesh of the perfect-axon pitchfork fit
    map_rho: tuple  # (start, stop, count) for Fig. 4
    map_lambda_a: tuple
    curve_points: int  # k samples per marginal curve (Fig. 3)
    azimuthal_points: int  # k samples per non-axisymmetric check
    mu_max: float = 2000.0
    save_at: tuple = (1000.0, 2000.0)
    tension_lambda_a: tuple = (0.3, 1.0, 8)  # (start, stop, count) of the regime map (rho = 0.9)
    tension_mus: tuple = (2.0, 20.0, 300.0)  # its rows: the fixed stiffness ratios
    strain_grid: tuple = (0.3, 1.0, 8)  # (start, stop, count) of lambda_theta and of lambda_z (rho = 0.9, Gamma = 0)
    capillary_length: float = 30.0  # the tethered axon of the capillary FEM run (units of Ro)
    capillary_h: float = 0.3
    error_rho: float = 0.9  # the discretisation-error table: its axon (lambda_a = paper.LAMBDA_FEM) ...
    error_hs: tuple = (0.1, 0.0707)  # ... its meshes ...
    error_augmentations: tuple = (1.0,)  # ... its formulations (1: this package's augmented term; 0: the paper's plain P2/P0) ...
    error_mus: tuple = (700.0, 2000.0)  # ... and where it reads Delta r
    criticality_h: float = 0.2  # the mesh of the normal forms and the tricritical tension (issue 21)
    criticality_gammas: tuple = (0.0, 200.0, 11)  # (start, stop, count): the tensions scanned for it (rho 0.9)
    states_length: float = 19.0  # every state of a tethered axon (issue 22): its length (rho 0.9, lambda_a = LAMBDA_FEM) ...
    states_mu: float = 800.0  # ... the stiffness ratio ...
    states_h: float = 0.3  # ... the mesh ...
    states_steps: int = 12  # ... and the values of mu of the deflated continuation (0: no such step)
    bending_hs: tuple = (0.1, 0.0707)  # the bending and ovalling of beaded states (issue 24): the meshes (runs of error_hs) ...
    bending_mus: tuple = (2000.0,)  # ... the states of those runs ...
    bending_thetas: tuple = (0.0, math.pi / 2, math.pi)  # ... and the Bloch phases of m = 1 (m = 2 and the torsion: theta = 0)
    drained_poissons: tuple = (0.0, 0.2, 0.3, 0.4, 0.45, 0.46, 0.49)  # the drained axoplasm's Poisson ratios (issue 23; rho 0.9)
    poro_h: float = 0.2  # the poroelastic cell in time (issue 23; rho 0.9, nu = poro_poisson): its mesh (0: no such step)
    poro_poisson: float = PORO_DEFAULTS["poisson"]
    poro_t_end: float = 10.0  # ... and the end of its march (tau)
    poro_rates: tuple = (0.01, 100.0)  # ... and a slow and a fast depolymerisation of its network, from 0.8 mu_d (1/tau; (): none)
    poro_osmotic: float = 2.0  # ... and at 0.8 mu_d an osmotic bath: its beading step, and a march after this many times it (0: none)
    plain_ds: float = 0.02  # the largest step of the plain P2/P0 runs (with 0.2 they leave the beaded branch past the onset)
    frames: int = 60  # frames of each animation
    expected_minutes: float = 0.0


QUICK = Plan("quick", h=DEFAULT_H, pitchfork_h=0.2, map_rho=(0.7, 0.95, 11), map_lambda_a=(0.2, 0.6, 9), curve_points=120,
             azimuthal_points=40, expected_minutes=6)
FULL = Plan("full", h=paper.PAPER_H, pitchfork_h=0.05, map_rho=(0.7, 0.95, 26), map_lambda_a=(0.2, 0.6, 21), curve_points=200,
            azimuthal_points=150, tension_lambda_a=(0.2, 1.0, 17), tension_mus=(2.0, 5.0, 20.0, 50.0, 300.0), strain_grid=(0.3, 1.0, 15),
            capillary_length=40.0, capillary_h=0.2, poro_h=0.1, error_hs=(0.1, 0.05, 0.0354, 0.025), error_augmentations=(1.0, 0.0),
            criticality_h=0.1, states_length=40.0, states_h=0.2, states_steps=16, bending_hs=(0.1, 0.05),
            bending_mus=(700.0, 2000.0), bending_thetas=tuple(np.linspace(0.0, math.pi, 5)), expected_minutes=70)

#: The axon of the capillary FEM run (weak activity) and the end of its continuation in Gamma.
CAPILLARY_AXON, CAPILLARY_GAMMA = Axon(0.9, 0.9, mu=2.0), 8.0
#: Physical scenarios of the tension section: Ro, cortex thickness, membrane tensions, axoplasm moduli.
UNITS_AXON = ("0.5um", "50nm", 0.5)
UNITS_TENSIONS = ("10pN/um", "50pN/um")
UNITS_MODULI = ("1kPa", "100Pa", "10Pa", "1Pa")


def software_versions() -> dict:
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for name in ("axonbeading", "numpy", "scipy", "matplotlib", "pint", "dolfinx-solver-real", "fenics-dolfinx", "fenics-ufl"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            pass
    try:
        import dolfinx_solver  # noqa: F401
        from petsc4py import PETSc
        from slepc4py import SLEPc

        out["PETSc"] = ".".join(map(str, PETSc.Sys.getVersion()))
        out["SLEPc"] = ".".join(map(str, SLEPc.Sys.getVersion()))
    except ImportError:
        pass
    return out


def _figure(fig, out, stem):
    import matplotlib.pyplot as plt

    files = [save_figure(fig, out / "figures" / f"{stem}.{ext}") for ext in ("png", "pdf")]
    plt.close(fig)
    return [str(f.relative_to(out)) for f in files]


# -- steps ---------------------------------------------------------------------------------------
def step_linear(plan: Plan, out: Path, progress) -> dict:
    """Fig. 3 (marginal curves), critical points, mode shapes, the printed eq. (A12), lambda_a = 1."""
    from ..plotting.linear import plot_marginal_curves

    panels, crit = marginal_panels(np.linspace(0.01, 2.0, plan.curve_points))
    rows, curves = [], []
    for title in panels:
        rows += [cp.to_dict() for cp in crit[title]]
        for c in panels[title]:
            curves += [{**c.axon.parameters(), "k": float(kk), "mu": float(m)} for kk, m in zip(c.k, c.mu)]
        progress()
    write_csv(out / "tables" / "critical_points.csv", rows, ["rho", "lambda_a", "m", "k_cr", "mu_cr", "wavelength", "regime"])
    write_csv(out / "tables" / "marginal_curves.csv", curves, ["rho", "lambda_a", "k", "mu"])
    files = _figure(plot_marginal_curves(panels, crit), out, "fig3_marginal_curves")
    for stem, fig in mode_figures().items():
        files += _figure(fig, out, stem)
    # finite critical wavelength: mu(k) rises again as k -> 0 (no long-wave instability)
    small_k = [{"rho": r["rho"], "lambda_a": r["lambda_a"], "mu_k0.02": marginal_mu(Axon(r["rho"], r["lambda_a"]), Mode(0.02)),
                "mu_cr": r["mu_cr"]} for r in rows]
    # eq. (A12) as printed (drops rho) against the derived condition, rho = 0.8, lambda_a = 0.5
    kk = np.linspace(0.3, 2.0, 341)
    mp = printed_marginal_mu(paper.fem_axon(0.8), Mode(kk))
    i = int(np.nanargmin(mp))
    printed = {"k": float(kk[i]), "mu": float(mp[i])}
    progress()
    return {"critical_points": rows, "small_k": small_k, "printed_a12": printed,
            "lambda_a_1_stable": all(critical_point(Axon(rho, 1.0)).k_cr is None for rho in paper.FIGURE_RHOS),
            "files": files}


def step_map(plan: Plan, out: Path, progress) -> dict:
    """Fig. 4: k_cr and mu_cr over (rho, lambda_a); linearity of k_cr in rho."""
    from ..plotting.linear import plot_critical_map

    rho = np.linspace(*plan.map_rho[:2], int(plan.map_rho[2]))
    lam = np.linspace(*plan.map_lambda_a[:2], int(plan.map_lambda_a[2]))
    cm = critical_map(rho, lam)
    write_csv(out / "tables" / "critical_map.csv", cm.rows(), cm.columns)
    files = _figure(plot_critical_map(cm), out, "fig4_critical_map")
    dev = []  # largest relative distance of k_cr(rho) from its least-squares line, per lambda_a
    for j in range(len(lam)):
        ok = np.isfinite(cm.k_cr[:, j])
        if ok.sum() >= 3:
            c = np.polyfit(rho[ok], cm.k_cr[ok, j], 1)
            dev.append(float(np.max(np.abs(cm.k_cr[ok, j] / np.polyval(c, rho[ok]) - 1))))
    mono = bool(np.all(np.diff(cm.mu_cr, axis=1)[np.isfinite(np.diff(cm.mu_cr, axis=1))] > 0))
    in_datar = [(float(r), float(la)) for (i, r) in enumerate(rho) for (j, la) in enumerate(lam)
                if abs(cm.wavelength[i, j] - paper.DATAR_WAVELENGTH[0]) <= paper.DATAR_WAVELENGTH[1]]
    progress()
    return {"rho": rho.tolist(), "lambda_a": lam.tolist(), "status": cm.counts(),
            "k_cr_range": [float(np.nanmin(cm.k_cr)), float(np.nanmax(cm.k_cr))],
            "wavelength_range": [float(np.nanmin(cm.wavelength)), float(np.nanmax(cm.wavelength))],
            "mu_cr_increasing_with_lambda_a": mono, "k_cr_line_deviation": max(dev) if dev else None,
            "datar_points": in_datar, "points": int(cm.k_cr.size), "files": files}


def step_azimuthal(plan: Plan, out: Path, progress) -> dict:
    """Non-axisymmetric modes m = 1, 2, 3: the largest real neutral mu over k, for the figures' parameters."""
    from ..plotting.linear import plot_azimuthal

    k = azimuthal_k(plan.azimuthal_points)
    figure_axon = paper.fem_axon(0.8)
    rows, figure_roots = [], {}
    for rho in paper.FIGURE_RHOS:
        for axon in paper.figure_axons(rho):
            for m, roots in azimuthal_roots(axon, k, paper.MODES_M).items():
                rows.append({**axon.parameters(), "m": m, "largest_neutral_mu": float(np.nanmax(roots)), "k_samples": len(k)})
                if axon == figure_axon:
                    figure_roots[m] = roots
        progress()
    figure_roots = {**azimuthal_roots(figure_axon, k, (0,)), **figure_roots}
    write_csv(out / "tables" / "azimuthal.csv", rows, ["rho", "lambda_a", "m", "largest_neutral_mu", "k_samples"])
    files = _figure(plot_azimuthal(k, figure_roots, figure_axon), out, azimuthal_stem(figure_axon))
    return {"rows": rows, "stable": all(r["largest_neutral_mu"] <= 0 for r in rows), "files": files}


def step_postbuckle(plan: Plan, out: Path, progress, rho: float) -> dict:
    """One FEM continuation mu = 1 -> mu_max at k_cr (resumes an interrupted run)."""
    from ..fem.forms import Discretisation
    from .postbuckle import run_postbuckle

    run_dir = out / "runs" / f"rho{rho:g}"
    summary = run_postbuckle(paper.fem_axon(rho), run_dir, disc=Discretisation(h=plan.h), mu_max=plan.mu_max,
                             resume=has_checkpoint(run_dir), save_at=plan.save_at, progress=progress, land_on=plan.error_mus)
    if summary["error"]:
        raise RuntimeError(summary["error"])
    folder = RunFolder(run_dir)
    branch = folder.columns()
    below = branch["mu"] < 0.9 * summary["linear_mu"]
    final = {key: float(branch[key][-1]) for key in ("mu", "delta_r", "energy_ratio", "cortex_bulge", "cortex_neck")}
    return {"summary": summary, "final": final, "stable_all": bool(np.all(branch["stable"])),
            "energy_error_below_onset": float(np.max(np.abs(branch["energy_ratio"][below] - 1))) if below.any() else None,
            "dofs": folder.dofs(),
            "run_dir": str(run_dir.relative_to(out))}


def step_pitchfork(plan: Plan, out: Path, progress) -> dict:
    """Supercritical pitchfork: exponent of Delta r ~ (mu - mu_c)^beta (perfect axon, branch switching)."""
    from .onset import pitchfork_fit

    res = pitchfork_fit(paper.fem_axon(0.8), plan.pitchfork_h, out / "runs" / "pitchfork_rho0.8")
    progress()
    return res


def step_criticality(plan: Plan, out: Path, progress) -> dict:
    """Beyond the paper (issue 21): the normal form at the FEM onset of the figures' cells (k_cr), and at rho 0.9 the
    tension where the onset turns abrupt, with the FEM states at fixed amplitude on both sides of it."""
    from ..fem.forms import Discretisation
    from .onset import bifurcation_point, fixed_amplitude_states, tricritical_tension

    disc = Discretisation(h=plan.criticality_h)
    cells = [{**paper.fem_axon(rho).parameters(), **bifurcation_point(paper.fem_axon(rho), "critical", disc, normal_form=True)}
             for rho in paper.FIGURE_RHOS]
    progress()
    axon = paper.fem_axon(0.9)
    tri = tricritical_tension(axon, np.linspace(*plan.criticality_gammas[:2], int(plan.criticality_gammas[2])), disc=disc)
    progress()
    sides = []
    if tri["gamma_t"] is not None:
        g_t, g_end = tri["gamma_t"], tri["gamma_end"]
        for gamma in (g_t - 3.0, g_t + 0.5 * ((g_end if g_end is not None else g_t + 2.0) - g_t)):
            s = fixed_amplitude_states(axon.replace(gamma=gamma), "critical", disc, [0.01, 0.02])
            sides.append({"gamma": gamma, "b": s["b"], "mu_c": s["mu_c"], "predicted": s["predicted"],
                          "extrapolated": s["extrapolated"], "mu": [r["mu"] for r in s["rows"]]})
    progress()
    return {"h": plan.criticality_h, "cells": cells, "lambda_a": axon.lambda_theta, "rho": axon.rho,
            "gamma_t": tri["gamma_t"], "mu_t": tri["mu_t"], "k_t": tri["k_t"], "gamma_end": tri["gamma_end"],
            "scan": [{"gamma": r["gamma"], "b": r["coefficient"], "mu_c": r["mu_c"]} for r in tri["rows"]], "sides": sides}


def step_states(plan: Plan, out: Path, progress) -> dict:
    """Beyond the paper (issue 22): every state of a tethered axon at ``plan.states_mu`` by deflated continuation
    (``workflows.states.find_states``), with its bifurcation diagram; resumed from its checkpoint if interrupted."""
    import shutil

    from .states import find_states

    run_dir = out / "runs" / "states"
    summary = find_states(paper.fem_axon(0.9).replace(mu=plan.states_mu), plan.states_length, run_dir, h=plan.states_h,
                          steps=plan.states_steps, resume=True)
    files = []
    for stem in ("bifurcation_diagram", "states"):
        target = out / "figures" / f"states_{stem}.png"
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(run_dir / f"{stem}.png", target)
        files.append(str(target.relative_to(out)))
    progress()
    return {**{k: summary[k] for k in ("rho", "lambda_a", "mu", "length", "h", "steps", "dofs", "thresholds",
                                       "expected_bifurcating", "beaded_found", "states", "branches", "ground_state")},
            "run_dir": str(run_dir.relative_to(out)), "files": files}


def step_discretisation(plan: Plan, out: Path, progress) -> dict:
    """The discretisation error of the FEM numbers: the onset and Delta r at ``plan.error_mus`` of the axon
    ``(plan.error_rho, LAMBDA_FEM)`` on every mesh of ``plan.error_hs``, with every formulation of
    ``plan.error_augmentations``.  The run of the post-buckling step is reused where it is the same run.

    The plain P2/P0 runs (augmentation 0) go without the stability and with steps of at most ``plan.plain_ds``:
    with the default step the predictor past the onset lands nearer the unstable near-straight branch, which Newton
    then follows (Delta r ~ 2e-4 at mu = 2000 on every mesh tried).  Where such a run stops (Newton fails on the
    plain branch) the point reached is recorded and the values beyond it are missing.  That point is set by the steps,
    not by the branch (at h = 0.3: mu = 621 with the engine's rules before issue 20, 579 with today's, 700 and beyond
    with the old step control alone), so these runs keep the rules they were measured with (``before_issue_20``)."""
    from ..fem.forms import Discretisation
    from .postbuckle import delta_r_at, run_postbuckle

    rows = []
    for c in plan.error_augmentations:
        for h in plan.error_hs:
            run_dir, reused = discretisation_run(plan, out, h, c)
            if reused:  # done by step_postbuckle, same parameters
                summary = RunFolder(run_dir).summary()
            else:
                summary = run_postbuckle(paper.fem_axon(plan.error_rho), run_dir, disc=Discretisation(h=h, augmentation=c),
                                         mu_max=max(plan.error_mus), resume=has_checkpoint(run_dir), eigenvalues=c > 0,
                                         ds=0.2 if c > 0 else plan.plain_ds, land_on=plan.error_mus,
                                         engine_rules="current" if c > 0 else "before_issue_20")
                if summary["error"] and c > 0:
                    raise RuntimeError(summary["error"])
            branch = RunFolder(run_dir).columns()
            rows.append({"h": h, "augmentation": c, "dofs": summary["dofs"], "onset_mu": summary["onset_mu"],
                         "linear_mu": summary["linear_mu"], "mu_reached": summary["mu_reached"],
                         "delta_r_reached": summary["delta_r_final"],
                         **{f"delta_r_{mu:g}": delta_r_at(branch["mu"], branch["delta_r"], mu) for mu in plan.error_mus},
                         "run_dir": str(run_dir.relative_to(out))})
            progress()
    write_csv(out / "tables" / "discretisation.csv", rows, list(rows[0]))
    return {"rho": plan.error_rho, "lambda_a": paper.LAMBDA_FEM, "mus": list(plan.error_mus), "rows": rows}


def discretisation_run(plan: Plan, out: Path, h: float, augmentation: float) -> tuple[Path, bool]:
    """The run folder of the discretisation step on the mesh ``h`` with the ``augmentation``, and whether it is the
    post-buckling step's run (the same run, reused) rather than ``runs/discretisation/h<h>_c<c>``."""
    if augmentation == 1.0 and h == plan.h and plan.error_rho in paper.FIGURE_RHOS and max(plan.error_mus) <= plan.mu_max:
        return out / "runs" / f"rho{plan.error_rho:g}", True
    return out / "runs" / "discretisation" / f"h{h:g}_c{augmentation:g}", False


def step_bending(plan: Plan, out: Path, progress) -> dict:
    """Beyond the paper (issue 24): do beaded axons bend, ovalise or twist?  The Bloch spectra of the families m = 1
    (bending, over ``plan.bending_thetas``), m = 2 (ovalling, theta = 0: its band is flat to 1e-4) and the torsion
    (theta = 0) of the beaded states at ``plan.bending_mus`` of the discretisation step's runs on every mesh of
    ``plan.bending_hs`` (the axon ``(plan.error_rho, LAMBDA_FEM)`` at k_cr): the negative directions (exact, inertia)
    and the smallest eigenvalue of each family on each mesh."""
    from .bloch import bloch_spectra, state_from_run

    if not set(plan.bending_hs) <= set(plan.error_hs):
        raise ValueError(f"bending_hs {plan.bending_hs} must be meshes of error_hs {plan.error_hs}")
    rows = []
    for h in plan.bending_hs:
        run_dir, _ = discretisation_run(plan, out, h, 1.0)
        for mu in plan.bending_mus:
            problem = state_from_run(run_dir, mu)
            row = {"h": h, "mu": mu, "delta_r": problem.delta_r(), "dofs": problem.dofs}
            spectra = {**bloch_spectra(problem, plan.bending_thetas, (1,), n=2),
                       **bloch_spectra(problem, (0.0,), (2,), n=2, torsion=True)}
            for key, specs in spectra.items():
                lowest = [sp.min_eigenvalue for sp in specs]
                row[f"negative_{key}"] = sum(sp.negative_directions for sp in specs)
                row[f"min_{key}"] = min(lowest)
                row[f"theta_min_{key}"] = specs[int(np.argmin(lowest))].theta
            rows.append(row)
            progress()
    write_csv(out / "tables" / "bending.csv", rows, list(rows[0]))
    return {"rho": plan.error_rho, "lambda_a": paper.LAMBDA_FEM, "hs": list(plan.bending_hs), "mus": list(plan.bending_mus),
            "thetas": [float(t) for t in plan.bending_thetas], "rows": rows}


def step_figures(plan: Plan, out: Path, progress) -> dict:
    """Figs. 5-8 and the animations from the two post-buckling runs."""
    from .postbuckle import postbuckle_figures

    files, _ = postbuckle_figures([out / "runs" / f"rho{rho:g}" for rho in paper.FIGURE_RHOS], out / "figures", plan.frames)
    progress()
    return {"files": [str(Path(f).relative_to(out)) for f in files]}


def step_tension(plan: Plan, out: Path, progress) -> dict:
    """Surface tension (beyond the paper): the Rayleigh-Plateau limit Gamma = 6 by two methods, the regime map,
    physical tensions and moduli, and the capillary regime on a long tethered axon (FEM) against the Maxwell construction."""
    from ..linear import collocation
    from ..linear.critical import parameter_map
    from ..linear.general import marginal_values
    from ..plotting.linear import plot_critical_map
    from ..units import predict
    from .capillary import capillary_figure, run_capillary

    cyl = Axon(0.8, 1.0, mu=1.0)
    cp = critical_point(cyl, solve_for="gamma")
    ks = [0.05, 0.3, 0.6]
    impedance = marginal_values(cyl, Mode(np.array(ks)), "gamma").tolist()
    colloc = [float(collocation.neutral_values(cyl, Mode(k), "gamma", n_core=24, n_cortex=40, v_max=1e4)[0]) for k in ks]
    mora = {"gamma_cr": cp.gamma_cr, "k_cr": cp.k_cr, "regime": cp.regime, "k": ks, "impedance": impedance, "collocation": colloc}
    progress()
    lam = np.linspace(*plan.tension_lambda_a[:2], int(plan.tension_lambda_a[2]))
    cm = parameter_map(("mu", plan.tension_mus), ("lambda_a", lam), {"rho": 0.9}, solve_for="gamma")
    write_csv(out / "tables" / "regime_map.csv", cm.rows(), cm.columns)
    files = _figure(plot_critical_map(cm), out, "regime_map")
    regime = [{"mu": float(mu), "lambda_a": float(la), "gamma_cr": float(cm.value_cr[i, j]), "k_cr": float(cm.k_cr[i, j]),
               "regime": str(cm.regime[i, j]), "status": str(cm.status[i, j])}
              for i, mu in enumerate(plan.tension_mus) for j, la in enumerate(lam)]
    strain = np.linspace(*plan.strain_grid[:2], int(plan.strain_grid[2]))
    am = parameter_map(("lambda_theta", strain), ("lambda_z", strain), {"rho": 0.9})
    write_csv(out / "tables" / "anisotropy_map.csv", am.rows(), am.columns)
    files += _figure(plot_critical_map(am), out, "anisotropy_map")
    i_half = int(np.argmin(np.abs(strain - 0.5)))
    anisotropy = {"lambda": strain.tolist(), "hoop_half": {"lambda_theta": float(strain[i_half]),
                  "by_lambda_z": [{"lambda_z": float(lz), "mu_cr": float(am.mu_cr[i_half, j]), "k_cr": float(am.k_cr[i_half, j])}
                                  for j, lz in enumerate(strain)]},
                  "axial_only_stable": bool(np.all(am.status[strain >= 0.8 - 1e-12, :] == "stable")),
                  # sign of the net axial force (proportional to mu at Gamma = 0): < 0 is compression of the tethered axon
                  "compressed_unstable": int(sum(BaseState.of(Axon(0.9, lambda_theta=lt, lambda_z=lz, mu=1.0)).axial_force() < 0
                                                 for i, lt in enumerate(strain) for j, lz in enumerate(strain)
                                                 if am.status[i, j] == "ok")),
                  "counts": am.counts()}
    progress()
    physical = []
    radius, cortex, la = UNITS_AXON
    for tension in UNITS_TENSIONS:
        for mu_i in UNITS_MODULI:
            r = predict(radius, cortex, la, mu_axoplasm=mu_i, tension=tension)
            physical.append({"tension": tension, "mu_axoplasm": mu_i, "gamma": r.gamma, "mu_cr": r.mu_cr, "k_cr": r.k_cr,
                             "mu_long_wave": r.mu_long_wave, "capillary_possible": r.gamma > 6 * r.rho**2})
    free = predict(radius, cortex, la)
    progress()
    run_dir = out / "runs" / "capillary"
    summary = run_capillary(CAPILLARY_AXON, run_dir, plan.capillary_length, CAPILLARY_GAMMA, h=plan.capillary_h,
                            resume=has_checkpoint(run_dir))
    if summary["error"]:
        raise RuntimeError(summary["error"])
    files += [str(f.relative_to(out)) for f in capillary_figure(run_dir, out / "figures" / "capillary")]
    progress()
    return {"mora": mora, "regime_map": regime, "anisotropy": anisotropy, "physical": physical, "mu_cr_free": free.mu_cr, "rho_units": free.rho,
            "units_axon": list(UNITS_AXON),
            "capillary": summary, "capillary_run_dir": str(run_dir.relative_to(out)), "files": files}


def step_drained(plan: Plan, out: Path, progress) -> dict:
    """A drained axoplasm (issue 23, beyond the paper): the long-time thresholds of the paper's axon (rho 0.9, lambda_a =
    ``paper.LAMBDA_FEM``) against the drained Poisson ratio (``Axon.poisson``), the limit nu -> 1/2 against the undrained
    (the paper's) critical point, and the collocation route against the Bessel route at one k and every drained ratio."""
    from ..linear import collocation, neutral_mus

    axon = Axon(0.9, paper.LAMBDA_FEM)
    undrained = critical_point(axon)
    limit = critical_point(axon.replace(poisson=0.5 - 1e-12))
    rows, k_check, worst = [], undrained.k_cr, 0.0
    for nu in plan.drained_poissons:
        drained = axon.replace(poisson=nu)
        cp = critical_point(drained)
        bessel = neutral_mus(drained, Mode(np.array([k_check])))[0]
        bessel = bessel[np.isfinite(bessel)]
        colloc = collocation.neutral_values(drained, Mode(k_check), v_max=1e6, v_min=-1e6)
        worst = max(worst, float(np.max(np.abs(colloc / bessel - 1))) if bessel.size == colloc.size else math.inf)
        rows.append({"poisson": nu, "k_cr": cp.k_cr, "mu_cr": cp.mu_cr, "regime": cp.regime,
                     "ratio": cp.mu_cr / undrained.mu_cr, "mu_at_k_check": float(marginal_mu(drained, Mode(np.array([k_check])))[0])})
    write_csv(out / "tables" / "drained.csv", rows, list(rows[0]))
    progress()
    return {"rho": axon.rho, "lambda_a": axon.lambda_a, "undrained": {"k_cr": undrained.k_cr, "mu_cr": undrained.mu_cr},
            "limit": {"k_cr": limit.k_cr, "mu_cr": limit.mu_cr}, "rows": rows, "k_check": k_check, "routes_worst": worst}


def step_poro(plan: Plan, out: Path, progress) -> dict:
    """The poroelastic axoplasm in time (issue 23, beyond the paper): the paper's cell (rho 0.9, lambda_a =
    ``paper.LAMBDA_FEM``, k_cr) with a network of Poisson ratio ``poro_poisson``, marched from its undrained to its drained
    response at the geometric mean of its two thresholds (``workflows.poro.run_poro``), and the sign of its FEM growth rate
    at 0.99 and 1.01 times the drained linear threshold (the zero between them against the linear value); then the
    same cell from 0.8 times its drained threshold with its network depolymerising (exponentially) at each rate of
    ``poro_rates``: when it beads (the march ends at Delta r = 0.1), against the times its two thresholds are crossed;
    with ``poro_osmotic`` the cell at 0.8 times its drained threshold in an osmotic bath: the step that beads it by
    collocation (``linear.swollen``) against the zero of the FEM's growth rate at ``(1 -+ 0.002)`` times it, and a march
    after ``poro_osmotic`` times that step."""
    from ..damage import Depolymerisation
    from ..linear.swollen import swollen_neutral_values
    from ..swelling import osmotic_maximum
    from .poro import fem_threshold, run_poro, swollen_growth_rate

    axon = Axon(0.9, paper.LAMBDA_FEM, poisson=plan.poro_poisson)
    run_dir = out / "runs" / "poro"
    summary = run_poro(axon, run_dir, h=plan.poro_h, t_end=plan.poro_t_end, frames=plan.frames)
    progress()
    zero, rates = fem_threshold(axon, summary["k"], plan.poro_h)
    progress()
    depolymerised = []
    for r in plan.poro_rates:
        s = run_poro(axon, out / "runs" / f"poro_rate{r:g}", h=plan.poro_h, depolymerisation=Depolymerisation(r), stop_delta_r=0.1,
                     frames=0)
        depolymerised.append({**{key: s[key] for key in ("depolymerisation_rate", "mu", "onset_time", "drained_time", "undrained_time",
                                                      "delta_r_final", "steps", "error")},
                              "mu_onset": s["mu_onset"],
                              "run_dir": str((out / "runs" / f"poro_rate{r:g}").relative_to(out))})
        progress()
    osmotic = None
    if plan.poro_osmotic:
        k = summary["k"]
        bathed = axon.replace(mu=0.8 * marginal_mu(axon, Mode(k)))
        roots = swollen_neutral_values(bathed, Mode(k), "dpi", (0.0, 0.999 * osmotic_maximum(bathed)[1]), 21)
        dpi_c = float(roots[0]) if roots.size else None
        osmotic = {"mu": bathed.mu, "k": k, "h": plan.poro_h, "collocation": dpi_c}
        if dpi_c is not None:
            fem = [swollen_growth_rate(bathed, k, f * dpi_c, plan.poro_h)[0] for f in (0.998, 1.002)]
            osmotic.update(fem_rates=fem, fem=dpi_c * (0.998 + 0.004 * fem[0] / (fem[0] - fem[1])))
            progress()
            bath_dir = out / "runs" / "poro_osmotic"
            s = run_poro(bathed, bath_dir, k=k, h=plan.poro_h, osmotic=plan.poro_osmotic * dpi_c, frames=0)
            osmotic["march"] = {key: s[key] for key in ("osmotic", "swollen_growth_rate", "onset_time", "delta_r_final", "t_final",
                                                        "water_final", "swelling_equilibrium", "swelling_time", "steps", "error")}
            osmotic["run_dir"] = str(bath_dir.relative_to(out))
        progress()
    return {"rho": axon.rho, "lambda_a": axon.lambda_a, "summary": summary, "rates": list(rates), "fem_threshold": zero,
            "run_dir": str(run_dir.relative_to(out)), "depolymerised": depolymerised, "osmotic": osmotic}


def _steps(plan):
    steps = [("linear", step_linear, 3), ("map", step_map, 1), ("azimuthal", step_azimuthal, 2), ("tension", step_tension, 5),
             ("drained", step_drained, 1)]
    steps += [("poro", step_poro, 2 + len(plan.poro_rates) + (2 if plan.poro_osmotic else 0))] if plan.poro_h else []
    steps += [(f"postbuckle_rho{rho:g}", lambda p, o, g, rho=rho: step_postbuckle(p, o, g, rho), None) for rho in paper.FIGURE_RHOS]
    steps += [("discretisation", step_discretisation, len(plan.error_hs) * len(plan.error_augmentations)),
              ("pitchfork", step_pitchfork, 1), ("criticality", step_criticality, 3)]
    steps += [("bending", step_bending, len(plan.bending_hs) * len(plan.bending_mus))] if plan.bending_mus else []
    steps += [("states", step_states, 1)] if plan.states_steps else []
    steps += [("figures", step_figures, 1)]
    return steps


def reproduce(out, plan: Plan = QUICK, log=print, bar=None) -> dict:
    """Run (or continue) every step of ``plan`` into ``out`` and write ``report.md`` / ``report.html``.

    ``log(text)`` receives one line per step; ``bar(name, total)`` returns a progress
    callback (``None``: silent).  Returns ``{step: results}``.
    """
    from .report import write_report

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    plan_file = out / "data" / "plan.json"
    settings = {k: v for k, v in json.loads(json.dumps(asdict(plan))).items() if k != "expected_minutes"}
    if plan_file.exists():
        saved = json.loads(plan_file.read_text())
        saved.pop("expected_minutes", None)
        if saved != settings:
            raise ValueError(f"{out} holds a '{saved.get('name')}' reproduction with other settings; use another --out")
    else:
        write_json(plan_file, settings)
    results, timings = {}, {}
    for name, func, total in _steps(plan):
        cache = out / "data" / f"{name}.json"
        if cache.exists():
            saved = json.loads(cache.read_text())
            results[name], timings[name] = saved["results"], saved["seconds"]
            log(f"{name}: done before ({saved['seconds']:.1f} s), kept")
            continue
        t = time.perf_counter()
        tick = bar(name, total) if bar else (lambda *a: None)
        try:
            results[name] = func(plan, out, tick)
        finally:
            getattr(tick, "close", lambda: None)()
        timings[name] = time.perf_counter() - t
        write_json(cache, {"results": results[name], "seconds": timings[name]})
        log(f"{name}: {timings[name]:.1f} s")
    files = write_report(out, plan, results, timings, software_versions())
    log(f"wrote {', '.join(str(f) for f in files)}")
    return results


def expected_duration(plan: Plan) -> str:
    return f"about {plan.expected_minutes:g} min on a 2-core machine" + (" (the FEM runs on the paper's mesh dominate)" if plan.name == "full" else "")

