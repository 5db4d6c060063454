"""The perfect axon on the finite-element mesh: its onset (the first bifurcation of the straight branch)
and the supercritical pitchfork past it.

The straight axon is an exact discrete solution (``fem.forms``), so on the perfect axon
(imperfection 0) the bifurcation is sharp: the smallest eigenvalue of the constrained Hessian
crosses zero at the FEM onset, which the continuation engine locates as an event.  This is
the onset ``postbuckle`` reports (the dip of the smallest eigenvalue on an imperfect branch is
biased by the imperfection), and the start of the pitchfork fit.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
from mpi4py import MPI

from ..continuation import Branch, BranchPointCurve, ContinuationError, NewtonSettings, Settings, continuation
from ..continuation.newton import Correctors
from ..continuation.normalform import normal_form
from ..continuation.protocol import weighted_dot
from ..fem.forms import Discretisation
from ..fem.geometry import Domain
from ..fem.problem import SECOND_PARAMETERS, AxonProblem
from ..io import write_csv
from ..linear import critical_point, marginal_mu
from ..model import Axon, Mode, ParameterError
from ..runfolder import RunFolder

__all__ = ["perfect_axon_branch", "fem_onset", "pitchfork_fit", "criticality", "TRACKED", "bifurcation_point", "onset_curve",
           "fixed_amplitude_states", "tricritical_tension", "tricritical_curve"]

#: the parameters an onset curve can run along: on one mesh (the forms' constants) or on a mesh per value
TRACKED = ("lambda_a", "gamma", "rho", "k")


def perfect_axon_branch(axon: Axon, mode: Mode, disc: Discretisation, out, window, ds: float, method: str = "natural",
                        switch_amplitude: float = 0.0, comm=None, resume: bool = False, ds_max: float | None = None,
                        warm_start: float | None = None, locate_tol: float = 1e-6) -> Branch:
    """Continue one periodic cell of the perfect axon (no imperfection) over ``window = (mu_start, mu_stop)``.

    ``warm_start``: a stiffness ratio below the window at which the straight state is first converged
    (the discrete straight state carries the quadrature error of the base pressure, ~1e-12)."""
    problem = AxonProblem(axon, Domain.cell(mode), dataclasses.replace(disc, imperfection=0.0), comm)
    if warm_start is not None:
        Correctors(problem, problem.parameter, NewtonSettings()).natural(warm_start)
    settings = Settings(start=window[0], stop=window[1], ds=ds, ds_max=ds if ds_max is None else ds_max, method=method,
                        switch_amplitude=switch_amplitude, locate_tol=locate_tol)
    return continuation(problem, settings, out, resume=resume, rank=problem.comm.rank, columns=problem.columns)


def fem_onset(axon: Axon, mode: Mode, disc: Discretisation, out, linear: float | None = None, window=(0.95, 1.05), ds: float = 0.01,
              ds_max: float | None = None, comm=None, resume: bool = False, locate_tol: float = 1e-10) -> float | None:
    """The FEM onset at the mode's wave number: the first located bifurcation of the perfect axon's straight branch,
    searched in ``window`` x the linear ``mu(k)`` (None if none there).

    Located to ``locate_tol`` in ``log mu``, so that the reported digits are converged: at 1e-6 the
    last secant iterate can be 2.5e-7 off (rho = 0.9, h = 0.1: 594.512286, where the converged value
    is 594.5121351), and a rounding-level change of the Jacobian moves it that much."""
    linear = float(marginal_mu(axon, mode)) if linear is None else linear
    branch = perfect_axon_branch(axon, mode, disc, out, (window[0] * linear, window[1] * linear), ds, ds_max=ds_max, comm=comm,
                                 resume=resume, warm_start=0.9 * linear, locate_tol=locate_tol)
    return float(branch.bifurcations[0]) if branch.bifurcations else None


def pitchfork_fit(axon: Axon, h: float, out, k: float | None = None, window=(1e-4, 0.06), comm=None) -> dict:
    """Exponent ``beta`` of ``Delta r ~ (mu - mu_c)^beta`` on the bifurcated branch of the perfect axon.

    Straight branch from 0.98 x the linear threshold, zero crossing of the smallest eigenvalue
    (``mu_c``), branch switching along the critical mode, pseudo-arclength continuation to
    1.06 x; least-squares fit of ``log Delta r`` on ``log(mu/mu_c - 1)`` over ``window``.
    Returns ``{mu_c, linear_mu, beta, points, range, ...}``.
    """
    mode = critical_point(axon).mode if k is None else Mode(k)
    lin = float(marginal_mu(axon, mode))
    branch = perfect_axon_branch(axon, mode, Discretisation(h=h), out, (0.98 * lin, 1.06 * lin), 0.004, method="arclength",
                                 switch_amplitude=2e-2, comm=comm, warm_start=0.9 * lin)
    if not branch.bifurcations:
        raise ContinuationError(f"no zero crossing of the smallest eigenvalue in [0.98, 1.06] x {lin:.6g}", branch)
    mu_c = branch.bifurcations[0]
    pts = np.array([(r["mu"], r["delta_r"]) for r in branch.points
                    if window[0] < r["mu"] / mu_c - 1 < window[1] and r["delta_r"] > 1e-6])
    if len(pts) < 3:
        raise ContinuationError(f"only {len(pts)} points of the bifurcated branch in the fit window", branch)
    x, y = np.log(pts[:, 0] / mu_c - 1), np.log(pts[:, 1])
    beta = float(np.polyfit(x, y, 1)[0])
    return {**axon.parameters(), "h": h, "k": float(mode.k), "mu_c": mu_c, "linear_mu": lin, "beta": beta,
            "points": int(len(pts)), "range": [float(np.exp(x.min())), float(np.exp(x.max()))]}


def criticality(axon: Axon, mode: Mode, disc: Discretisation, out, comm=None) -> dict:
    """The normal form of the perfect cell's first bifurcation (``continuation.normalform``): the FEM onset ``mu_c``
    (``fem_onset``), then at the straight state there, with the critical eigenvector, the coefficients of
    ``a log(mu/mu_c) A + c A^2 + b A^3 = 0``; ``criticality`` (``"supercritical"``: b > 0, a continuous onset;
    ``"subcritical"``: abrupt) and ``amplitude_coefficient`` ``C`` of ``Delta r ~ C sqrt(log(mu/mu_c))`` (to first
    order ``C sqrt(mu/mu_c - 1)``), on the same mesh.  Returns those with ``a``, ``b``, ``c``, ``linear_mu``."""
    from pathlib import Path

    lin = float(marginal_mu(axon, mode))
    mu_c = fem_onset(axon, mode, disc, Path(out) / "onset", linear=lin, comm=comm)
    if mu_c is None:
        raise ContinuationError(f"no FEM onset within 5 % of the linear mu(k) = {lin:.6g}", Branch("mu", [], []))
    problem = AxonProblem(axon, Domain.cell(mode), dataclasses.replace(disc, imperfection=0.0), comm)
    newton = Correctors(problem, problem.parameter, NewtonSettings())
    newton.natural(0.9 * lin)
    newton.natural(mu_c * math.exp(-1e-4))  # the straight state (an exact discrete solution for every mu) just below
    below = problem.get_state()
    newton.natural(mu_c)
    # at mu_c J is singular to the location's tolerance: Newton's last step drifts along the critical mode by rounding
    # over sigma (3e-5 at h = 0.2).  The straight branch has no component along the mode (its symmetry): remove it.
    problem.factorize(mu_c)
    problem.stability()
    phi, x = problem.eigenvector, problem.get_state()
    drift = weighted_dot(problem, phi, x - below) / weighted_dot(problem, phi, phi)
    problem.set_state(x - drift * phi)
    problem.factorize(mu_c)
    problem.stability()
    nf = normal_form(problem, mu_c, problem.eigenvector)
    return {**axon.parameters(), "k": float(mode.k), "h": disc.h, "mu_c": mu_c, "linear_mu": lin, "a": nf.a, "b": nf.b,
            "c": nf.c, "criticality": nf.criticality, "amplitude_coefficient": nf.coefficient("delta_r")}


def _onset_point(axon: Axon, mode: Mode, disc: Discretisation, second: str, linear: float, comm=None, normal_form=False,
                 parameter: str = "mu"):
    """The FEM cell's straight state at the linear threshold ``linear`` of ``parameter`` (``mu``, or ``gamma`` at the
    axon's mu), and the ``BranchPointCurve`` of its bifurcation there (started from the eigenvector of the smallest
    eigenvalue), the second parameter ``second``."""
    problem = AxonProblem(axon, Domain.cell(mode), dataclasses.replace(disc, imperfection=0.0), comm, parameter=parameter,
                          second=second)
    problem.factorize(linear)
    problem.stability()
    value = getattr(axon, second) if second != "lambda_a" else axon.lambda_theta
    return problem, BranchPointCurve(problem, linear, value, problem.eigenvector, normal_form=normal_form)


def _row(axon: Axon, mode: Mode, linear: float, observed: dict, normal_form: bool, name: str = "mu") -> dict:
    row = {"k": float(mode.k), f"{name}_c": observed[name], f"linear_{name}": linear,
           "relative_difference": observed[name] / linear - 1}
    if normal_form:
        row.update({"coefficient": observed["nf_b"], "amplitude_coefficient": observed["C_delta_r"],
                    "criticality": "supercritical" if observed["nf_b"] > 0 else "subcritical"})
    return row


def _threshold(axon: Axon, k, solve_for: str = "mu") -> tuple:
    """``(mode, linear threshold)`` of the cell in ``solve_for`` (``mu``; or ``gamma`` at the axon's mu): ``k`` a
    number, or ``"critical"`` (``k_cr`` of the linear analysis); ``ParameterError`` naming the axon where the cell has no
    finite threshold (above mu = 1)."""
    from ..linear import marginal_curve
    from ..linear.critical import BelowMuMinError

    if solve_for == "gamma" and axon.mu is None:
        raise ParameterError("the onset in the tension is at a fixed stiffness ratio: give mu (--mu)")
    if k == "critical":
        try:
            cp = critical_point(axon, solve_for=solve_for)
        except BelowMuMinError as exc:
            raise ParameterError(f"{axon.label()}: no onset of a cell (the capillary band is unstable already: {exc})") from None
        if cp.k_cr is None or cp.k_cr == 0:
            raise ParameterError(f"{axon.label()}: no finite critical wave number (stable, or a long-wave onset): give --k")
        k = cp.k_cr
    mode = Mode(k)
    if solve_for == "mu":
        linear = float(marginal_mu(axon, mode))
    else:
        linear = float(np.ravel(marginal_curve(axon.replace(gamma=0.0), mode, solve_for="gamma").values)[0])
    if not math.isfinite(linear):
        raise ParameterError(f"{axon.label()}: the cell of k = {mode.k:.6g} has no linear threshold in {solve_for}"
                             + (" above mu = 1" if solve_for == "mu" else "")
                             + f" (stable for every {solve_for}, or unstable at every one): give a range where it has one")
    return mode, linear


def bifurcation_point(axon: Axon, k="critical", disc: Discretisation = Discretisation(), comm=None,
                      normal_form: bool = False, solve_for: str = "mu") -> dict:
    """The FEM onset of one perfect cell of wave number ``k`` (or ``"critical"``: ``k_cr``) in ``solve_for`` (``mu``,
    or ``gamma`` at the axon's mu: a tension raised on a given axon) as the solution of the minimally augmented system
    of ``continuation.branchpoint``, by Newton from the linear threshold on the straight state (no continuation); with
    ``normal_form``, the reduced equation there (``b`` does not depend on the parameter that crosses the point; ``a``
    and ``C`` do: ``Delta r ~ C sqrt(log(mu/mu_c))``, or ``C sqrt(Gamma - Gamma_c)``).  Returns ``k``, ``mu_c`` and
    ``linear_mu`` (or ``gamma_c``, ``linear_gamma``), ``relative_difference`` (and ``coefficient`` b,
    ``amplitude_coefficient`` C, ``criticality``), ``dofs``."""
    if solve_for not in ("mu", "gamma"):
        raise ParameterError(f"solve_for must be mu or gamma, got {solve_for!r}")
    mode, linear = _threshold(axon, k, solve_for)
    second = "gamma" if solve_for == "mu" else "mu"
    problem, curve = _onset_point(axon.replace(**{solve_for: linear}), mode, disc, second, linear, comm, normal_form, solve_for)
    Correctors(curve, curve.parameter, NewtonSettings()).natural(getattr(axon, second))
    curve.factorize(getattr(axon, second))
    return {**_row(axon, mode, linear, curve.observables(), normal_form, solve_for), "dofs": problem.dofs}


def onset_curve(axon: Axon, parameter: str, values, out, k=None, disc: Discretisation = Discretisation(),
                normal_form: bool = False, comm=None, progress=None) -> dict:
    """The FEM onset ``mu_c`` of one periodic cell along a second ``parameter`` (``TRACKED``) at ``values``, with the
    linear threshold ``mu(k)`` of each (the check) and, with ``normal_form``, the cubic coefficient and ``C`` of the
    reduced equation at each onset (``criticality``).

    The onset is the bifurcation of the straight state (an exact discrete solution), solved as the minimally augmented
    system of ``continuation.branchpoint`` by Newton from the linear threshold.  Along ``lambda_a`` and ``gamma`` (the
    forms' constants) on one cell, one curve is continued by the engine from the first value, landing on each; ``rho``
    and ``k`` change the mesh, and so does ``k = "critical"`` (the cell at each value's ``k_cr``): there each value is
    ``bifurcation_point`` on its own mesh.  ``k``: the cell's wave number (default: ``k_cr`` at the first value; along
    ``k``, the values).  Writes ``params.json``, ``onset_curve.csv`` and ``summary.json`` in ``out``; returns the
    summary: ``parameter``, ``k`` (``None`` when it varies), ``h``, ``onset_curve`` ``[[value, mu_c], ...]``, ``linear``
    ``[[value, mu], ...]``, ``relative_difference``, ``wave_numbers``, and with the normal form its ``coefficient`` (b),
    ``amplitude_coefficient`` (C of ``Delta r ~ C sqrt(mu/mu_c - 1)``) and ``criticality`` per value, and
    ``tricritical`` ``[[value, mu_c], ...]`` where ``b`` vanishes: events of the continued curve (located by the engine
    to 1e-8 in the parameter), or on a mesh per value a sign change of ``b`` between two
    values refined by Brent's method to 1e-7 (relative).  ``ParameterError`` (one line) where a cell has no threshold."""
    from pathlib import Path

    from scipy.optimize import brentq

    if parameter not in TRACKED:
        raise ParameterError(f"parameter must be one of {', '.join(TRACKED)}, got {parameter!r}")
    values = [float(v) for v in values]
    if len(values) < 2 or len(set(values)) != len(values):
        raise ParameterError(f"--{parameter.replace('_', '-')} needs at least two different values (start:stop:count)")
    if parameter == "lambda_a" and axon.lambda_theta != axon.lambda_z:
        raise ParameterError("an onset curve in lambda_a needs an isotropic active strain (give --lambda-a, not the two stretches)")
    at = (lambda v: axon) if parameter == "k" else (lambda v: axon.replace(**{parameter: v}))  # noqa: E731
    if parameter == "k":
        ks = values
    else:
        ks = [_threshold(at(values[0]), "critical")[0].k if k is None else k] * len(values)
    thresholds = [_threshold(at(v), kv) for v, kv in zip(values, ks)]  # bad input: one line, before any FEM
    one_cell = parameter in SECOND_PARAMETERS and k != "critical"
    out = Path(out)
    folder = RunFolder(out, MPI.COMM_WORLD if comm is None else comm)
    fixed = {name: v for name, v in axon.parameters().items() if name != parameter}
    rows, degenerate = [], []

    def record(value, row):
        rows.append({parameter: value, **row})
        if progress is not None:
            progress(rows[-1])

    if one_cell:
        (mode, linear0) = thresholds[0]
        problem, curve = _onset_point(at(values[0]), mode, disc, parameter, linear0, comm, normal_form)
        step = abs(values[1] - values[0])
        wanted = iter(zip(values, thresholds))
        target = [next(wanted)]

        def on_point(row):  # the engine lands on every value, in order
            if target[0] is not None and abs(row[parameter] - target[0][0]) <= 1e-12 * max(1.0, abs(target[0][0])):
                record(target[0][0], _row(at(target[0][0]), mode, target[0][1][1], row, normal_form))
                target[0] = next(wanted, None)

        branch = continuation(curve, Settings(start=values[0], stop=values[-1], ds=step, ds_max=step, ds_min=step * 1e-3,
                                              method="natural", land_on=tuple(values), locate_tol=1e-8), out / "curve",
                              rank=problem.comm.rank, progress=on_point)
        for event in branch.events if normal_form else ():  # the cubic coefficient's zeros: where the onset turns abrupt
            if event.located:
                degenerate.append([event.value, event.at["mu"]])
        if len(rows) != len(values):
            raise ContinuationError(f"the onset curve reached {len(rows)} of {len(values)} values of {parameter}",
                                    Branch(parameter, [], []))
    else:
        @functools.lru_cache(maxsize=None)  # Brent's last evaluation is the root's: not computed twice
        def point(v, kv):
            return bifurcation_point(at(v), kv, disc, comm, normal_form)

        for v, kv in zip(values, ks):
            record(v, point(v, kv))
        for r0, r1, kv in zip(rows, rows[1:], ks) if normal_form else ():
            if r0["coefficient"] * r1["coefficient"] < 0:
                root = brentq(lambda v: point(v, kv if parameter != "k" else v)["coefficient"], r0[parameter], r1[parameter],
                              xtol=1e-7 * max(1.0, abs(r0[parameter])))
                degenerate.append([root, point(root, kv if parameter != "k" else root)["mu_c"]])
    k_fixed = ks[0] if parameter != "k" and k != "critical" else None
    folder.write_parameters({**fixed, "parameter": parameter, "values": values, "k": k_fixed, "h": disc.h,
                             "normal_form": normal_form}, problem.dofs if one_cell else rows[0]["dofs"])
    if folder.rank == 0:
        write_csv(out / "onset_curve.csv", rows, list(rows[0]))
    summary = {**fixed, "parameter": parameter, "k": k_fixed, "h": disc.h,
               "onset_curve": [[r[parameter], r["mu_c"]] for r in rows], "linear": [[r[parameter], r["linear_mu"]] for r in rows],
               "relative_difference": [r["relative_difference"] for r in rows], "wave_numbers": [r["k"] for r in rows]}
    if normal_form:
        summary.update({"coefficient": [[r[parameter], r["coefficient"]] for r in rows],
                        "amplitude_coefficient": [[r[parameter], r["amplitude_coefficient"]] for r in rows],
                        "criticality": [r["criticality"] for r in rows], "tricritical": degenerate})
    folder.write_summary(summary)
    return summary


def fixed_amplitude_states(axon: Axon, k, disc: Discretisation, amplitudes, comm=None) -> dict:
    """The bifurcated states of one perfect cell at fixed amplitudes ``A`` along the critical mode, against the normal
    form (the independent route for its cubic coefficient and its sign): from the onset (``bifurcation_point``'s
    system) with its null vector ``phi`` (unit arclength norm), ``F(x, mu) = 0`` with ``<w phi, x - x_c> = A`` (the
    bordered corrector), so that ``eps = log(mu/mu_c)`` follows the branch through a fold too.  The reduced equation
    ``a eps A + b A^3 = 0`` (``c = 0``: the cell's symmetry) predicts ``eps / A^2 -> -b / a``: a supercritical onset
    has the branch above ``mu_c`` (``-b/a > 0``, as ``a < 0``), a subcritical one below it.  Returns ``mu_c``, ``a``,
    ``b``, ``predicted`` (``-b/a``), ``rows`` (``amplitude``, ``mu``, ``eps``, ``ratio`` = eps / A^2, ``delta_r``) and
    ``extrapolated``: the ratio at ``A -> 0`` from the two smallest amplitudes (Richardson in ``A^2``)."""
    mode, linear = _threshold(axon, k)
    problem, curve = _onset_point(axon, mode, disc, "gamma", linear, comm, normal_form=True)
    Correctors(curve, curve.parameter, NewtonSettings()).natural(axon.gamma)
    curve.factorize(axon.gamma)
    nf = curve.normal_form()
    x_c, mu_c = problem.get_state(), curve.lam
    phi = curve.null_vector
    phi = phi / math.sqrt(weighted_dot(problem, phi, phi))
    par = problem.parameter
    s_c = par.to_s(mu_c)
    newton = Correctors(problem, par, NewtonSettings())
    rows = []
    for amp in sorted(float(a) for a in amplitudes):
        eps, delta_r = [], []
        for signed in (amp, -amp):  # the two halves: their mean removes the A^-1 term of the mesh's small c (odd in A)
            problem.set_state(x_c + signed * phi)
            _, s = newton.bordered(x_c, s_c, phi, 0.0, signed, s_c - nf.b / nf.a * amp * amp, polish=True)
            eps.append(s - s_c)
            delta_r.append(problem.observables()["delta_r"])
        mean = 0.5 * (eps[0] + eps[1])
        rows.append({"amplitude": amp, "mu": par.from_s(s_c + mean), "eps": mean, "ratio": mean / amp**2,
                     "asymmetry": 0.5 * (eps[0] - eps[1]) / amp**2, "delta_r": delta_r[0]})
    (a1, r1), (a2, r2) = [(r["amplitude"], r["ratio"]) for r in rows[:2]]
    return {"k": float(mode.k), "mu_c": mu_c, "a": nf.a, "b": nf.b, "predicted": -nf.b / nf.a, "rows": rows,
            "extrapolated": (a2**2 * r1 - a1**2 * r2) / (a2**2 - a1**2)}


def tricritical_tension(axon: Axon, gammas, k="critical", disc: Discretisation = Discretisation(), comm=None,
                        xtol: float = 1e-6) -> dict:
    """The tension ``Gamma_t`` where the onset of one cell turns from continuous to abrupt (the cubic coefficient ``b``
    of the normal form vanishes) for the axon's rho and active strain: ``bifurcation_point`` with the normal form at
    each of ``gammas`` (increasing) where the linear analysis gives the cell a threshold, and at the end of that range
    (located by bisection on the linear analysis to 1e-4, minus 0.2 %: past it the capillary band is unstable at every
    mu, and ``b`` often changes sign just before), until ``b`` changes sign; then Brent's method on ``b(Gamma)`` to
    ``xtol`` (relative).  ``k``: the cell's wave number, or ``"critical"`` (``k_cr`` at each tension: the physical
    onset of a long axon).  Returns ``gamma_t`` (None if ``b`` keeps its sign over the scan), ``mu_t`` and ``k_t`` there,
    ``gamma_end`` (the end of the range with a threshold; None if it holds the whole scan) and the scan's ``rows``."""
    from scipy.optimize import brentq

    def has_threshold(g):
        try:
            _threshold(axon.replace(gamma=g), k)
            return True
        except ParameterError:
            return False

    scan, end = [], None
    for g in (float(v) for v in gammas):
        if not has_threshold(g):
            lo, hi = (scan[-1], g) if scan else (None, g)
            if lo is not None:
                while hi - lo > 1e-4 * hi:
                    mid = 0.5 * (lo + hi)
                    lo, hi = (mid, hi) if has_threshold(mid) else (lo, mid)
                end = lo
                scan.append(lo * (1 - 2e-3))
            break
        scan.append(g)

    @functools.lru_cache(maxsize=None)  # Brent's last evaluation is the root's: not computed twice
    def b_at(g):
        return bifurcation_point(axon.replace(gamma=g), k, disc, comm, normal_form=True)

    rows = []
    for g in scan:
        rows.append({"gamma": g, **b_at(g)})
        if len(rows) > 1 and rows[-2]["coefficient"] * rows[-1]["coefficient"] < 0:
            g_t = brentq(lambda x: b_at(x)["coefficient"], rows[-2]["gamma"], g, xtol=xtol * abs(g))
            at = b_at(g_t)
            return {"gamma_t": g_t, "mu_t": at["mu_c"], "k_t": at["k"], "gamma_end": end, "rows": rows}
    return {"gamma_t": None, "mu_t": None, "k_t": None, "gamma_end": end, "rows": rows}


def tricritical_curve(axon: Axon, lambda_as, gammas, out, k="critical", disc: Discretisation = Discretisation(), comm=None,
                      progress=None) -> dict:
    """The phase diagram of the onset's criticality over (lambda_a, Gamma) at the axon's rho: for each active strain,
    ``tricritical_tension`` over ``gammas`` (the tension where the onset turns abrupt, and where the cell's threshold
    ends).  Writes ``tricritical.csv``, ``summary.json`` and the figure ``phase_diagram.png``/``.pdf`` in ``out``;
    returns the summary: ``rho``, ``k``, ``h``, ``rows`` (``lambda_a``, ``gamma_t``, ``mu_t``, ``k_t``, ``gamma_end``,
    ``b_first``: b at the first tension), ``tricritical`` ``[[lambda_a, gamma_t], ...]`` (where there is one)."""
    from pathlib import Path

    from .figures import _save

    out = Path(out)
    folder = RunFolder(out, MPI.COMM_WORLD if comm is None else comm)
    for la in lambda_as:  # bad input: one line, before any FEM
        _threshold(axon.replace(lambda_a=float(la), gamma=float(gammas[0])), k)
    rows = []
    for la in (float(v) for v in lambda_as):
        res = tricritical_tension(axon.replace(lambda_a=la), gammas, k, disc, comm)
        rows.append({"lambda_a": la, "gamma_t": res["gamma_t"], "mu_t": res["mu_t"], "k_t": res["k_t"],
                     "gamma_end": res["gamma_end"], "b_first": res["rows"][0]["coefficient"], "dofs": res["rows"][0]["dofs"]})
        if progress is not None:
            progress(rows[-1])
    folder.write_parameters({"rho": axon.rho, "lambda_a": [float(v) for v in lambda_as], "gamma": [float(g) for g in gammas],
                             "k": k, "h": disc.h}, rows[0]["dofs"])
    summary = {"rho": axon.rho, "k": k, "h": disc.h, "gammas": [float(g) for g in gammas], "rows": rows,
               "tricritical": [[r["lambda_a"], r["gamma_t"]] for r in rows if r["gamma_t"] is not None]}
    if folder.rank == 0:
        from ..plotting.linear import plot_criticality_phase_diagram

        write_csv(out / "tricritical.csv", rows, list(rows[0]))
        fig = plot_criticality_phase_diagram(rows, max(summary["gammas"]), f"rho = {axon.rho:g}, h = {disc.h:g}, "
                                             + ("k = k_cr" if k == "critical" else f"k = {k:g}"))
        summary["figures"] = [str(f) for f in _save({"phase_diagram": fig}, out)]
    folder.write_summary(summary)
    return summary
