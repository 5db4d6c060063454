"""Figures of the post-buckling runs (paper Figs. 5-8 and the supplemental animation).

Draws ``runfolder.Run`` objects (a ``postbuckle`` run folder read back: its summary, branch and surfaces); needs
matplotlib only, not DOLFINx.  Animations are returned (``matplotlib.animation.FuncAnimation``) for
``io.save_animation``.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["plot_amplitude", "plot_energy", "plot_deformed", "plot_revolved", "draw_revolved", "animation", "figures",
           "plot_states", "plot_bifurcation_diagram"]

AXOPLASM, CORTEX = "#4caf50", "#2f6fb0"


def _styles():
    return iter(["-", "--", ":", "-."])


def _branch_plot(runs, key, ylabel, threshold_y):
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    for run, ls in zip(runs, _styles()):
        b = run.branch
        ax.plot(b["mu"], b[key], ls, color="k", label=run.label)
        unstable = ~b["stable"]
        if unstable.any():
            ax.plot(b["mu"][unstable], b[key][unstable], "x", color="tab:red", ms=3, label="unstable")
        if run.summary.get("linear_mu"):
            ax.plot(run.summary["linear_mu"], threshold_y, "o", color="tab:orange", ms=6, zorder=5)
    ax.set_xlabel(r"$\mu = \mu_o/\mu_i$")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return fig


def plot_amplitude(runs):
    """Fig. 5: beading amplitude Delta r / Ro against mu, linear thresholds as orange circles."""
    return _branch_plot(runs, "delta_r", r"$\Delta r / R_o$", 0.0)


def plot_energy(runs):
    """Fig. 6: energy ratio E_num / E_th against mu, linear thresholds as orange circles."""
    return _branch_plot(runs, "energy_ratio", r"$E_{num}/E_{th}$", 1.0)


def _section(ax, outer, interface, periods=2):
    """Axial section of the deformed axon: axoplasm and cortex, mirrored about the axis."""
    L = outer[-1, 0] - outer[0, 0]

    def repeat(curve):  # the periods joined into one curve: no seam where two periods meet
        z = np.concatenate([curve[:, 0] + n * L for n in range(periods)])
        r = np.tile(curve[:, 1], periods)
        return z, r

    (zo, ro), (zi, ri) = repeat(outer), repeat(interface)
    # the whole section in the cortex colour, the axoplasm on top: one region each across the axis, so no white seam
    # along it, between periods, or at the interface (an edge blends into the colour beneath, not the background)
    ax.fill_between(zo, -ro, ro, color=CORTEX, lw=0)
    ax.fill_between(zi, -ri, ri, color=AXOPLASM, lw=0)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$z/R_o$")
    ax.set_ylabel(r"$r/R_o$")


def plot_deformed(runs, index=-1, periods=2):
    """Fig. 7: deformed configurations at the last (or given) point of each run."""
    fig, axes = plt.subplots(len(runs), 1, figsize=(8, 2.2 * len(runs)), squeeze=False)
    for ax, run, tag in zip(axes[:, 0], runs, "abcdefgh"):
        _section(ax, run.outer[index], run.interface[index], periods)
        ax.set_title(f"({tag}) {run.label}, " + rf"$\mu={run.values[index]:.4g}$", fontsize=9)
    fig.tight_layout()
    return fig


def plot_revolved(run, index=-1, periods=4):
    """Fig. 8: several periods of the outer surface revolved about the axis, rendered as a shaded tube.

    The surface ``r(z)`` seen from the side: a point at height ``y`` has the outward normal
    component ``sqrt(1 - (y/r)^2)`` towards the viewer, used as the Lambertian shade; the
    colour is the local radius (bulges bright, necks dark).
    """
    outer = run.outer[index]
    L = outer[-1, 0] - outer[0, 0]
    zz = np.linspace(outer[0, 0], outer[0, 0] + periods * L, 240 * periods)
    r = np.interp((zz - outer[0, 0]) % L + outer[0, 0], outer[:, 0], outer[:, 1])
    fig, ax = plt.subplots(figsize=(11, 2.6))
    draw_revolved(ax, zz, r)
    ax.set_xlabel(r"$z/R_o$")
    ax.set_yticks([])
    ax.set_title(f"{run.label}, " + rf"$\mu={run.values[index]:.4g}$, {periods} periods", fontsize=9)
    fig.tight_layout()
    return fig


def revolved_image(z, r, rmax=None, ny=400, r_range=None):
    """The picture of ``draw_revolved``: ``(rgb, extent)``, an ``ny x len(z) x 3`` image and its ``imshow`` extent."""
    r = np.asarray(r, dtype=float)
    rmax = float(r.max()) if rmax is None else rmax
    lo, hi = (float(r.min()), float(r.max())) if r_range is None else r_range
    y = np.linspace(-1.05 * rmax, 1.05 * rmax, ny)[:, None]
    inside = np.abs(y) < r[None, :]
    shade = np.sqrt(np.clip(1.0 - (y / r[None, :]) ** 2, 0.0, 1.0))
    colour = plt.cm.viridis(np.clip((r - lo) / max(hi - lo, 1e-12), 0.0, 1.0))[None, :, :3]
    img = np.where(inside[..., None], colour * (0.25 + 0.75 * shade[..., None]), 1.0)
    return img, (z[0], z[-1], y[0, 0], y[-1, 0])


def draw_revolved(ax, z, r, rmax=None, ny=400, r_range=None):
    """Draw the surface of revolution of ``r(z)`` seen from the side into ``ax`` (the shading of ``plot_revolved``);
    returns the image.

    ``rmax`` fixes the half-height of the picture and ``r_range = (r_min, r_max)`` the colour scale (frames of an
    animation share both); by default they are those of ``r``."""
    img, extent = revolved_image(z, r, rmax, ny, r_range)
    image = ax.imshow(img, extent=extent, origin="lower", interpolation="bilinear")
    ax.set_aspect("equal")
    return image


def frames_of(count: int, frames: int) -> np.ndarray:
    """Indices of at most ``frames`` points spread over ``count`` points (an animation's frames)."""
    return np.unique(np.linspace(0, count - 1, min(frames, count)).astype(int))


def animation(run, periods=2, frames=60):
    """The post-buckling evolution (the supplemental videos): a ``FuncAnimation`` over the run's points."""
    from matplotlib.animation import FuncAnimation

    fig, ax = plt.subplots(figsize=(8, 2.6))
    rmax = float(np.max(run.outer[:, :, 1])) * 1.05
    L = run.outer[0, -1, 0] - run.outer[0, 0, 0]

    def draw(i):
        ax.clear()
        _section(ax, run.outer[i], run.interface[i], periods)
        ax.set_ylim(-rmax, rmax)
        ax.set_xlim(run.outer[i, 0, 0], run.outer[i, 0, 0] + periods * L)
        ax.set_title(f"{run.label}, " + rf"$\mu={run.values[i]:.4g}$", fontsize=9)

    return FuncAnimation(fig, draw, frames=frames_of(len(run.values), frames))


def figures(runs) -> dict:
    """Figs. 5-8: ``{file stem: figure}`` of the runs (Fig. 8 of the last)."""
    return {"fig5_amplitude": plot_amplitude(runs), "fig6_energy": plot_energy(runs), "fig7_deformed": plot_deformed(runs),
            "fig8_revolved": plot_revolved(runs[-1])}


def plot_states(states, value: float, parameter: str = "mu"):
    """The outer surface ``r(z)`` of every state of a tethered axon at ``parameter = value`` (``workflows.states``: ``curve``,
    ``n_beads``, ``energy``, ``n_unstable``), lowest energy first, stable ones solid."""
    fig, ax = plt.subplots(figsize=(8, 1.0 + 0.45 * max(1, len(states))))
    gap = 1.2 * max([0.05] + [float(np.ptp(s["curve"][:, 1])) for s in states])
    for i, s in enumerate(states):
        z, r = s["curve"][:, 0], s["curve"][:, 1]
        off = -i * gap
        ax.plot(z, r + off, "-" if s["n_unstable"] == 0 else "--", lw=1.2)
        ax.text(z.max(), off + 1.0, f"  {s['n_beads']} beads, E = {s['energy']:.6g}, unstable {s['n_unstable']}", fontsize=7,
                va="center")
    ax.set_xlabel("z / Ro")
    ax.set_yticks([])
    ax.set_title(f"every state found at {parameter} = {value:g} (solid: stable; offset for legibility)", fontsize=9)
    fig.tight_layout()
    return fig


def plot_bifurcation_diagram(rows, parameter: str = "mu", column: str = "delta_r"):
    """Every branch of a deflated continuation (``continuation.defcon`` rows: ``branch``, the parameter, ``column``,
    ``n_unstable``): ``column`` against the parameter, stable stretches solid, unstable dashed, and at each value the
    branch of lowest energy marked (``energy_ratio`` or ``energy``, if the rows have it)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    colours = plt.get_cmap("tab10")
    for b in sorted({r["branch"] for r in rows}):
        pts = sorted((r for r in rows if r["branch"] == b), key=lambda r: r[parameter])
        x = np.array([r[parameter] for r in pts])
        y = np.array([r[column] for r in pts])
        stable = np.array([r["n_unstable"] == 0 for r in pts])
        c = colours(b % 10)
        ax.plot(x, np.where(stable, y, np.nan), "-o", color=c, ms=3, label=f"branch {b}")
        ax.plot(x, np.where(~stable, y, np.nan), "--o", color=c, ms=3, mfc="white")
    key = "energy_ratio" if rows and "energy_ratio" in rows[0] else ("energy" if rows and "energy" in rows[0] else None)
    if key is not None:
        for v in sorted({r[parameter] for r in rows}):
            ground = min((r for r in rows if r[parameter] == v), key=lambda r: r[key])
            ax.plot([v], [ground[column]], "k*", ms=8)
    ax.set_xlabel(parameter)
    ax.set_ylabel(column.replace("_", " "))
    ax.set_title("every branch found (solid: stable, dashed: unstable; *: lowest energy)", fontsize=9)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig
