"""Figures of a poroelastic run (``axonbeading poro``): the kymograph of the outer radius in time and the beading
amplitude against time, and the animation of the revolved cell in time.  Draws the arrays the workflow
(``workflows.poro``) gives; no DOLFINx."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .postbuckling import draw_revolved, frames_of, revolved_image  # noqa: E402

__all__ = ["plot_kymograph_in_time", "animation_in_time"]


def _log_times(times: np.ndarray) -> np.ndarray:
    """The times for a log axis: the first, 0, at half the second."""
    t = times.copy()
    t[0] = 0.5 * t[1] if t.size > 1 and t[0] <= 0 else t[0]
    return t


def plot_kymograph_in_time(times, outer, delta_r, summary: dict):
    """The outer radius ``r(z)`` in colour against time (``outer[i]``: the ``(z, r)`` of the outer surface at
    ``times[i]``, in units of tau), with ``delta_r(t)`` beside it on log axes (the first time, 0, drawn at half the
    second), the undrained and drained thresholds and the onset time of ``summary`` (``run_poro``'s); with a
    depolymerisation (``summary["depolymerisation_rate"] > 0``) the times at which ``mu/m(t)`` crosses the two
    thresholds (dotted)."""
    times, delta_r = np.asarray(times, dtype=float), np.asarray(delta_r, dtype=float)
    t = _log_times(times)
    z = np.linspace(min(o[:, 0].min() for o in outer), max(o[:, 0].max() for o in outer), 400)
    r = np.array([np.interp(z, o[:, 0], o[:, 1]) for o in outer])
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4), gridspec_kw={"width_ratios": [3, 2]})
    mesh = ax1.pcolormesh(z, times, r, shading="nearest", cmap="magma", rasterized=True)
    fig.colorbar(mesh, ax=ax1, label=r"outer radius $r/R_o$")
    ax1.set_xlabel(r"$z$ ($R_o$; one cell)")
    ax1.set_ylabel(r"$t$ (units of $\tau = \eta R_o^2 / (k\, \mu_i)$)")
    ax2.loglog(t, np.maximum(delta_r, 1e-16), color="k")
    if summary.get("onset_time"):  # dashed: the onset (Delta r = onset_delta_r)
        ax1.axhline(summary["onset_time"], color="w", ls="--", lw=0.8)
        ax2.axvline(summary["onset_time"], color="tab:orange", ls="--", lw=0.8, label="onset")
    for key, colour, label in (("drained_time", "tab:blue", "drained threshold crossed"),
                               ("undrained_time", "tab:red", "undrained threshold crossed")):
        if summary.get(key) and summary[key] <= times[-1]:  # the crossings within the run
            ax1.axhline(summary[key], color=colour, ls=":", lw=0.8)
            ax2.axvline(summary[key], color=colour, ls=":", lw=0.8, label=label)
    if ax2.get_legend_handles_labels()[0]:
        ax2.legend(fontsize=8)
    ax2.set_xlabel(r"$t/\tau$")
    ax2.set_ylabel(r"$\Delta r / R_o$")
    ax2.grid(alpha=0.3, which="both")
    rate = summary.get("depolymerisation_rate") or 0.0
    law = (f"\nthe network's modulus falling at the rate {rate:g}/tau ({summary.get('law')}, floor "
           f"{summary.get('modulus_floor', 0.0):g})" if rate > 0 else "")
    if summary.get("osmotic") is not None:
        neutral = summary.get("osmotic_neutral")
        law += (f"\nan osmotic step {summary['osmotic']:g} mu_i at t = 0 (membrane {summary.get('membrane'):g}; the cell's "
                f"neutral step {'none' if neutral is None else f'{neutral:.4g}'})")
    fig.suptitle(f"poroelastic axoplasm, rho = {summary.get('rho', float('nan')):g}, nu = {summary['poisson']:g}, "
                 f"mu = {summary['mu']:.4g}{' at t = 0' if rate > 0 else ''} (drained threshold "
                 f"{summary['drained_threshold']:.4g}, undrained {summary['undrained_threshold']:.4g}){law}", fontsize=9)
    fig.tight_layout()
    return fig


def animation_in_time(times, outer, delta_r, frames: int = 24, periods: int = 2):
    """The revolved axon (``periods`` cells) at ``frames`` of the accepted steps, with ``delta_r(t)`` beneath and the
    frame's time marked on it: a ``FuncAnimation`` (``outer[i]``, the ``(z, r)`` of the outer surface at ``times[i]``)."""
    from matplotlib.animation import FuncAnimation

    times, delta_r = np.asarray(times, dtype=float), np.asarray(delta_r, dtype=float)
    t = _log_times(times)

    def surface(o):  # periods cells side by side
        L = o[-1, 0] - o[0, 0]
        z = np.concatenate([o[:, 0] + j * L for j in range(periods)])
        return z, np.tile(o[:, 1], periods)

    rmax = max(float(o[:, 1].max()) for o in outer)
    r_range = (min(float(o[:, 1].min()) for o in outer), rmax)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 3.6), gridspec_kw={"height_ratios": [1.4, 1]})
    image = draw_revolved(ax1, *surface(outer[0]), rmax, ny=160, r_range=r_range)
    ax1.set_yticks([])
    ax1.set_xlabel(r"$z$ ($R_o$)")
    title = ax1.set_title("", fontsize=9)
    ax2.loglog(t, np.maximum(delta_r, 1e-16), color="k", lw=1)
    (marker,) = ax2.plot([t[0]], [max(delta_r[0], 1e-16)], "o", color="tab:red")
    ax2.set_xlabel(r"$t/\tau$")
    ax2.set_ylabel(r"$\Delta r / R_o$")
    fig.tight_layout()

    def draw(i):
        img, extent = revolved_image(*surface(outer[i]), rmax, ny=160, r_range=r_range)
        image.set_data(img)
        image.set_extent(extent)
        marker.set_data([t[i]], [max(delta_r[i], 1e-16)])
        title.set_text(f"t = {times[i]:.4g} tau, Delta r = {delta_r[i]:.3g} Ro")

    return FuncAnimation(fig, draw, frames=frames_of(len(times), frames))
