"""The poroelastic axon in time (issue 23): one periodic cell (or a tethered axon, ``length``) marched from its
undrained to its drained response.

``run_poro`` builds the cell of ``axon`` (``poisson`` the network's, ``mu`` between or beyond the thresholds) at the
wave number ``k`` (default: the undrained ``k_cr``, the paper's pattern; the drained critical point is long-wave for
``nu <= 0.45``, which no cell holds), gives it the linear context (the cell's undrained and drained thresholds,
``linear.marginal_mu``, and the FEM's leading linearised growth rate, ``PoroProblem.growth_rates``), marches it
(``continuation.timestep.march``) to ``t_end``, its network's modulus falling in time if a ``depolymerisation``
(``damage.Depolymerisation``) is given, and writes the run folder::

    params.json        the parameters, the size and the versions (runfolder.RunFolder)
    trajectory.csv     t, Delta r, the network's modulus m(t), the water that left the axoplasm, the water moved into
                       its swollen parts (a fraction of its volume), RMS(J - 1) in each layer, J's range
                       in the core (Gauss points), p on the axis, the Newton iterations of each accepted step
    profiles.npz       t and the outer surface (z, r) at every accepted step
    summary.json       the thresholds, the growth rate, Delta r undrained (after a first step of 1e-8) and final, the
                       onset time (Delta r reaches onset_delta_r), the steps; with a depolymerisation the times at
                       which mu/m(t) crosses the drained and the undrained thresholds; with an osmotic step (``osmotic``)
                       the swollen straight axon (``swelling``: exact, and the FEM's at the end), the swelling time, the
                       largest step the axon holds, the swollen cell's growth rate (FEM) and its neutral step
                       (``linear.swollen``: collocation)
    kymograph.png/pdf  the outer radius r(z) in colour against time, and Delta r(t) (plotting.poro)
    animation.gif      the revolved cell (two periods) in time, Delta r(t) beneath (``frames``; 0: none)
    checkpoint_rank<r>.npz  each process's state, the trajectory and the surfaces so far, every CHECKPOINT_STEPS accepted steps or
                       CHECKPOINT_SECONDS (``resume=True`` continues from it, the same steps as without the interruption)

Time is in units of ``tau = eta Ro^2/(k_perm mu_i)`` (docs/derivations.md, "The poroelastic axoplasm in time").  An
osmotic step ``osmotic = dpi`` puts the axoplasm's water in exchange with a bath from ``t = 0+`` through the membrane
(conductance ``membrane``; docs/derivations.md, "An osmotic bath").
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
from mpi4py import MPI

from ..continuation import ConvergenceError, checkpoint_path
from ..continuation.timestep import TimeSettings, Trajectory, march
from ..damage import Depolymerisation
from ..fem.forms import Discretisation
from ..fem.geometry import Domain
from ..fem.poro import PoroProblem
from ..io import save_npz, write_csv
from ..linear import critical_point, marginal_mu
from ..linear.critical import tethered_threshold
from ..model import Axon, Mode, ParameterError
from ..parameters import PARAMETERS, PORO_DEFAULTS
from ..runfolder import RunFolder
from ..swelling import swollen_radii

__all__ = ["COLUMNS", "poro_thresholds", "tethered_poro_thresholds", "fem_threshold", "onset_time", "run_poro", "swell",
           "swollen_growth_rate"]

#: A march's checkpoint after this many accepted steps or seconds since the last one, whichever comes first.
CHECKPOINT_STEPS, CHECKPOINT_SECONDS = 20, 30.0

#: With an osmotic step, the march ends once Delta r reaches this (beads as deep as the axon's radius), unless told
#: otherwise: fed by the bath, a bead may swell without bound.
OSMOTIC_STOP_DELTA_R = 1.0

#: The columns of trajectory.csv.
COLUMNS = ("t", "delta_r", "modulus", "water", "water_moved", "dJ_axoplasm", "dJ_cortex", "J_min", "J_max", "p_axis", "iterations")


def poro_thresholds(axon: Axon, k: float | None = None) -> tuple:
    """``(k, undrained, drained)``: the cell's wave number (default the undrained ``k_cr``) and its thresholds
    (``marginal_mu`` of the undrained axon and of the drained one, ``axon.poisson``)."""
    undrained_axon = axon.replace(poisson=None, mu=None)
    if k is None:
        k = float(critical_point(undrained_axon).k_cr)
    mode = Mode(k)
    return k, float(marginal_mu(undrained_axon, mode)), float(marginal_mu(axon.replace(mu=None), mode))


def tethered_poro_thresholds(axon: Axon, length: float) -> tuple:
    """``(k, undrained, drained)`` of a tethered axon of ``length`` (sliding ends): its thresholds, the smallest over
    the waves ``cos(n pi Z/L)`` it admits (``linear.tethered_threshold``), and ``k = n pi/L`` of the drained one's wave."""
    undrained, _ = tethered_threshold(axon.replace(poisson=None, mu=None), length)
    drained, n = tethered_threshold(axon.replace(mu=None), length)
    if drained is None or undrained is None:
        raise ParameterError(f"length: no wave of a tethered axon of length {length:g} destabilises it (give a longer one)")
    return n * math.pi / length, undrained, drained


