"""The reproduction report: each quantitative statement of the paper beside the computed value.

``checks(results)`` turns the results of ``reproduce`` into rows ``(statement, paper, computed,
verdict)``; ``write_report`` writes ``report.md`` and a self-contained ``report.html`` (figures
inline as data URIs) with the tables, the figures, the errors found in the printed formulas, the
parameters, the software versions and the run times.
"""

from __future__ import annotations

import base64
import re
from dataclasses import asdict, dataclass
from datetime import datetime, timezone
from pathlib import Path

from .. import paper
from ..io import atomic_write_text
from ..parameters import DEFAULT_H

__all__ = ["Check", "checks", "write_report", "markdown_table", "html_document"]


@dataclass(frozen=True)
class Check:
    statement: str
    paper: str
    computed: str
    holds: bool | None  # None: not computed in this plan

    @property
    def verdict(self) -> str:
        return {True: "holds", False: "does not hold", None: "not checked"}[self.holds]


def _f(x, spec=".4g"):
    return "n/a" if x is None else format(x, spec)


def checks(results: dict) -> list[Check]:
    """The paper's statements checked against ``results`` (the dict returned by ``reproduce``)."""
    lin, cmap, azi = results["linear"], results["map"], results["azimuthal"]
    cps = lin["critical_points"]
    ks = [c["k_cr"] for c in cps]
    wl = [c["wavelength"] for c in cps]
    out = [
        Check("k_cr of the figures' parameters (rho = 0.8, 0.9; lambda_a = 0.2 ... 0.6)",
              f"in [{paper.K_RANGE[0]}, {paper.K_RANGE[1]}]", f"[{min(ks):.4f}, {max(ks):.4f}]; "
              f"whole map (rho {cmap['rho'][0]:g} ... {cmap['rho'][-1]:g}): [{cmap['k_cr_range'][0]:.4f}, {cmap['k_cr_range'][1]:.4f}]",
              paper.K_RANGE[0] <= min(ks) and max(ks) <= paper.K_RANGE[1]),
        Check("wavelength 2 pi / k_cr of the figures' parameters", f"{paper.WAVELENGTH_RANGE[0]} ... {paper.WAVELENGTH_RANGE[1]} Ro",
              f"{min(wl):.3f} ... {max(wl):.3f} Ro; whole map {cmap['wavelength_range'][0]:.3f} ... {cmap['wavelength_range'][1]:.3f} Ro",
              paper.WAVELENGTH_RANGE[0] <= min(wl) and max(wl) <= paper.WAVELENGTH_RANGE[1]),
    ]
    by_rho = {}
    for c in cps:
        by_rho.setdefault(c["rho"], []).append(c["mu_cr"])
    mono_fig = all(all(a < b for a, b in zip(v, v[1:])) for v in by_rho.values())
    out.append(Check("mu_cr falls as lambda_a falls (stronger contraction)", "yes",
                     f"monotone on the figures' parameters: {mono_fig}; on the {cmap['points']}-point map: "
                     f"{cmap['mu_cr_increasing_with_lambda_a']}", mono_fig and cmap["mu_cr_increasing_with_lambda_a"]))
    dev = cmap["k_cr_line_deviation"]
    out.append(Check("k_cr depends (about) linearly on rho", "\"appears to depend linearly\"",
                     f"k_cr(rho) within {_f(None if dev is None else 100 * dev, '.2g')} % of its least-squares line at every lambda_a",
                     None if dev is None else dev < 0.025))
    ratio = min(s["mu_k0.02"] / s["mu_cr"] for s in lin["small_k"])
    out.append(Check("finite critical wavelength (the elastic Rayleigh-Plateau instability has an infinite one)",
                     "finite k_cr", f"0 < k_cr for every unstable point; mu(k = 0.02) / mu_cr >= {ratio:.3g}: the marginal "
                     "curve rises again at long waves", ratio > 1 and min(ks) > 0))
    lo, hi = paper.DATAR_WAVELENGTH[0] - paper.DATAR_WAVELENGTH[1], paper.DATAR_WAVELENGTH[0] + paper.DATAR_WAVELENGTH[1]
    pts = cmap["datar_points"]
    lam_in = sorted({la for _, la in pts})
    out.append(Check("agreement with Datar et al. 2019 (PC12 neurites)", f"{paper.DATAR_WAVELENGTH[0]} +- {paper.DATAR_WAVELENGTH[1]} Ro",
                     f"{len(pts)} of {cmap['points']} map points predict a wavelength in [{lo:.3f}, {hi:.3f}] Ro"
                     + (f" (lambda_a = {', '.join(f'{v:.3g}' for v in lam_in)})" if lam_in else ""), bool(pts)))
    worst = max(r["largest_neutral_mu"] for r in azi["rows"])
    out.append(Check("non-axisymmetric modes (m = 1, 2, 3) are stable", "stable",
                     f"largest real neutral mu over k, rho, lambda_a: {worst:.3g} (no positive threshold)", azi["stable"]))
    out.append(Check("no beading without active contraction (lambda_a = 1)", "(implied)",
                     "stable for every mu" if lin["lambda_a_1_stable"] else "unstable", lin["lambda_a_1_stable"]))
    fem = [results.get(f"postbuckle_rho{rho:g}") for rho in paper.FIGURE_RHOS]
    if all(fem):
        rel = [f["summary"]["relative_difference"] for f in fem]
        out.append(Check("FEM thresholds match the linear analysis", "\"perfect match\"",
                         "; ".join(f"rho = {f['summary']['rho']:g}: {f['summary']['onset_mu']:.6g} vs {f['summary']['linear_mu']:.6g} "
                                   f"({r:+.1e})" for f, r in zip(fem, rel)), all(abs(r) < 5e-3 for r in rel)))
        out.append(Check("below onset the FEM state is the straight base state", "E_num/E_th = 1",
                         "max abs(E_num/E_th - 1) below 0.9 mu_cr on the imperfect mesh (amplitude 2.5e-5): "
                         + ", ".join(_f(f["energy_error_below_onset"], ".1e") for f in fem)
                         + " (the perfect axon gives 1 to 1e-9, tested)",
                         all(f["energy_error_below_onset"] is not None and f["energy_error_below_onset"] < 1e-6 for f in fem)))
        d8, d9 = (f["final"]["delta_r"] for f in fem)
        out.append(Check("Delta r/Ro grows faster for the larger rho despite its higher threshold", "rho = 0.9 above rho = 0.8",
                         f"Delta r/Ro at mu = {fem[0]['final']['mu']:.4g}: {d8:.4f} (rho = 0.8), {d9:.4f} (rho = 0.9)", d9 > d8))
        out.append(Check("the cortex is thinner at the bulges, thicker at the necks", "yes",
                         "; ".join(f"rho = {f['summary']['rho']:g}: {f['final']['cortex_bulge']:.4f} at the bulge, {f['final']['cortex_neck']:.4f} "
                                   f"at the neck (reference {1 - f['summary']['rho']:.2f})" for f in fem),
                         all(f["final"]["cortex_bulge"] < 1 - f["summary"]["rho"] < f["final"]["cortex_neck"] for f in fem)))
        out.append(Check("every computed state is stable (supercritical branch)", "(implied)",
                         ", ".join(f"rho = {f['summary']['rho']:g}: {'all stable' if f['stable_all'] else 'some unstable'}" for f in fem),
                         all(f["stable_all"] for f in fem)))
    ten = results.get("tension")
    if ten:
        mora, cap = ten["mora"], ten["capillary"]
        agree = max(abs(a / b - 1) for a, b in zip(mora["impedance"], mora["collocation"]))
        rising = all(a < b for a, b in zip(mora["impedance"], mora["impedance"][1:]))
        out.append(Check("the elastic Rayleigh-Plateau instability (Mora et al. 2010) has an infinite critical wavelength",
                         "Gamma > 6, k_cr = 0", f"homogeneous cylinder: Gamma_cr = {mora['gamma_cr']:.12g} at k_cr = {mora['k_cr']:g}; "
                         f"marginal Gamma(k) rising with k, impedance and collocation within {agree:.1e}",
                         mora["k_cr"] == 0 and abs(mora["gamma_cr"] - 6) < 1e-12 and rising and agree < 1e-8))
        radii = max(abs(cap["radius_bulge_error"]), abs(cap["radius_neck_error"]))
        out.append(Check("the capillary buckled state is a single localised swelling, not periodic beads (Sec. I)",
                         "localised (Xuan & Biggins 2017)", f"tethered axon, L = {cap['length']:g}: one neck and one bulge; "
                         f"radii {cap['radius_neck']:.5f}, {cap['radius_bulge']:.5f} against the Maxwell construction "
                         f"{cap['maxwell']['radius_neck']:.5f}, {cap['maxwell']['radius_bulge']:.5f} (within {radii:.1e}); "
                         f"subcritical (fold at Gamma = {cap['fold_gamma']:.5g} below the onset {cap['onset_gamma']:.5g})",
                         radii < 5e-3 and cap["fold_gamma"] is not None and cap["fold_gamma"] < cap["onset_gamma"]))
    pf = results.get("pitchfork")
    if pf:
        out.append(Check("supercritical pitchfork: Delta r ~ (mu - mu_c)^(1/2)", "continuous growth at onset",
                         f"fitted exponent {pf['beta']:.4f} over {pf['points']} points, mu/mu_c - 1 in "
                         f"[{pf['range'][0]:.1e}, {pf['range'][1]:.1e}] (perfect axon, h = {pf['h']:g})", abs(pf["beta"] - 0.5) < 0.05))
    cr = results.get("criticality")
    if cr:
        sides = cr["sides"]
        confirmed = len(sides) == 2 and all(m > sides[0]["mu_c"] for m in sides[0]["mu"]) and all(m < sides[1]["mu_c"] for m in sides[1]["mu"])
        out.append(Check("the onset is continuous: a supercritical pitchfork (normal form)", "supercritical",
                         "; ".join(f"rho = {c['rho']:g}: b = {c['coefficient']:.4g}, Delta r ~ {c['amplitude_coefficient']:.4f} "
                                   f"sqrt(mu/mu_c - 1)" for c in cr["cells"]) + f" (h = {cr['h']:g}, k_cr)",
                         all(c["criticality"] == "supercritical" for c in cr["cells"])))
        out.append(Check("a membrane tension makes the onset abrupt before the capillary mechanism takes over (beyond the paper)",
                         "(beyond the paper)", "no sign change of b over the scan" if cr["gamma_t"] is None else
                         f"rho = {cr['rho']:g}, lambda_a = {cr['lambda_a']:g}: b = 0 at Gamma_t = {cr['gamma_t']:.6g} (mu_c = "
                         f"{cr['mu_t']:.5g}), the cell's threshold ends at {_f(cr['gamma_end'], '.5g')}; FEM states at fixed amplitude: "
                         + ("above mu_c below Gamma_t, below mu_c above it" if confirmed else "not confirmed"),
                         cr["gamma_t"] is not None and confirmed))
    if results.get("states"):
        out.append(_states_check(results["states"]))
    if results.get("bending"):
        out.append(_bending_check(results["bending"]))
    if results.get("drained"):
        out.append(_drained_check(results["drained"]))
    if results.get("poro"):
        out.append(_poro_check(results["poro"]))
        if results["poro"].get("depolymerised"):
            out.append(_depolymerisation_check(results["poro"]))
        if results["poro"].get("osmotic"):
            out.append(_osmotic_check(results["poro"]))
    return out


