"""The report of a damage run (``workflows.damage``): ``report.md`` and ``report.html`` with the onset against the
linear references, the beads at the last point against ``2 pi / k_cr``, the order in which beads appeared
(``damage.bead_history``), the width table of a width study and the figures."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..damage import CONTINUED, bead_history
from ..io import atomic_write_text
from ..model import Axon
from ..runfolder import RunFolder
from .report import html_document, markdown_table

__all__ = ["write_report", "mean_spacing"]


def mean_spacing(summary) -> float | None:
    """The mean bead spacing at the last point of a run (None without two beads)."""
    s = summary.get("bead_spacings") or []
    return float(np.mean(s)) if s else None


def _rel(x, ref) -> str:
    return format(x / ref - 1, "+.3e") if x and ref else "-"


def _g(x, spec=".6g"):
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _report_text(summary: dict, history: list[dict], widths: list[dict] | None, figures: list[str]) -> str:
    strain = {k: summary[k] for k in ("lambda_a", "lambda_theta", "lambda_z") if k in summary}
    k_cr = summary.get("k_cr")
    if k_cr is None:  # run folders before the summary recorded it
        from ..linear import critical_point

        k_cr = critical_point(Axon.from_parameters(summary, mu=None)).k_cr
    wavelength = 2 * math.pi / k_cr
    name = CONTINUED[summary["continue"]]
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
    spacing = mean_spacing(summary)
    ends = summary.get("end_beads") or []
    halves = f" ({len(ends)} of them half a bead at a sliding end, Z = {', '.join(f'{z:.3f}' for z in ends)})" if ends else ""
    md.append(f"{summary.get('n_beads', 0)} beads{halves} at Z = " + ", ".join(f"{z:.3f}" for z in summary.get("bead_positions", []))
              + ("." if not spacing else f"; mean spacing {spacing:.4f} Ro = {spacing / wavelength:.4f} x 2 pi / k_cr "
                 f"({wavelength:.4f} Ro, k_cr = {k_cr:.8f} of the homogeneous axon), from "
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
    out = Path(out)
    name, values, outers, _ = RunFolder(out).profiles()
    text = _report_text({**summary, "reached": float(values[-1])}, bead_history(values, outers, name), widths, list(figures))
    return [atomic_write_text(out / "report.md", text),
            atomic_write_text(out / "report.html", html_document(text, out, "axonbeading damage report"))]