def fem_threshold(axon: Axon, k: float, h: float, kappa: float = 1.0) -> tuple:
    """``(mu_0, (s_below, s_above))``: the zero of the FEM cell's leading linearised growth rate
    (``PoroProblem.growth_rates``) interpolated between 0.99 and 1.01 times the drained linear threshold of the cell
    (``poro_thresholds``), and the two rates: the FEM's route to the drained threshold."""
    _, _, drained = poro_thresholds(axon, k)
    rates = tuple(float(PoroProblem.cell(axon.replace(mu=f * drained), Domain.cell(Mode(k)), Discretisation(h=h, imperfection=0.0),
                                         kappa).growth_rates(4, 0.3)[0].real) for f in (0.99, 1.01))
    return drained * (0.99 - 0.02 * rates[0] / (rates[1] - rates[0])), rates


def swell(problem: PoroProblem, dpi: float, increment: float = 0.25) -> int:
    """Bring the straight cell ``problem`` (built with a bath) to its drained equilibrium with the bath ``dpi``: drained
    solves (one step of ``dt = 1e6/min(1, ell)``, Newton to the round-off of the residual) at steps of the bath of at most
    ``increment``; the clock is left where it was.  Returns the number of solves."""
    if problem.bath is None:
        raise ValueError("swell needs a problem with a bath (PoroProblem(..., bath=0.0))")
    n = max(1, math.ceil(abs(dpi - problem.bath) / increment))
    start, clock = problem.bath, problem.time
    # a step long against the membrane's time too: the equilibrium does not depend on ell, its residual's weight does
    dt = 1e6 / min(1.0, problem.membrane)
    settings = TimeSettings(t_end=dt, dt=dt, dt_min=1e-4, rtol=1e-15, atol=1e-11 * problem.scale, max_iterations=30)
    for j in range(1, n + 1):
        problem.set_bath(start + (dpi - start) * j / n)
        march(problem, settings)
        problem.time = clock
    return n


def swollen_growth_rate(axon: Axon, k: float, dpi: float, h: float, kappa: float = 1.0, membrane: float = 1.0,
                        length: float | None = None) -> tuple:
    """``(s, a)``: the leading growth rate (``PoroProblem.leading_growth_rate``) of the straight cell of wave number
    ``k`` (or the tethered axon of ``length``) swollen into equilibrium with the bath ``dpi`` (``swell``), and the FEM's
    swelling ``a`` (the interface's mean radius over ``rho``): its zero in ``dpi`` is the FEM's route to the osmotic
    threshold (``linear.swollen`` the collocation's)."""
    disc = Discretisation(h=h, imperfection=0.0, quadrature_degree=8)
    if length is None:
        problem = PoroProblem.cell(axon, Domain.cell(Mode(k)), disc, kappa, bath=0.0, membrane=membrane)
    else:
        problem = PoroProblem.tethered(axon, length, disc, None, kappa, bath=0.0, membrane=membrane)
    swell(problem, dpi)
    a = float(np.mean(problem.curve("interface")[:, 1])) / axon.rho
    return problem.leading_growth_rate(), a


def onset_time(times, delta_r, level: float) -> float | None:
    """The time at which ``delta_r`` first reaches ``level``, ``log delta_r`` interpolated linearly between the two
    accepted steps around it (the growth is exponential there); None if it never does."""
    times, delta_r = np.asarray(times, dtype=float), np.asarray(delta_r, dtype=float)
    reached = np.flatnonzero(delta_r >= level)
    if not reached.size:
        return None
    i = int(reached[0])
    if i == 0 or not delta_r[i - 1] > 0:
        return float(times[i])
    a, b = math.log(delta_r[i - 1]), math.log(delta_r[i])
    return float(times[i - 1] + (times[i] - times[i - 1]) * (math.log(level) - a) / (b - a))