def _poro_check(po: dict) -> Check:
    """The statement of the poro step: the FEM growth rate changes sign at the drained linear threshold (1e-3), and
    between the thresholds the cell beads in finite time with its water conserved (1e-8)."""
    s = po["summary"]
    err = po["fem_threshold"] / s["drained_threshold"] - 1
    return Check("a poroelastic axoplasm beads in time between its drained and its undrained thresholds (beyond the paper)",
                 "(beyond the paper)",
                 f"rho = {po['rho']:g}, lambda_a = {po['lambda_a']:g}, nu = {s['poisson']:g}, k = {s['k']:.4g} (h = {s['h']:g}): "
                 f"the FEM growth rate changes sign at "
                 f"mu = {po['fem_threshold']:.7g}, the drained linear threshold {s['drained_threshold']:.7g} ({err:+.1e}; "
                 f"undrained {s['undrained_threshold']:.6g}); at mu = {s['mu']:.5g} Delta r reaches {s['onset_delta_r']:g} at "
                 f"t = {_f(s['onset_time'], '.4g')} tau (growth rate {s['growth_rate']:.4g}/tau) and {s['delta_r_final']:.4f} at "
                 f"t = {s['t_final']:g}, the water conserved to {abs(s['water_final']):.1e} (the section on the poroelastic axoplasm)",
                 po["rates"][0] < 0 < po["rates"][1] and abs(err) < 1e-3 and s["onset_time"] is not None
                 and abs(s["water_final"]) < 1e-8 and s["error"] is None)


def _osmotic_check(po: dict) -> Check:
    """The statement of the osmotic bath: the cell at 0.8 times its drained threshold has a beading step, the FEM's
    growth rate changes sign there (2e-3), and a march after twice that step beads."""
    o = po["osmotic"]
    march = o.get("march") or {}
    err = None if o.get("fem") is None else o["fem"] / o["collocation"] - 1
    holds = (err is not None and o["fem_rates"][0] < 0 < o["fem_rates"][1] and abs(err) < 2e-3
             and march.get("onset_time") is not None and march.get("error") is None)
    return Check("a hypo-osmotic step beads an axon that is stable without it (beyond the paper)", "(beyond the paper)",
                 f"rho = {po['rho']:g}, lambda_a = {po['lambda_a']:g}, nu = {po['summary']['poisson']:g}, k = {o['k']:.4g}, "
                 f"mu = {o['mu']:.5g} (0.8 times the drained threshold): the step that beads it {_f(o['collocation'], '.7g')} "
                 f"mu_i (collocation about the swollen axon); the FEM's growth rate changes sign at {_f(o.get('fem'), '.7g')} "
                 f"({_f(err, '+.1e')}, h = {o['h']:g}); after a step of {_f(march.get('osmotic'), '.4g')} Delta r reaches 0.01 at "
                 f"t = {_f(march.get('onset_time'), '.4g')} tau (the section on the poroelastic axoplasm)", holds)


def _depolymerisation_check(po: dict) -> Check:
    """The statement of the depolymerising cells: the slowest rate beads near the drained threshold (below 1.5 mu_d),
    the fastest at the undrained one (within 5 %)."""
    s, runs = po["summary"], sorted(po["depolymerised"], key=lambda d: d["depolymerisation_rate"])
    slow, fast = runs[0], runs[-1]
    holds = (len(runs) >= 2 and all(d["mu_onset"] is not None and d["error"] is None for d in runs)
             and slow["mu_onset"] < 1.5 * s["drained_threshold"] and abs(fast["mu_onset"] / s["undrained_threshold"] - 1) < 0.05)
    return Check("a network that softens slower than its water moves beads at the drained threshold, a faster one at the "
                 "paper's (beyond the paper)", "(beyond the paper)",
                 f"rho = {po['rho']:g}, nu = {s['poisson']:g}, k = {s['k']:.4g} (h = {s['h']:g}), the network's modulus "
                 f"exp(-r t) from mu = {slow['mu']:.4g}: " + "; ".join(
                     f"r tau = {d['depolymerisation_rate']:g}: Delta r = {s['onset_delta_r']:g} at t = {_f(d['onset_time'], '.4g')} "
                     f"tau, mu/m = {_f(d['mu_onset'], '.4g')}" for d in runs)
                 + f" (drained threshold {s['drained_threshold']:.4g}, undrained {s['undrained_threshold']:.4g}; the section on "
                 "the poroelastic axoplasm)", holds)


def _poro_section(po: dict) -> list:
    """The poroelastic axoplasm in time (beyond the paper): the run's summary."""
    s = po["summary"]
    return ["## A poroelastic axoplasm: beads in time (beyond the paper)", "",
            f"rho = {po['rho']:g}, lambda_a = {po['lambda_a']:g}, a network of drained Poisson ratio nu = {s['poisson']:g} saturated with water (no "
            f"flux through the outer surface), the cell of k = {s['k']:.6f} (h = {s['h']:g}), mu = {s['mu']:.6g} between its "
            f"drained ({s['drained_threshold']:.6g}) and undrained ({s['undrained_threshold']:.6g}) thresholds; time in units of "
            "tau = eta Ro^2 / (k_perm mu_i), backward Euler with adaptive steps (`docs/derivations.md`, \"The poroelastic "
            f"axoplasm in time\"). Undrained response (t = 1e-8): Delta r {_f(s['delta_r_undrained'], '.3g')}; the linearised growth "
            f"rate {s['growth_rate']:.5g}/tau; Delta r = {s['onset_delta_r']:g} at t = {_f(s['onset_time'], '.5g')} tau; at "
            f"t = {s['t_final']:g} tau Delta r = {s['delta_r_final']:.5f}, J in the core from {s['J_min']:.3f} (necks) to "
            f"{s['J_max']:.3f} (bulges): the water has moved from the necks into the bulges, "
            f"{100 * s['water_moved_final']:.1f} % of the core's volume; {s['steps']} steps. The FEM "
            f"growth rate at 0.99 and 1.01 times the drained threshold: {po['rates'][0]:.4g}, {po['rates'][1]:.4g}/tau.", "",
            f"![kymograph in time]({po['run_dir']}/kymograph.png)", "",
            *([f"![the cell in time]({po['run_dir']}/animation.gif)", ""]
              if any(str(f).endswith("animation.gif") for f in s.get("figures", [])) else []),
            f"Run folder: `{po['run_dir']}` (`trajectory.csv`, `profiles.npz`).", ""] + _depolymerisation_lines(po) + _osmotic_lines(po)


def _osmotic_lines(po: dict) -> list:
    """The osmotic bath of the poro step: the beading step by two routes and the march after twice it."""
    o = po.get("osmotic")
    if not o or not o.get("march"):
        return []
    m = o["march"]
    return ["### An osmotic bath", "",
            f"The cell at mu = {o['mu']:.5g} (0.8 times its drained threshold) exchanges water with a bath through its membrane "
            "(`docs/derivations.md`, \"An osmotic bath\"). A hypo-osmotic step swells it. Its straight state turns unstable at "
            f"the step {o['collocation']:.7g} mu_i (collocation about the swollen axon; the FEM's growth rate changes sign at "
            f"{o['fem']:.7g}). After a step of {m['osmotic']:.4g} mu_i the straight axon swells by a = "
            f"{m['swelling_equilibrium']:.5f} (swelling time {m['swelling_time']:.3g} tau), the swollen cell grows at "
            f"{m['swollen_growth_rate']:.4g}/tau, Delta r reaches 0.01 at t = {_f(m['onset_time'], '.4g')} tau and "
            f"{m['delta_r_final']:.3g} at t = {m['t_final']:.4g} tau; water taken up {m['water_final']:.4g} (per radian).", "",
            f"![kymograph after an osmotic step]({o['run_dir']}/kymograph.png)", ""]


def _depolymerisation_lines(po: dict) -> list:
    """The depolymerising cells of the poro step: when they bead against the crossings of the two thresholds."""
    runs = po.get("depolymerised") or []
    if not runs:
        return []
    s = po["summary"]
    rows = [f"| {d['depolymerisation_rate']:g} | {_f(d['onset_time'], '.5g')} | {_f(d['drained_time'], '.5g')} | "
            f"{_f(d['undrained_time'], '.5g')} | "
            f"{_f(d['mu_onset'], '.5g')} | {d['steps']} | `{d['run_dir']}` |" for d in runs]
    return ["### The network depolymerising in time", "",
            f"The same cell from mu = {runs[0]['mu']:.5g} (0.8 times its drained threshold), its network's modulus falling as "
            "m(t) = exp(-r t): the stiffness ratio mu/m(t) crosses the drained threshold "
            f"({s['drained_threshold']:.5g}) at t_d and the undrained one ({s['undrained_threshold']:.5g}) at t_u "
            "(`docs/derivations.md`, \"A network depolymerising in time\").", "",
            "| r tau | onset time (tau) | t_d | t_u | mu/m at the onset | steps | run folder |", "|---|---|---|---|---|---|---|",
            *rows, ""]