def run_poro(axon: Axon, out, k: float | None = None, t_end: float | None = None, kappa: float | None = None,
             h: float = PORO_DEFAULTS["h"], imperfection: float | None = None, dt_max: float | None = None,
             onset_delta_r: float | None = None, depolymerisation: Depolymerisation | None = None, watch_change: float = 0.1,
             stop_delta_r: float | None = None, resume: bool = False, frames: int | None = None, length: float | None = None,
             where=None, osmotic: float | None = None, membrane: float | None = None, progress=None) -> dict:
    """March the cell of ``axon`` in time into the folder ``out`` (see the module); returns the summary.

    ``axon.poisson`` is required; ``axon.mu`` (the initial stiffness ratio) defaults to the geometric mean of the
    cell's drained and undrained thresholds, or with a ``depolymerisation`` (rate > 0) to 0.8 times the drained one
    (the cell beads once the network has softened past it).  ``t_end``, ``kappa``, ``imperfection``,
    ``onset_delta_r``: ``parameters.PARAMETERS`` defaults, except ``t_end`` with a depolymerisation: the time at which
    ``mu/m(t)`` reaches 1.5 times the undrained threshold (else its settled_time).  ``dt_max``: default a tenth of the
    e-folding time ``1/s`` of the leading growth rate (unbounded when it decays), and with a depolymerisation at most
    ``0.05/rate``, the steps then cut to a relative change of Delta r of at most ``watch_change`` each, above 1 % of
    ``onset_delta_r``, after the undrained step (``TimeSettings.watch``). ``stop_delta_r``: the march ends once Delta r
    reaches it (None: at ``t_end``). ``resume``: continue from the folder's checkpoint (``ValueError`` if its parameters
    differ; without a checkpoint, from the start). ``frames``: of ``animation.gif`` (0: none; default ``PARAMETERS``').
    ``length``: a tethered axon of that length (sliding ends; ``PoroProblem.tethered``) instead of the cell, its
    thresholds ``tethered_poro_thresholds`` and its imperfection along every wave it admits (``k`` ignored);
    ``where``: a ``damage.DamageProfile`` whose shape localises the depolymerisation.  ``osmotic``: the osmotic step
    ``dpi`` of a bath the axoplasm exchanges water with from ``t = 0+`` through the membrane of conductance ``membrane``
    (default ``PARAMETERS``'); ``t_end`` then defaults to at least 10 swelling times
    (``linear.consolidation.osmotic_swelling_time``) and 25 e-foldings of the swollen cell's growth after them,
    ``dt_max`` to at most a tenth of a swelling time (or ``t_end/2000`` if that is longer), ``stop_delta_r`` to
    ``OSMOTIC_STOP_DELTA_R``.  ``progress(t, observables)``
    after every step."""
    if axon.poisson is None:
        raise ParameterError("poro needs the network's Poisson ratio (--poisson)")
    if axon.gamma:
        raise ParameterError("poro: a surface tension is not supported yet (gamma must be 0)")
    defaults = {name: PARAMETERS[name].default for name in ("t_end", "kappa", "imperfection", "onset_delta_r", "frames")}
    frames = defaults["frames"] if frames is None else PARAMETERS["frames"].check(frames)
    t_end = t_end_given = None if t_end is None else PARAMETERS["t_end"].check(t_end)
    kappa = defaults["kappa"] if kappa is None else PARAMETERS["kappa"].check(kappa)
    imperfection = defaults["imperfection"] if imperfection is None else imperfection
    onset_delta_r = defaults["onset_delta_r"] if onset_delta_r is None else onset_delta_r
    if membrane is not None and osmotic is None:
        raise ParameterError("membrane is the conductance of an osmotic bath: give --osmotic too")
    if osmotic is not None:
        osmotic = PARAMETERS["osmotic"].check(osmotic)
        membrane = PARAMETERS["membrane"].check(PARAMETERS["membrane"].default if membrane is None else membrane)
        if stop_delta_r is None:  # a bulge fed by the bath may swell without bound (a neo-Hookean cortex does not stiffen)
            stop_delta_r = OSMOTIC_STOP_DELTA_R
    law = depolymerisation if depolymerisation is not None and depolymerisation.rate > 0 else None
    if length is not None:
        length = PARAMETERS["length"].check(length)
        k, undrained, drained = tethered_poro_thresholds(axon, length)
    else:
        k, undrained, drained = poro_thresholds(axon, k)
    if axon.mu is None:
        axon = axon.replace(mu=0.8 * drained if law is not None else math.sqrt(undrained * drained))
    swelling_time = None
    if osmotic is not None:
        from ..constitutive import lame_lambda
        from ..linear.consolidation import osmotic_swelling_time
        from ..swelling import swelling_stiffness

        try:
            swollen = swollen_radii(axon, osmotic)
        except ValueError as exc:
            raise ParameterError(str(exc)) from None
        swelling_time = osmotic_swelling_time(axon.rho, lame_lambda(axon.poisson), swelling_stiffness(axon), kappa, membrane)
    if t_end is None:
        t_end = defaults["t_end"] if swelling_time is None else max(defaults["t_end"], 10.0 * swelling_time)
        if law is not None:  # until mu/m(t) reaches 1.5 mu_u, or the network has (nearly) reached its floor
            t_end = law.time_to(axon.mu, 1.5 * undrained) or law.settled_time()
    if law is not None and not law.modulus(t_end) >= 1e-6:
        raise ParameterError(f"t_end must be at most {law.time_of_modulus(1e-6):.6g} here (the network's modulus falls below "
                             f"1e-6 of its initial value after it), got {t_end:g}")
    start = time.time()
    comm = MPI.COMM_WORLD
    folder = RunFolder(Path(out), comm)
    folder.path.mkdir(parents=True, exist_ok=True)
    mode, disc = Mode(k), Discretisation(h=h, imperfection=imperfection)

    def build(discretisation, depolymerisation=None, bath=None):
        if length is None:
            return PoroProblem.cell(axon, Domain.cell(mode), discretisation, kappa, depolymerisation=depolymerisation, bath=bath,
                                    membrane=membrane or 1.0)
        return PoroProblem.tethered(axon, length, discretisation, None, kappa, depolymerisation=depolymerisation, where=where,
                                    bath=bath, membrane=membrane or 1.0)

    rate = build(Discretisation(h=h, imperfection=0.0)).leading_growth_rate()
    osmotic_context = {}
    if osmotic is not None:  # the swollen straight cell: its growth rate (FEM) and the collocation's neutral step of its wave
        from ..linear.swollen import swollen_neutral_values
        from ..swelling import osmotic_maximum

        s_swollen, a_fem = swollen_growth_rate(axon, k, osmotic, h, kappa, membrane, length)
        a_max, dpi_max = osmotic_maximum(axon)
        neutral = None
        if not axon.gamma:
            roots = swollen_neutral_values(axon, mode, "dpi", (0.0, dpi_max * (1 - 1e-9)), 21)
            neutral = float(roots[roots > 0][0]) if (roots > 0).any() else None
        osmotic_context = {"swelling_time": swelling_time, "swelling_equilibrium": swollen["a"], "swelling_fem_straight": a_fem,
                           "outer_radius_equilibrium": swollen["outer"], "osmotic_maximum": dpi_max, "swelling_maximum": a_max,
                           "swollen_growth_rate": s_swollen, "osmotic_neutral": neutral}
        rate = max(rate, s_swollen)
        if t_end_given is None and law is None:  # the swelling, then 25 e-foldings of the swollen cell's growth
            t_end = max(t_end, 10.0 * swelling_time + (25.0 / s_swollen if s_swollen > 0 else 0.0))
    params = {**axon.parameters(include_mu=True), "k": k, "kappa": kappa, "h": h, "imperfection": imperfection, "t_end": t_end,
              "onset_delta_r": onset_delta_r, **(law or Depolymerisation()).parameters(), "dt_max": dt_max, "length": length,
              **({"where": where.kind, "front": where.position, "width": where.width, "end": where.end} if where else {}),
              "watch_change": watch_change, "stop_delta_r": stop_delta_r, "osmotic": osmotic, "membrane": membrane,
              "processes": comm.size}
    if resume:  # older folders: no bath, one process
        folder.check_resume(params, {"osmotic": None, "membrane": None, "processes": 1})
    problem = build(disc, law, osmotic)
    folder.write_parameters(params, problem.W.dofmap.index_map.size_global)
    if dt_max is None:
        dt_max = 0.1 / rate if rate > 0 else np.inf
        if law is not None:
            dt_max = min(dt_max, 0.05 / law.rate)
        if swelling_time is not None:  # the swelling resolved, but not at the cost of 10^6 steps near a threshold
            dt_max = min(dt_max, max(0.1 * swelling_time, t_end / 2000.0))
    outer, restart, checkpoint = [problem.curve("outer")], None, checkpoint_path(folder.path, comm.rank)
    if resume and comm.allreduce(int(checkpoint.exists()), op=MPI.MIN):  # every process has its own
        with np.load(checkpoint) as saved:
            problem.restore(saved["state"], float(saved["time"]))
            outer = list(saved["outer"])
            restart = Trajectory.from_arrays({name[3:]: saved[name] for name in saved.files if name.startswith("tr_")})
        if len(set(comm.allgather(problem.time))) > 1:
            raise ValueError(f"--resume: the processes' checkpoints in {folder.path} are at different times (an interrupted "
                             "write): run again without --resume")
    last = {"steps": len(restart.times) if restart else 1, "time": time.time()}

    def record(t, prob, trajectory):
        outer.append(prob.curve("outer"))
        if progress is not None:
            progress(t, prob.observables())
        due = len(trajectory.times) - last["steps"] >= CHECKPOINT_STEPS or time.time() - last["time"] >= CHECKPOINT_SECONDS
        if comm.bcast(due, root=0):  # rank 0's clock decides: every process's checkpoint holds the same step
            save_npz(checkpoint, state=prob.get_state(), time=np.array(prob.time), outer=np.array(outer),
                     **{f"tr_{name}": value for name, value in trajectory.arrays().items()})
            last.update(steps=len(trajectory.times), time=time.time())

    # the undrained response first (one step of 1e-8, landed on), then steps from 1e-3 tau growing by 1.2 when easy
    settings = TimeSettings(t_end=t_end, dt=min(1e-3, dt_max, t_end), grow=1.2, dt_max=min(dt_max, t_end), land_on=(1e-8,),
                            watch="delta_r" if law is not None else None, watch_floor=0.01 * onset_delta_r, watch_after=1e-8,
                            watch_change=watch_change, stop_when=None if stop_delta_r is None else ("delta_r", stop_delta_r))
    error = None
    try:
        tr = march(problem, settings, callback=record, resume=restart)
    except ConvergenceError as exc:  # a failed march still writes what it has
        tr, error = exc.trajectory, f"{exc}"
    times = np.array(tr.times)
    rows = [{"t": t, **{name: tr[name][i] for name in COLUMNS[1:-1]}, "iterations": tr.iterations[i]} for i, t in enumerate(times)]
    if folder.rank == 0:
        write_csv(folder.path / "trajectory.csv", rows, COLUMNS)
        save_npz(folder.path / "profiles.npz", t=times, outer=np.array(outer))
    delta = tr["delta_r"]
    fast = np.flatnonzero(np.isclose(times, 1e-8, rtol=1e-9, atol=0.0))  # the landed-on time of the undrained step
    onset = onset_time(times, delta, onset_delta_r)
    summary = {"k": k, "mu": axon.mu, "poisson": axon.poisson, "kappa": kappa, "h": h, "length": length,
               "undrained_threshold": undrained, "drained_threshold": drained, "growth_rate": rate,
               **(law or Depolymerisation()).parameters(),
               "drained_time": law.time_to(axon.mu, drained) if law else None,
               "undrained_time": law.time_to(axon.mu, undrained) if law else None,
               "mu_final": axon.mu / problem.modulus(times[-1]),
               "mu_onset": None if onset is None else axon.mu / problem.modulus(onset),
               "delta_r_undrained": float(delta[fast[0]]) if fast.size else None, "delta_r_final": float(delta[-1]),
               "t_final": float(times[-1]), "onset_time": onset, "onset_delta_r": onset_delta_r,
               "water_final": float(tr["water"][-1]), "water_moved_final": float(tr["water_moved"][-1]),
               "J_min": float(tr["J_min"].min()), "J_max": float(tr["J_max"].max()),
               "steps": len(times) - 1, "rejected": tr.rejected, "seconds": time.time() - start,
               **({"osmotic": osmotic, "membrane": membrane, **osmotic_context,
                   "swelling_final": float(np.mean(problem.curve("interface")[:, 1])) / axon.rho} if osmotic is not None else {}),
               "trajectory_csv": str(folder.path / "trajectory.csv"), "error": error}
    if folder.rank == 0 and len(times) > 1:
        from ..io import save_animation
        from ..plotting.poro import animation_in_time, plot_kymograph_in_time
        from .figures import _save

        fig = plot_kymograph_in_time(times, outer, delta, {**summary, "rho": axon.rho})
        summary["figures"] = [str(f) for f in _save({"kymograph": fig}, folder.path)]
        if frames:
            gif = save_animation(animation_in_time(times, outer, delta, frames), folder.path / "animation.gif", fps=8)
            summary["figures"].append(str(gif))
    folder.write_summary(summary)
    return summary