def _drained_check(d: dict) -> Check:
    """The statement of the drained step: every drained ratio lowers the threshold, nu -> 1/2 gives the paper's critical
    point (1e-8), the collocation and the Bessel routes agree (1e-8)."""
    und, lim = d["undrained"], d["limit"]
    limit_error = max(abs(lim["k_cr"] / und["k_cr"] - 1), abs(lim["mu_cr"] / und["mu_cr"] - 1))
    long_wave = [r["poisson"] for r in d["rows"] if r["regime"] == "long-wave"]
    return Check("a drained axoplasm (the poroelastic one's long-time limit) beads at a lower stiffness ratio (beyond the "
                 "paper)", "(beyond the paper)",
                 f"rho = {d['rho']:g}, lambda_a = {d['lambda_a']:g}: mu_cr / undrained mu_cr = "
                 + ", ".join(f"{r['ratio']:.4g} (nu = {r['poisson']:g})" for r in d["rows"])
                 + (f"; long-wave (k_cr = 0) for nu = {', '.join(f'{n:g}' for n in long_wave)}" if long_wave else "")
                 + f"; nu -> 1/2 gives the undrained critical point to {limit_error:.1e}; collocation against Bessel at "
                 f"k = {d['k_check']:.4g}: {d['routes_worst']:.1e} (the section on the drained axoplasm)",
                 all(r["ratio"] < 1 for r in d["rows"]) and limit_error < 1e-8 and d["routes_worst"] < 1e-8)


def _drained_section(d: dict) -> list:
    """The drained axoplasm (beyond the paper): its critical points against the Poisson ratio."""
    return ["## A drained axoplasm: the long-time thresholds (beyond the paper)", "",
            f"rho = {d['rho']:g}, lambda_a = {d['lambda_a']:g}. A poroelastic axoplasm whose water has redistributed "
            "(no flux through the outer surface) is, incrementally, a compressible network of drained Poisson ratio nu "
            "about the paper's base state, with a uniform pore pressure (`docs/derivations.md`, \"The drained axoplasm\"). "
            f"The undrained (the paper's) critical point: k_cr = {d['undrained']['k_cr']:.8f}, mu_cr = "
            f"{d['undrained']['mu_cr']:.8g}; nu = 1/2 - 1e-12: k_cr = {d['limit']['k_cr']:.8f}, mu_cr = {d['limit']['mu_cr']:.8g}. "
            "k_cr = 0 is the long-wave limit: the first unstable mode has an infinite wavelength, the core's water "
            "moving along the axon, not periodic beads.", "",
            markdown_table([(f"{r['poisson']:g}", f"{r['k_cr']:.8f}", f"{r['mu_cr']:.8g}", r["regime"], f"{r['ratio']:.4f}",
                             f"{r['mu_at_k_check']:.8g}") for r in d["rows"]],
                           ["nu", "k_cr", "mu_cr", "regime", "mu_cr / undrained", f"mu at k = {d['k_check']:.4f}"]), "",
            "Table: `tables/drained.csv`.", ""]


def _bending_check(b: dict) -> Check:
    """The statement of the bending step: on the finest mesh no negative direction of m = 1 or m = 2 at any state, and
    the smallest eigenvalues of the two finest meshes within 2 % where both have none."""
    rows = {(r["h"], r["mu"]): r for r in b["rows"]}
    fine, coarse = sorted(b["hs"])[0], sorted(b["hs"])[1] if len(b["hs"]) > 1 else None
    stable = all(rows[(fine, mu)][f"negative_{m}"] == 0 for mu in b["mus"] for m in ("1", "2"))
    diffs = [abs(rows[(fine, mu)][f"min_{m}"] / rows[(coarse, mu)][f"min_{m}"] - 1) for mu in b["mus"] for m in ("1", "2")
             if coarse is not None and rows[(coarse, mu)][f"negative_{m}"] == 0 and rows[(fine, mu)][f"negative_{m}"] == 0]
    agree = max(diffs) if diffs else None
    parts = []
    for mu in b["mus"]:
        r = rows[(fine, mu)]
        parts.append(f"mu = {mu:g} (Delta r {r['delta_r']:.3f}): on h = {fine:g} " + ", ".join(
            f"m = {m}: {r[f'negative_{m}']} negative, lowest {r[f'min_{m}']:.5g}" for m in ("1", "2")))
        if coarse is not None:
            c = rows[(coarse, mu)]
            parts[-1] += f"; on h = {coarse:g}: " + ", ".join(f"m = {m}: {c[f'negative_{m}']} negative" for m in ("1", "2"))
    return Check("beaded axons neither bend (m = 1) nor ovalise (m = 2) (beyond the paper)", "(beyond the paper)",
                 f"rho = {b['rho']:g}, lambda_a = {b['lambda_a']:g}, k_cr; " + "; ".join(parts)
                 + (f"; the lowest eigenvalues of the two finest meshes within {100 * agree:.2g} %" if agree is not None else "")
                 + " (the section on bending)", stable and (agree is None or agree < 0.02))


def _bending_section(b: dict) -> list:
    """Bending, ovalling and twisting of beaded states (beyond the paper): the families' negative directions and smallest
    eigenvalues on every mesh."""
    def cell(r, m):
        return f"{r[f'negative_{m}']} / {r[f'min_{m}']:.6g}"

    fine = min(b["hs"])
    twisting = [r["mu"] for r in b["rows"] if r["h"] == fine and r["negative_torsion"]]

    return ["## Do beaded axons bend, ovalise or twist? (beyond the paper)", "",
            f"rho = {b['rho']:g}, lambda_a = {b['lambda_a']:g}, the cell of k_cr: the beaded states of the discretisation "
            "runs, each perturbed by the Bloch waves of azimuthal number m = 1 (bending; Bloch phases "
            + ", ".join(f"{t:.4g}" for t in b["thetas"]) + "), m = 2 (ovalling) and by the torsion (u_Theta(Z, R)), both at "
            "theta = 0. Each entry: the number of negative directions (exact: inertia) / the smallest eigenvalue. On coarse "
            "meshes the thin necks carry negative directions that go with refinement (a resolution limit of P2/P0 under the "
            "necks' pressure gradients, `docs/derivations.md`). "
            + (f"The torsion's, at the neck's axis, fall under refinement but are not gone on h = {fine:g} at mu = "
               + ", ".join(f"{m:g}" for m in twisting) + ": read them as unresolved, not as a twisting instability."
               if twisting else f"The torsion has none on h = {fine:g}."), "",
            markdown_table([(f"{r['h']:g}", f"{r['mu']:g}", r["dofs"], f"{r['delta_r']:.5f}", cell(r, "1"), cell(r, "2"),
                             cell(r, "torsion")) for r in sorted(b["rows"], key=lambda r: (r["mu"], -r["h"]))],
                           ["h", "mu", "dofs", "Delta r", "m = 1", "m = 2", "torsion"]),
            "", "Table: `tables/bending.csv`.", ""]


def _states_check(st: dict) -> Check:
    """The statement of the states step: every state bifurcating below mu found (against the linear thresholds), the
    straight axon with one unstable direction per threshold below mu, a stable beaded ground state."""
    straight = [x for x in st["states"] if x["n_beads"] == 0]
    ground = st["states"][0]
    spacing = "" if ground["mean_spacing"] is None else f", spacing {ground['mean_spacing']:.4g}"
    return Check("every state that bifurcates from the straight axon below mu is found (deflated continuation, beyond the "
                 "paper)", "(beyond the paper)",
                 f"tethered axon L = {st['length']:g}, mu = {st['mu']:g} (h = {st['h']:g}): linear thresholds below mu "
                 f"n = {', '.join(str(n) for n, _ in st['thresholds'])}, so {st['expected_bifurcating']} bifurcating "
                 f"states; found {st['beaded_found']} with beads, and the straight axon with "
                 f"{straight[0]['n_unstable'] if straight else '?'} unstable directions; ground state: "
                 f"{ground['n_beads']} beads{spacing}, {'stable' if ground['stable'] else 'unstable'}",
                 st["beaded_found"] >= st["expected_bifurcating"] and len(straight) == 1
                 and straight[0]["n_unstable"] == len(st["thresholds"]) and ground["stable"] and ground["n_beads"] > 0)


def _states_section(st: dict) -> list:
    """Every state of a tethered axon at one mu (beyond the paper): the table, the bifurcation diagram, the ground state."""
    changes = [g for i, g in enumerate(st["ground_state"]) if i == 0 or g[1] != st["ground_state"][i - 1][1]]
    return ["## Every state of a tethered axon at one stiffness (deflated continuation, beyond the paper)", "",
            f"rho = {st['rho']:g}, lambda_a = {st['lambda_a']:g}, a tethered axon of length L = {st['length']:g} (sliding ends; "
            f"h = {st['h']:g}, {st['dofs']} unknowns) continued in mu over {st['steps']} values up to mu = {st['mu']:g}; at each "
            "value every known state is continued and new ones are sought by deflated Newton from each state, displaced along "
            "its unstable directions (`continuation.defcon`, Farrell, Beentjes and Birkisson 2016). Linear thresholds "
            "mu(n pi / L) below mu: " + ", ".join(f"n = {n}: {m:.6g}" for n, m in st["thresholds"])
            + f" ({st['expected_bifurcating']} states bifurcate from the straight axon, two halves per mode). The states at "
            f"mu = {st['mu']:g}, by energy ({st['branches']} branches over the run):", "",
            markdown_table([(x["branch"], x["n_beads"], _f(x["mean_spacing"], ".5g"), f"{x['energy']:.10g}", x["n_unstable"],
                             "yes" if x["stable"] else "no", f"{x['delta_r']:.5f}") for x in st["states"]],
                           ["branch", "beads", "mean spacing (Ro)", "energy", "unstable directions", "stable", "Delta r"]), "",
            "The lowest energy against mu (the ground state found): " + "; ".join(
                f"from mu = {g[0]:.5g}, branch {g[1]} (Delta r {g[2]:.3g}, {g[3]} unstable)" for g in changes) + ".", "",
            f"![bifurcation diagram]({st['files'][0]})", "", f"![states]({st['files'][1]})", "",
            f"Run folder: `{st['run_dir']}` (`branches.csv`: every branch at every value).", ""]


def _criticality_section(cr: dict) -> list:
    """Where beading turns abrupt (beyond the paper): the normal forms and the tricritical tension."""
    md = ["## Continuous or abrupt onset: the normal form (beyond the paper)", "",
          f"At the FEM onset of one cell (h = {cr['h']:g}, k_cr), the reduced equation a log(mu/mu_c) A + c A^2 + b A^3 = 0 "
          "from the critical mode and differences of the residual (`continuation.normalform`); the onset is continuous "
          "(supercritical) when b > 0, abrupt (subcritical, a fold below mu_c) when b < 0.", "",
          markdown_table([(f"{c['rho']:g}", f"{c['lambda_a']:g}", f"{c['k']:.6f}", f"{c['mu_c']:.6f}", f"{c['relative_difference']:+.1e}",
                           f"{c['coefficient']:.5g}", c["criticality"], f"{c['amplitude_coefficient']:.5f}") for c in cr["cells"]],
                         ["rho", "lambda_a", "k_cr", "mu_c (FEM)", "against linear", "b", "onset", "C"]), "",
          f"**With a membrane tension** (rho = {cr['rho']:g}, lambda_a = {cr['lambda_a']:g}, k_cr at each Gamma): b falls with Gamma"]
    if cr["gamma_t"] is None:
        md[-1] += " but keeps its sign over the scan."
    else:
        md[-1] += (f" and vanishes at the tricritical tension Gamma_t = {cr['gamma_t']:.7g} (mu_c = {cr['mu_t']:.6g}, k_cr = "
                   f"{cr['k_t']:.5f}); above it the onset is abrupt, until at Gamma = {_f(cr['gamma_end'], '.6g')} the cell's "
                   "threshold ends (the capillary band is unstable at every mu). The check by the FEM states at fixed amplitudes "
                   "+-A along the critical mode, log(mu/mu_c)/A^2 extrapolated to A = 0 against -b/a:")
    md += ["", markdown_table([(f"{r['gamma']:.5g}", f"{r['b']:.4g}", f"{r['mu_c']:.6f}", f"{r['predicted']:.6f}", f"{r['extrapolated']:.6f}",
                                f"{r['extrapolated'] / r['predicted'] - 1:+.1e}") for r in cr["sides"]],
                              ["Gamma", "b", "mu_c", "-b/a", "FEM states", "difference"]), "",
           "Scan: " + ", ".join(f"Gamma = {r['gamma']:.4g}: b = {r['b']:.3g}" for r in cr["scan"]) + ".", ""]
    return md


def markdown_table(rows, header):
    """A Markdown table of ``rows`` (sequences of cells) under ``header``."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def _markdown(plan, results, timings, versions) -> str:
    cs = checks(results)
    n_hold = sum(c.holds is True for c in cs)
    lin = results["linear"]
    md = ["# Reproduction of Riccobelli, Phys. Rev. E (2021): axonal beading as an elastic instability",
          "",
          f"Plan **{plan.name}**, generated {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC by axonbeading "
          f"{versions.get('axonbeading', '?')}; total run time {sum(timings.values()) / 60:.1f} min. "
          f"{n_hold} of {len(cs)} statements hold" + (", the others are discussed below." if n_hold < len(cs) else "."),
          "",
          "Lengths are in units of the outer radius Ro, moduli in units of the axoplasm modulus mu_i; mu = mu_o/mu_i.",
          "",
          "## The paper's statements",
          "",
          markdown_table([(c.statement, c.paper, c.computed, f"**{c.verdict}**") for c in cs], ["statement", "paper", "computed", "verdict"]),
          "",
          "## Linear stability (Figs. 3, 4)",
          "",
          "Critical points (minimum of the marginal curve; Riccati integration of the cortex impedance, "
          "checked against Chebyshev collocation in the test suite):",
          "",
          markdown_table([(f"{c['rho']:g}", f"{c['lambda_a']:g}", f"{c['k_cr']:.10f}", f"{c['mu_cr']:.10g}", f"{c['wavelength']:.6f}")
                  for c in lin["critical_points"]], ["rho", "lambda_a", "k_cr", "mu_cr", "wavelength (Ro)"]),
          "",
          "![Fig. 3](figures/fig3_marginal_curves.png)",
          "",
          "![Fig. 4](figures/fig4_critical_map.png)",
          "",
          "Critical modes (displacement and pressure increments) and the non-axisymmetric check:",
          "",
          "![mode](figures/mode_rho0.8_la0.5.png)",
          "",
          "![azimuthal](figures/azimuthal_rho0.8_la0.5.png)",
          ""]
    if results.get("tension"):
        md += _tension_section(results["tension"])
    fem = [results.get(f"postbuckle_rho{rho:g}") for rho in paper.FIGURE_RHOS]
    if all(fem):
        md += ["## Post-buckling by finite elements (Figs. 5 - 8)", "",
               f"DOLFINx, P2 displacement / P0 pressure, structured mesh h = {plan.h:g} ("
               + ("the paper's mesh" if plan.h == paper.PAPER_H else
                  ("this package's default mesh" if plan.h == DEFAULT_H else "not the default mesh")
                  + f"; the paper's is h = {paper.PAPER_H:g}")
               + "; its discretisation error: the section below), imperfection 2.5e-5, one "
               "wavelength 2 pi/k_cr, periodic in Z, pseudo-arclength continuation in log mu; stability of every state from "
               "the inertia of the LDL^T factorisation and the smallest eigenvalues (SLEPc). The onset is the zero crossing "
               "of the smallest eigenvalue of the perfect axon on the same mesh.", "",
               markdown_table([(f"{f['summary']['rho']:g}", f["dofs"], f["summary"]["points"], f"{f['summary']['onset_mu']:.6f}",
                        f"{f['summary']['linear_mu']:.6f}", f"{f['summary']['relative_difference']:+.2e}", f"{f['final']['delta_r']:.6f}",
                        f"{f['final']['energy_ratio']:.6f}", f"{timings[f'postbuckle_rho{f['summary']['rho']:g}'] / 60:.1f} min")
                       for f in fem],
                      ["rho", "dofs", "points", "onset mu (FEM)", "linear mu(k)", "relative difference", "Delta r/Ro at mu_max",
                       "E_num/E_th at mu_max", "run time"]), "",
               "![Fig. 5](figures/fig5_amplitude.png)", "", "![Fig. 6](figures/fig6_energy.png)", "",
               "![Fig. 7](figures/fig7_deformed.png)", "", "![Fig. 8](figures/fig8_revolved.png)", "",
               "Animation of the post-buckling evolution (the supplemental videos): "
               "![animation](figures/animation_rho0.9.gif)", "",
               "Run folders (branch.csv, profiles.npz, XDMF fields for ParaView, checkpoints): "
               + ", ".join(f"`{f['run_dir']}`" for f in fem) + ".", ""]
    if results.get("discretisation"):
        md += _discretisation_section(results["discretisation"], plan)
    if results.get("criticality"):
        md += _criticality_section(results["criticality"])
    if results.get("states"):
        md += _states_section(results["states"])
    if results.get("bending"):
        md += _bending_section(results["bending"])
    if results.get("drained"):
        md += _drained_section(results["drained"])
    if results.get("poro"):
        md += _poro_section(results["poro"])
    pr = lin["printed_a12"]
    md += ["## Errors in the printed formulas, and what was used instead", "",
           "* **Eq. (A12)** (with A11): the printed bifurcation condition det(Sigma - Z Omega) = 0 drops a factor rho. With the "
           "impedance defined by R S = Z U (eq. A5), continuity of displacement and traction at R = rho gives "
           "det(rho Sigma - Z Omega) = 0, which is used here. The printed condition would put the critical point of "
           f"rho = 0.8, lambda_a = 0.5 at k = {pr['k']:.3f}, mu = {pr['mu']:.4g} instead of "
           f"k = {next(c['k_cr'] for c in lin['critical_points'] if c['rho'] == 0.8 and c['lambda_a'] == 0.5):.4f}, "
           f"mu = {next(c['mu_cr'] for c in lin['critical_points'] if c['rho'] == 0.8 and c['lambda_a'] == 0.5):.6g}.",
           "* The printed N1, N2, N3 (A3), the base-state constants after eq. (9) and the Bessel solutions (14) are correct "
           "(checked symbolically and numerically in the tests).",
           "* Not a typo but a deviation from the paper's FEM formulation: an augmented-Lagrangian term (mu/2)(J - 1)^2, "
           "zero on every exact solution, removes spurious negative modes of P2/P0 after onset; and the pressure is split "
           "as the exact base pressure plus a P0 unknown, so that the straight axon is a discrete solution.", ""]
    md += ["## Parameters", "", "```", "\n".join(f"{k} = {v}" for k, v in asdict(plan).items()), "```", "",
           "## Software and run times", "",
           markdown_table(sorted(versions.items()), ["software", "version"]), "",
           markdown_table([(k, f"{v:.1f} s") for k, v in timings.items()] + [("total", f"{sum(timings.values()):.1f} s")], ["step", "run time"]),
           "", "Tables behind the figures: `tables/*.csv`; per-step results: `data/*.json`.", ""]
    return "\n".join(md)


def _discretisation_section(d: dict, plan) -> list:
    """The onset and Delta r on several meshes, with and without the augmented term, against the finest augmented run."""
    import math

    rows, mus = d["rows"], d["mus"]
    aug = [r for r in rows if r["augmentation"] > 0]
    ref = min(aug, key=lambda r: r["h"])
    name = {True: "augmented (this package)", False: "plain P2/P0 (the paper's)"}

    def value(r, key):
        v = r.get(key)
        return v if v is not None and math.isfinite(v) else None

    def cell(r, key, spec=".6f"):
        v = value(r, key)
        return "not reached" if v is None else format(v, spec)

    def diff(r, key, spec="+.1e"):
        if r is ref:
            return "reference"
        a, b = value(r, key), value(ref, key)
        return "" if a is None or b is None else format(a - b, spec)

    dr = [f"delta_r_{mu:g}" for mu in mus]
    table = [(f"{r['h']:g}", name[r["augmentation"] > 0], r["dofs"], cell(r, "onset_mu"), *(cell(r, k) for k in dr),
              diff(r, "onset_mu", "+.2e"), *(diff(r, k) for k in dr)) for r in rows]
    md = ["## Discretisation error of the FEM numbers", "",
          f"The axon rho = {d['rho']:g}, lambda_a = {d['lambda_a']:g} (imperfection 2.5e-5, k = k_cr) on every mesh, "
          + ("with the augmented term and without it (the paper's formulation), " if any(r["augmentation"] == 0 for r in rows) else "")
          + "against the finest mesh with the augmented term. "
          "The onset is the perfect axon's on the same mesh (the linear value is "
          f"{ref['linear_mu']:.6f}); Delta r at mu = {', '.join(f'{mu:g}' for mu in mus)} is that of a branch point (the "
          "continuation lands on these values)."
          + (f" The plain runs take steps of at most {plan.plain_ds:g} (0.2 for the others): with larger ones they leave the "
             "beaded branch past the onset for the unstable near-straight one." if any(r["augmentation"] == 0 for r in rows) else ""),
          "",
          markdown_table(table, ["h", "formulation", "dofs", "onset mu", *(f"Delta r({mu:g})" for mu in mus), "onset - reference",
                                 *(f"Delta r({mu:g}) - reference" for mu in mus)]), ""]
    stops = [r for r in rows if r["mu_reached"] is not None and r["mu_reached"] < max(mus) * (1 - 1e-9)]
    if stops:
        md += ["Runs that stop before mu = " + f"{max(mus):g} (Newton fails on the branch even with the smallest step): "
               + "; ".join(f"{name[r['augmentation'] > 0]}, h = {r['h']:g}: at mu = {r['mu_reached']:.6g} (Delta r = "
                           f"{r['delta_r_reached']:.4f})" for r in stops) + ".", ""]
    mine = next((r for r in aug if r["h"] == plan.h), None)
    finer = next((r for r in aug if abs(r["h"] * 2 ** 0.5 / plan.h - 1) < 0.01), None)
    if mine and finer:
        md += [f"**This report's mesh** (h = {plan.h:g}) against h/sqrt(2) = {finer['h']:g}: the onset changes by "
               f"{finer['onset_mu'] - mine['onset_mu']:+.2e} and Delta r by "
               + ", ".join(f"{finer[k] - mine[k]:+.1e} at mu = {mu:g}" for k, mu in zip(dr, mus))
               + ": the discretisation error of its FEM numbers.", ""]
    plain = next((r for r in rows if r["augmentation"] == 0 and r["h"] == paper.PAPER_H), None)
    if plain is not None:
        same = next((r for r in aug if r["h"] == paper.PAPER_H), None)
        parts = []
        for k, mu in zip(dr, mus):
            a, b = value(plain, k), value(ref, k)
            if a is None:
                parts.append(f"does not reach mu = {mu:g}")
                continue
            text = f"gives Delta r({mu:g}) = {a:.5f}, {a - b:+.2e} ({100 * (a - b) / b:+.1f} %) from the reference {b:.5f}"
            if same is not None and value(same, k) is not None:
                text += f" (the augmented term on the same mesh: {value(same, k) - b:+.1e})"
            parts.append(text)
        md += [f"**The paper's amplitudes.** Its formulation on its mesh (plain P2/P0, h = {paper.PAPER_H:g}) "
               + "; it ".join(parts) + ". The paper's Fig. 5 carries errors of this size; the augmented formulation's "
               "are those of the table.", ""]
    return md


def _tension_section(ten: dict) -> list:
    """Surface tension and the Rayleigh-Plateau limit (beyond the paper)."""
    mora, cap = ten["mora"], ten["capillary"]
    finite = [r for r in ten["regime_map"] if r["regime"] == "finite-wavelength"]
    long = [r for r in ten["regime_map"] if r["regime"] == "long-wave"]
    md = ["## Surface tension and the Rayleigh-Plateau limit (beyond the paper)", "",
          "A tension Gamma = gamma/(mu_i Ro) on the current area of the outer surface: its incremental condition is "
          "S(1) = -Gamma M U(1), with M the second variation of the area (checked symbolically), the start value of the "
          "impedance; the straight axon's energy per length e(lambda) under homogeneous stretch gives the exact long-wave "
          "limit Gamma = 6 rho^2 + 2 (1 - rho^2) mu (B_RR + B_TT + B_ZZ): activity stabilises long waves.", "",
          "**Homogeneous cylinder** (lambda_a = 1, mu = 1; Mora et al., PRL 105, 214301, 2010): threshold "
          f"Gamma_cr = {mora['gamma_cr']:.12g} at k_cr = {mora['k_cr']:g} ({mora['regime']}).", "",
          markdown_table([(f"{k:g}", f"{a:.10f}", f"{b:.10f}", f"{a / b - 1:+.1e}") for k, a, b in
                  zip(mora["k"], mora["impedance"], mora["collocation"])],
                 ["k", "Gamma(k), impedance", "Gamma(k), collocation", "difference"]), "",
          "**Which mechanism sets the threshold** (rho = 0.9, solving for the tension at fixed mu): "
          f"{len(finite)} points have a finite k_cr (periodic beads), {len(long)} the long-wave capillary mode (k_cr = 0: "
          f"a localised bulge). By row: {_regime_rows(ten['regime_map'])}. A soft, weakly contracted cortex is capillary; "
          "strong contraction, or a stiff cortex even without contraction (a stiff shell on a soft core under tension), "
          "selects a finite wavelength. Table `tables/regime_map.csv`.", "",
          "![regime map](figures/regime_map.png)", "",
          "**Anisotropic active strain** (rho = 0.9, Gamma = 0; the axonal cortex is organised in circumferential rings): "
          + _anisotropy_text(ten["anisotropy"]), "",
          "![anisotropy map](figures/anisotropy_map.png)", "",
          f"**Real axons** (Ro = {ten['units_axon'][0]}, cortex {ten['units_axon'][1]}: rho = {ten['rho_units']:.3g}, lambda_a = {ten['units_axon'][2]}; "
          "membrane tension of neurons ~10 pN/um, BioNumbers 110849 from Hochmuth et al. 1996 and Dai et al. 1998; "
          "axon shear moduli ~1 kPa from AFM, Zhang et al. 2017, softer after microtubule loss). "
          f"Without tension mu_cr = {ten['mu_cr_free']:.6g}.", "",
          markdown_table([(r["tension"], r["mu_axoplasm"], f"{r['gamma']:.3g}", f"{r['mu_cr']:.6g}",
                   f"{(r['mu_cr'] / ten['mu_cr_free'] - 1) * 100:+.2g} %", _f(r["mu_long_wave"], ".4g"),
                   "yes" if r["capillary_possible"] else "no") for r in ten["physical"]],
                 ["membrane tension", "mu_i", "Gamma", "mu_cr (active)", "shift by the tension", "capillary below mu",
                  "Gamma > 6 rho^2"]), "",
          "The capillary mechanism needs Gamma > 6 rho^2 whatever the cortex (its threshold only rises with activity), "
          "i.e. an axoplasm softer than gamma/(6 rho^2 Ro) ~ a few Pa for these tensions: at measured tensions and "
          "moduli the active mechanism sets the threshold and the tension only shifts mu_cr slightly.", "",
          f"**The capillary regime on a long axon** (FEM, tethered, L = {cap['length']:g} Ro, h = {cap['h']:g}, {cap['dofs']} dofs; "
          f"rho = {cap['rho']:g}, lambda_a = {cap['lambda_a']:g}, mu = {cap['mu']:g}; continuation in Gamma): onset at "
          f"Gamma = {cap['onset_gamma']:.8g} against the linear {cap['linear_onset_gamma']:.8g} (mode n = {cap['linear_mode_n']}, "
          f"{cap['relative_difference']:+.1e}); the branch is subcritical and turns at a fold, Gamma = {cap['fold_gamma']:.6g} "
          f"(hysteresis; e(lambda) loses convexity at {cap['convexity_threshold']:.6g}); at Gamma = {cap['gamma_reached']:g} the "
          f"axon has separated into a neck of radius {cap['radius_neck']:.6f} and a bulge of radius {cap['radius_bulge']:.6f}, "
          f"against {cap['maxwell']['radius_neck']:.6f} and {cap['maxwell']['radius_bulge']:.6f} from the Maxwell construction "
          "(Xuan & Biggins, PRE 95, 053106, 2017).", "",
          "![capillary](figures/capillary.png)", ""]
    return md


def _regime_rows(rows: list) -> str:
    """Per fixed mu: the lambda_a range of each regime, e.g. ``mu = 2: finite-wavelength for lambda_a <= 0.3, long-wave above``."""
    parts = []
    for mu in sorted({r["mu"] for r in rows}):
        row = [r for r in rows if r["mu"] == mu]
        long = [r["lambda_a"] for r in row if r["regime"] == "long-wave"]
        fin = [r["lambda_a"] for r in row if r["regime"] == "finite-wavelength"]
        zero = [r["lambda_a"] for r in row if r["status"] == "unstable_without_tension"]
        def span(v):
            return f"at lambda_a = {v[0]:.3g}" if min(v) == max(v) else f"for lambda_a in [{min(v):.3g}, {max(v):.3g}]"

        text = f"mu = {mu:g}: "
        text += ", ".join(w for w in (
            f"long-wave {span(long)}" if long else "",
            f"finite wavelength {span(fin)}" if fin else "",
            f"unstable without tension for lambda_a <= {max(zero):.3g}" if zero else "") if w)
        parts.append(text)
    return "; ".join(parts)


def _anisotropy_text(an: dict) -> str:
    hoop = an["hoop_half"]
    ends = [r for r in hoop["by_lambda_z"] if r["mu_cr"] == r["mu_cr"]]
    text = (f"at lambda_theta = {hoop['lambda_theta']:.3g}, mu_cr and k_cr go from {ends[0]['mu_cr']:.4g}, {ends[0]['k_cr']:.4f} "
            f"(lambda_z = {ends[0]['lambda_z']:.3g}) to {ends[-1]['mu_cr']:.4g}, {ends[-1]['k_cr']:.4f} (lambda_z = "
            f"{ends[-1]['lambda_z']:.3g}): the hoop contraction drives the beading, and an axial contraction on top of it "
            "raises the threshold and lengthens the beads. ")
    text += ("Axial contraction with a weak hoop one (lambda_theta >= 0.8) is stable for every mu. " if an["axial_only_stable"]
             else "Some points with lambda_theta >= 0.8 are unstable. ")
    n_c, n_ok = an.get("compressed_unstable", 0), an["counts"].get("ok", 0)
    text += (f"Caveat: at {n_c} of the {n_ok} unstable points the net axial force of the straight axon is compressive "
             "(hoop-dominated contraction; `BaseState.axial_force`): a tethered axon there is also prone to Euler "
             "buckling (m = 1, long wave), which this axisymmetric map does not follow. ")
    return text + "Table `tables/anisotropy_map.csv`."


def html_document(md_text: str, out: Path, title: str = "axonbeading reproduction") -> str:
    """A self-contained HTML page of the Markdown ``md_text`` (PNG and GIF images under ``out`` inlined)."""
    import markdown

    body = markdown.markdown(md_text, extensions=["tables", "fenced_code"])

    def inline(m):
        path = out / m.group(1)
        if not path.exists():
            return m.group(0)
        mime = "image/gif" if path.suffix == ".gif" else "image/png"
        return f'src="data:{mime};base64,{base64.b64encode(path.read_bytes()).decode()}"'

    body = re.sub(r'src="([^"]+\.(?:png|gif))"', inline, body)
    style = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.45}"
             "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:4px 8px;font-size:90%}"
             "img{max-width:100%}code,pre{background:#f4f4f4}")
    return (f"<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{title}</title>"
            f"<style>{style}</style></head><body>\n{body}\n</body></html>\n")


def write_report(out, plan, results, timings, versions) -> list[Path]:
    """``report.md`` and the self-contained ``report.html`` in ``out``."""
    out = Path(out)
    text = _markdown(plan, results, timings, versions)
    return [atomic_write_text(out / "report.md", text), atomic_write_text(out / "report.html", html_document(text, out))]
