"""Command line: a thin shell over the library (argparse, tqdm).  It parses, builds the model objects, calls one API
function per command (``linear``, ``workflows``, ``units``) and prints.

Every option of a model or run parameter comes from its description (``parameters.PARAMETERS``): the option name, the
check and the help text.  Every failure is one line on stderr, ``axonbeading: error: ...``, and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from . import __version__
from .model import Axon, Mode, ParameterError
from .paper import PAPER_H
from .parameters import PARAMETERS, PORO_DEFAULTS

MAX_GRID = 10_000
#: The words of the active-strain rule on the command line.
STRAIN_FLAGS = {name: PARAMETERS[name].flag for name in ("lambda_a", "lambda_theta", "lambda_z")}


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise SystemExit(_fail(message))


def _fail(message: str) -> int:
    print(f"axonbeading: error: {message}", file=sys.stderr)
    return 2


# -- option types from the parameter descriptions ---------------------------------------------------
def grid(text: str, name: str) -> list:
    """A number or ``start:stop:count`` (``1 <= count <= MAX_GRID``) as a list of floats (``ParameterError`` naming
    ``name`` otherwise)."""
    parts = text.split(":")
    try:
        if len(parts) == 1:
            return [float(parts[0])]
        if len(parts) == 3 and 1 <= int(parts[2]) <= MAX_GRID:
            return np.linspace(float(parts[0]), float(parts[1]), int(parts[2])).tolist()
    except ValueError:
        pass
    raise ParameterError(f"{name} must be a number or start:stop:count (1 <= count <= {MAX_GRID}), got {text!r}")


def _typed(name: str, grids: bool = False):
    """argparse type of the described parameter ``name``: one checked value, or (``grids``) a number or
    ``start:stop:count`` as a list of checked values; the message names the parameter and its range (argparse adds
    the option)."""
    spec = PARAMETERS[name]

    def conv(text):
        try:
            if grids:
                return [spec.check(v) for v in grid(text, name)]
            return spec.check(text)
        except ParameterError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    conv.__name__ = name
    return conv


def option(p, name: str, *, grids: bool = False, help: str | None = None, flag: str | None = None, **kwargs):
    """Add the option of the described parameter ``name`` to ``p``: its flag, type and help (the description, its range
    and default; ``help`` replaces the description, ``flag`` the option's name); ``kwargs`` go to ``add_argument``
    (``default`` overrides the description's, ``dest`` the name)."""
    spec = PARAMETERS[name]
    default = kwargs.pop("default", spec.default)
    dest = kwargs.pop("dest", name)
    text = f"{help or spec.help}, {spec.range}" + ("" if default is None or grids else f" (default {_word(default)})")
    if grids:
        text += ": a number or start:stop:count"
    kwargs.setdefault("type", _typed(name, grids))
    if spec.choices:
        kwargs.pop("type")
        kwargs["choices"] = list(spec.choices)
    p.add_argument(flag or spec.flag, dest=dest, default=default, help=text.replace("%", "%%"), **kwargs)


def _word(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def _folder(text):
    """argparse type for an output folder: a path that is a folder or does not exist yet."""
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"{text} exists and is not a folder (give a new or an existing folder)")
    return path


def _flat(lists):
    return None if lists is None else [v for part in lists for v in part]


def _strain(p, grids: bool = False):
    """The active strain (``--lambda-a``, or ``--lambda-theta`` and ``--lambda-z``) and the tension ``--gamma``."""
    option(p, "lambda_a", grids=grids)
    option(p, "lambda_theta", grids=grids, help="hoop active stretch (default: --lambda-a)")
    option(p, "lambda_z", grids=grids, help="axial active stretch (default: --lambda-a)")
    option(p, "gamma", grids=grids, default=[0.0] if grids else 0.0)


def _axon_options(p):
    option(p, "rho", required=True)
    _strain(p)


def _out(p, resume: bool = True, json_flag: bool = True, help: str = "run folder"):
    p.add_argument("--out", type=_folder, required=True, help=help)
    if resume:
        p.add_argument("--resume", action="store_true", help="continue an interrupted run in --out")
    if json_flag:
        p.add_argument("--json", action="store_true", help="print one JSON object instead of text")


def _axon(a, mu=None) -> Axon:
    """The axon of the options ``--rho``, the active strain and ``--gamma`` (the strain rule in the options' words)."""
    return Axon.from_parameters({"rho": a.rho, "lambda_a": a.lambda_a, "lambda_theta": a.lambda_theta, "lambda_z": a.lambda_z,
                                 "gamma": a.gamma, "poisson": getattr(a, "poisson", None)}, mu=mu, names=STRAIN_FLAGS)


# -- the commands: their options ---------------------------------------------------------------------
def _linear_options(p):
    _axon_options(p)
    option(p, "m")
    option(p, "mu_min")
    option(p, "solve_for")
    option(p, "poisson")
    option(p, "mu", help="stiffness ratio mu_o/mu_i (the fixed one with --solve-for gamma)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")


def _marginal_options(p):
    _linear_options(p)
    option(p, "k", nargs="+", help="wave numbers (default: 200 points on (0, 2] and a plot)")
    p.add_argument("--out", type=_folder, default=Path("results"), help="folder for the plot (default: results)")


def _map_options(p):
    option(p, "rho", grids=True, required=True)
    _strain(p, grids=True)
    option(p, "mu", grids=True, help="stiffness ratio (with --solve-for gamma)")
    option(p, "poisson", grids=True)
    option(p, "solve_for")
    option(p, "m")
    option(p, "mu_min")
    _out(p, resume=False, json_flag=False, help="output folder")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def _postbuckle_options(p):
    _axon_options(p)
    option(p, "k", help="wave number of the cell (default: k_cr of the linear analysis)")
    option(p, "h", help=f"maximum cell diameter in Ro (the default: Delta r within 1e-3 of the finest mesh; the paper's mesh: "
                        f"--h {PAPER_H:g})")
    option(p, "mu_max")
    option(p, "mu_min")
    option(p, "imperfection")
    option(p, "ds", default=0.2, help="largest step, in log(mu) and displacement norm")
    option(p, "method")
    option(p, "eigenvalue_every", metavar="N", help="the smallest eigenvalues at every N-th point only, the inertia (stability) "
                                                    "at every point (N > 1 saves about 8 % at h = 0.1)")
    option(p, "save_at", nargs="+", default=[], metavar="MU", help="also write the fields to state_mu<MU>.xdmf when the branch "
                                                                   "reaches these mu")
    _out(p)


def _criticality_options(p):
    _axon_options(p)
    option(p, "k", help="wave number of the cell (default: k_cr of the linear analysis)")
    option(p, "h", default=0.2, help="maximum cell diameter in Ro (the coefficients are those of this mesh)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")


def _track_options(p):
    for name in ("rho", "lambda_a", "gamma", "k"):
        option(p, name, grids=True, required=name in ("rho", "lambda_a"), default=[0.0] if name == "gamma" else None,
               help={"k": "axial wave number of the cell (default: k_cr of the linear analysis at the first value)"}.get(name))
    option(p, "h")
    p.add_argument("--critical-k", dest="critical_k", action="store_true",
                   help="the cell at each value's critical wave number k_cr (a mesh per value) instead of one k")
    p.add_argument("--normal-form", dest="normal_form", action="store_true",
                   help="the normal form at every onset: criticality, the cubic coefficient and C of Delta r ~ C sqrt(mu/mu_c - 1)")
    _out(p, resume=False)


def _tricritical_options(p):
    option(p, "rho", required=True)
    option(p, "lambda_a", grids=True, required=True)
    option(p, "gamma", grids=True, default=None, required=True,
           help="the tensions scanned for each lambda_a (increasing; the scan also visits the end of the cell's threshold)")
    option(p, "k", help="wave number of the cell (default: k_cr at each point, the onset of a long axon)")
    option(p, "h", default=0.2)
    _out(p, resume=False)


def _states_options(p):
    _axon_options(p)
    option(p, "mu", required=True, help="stiffness ratio mu_o/mu_i at which every state is sought (with --gamma: the fixed one, "
                                        "the states being sought at the tension --gamma, continued in it; with --profile: "
                                        "the damaged part's, mu_d)")
    option(p, "length", required=True)
    option(p, "h", default=0.2)
    p.add_argument("--steps", type=int, default=16, help="values of mu (or of Gamma, with --gamma; geometric) from below the "
                                                         "first threshold (default 16)")
    option(p, "workers", default=None, help="run the continuations and searches on a local Dask cluster of this many worker "
                                            "processes (default: in this process)")
    p.add_argument("--scheduler", help="address (or scheduler file) of a running Dask cluster to run them on")
    option(p, "seed")
    option(p, "search")
    option(p, "search_h")
    p.add_argument("--capillary", action="store_true",
                   help="with --gamma: seed the search at the tension with the last state of an arclength continuation in it "
                        "(round the capillary branches' folds: the localised bulge)")
    option(p, "profile", default=None, help="a damage profile along the axon (its damaged part at --mu, the healthy one at "
                                            "--mu-healthy): the states of a damaged axon")
    for name in ("mu_healthy", "front", "centre", "end", "width"):
        option(p, name)
    _out(p)


def _capillary_options(p):
    _axon_options(p)
    option(p, "mu", required=True, help="stiffness ratio mu_o/mu_i (fixed)")
    option(p, "length", default=30.0)
    option(p, "gamma_max", required=True)
    option(p, "gamma_start", help="start of the continuation (default 0.9 x the linear onset of the tethered axon)")
    option(p, "h", default=0.2)
    option(p, "ds", default=0.05)
    option(p, "mu", grids=True, flag="--fold-mu", dest="fold_mu", default=None,
           help="the fold continued to these stiffness ratios (fold_curve: mu, fold Gamma, linear onset, Maxwell tension)")
    _out(p)


def _damage_options(p):
    _axon_options(p)
    for name in ("profile", "mu_healthy", "mu_damaged", "front", "centre", "end", "width"):
        option(p, name, required=name == "mu_healthy")
    option(p, "length", help="axon length in Ro (default: 12 critical wavelengths 2 pi / k_cr of the homogeneous axon)")
    option(p, "continue", dest="mode")
    option(p, "front_stop")
    p.add_argument("--neck-first", dest="neck_first", action="store_true",
                   help="switch onto the other half of the bifurcated branch: a neck, not a bead, where the critical mode is largest")
    p.add_argument("--views", type=float, nargs="+", metavar="VALUE",
                   help="values of the continued parameter (mu_d or Z_f) for the revolved views (default: 3 past the onset)")
    option(p, "width", flag="--widths", dest="widths", nargs="+", metavar="W", default=None,
           help="front or lesion widths of a width study (deepen runs in DIR/width_W): the report's spacing table")
    option(p, "h")
    option(p, "ds", default=0.1)
    from .workflows.damage import EIGENVALUE_EVERY

    option(p, "eigenvalue_every", metavar="N", default=EIGENVALUE_EVERY,
           help="the smallest eigenvalues at every N-th point only (and at every event), the inertia (stability) at every point")
    _out(p)


def _figures_options(p):
    _out(p, resume=False, json_flag=False, help="output folder")
    option(p, "gamma")
    option(p, "lambda_theta", help="fix the hoop active stretch; the figures' lambda_a values become lambda_z")
    option(p, "lambda_z", help="fix the axial active stretch; the figures' lambda_a values become lambda_theta")


def _bloch_options(p):
    _axon_options(p)
    option(p, "k", help="wave number of the cell (default: k_cr; with --run: the run's)")
    option(p, "mu", help="stiffness ratio of the state (a beaded state: needed)")
    option(p, "theta", grids=True, nargs="+", metavar="THETA", help="Bloch phases (default 0:3.14159:9)")
    option(p, "m", nargs="+", default=None, help="azimuthal numbers (default 0 1 2; with --neutral: 0; e.g. --m 0 1 2 3)")
    option(p, "h")
    p.add_argument("--run", type=Path, help="a postbuckle run folder: its state nearest --mu (Newton-corrected at --mu)")
    p.add_argument("--straight", action="store_true", help="the straight axon (no beads) on the cell of wave number --k")
    p.add_argument("--neutral", action="store_true", help="with --straight: the mu at which lambda_min(theta) reaches zero")
    p.add_argument("--torsion", action="store_true", help="also the torsion u_Theta(Z, R) (m = 0's twisting family)")
    p.add_argument("--no-check-mesh", dest="check_mesh", action="store_false",
                   help="a beaded state: do not solve the families other than m = 0 that have negative directions again "
                        "on the mesh h/sqrt(2)")
    _out(p, resume=False, help="output folder (bloch.json, bloch.csv, bloch.png)")


def _check3d_options(p):
    _axon_options(p)
    option(p, "k", help="wave number of the cell (default: k_cr)")
    option(p, "mu", required=True, help="stiffness ratio of the state (straight below the onset, beaded above)")
    option(p, "h", default=0.3, help="maximum cell diameter of the 3-D mesh (the axisymmetric one: 0.1)")
    _out(p, resume=False, help="output folder (check3d.json, check3d.csv, branch/)")


def _balloon_options(p):
    _axon_options(p)
    option(p, "k", grids=True, nargs="+", required=True, metavar="K", help="wave numbers (e.g. 0.45:0.9:10)")
    option(p, "mu_max", help="end of each branch")
    option(p, "band_at", nargs="+", default=[1000.0, 2000.0], metavar="MU",
           help="the stiffness ratios of the band of stable spacings (branch points; default 1000 2000)")
    option(p, "theta", grids=True, nargs="+", metavar="THETA", help="Bloch phases (default 0:3.14159:9)")
    option(p, "m", nargs="+", default=[0], help="azimuthal numbers")
    option(p, "states", help="beaded states analysed per k: the branch points nearest a log-spaced grid past the onset, and "
                             "those at --band-at")
    p.add_argument("--radius", help="outer radius Ro with a unit (e.g. 0.5um): the spacings in um too")
    option(p, "h")
    _out(p, help="output folder")


def _units_options(p):
    p.add_argument("--radius", required=True, help="outer radius Ro with a unit, e.g. 400nm or 0.4um")
    p.add_argument("--cortex", required=True, help="cortex thickness with a unit, e.g. 80nm")
    _strain(p)
    p.add_argument("--tension", help="membrane tension gamma with a unit, e.g. 50pN/um (needs the axoplasm modulus)")
    p.add_argument("--mu-axoplasm", dest="mu_axoplasm", help="axoplasm shear modulus mu_i with a unit, e.g. 10Pa")
    p.add_argument("--mu-cortex", dest="mu_cortex", help="cortex shear modulus mu_o with a unit, e.g. 5kPa")
    option(p, "mu_ratio")
    p.add_argument("--permeability", help="permeability of a poroelastic axoplasm with a unit, e.g. 1e-17m^2 (needs the "
                   "axoplasm modulus): the time unit tau of `poro`")
    p.add_argument("--viscosity", default=None, help="viscosity of the axoplasm's water with a unit (default: water at 37 C, "
                   "0.69mPa*s)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")


def _reproduce_options(p):
    p.add_argument("--out", type=_folder, required=True, help="output folder (an interrupted run continues in it)")
    p.add_argument("--quick", action="store_true", help="coarse mesh and grids: a few minutes")


def _sweep_options(p):
    from .workflows.sweep import TASKS

    p.add_argument("--task", choices=list(TASKS), required=True, help="what each task runs: " +
                   "; ".join(f"{name}: {kind.describe}" for name, kind in TASKS.items()))
    for name in dict.fromkeys(name for kind in TASKS.values() for name in kind.parameters):
        spec = PARAMETERS[name]
        tasks = [t for t, kind in TASKS.items() if name in kind.parameters]
        p.add_argument(spec.flag, dest=f"grid_{name}", nargs="+", metavar="V",
                       help=f"{spec.help}, {spec.range} ({', '.join(tasks)}): "
                            + ("words" if spec.choices else "values or start:stop:count"))
    option(p, "delta_r_at", nargs="+", default=[], metavar="MU", help="postbuckle: also report Delta r at these mu (a column "
                                                                      "and a map each)")
    _out(p, resume=False, help="sweep folder: sweep.json, tasks/<id>/, sweep.csv, figures")
    p.add_argument("--resume", action="store_true", help="continue the sweep in --out: skip finished tasks, resume the others")
    p.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. tcp://host:8786 (default: a local cluster)")
    option(p, "workers")
    option(p, "threads_per_worker", help="threads per worker of a local cluster (1: one task per process, no oversubscription)")
    option(p, "timeout")
    p.add_argument("--no-progress", dest="no_progress", action="store_true", help="hide the progress bar")


def _poro_options(p):
    _axon_options(p)
    option(p, "poisson", default=PORO_DEFAULTS["poisson"], help="drained Poisson ratio nu of the axoplasm's network")
    option(p, "mu", help="stiffness ratio mu_o/mu_i at t = 0 (default: the geometric mean of the cell's drained and undrained "
                         "thresholds; with --rate 0.8 times the drained one)")
    option(p, "k", help="wave number of the cell (default: the undrained k_cr of the linear analysis)")
    option(p, "t_end", default=None, help="end of the march in units of tau (default 10; with --rate when mu/m(t) reaches "
                                          "1.5 times the undrained threshold)")
    option(p, "kappa")
    option(p, "depolymerisation_rate")
    option(p, "modulus_floor")
    option(p, "law")
    option(p, "h", default=PORO_DEFAULTS["h"], help="maximum cell diameter in Ro")
    option(p, "imperfection")
    option(p, "onset_delta_r")
    option(p, "frames")
    option(p, "length", help="a tethered axon of this length in Ro (sliding ends) instead of one periodic cell")
    option(p, "profile", default=None, help="with --length and --rate: where the network depolymerises (default: everywhere)")
    for name in ("front", "centre", "end", "width"):
        option(p, name)
    option(p, "osmotic", help="osmotic step of a bath at t = 0+ in units of mu_i (> 0 hypo-osmotic: swelling; default: no "
                              "bath, no water crosses the axon's surface)")
    option(p, "membrane", default=None, help="with --osmotic: the membrane's hydraulic conductance in k_perm/(eta Ro) "
                                             "(default 1)")
    _out(p)


def _osmotic_options(p):
    _axon_options(p)
    option(p, "poisson", default=PORO_DEFAULTS["poisson"], help="drained Poisson ratio nu of the axoplasm's network")
    option(p, "mu", required=True)
    option(p, "osmotic", help="the swollen straight axon at this step (units of mu_i)")
    option(p, "k", help="the neutral steps of this wave number (default: the osmotic critical point over k)")
    option(p, "m")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")


def _postbuckle_figures_options(p):
    p.add_argument("runs", type=Path, nargs="+", help="run folders (e.g. rho = 0.8 and 0.9)")
    p.add_argument("--out", type=_folder, required=True, help="output folder")


# -- the commands: what they run and print -------------------------------------------------------------
def _fmt(x, spec=".10g"):
    return "none" if x is None else format(x, spec)


REGIME_WORDS = {"finite-wavelength": "finite wavelength: periodic beads (the active mechanism)",
                "long-wave": "long-wave (capillary, Rayleigh-Plateau: a localised bulge; drained: the core's water "
                             "redistributed along the axon): k_cr = 0, infinite wavelength, not periodic beads"}


def _solved_axon(a) -> Axon:
    """The axon of ``critical`` / ``marginal``: with ``mu`` when solving for ``gamma``."""
    return _axon(a, a.mu if a.solve_for == "gamma" else None)


def _print_critical(cp, solve_for):
    if solve_for == "gamma":
        if cp.status == "unstable_without_tension":
            print(f"unstable without tension (mu = {cp.mu_cr:g} is above the tension-free mu_cr): gamma_cr = 0")
            return
        if cp.k_cr is None:
            print("no surface tension destabilises the straight axon")
            return
        head = f"gamma_cr = {_fmt(cp.gamma_cr)}"
    else:
        if cp.k_cr is None:
            print("stable for every mu: no critical point")
            return
        head = f"mu_cr = {_fmt(cp.mu_cr)}"
    wl = "infinite" if cp.k_cr == 0 else f"{_fmt(cp.wavelength, '.6g')} Ro"
    print(f"k_cr = {_fmt(cp.k_cr)}  {head}  wavelength = {wl}")
    print(f"regime: {REGIME_WORDS[cp.regime]}")
    if cp.mu_long_wave is not None:
        print(f"also unstable at long waves (capillary) for mu < {cp.mu_long_wave:.8g}: the straight axon is stable for "
              f"{cp.mu_long_wave:.6g} < mu < {cp.mu_cr:.6g}")


def cmd_critical(a):
    from .linear import critical_point

    cp = critical_point(_solved_axon(a), a.m, a.mu_min, solve_for=a.solve_for)
    if a.json:
        print(json.dumps(cp.to_dict()))
        return
    print(f"{cp.axon.label()}, m = {cp.m}")
    _print_critical(cp, a.solve_for)


def cmd_marginal(a):
    from .linear import marginal_curve
    from .workflows.figures import marginal_outputs

    axon = _solved_axon(a)
    if a.k is not None:
        curve = marginal_curve(axon, Mode(a.k, a.m), a.mu_min, solve_for=a.solve_for)
        if a.json:
            print(json.dumps(curve.to_dict()))
            return
        for k, v in zip(curve.k, curve.values):
            print(f"k = {k:<10g} {a.solve_for} = {_fmt(v if np.isfinite(v) else None)}")
        return
    curve, cp, files = marginal_outputs(axon, a.m, a.mu_min, a.solve_for, a.out)
    if a.json:
        print(json.dumps({**curve.to_dict(), "critical": cp.to_dict(), "files": [str(f) for f in files]}))
        return
    print(f"{axon.label()}, m = {a.m}")
    _print_critical(cp, a.solve_for)
    _wrote(files)


def _wrote(files):
    for f in files:
        print(f"wrote {f}")


def cmd_map(a):
    from tqdm import tqdm

    from .linear.critical import MAP_AXES, map_axes, parameter_map
    from .workflows.figures import map_outputs

    rows, cols, fixed = map_axes({name: getattr(a, name) for name in MAP_AXES}, a.solve_for)
    total = len(rows[1]) * len(cols[1])
    with tqdm(total=total, unit="pt", desc="critical map", disable=a.no_progress, file=sys.stderr) as bar:
        result = parameter_map(rows, cols, fixed, a.m, a.solve_for, progress=bar.update, mu_min=a.mu_min)
    files = map_outputs(result, a.out)
    name = "mu_cr" if a.solve_for == "mu" else "gamma_cr"
    with np.errstate(all="ignore"):
        print(f"{total} grid points ({rows[0]} x {cols[0]}"
              + (", " + ", ".join(f"{k} = {v:g}" for k, v in fixed.items()) if fixed else "") + "): "
              f"k_cr in [{np.nanmin(result.k_cr):.6g}, {np.nanmax(result.k_cr):.6g}], "
              f"{name} in [{np.nanmin(result.value_cr):.6g}, {np.nanmax(result.value_cr):.6g}]")
    if a.solve_for == "gamma" or "gamma" in fixed:
        regimes = result.regime
        print(f"regime: {int(np.sum(regimes == 'finite-wavelength'))} finite-wavelength (periodic beads), "
              f"{int(np.sum(regimes == 'long-wave'))} long-wave (capillary, k_cr = 0)")
    other = {k: v for k, v in result.counts().items() if k != "ok"}
    if other:
        print("points without a critical point (column status): " + ", ".join(f"{v} {k}" for k, v in sorted(other.items()))
              + ("; lower --mu-min for below_mu_min" if "below_mu_min" in other else ""))
    _wrote(files)


def cmd_figures(a):
    from .workflows.figures import linear_figures

    _wrote(linear_figures(a.out, a.gamma, a.lambda_theta, a.lambda_z))


def _continuation_bar(desc, mu_max, disable=False):
    """A tqdm bar over log(mu) from 0 to log(mu_max); ``bar.tick(row)`` shows a branch point."""
    from tqdm import tqdm

    bar = tqdm(total=1000, desc=desc, disable=disable, file=sys.stderr, bar_format="{l_bar}{bar}| {elapsed} {postfix}",
               mininterval=1.0)
    span = math.log(mu_max)

    def tick(row):
        bar.set_postfix_str(f"mu={row['mu']:.5g} dr={row['delta_r']:.4g} eig={row['min_eigenvalue']:.3g}", refresh=False)
        bar.update(max(0, (int(1000 * math.log(row["mu"]) / span) if span > 0 else 1000) - bar.n))

    bar.tick = tick
    return bar


def _rank0() -> bool:
    from mpi4py import MPI

    return MPI.COMM_WORLD.rank == 0


def cmd_postbuckle(a):
    from .fem.forms import Discretisation
    from .workflows.postbuckle import run_postbuckle

    rank0, bars = _rank0(), []

    def progress(row):
        if not bars:  # created at the first point, so that input errors print one line only
            bars.append(_continuation_bar("continuation in log(mu)", a.mu_max, disable=not rank0))
        bars[0].tick(row)

    try:
        summary = run_postbuckle(_axon(a), a.out, k=a.k, disc=Discretisation(h=a.h, imperfection=a.imperfection), mu_max=a.mu_max,
                                 mu_min=a.mu_min, resume=a.resume, ds=a.ds, method=a.method, progress=progress, save_at=a.save_at,
                                 eigenvalue_every=a.eigenvalue_every)
    finally:
        for bar in bars:
            bar.close()
    if rank0:
        _print_summary(a, summary, ("k", "onset_mu", "linear_mu", "relative_difference", "mu_reached", "delta_r_final",
                                    "branch_csv"))


def cmd_criticality(a):
    import tempfile

    from .fem.forms import Discretisation
    from .linear import critical_point
    from .model import Mode
    from .workflows.onset import criticality

    axon = _axon(a)
    if a.k is None:
        cp = critical_point(axon)
        if cp.k_cr is None:
            raise ValueError(f"the straight axon is stable for every mu at {axon.label()}: give --k")
        if cp.k_cr == 0:
            raise ValueError(f"the onset at {axon.label()} is long-wave (k_cr = 0), which no periodic cell holds: give --k > 0")
        mode = cp.mode
    else:
        mode = Mode(a.k)
    with tempfile.TemporaryDirectory() as run:
        result = criticality(axon, mode, Discretisation(h=a.h), run)
    result["coefficient"] = result["b"]
    if not _rank0():
        return
    if a.json:
        print(json.dumps(result))
        return
    print(f"{axon.label()}, k = {result['k']:.8g}, h = {result['h']:g}: FEM onset mu_c = {result['mu_c']:.8g} "
          f"(linear {result['linear_mu']:.8g})")
    print(f"normal form a log(mu/mu_c) A + c A^2 + b A^3 = 0: a = {result['a']:.6g}, b = {result['b']:.6g}, c = {result['c']:.3g}")
    print(f"{result['criticality']}: Delta r ~ {result['amplitude_coefficient']:.6g} sqrt(mu/mu_c - 1)" if result["b"] > 0 else
          f"{result['criticality']}: the beaded branch bends back (a fold below mu_c); the onset is abrupt")


def cmd_track(a):
    from .fem.forms import Discretisation
    from .workflows.onset import TRACKED, onset_curve

    ranges = [name for name in TRACKED if len(getattr(a, name) or []) > 1]
    if len(ranges) != 1:
        raise ParameterError("give exactly one of --rho, --lambda-a, --gamma, --k as a range start:stop:count (count >= 2), "
                             f"the others as one value{'' if not ranges else ' (got ranges for ' + ', '.join(ranges) + ')'}")
    (parameter,) = ranges
    one = {name: (getattr(a, name) or [None])[0] for name in TRACKED}
    axon = Axon.from_parameters({"rho": one["rho"], "lambda_a": one["lambda_a"], "gamma": one["gamma"]}, names=STRAIN_FLAGS)

    def progress(row):
        if not a.json and _rank0():
            extra = (f"  b = {row['coefficient']:.6g}  C = {row['amplitude_coefficient']:.6g}" if a.normal_form else "")
            print(f"{parameter} = {row[parameter]:.8g}  mu_c = {row['mu_c']:.10g}  linear = {row['linear_mu']:.10g}  "
                  f"relative_difference = {row['relative_difference']:+.2e}{extra}", flush=True)

    if a.critical_k and (parameter == "k" or one["k"] is not None):
        raise ParameterError("--critical-k takes the wave number from the linear analysis: leave out --k")
    k = "critical" if a.critical_k else one["k"] if parameter != "k" else None
    summary = onset_curve(axon, parameter, getattr(a, parameter), a.out, k=k,
                          disc=Discretisation(h=a.h), normal_form=a.normal_form, progress=progress)
    if _rank0() and a.json:
        print(json.dumps(summary))


def cmd_tricritical(a):
    from .fem.forms import Discretisation
    from .workflows.onset import tricritical_curve

    gammas = sorted(a.gamma)
    if len(gammas) < 2:
        raise ParameterError("--gamma needs a range start:stop:count (count >= 2): the tensions scanned")

    def progress(row):
        if not a.json and _rank0():
            where = ("none: continuous up to the end of the threshold" if row["gamma_t"] is None
                     else f"{row['gamma_t']:.8g} (mu_c = {row['mu_t']:.8g}, k = {row['k_t']:.6g})")
            end = "beyond the scan" if row["gamma_end"] is None else f"{row['gamma_end']:.6g}"
            print(f"lambda_a = {row['lambda_a']:.6g}  tricritical Gamma_t = {where}  threshold ends at Gamma = {end}", flush=True)

    summary = tricritical_curve(Axon(a.rho, a.lambda_a[0]), a.lambda_a, gammas, a.out, k="critical" if a.k is None else a.k,
                                disc=Discretisation(h=a.h), progress=progress)
    if _rank0():
        print(json.dumps(summary) if a.json else f"figures = {', '.join(summary.get('figures', []))}")


def cmd_states(a):
    from .workflows.states import find_states

    if a.steps < 2:
        raise ParameterError(f"--steps must be an integer >= 2, got {a.steps}")

    def progress(v, rows):
        if not a.json and _rank0():
            print(f"{shown} = {v:.6g}: {len(rows)} states, unstable directions {[r['n_unstable'] for r in rows]}", flush=True)

    parameter = "gamma" if a.gamma else "mu"  # with a tension: continued in it at the fixed mu (the capillary regime)
    profile = None
    stray = [f"--{n.replace('_', '-')}" for n in ("mu_healthy", "front", "centre", "end", "width") if getattr(a, n) is not None]
    if a.profile is None and stray:
        raise ParameterError(f"{', '.join(stray)} describe a damage profile: give --profile too")
    if a.profile is not None:
        from .damage import DamageProfile

        if a.mu_healthy is None:
            raise ParameterError("--profile needs the healthy part's stiffness ratio --mu-healthy (below --mu)")
        profile = DamageProfile.from_parameters({**vars(a), "mu_damaged": a.mu}, a.length)
    shown = "mu_d" if profile else parameter
    summary = find_states(_axon(a, a.mu), a.length, a.out, h=a.h, steps=a.steps, resume=a.resume, progress=progress,
                          workers=a.workers, scheduler=a.scheduler, parameter=parameter, seed=a.seed, search=a.search,
                          profile=profile, search_h=a.search_h,
                          capillary=a.capillary)
    if not _rank0():
        return
    if a.json:
        print(json.dumps(summary))
        return
    print(f"linear thresholds{' of the uniform axon' if profile else ''} below {shown}: {', '.join(f'n = {n}: {m:.6g}' for n, m in summary['thresholds'])} "
          f"(expect {summary['expected_bifurcating']} states bifurcating from the straight axon; found {summary['beaded_found']} with beads)")
    for st in summary["states"]:
        spacing = "" if st["mean_spacing"] is None else f"  mean_spacing = {st['mean_spacing']:.6g}"
        healthy = "" if "healthy_beads" not in st else f"  healthy_beads = {st['healthy_beads']}"
        print(f"n_beads = {st['n_beads']}{spacing}  energy = {st['energy']:.10g}  n_unstable = {st['n_unstable']}  "
              f"stable = {st['stable']}  delta_r = {st['delta_r']:.6g}{healthy}")


def _point_printer(a, name):
    """A progress callback printing one line per branch point on rank 0 (silent with --json)."""
    rank0 = _rank0()

    def progress(row):
        if rank0 and not a.json:
            print(f"{name} = {row[name]:.6g}  delta_r = {row['delta_r']:.4g}  unstable = {row['negative_eigenvalues']}", flush=True)

    return progress


def _print_summary(a, summary, keys):
    """The run's summary: one JSON object, or ``key = value`` lines; a stopped continuation is then an error."""
    if a.json:
        print(json.dumps(summary))
    else:
        for key in keys:
            print(f"{key} = {summary.get(key)}")
    if summary["error"]:
        raise RuntimeError(summary["error"])


def cmd_capillary(a):
    from .workflows.capillary import run_capillary

    if a.gamma:
        raise ParameterError("capillary continues in gamma: give --gamma-start / --gamma-max, not --gamma")
    summary = run_capillary(_axon(a, a.mu), a.out, a.length, a.gamma_max, a.gamma_start, a.h, a.ds, a.resume,
                            _point_printer(a, "gamma"), figures=True, fold_mus=a.fold_mu or ())
    if _rank0():
        _print_summary(a, summary, ("onset_gamma", "linear_onset_gamma", "fold_gamma", "convexity_threshold", "gamma_reached",
                                    "radius_bulge", "radius_neck", "radius_bulge_error", "radius_neck_error", "branch_csv")
                       + (("fold_curve",) if a.fold_mu else ()))


def cmd_damage(a):
    from .damage import CONTINUED, DamageProfile
    from .workflows.damage import damage_study, default_length

    if a.gamma:
        raise ParameterError("damage: surface tension is not supported here yet (omit --gamma)")
    axon = _axon(a, a.mu_healthy)
    length = default_length(axon.replace(mu=None)) if a.length is None else a.length
    profile = DamageProfile.from_parameters(vars(a), length)
    stop = profile.mu_damaged if a.mode == "deepen" else a.front_stop
    summary = damage_study(axon, profile, a.out, a.mode, stop, a.h, a.ds, a.resume, _point_printer(a, CONTINUED[a.mode]),
                           a.neck_first, a.views, a.widths, a.eigenvalue_every)
    if _rank0():
        _print_summary(a, summary, ("onset", "onset_position", "linear_onset", "envelope_onset", "n_beads", "bead_positions",
                                    "end_beads", "bead_spacings", "branch_csv", "beads_csv", "figures", "report"))


def cmd_poro(a):
    from .workflows.poro import run_poro

    def progress(t, obs):
        if not a.json and _rank0():
            print(f"t = {t:.6g}  delta_r = {obs['delta_r']:.4g}  m = {obs['modulus']:.4g}  J in [{obs['J_min']:.3f}, "
                  f"{obs['J_max']:.3f}]", flush=True)

    from .damage import DamageProfile, Depolymerisation

    law, where = Depolymerisation.from_parameters(vars(a)), None
    if a.profile is not None:
        if a.length is None or law.rate == 0:
            raise ParameterError("profile localises the depolymerisation along a tethered axon: give --length and --rate")
        where = DamageProfile.from_parameters({**vars(a), "mu_healthy": 1.0, "mu_damaged": 1.0}, a.length)  # its shape H(Z)
    summary = run_poro(_axon(a, a.mu), a.out, a.k, a.t_end, a.kappa, a.h, a.imperfection, onset_delta_r=a.onset_delta_r,
                       depolymerisation=law, resume=a.resume, frames=a.frames, length=a.length, where=where,
                       osmotic=a.osmotic, membrane=a.membrane, progress=progress)
    rated = ("mu_onset", "drained_time", "undrained_time", "mu_final") if law.rate > 0 else ()
    bathed = ("osmotic", "swelling_time", "swelling_equilibrium", "swelling_final", "osmotic_maximum", "swollen_growth_rate",
              "osmotic_neutral", "water_final") if a.osmotic is not None else ()
    if _rank0():
        _print_summary(a, summary, ("k", "mu", "undrained_threshold", "drained_threshold", "growth_rate", "delta_r_undrained",
                                    "delta_r_final", "onset_time", *rated, *bathed, "water_moved_final", "J_min", "J_max", "steps",
                                    "trajectory_csv"))


def cmd_osmotic(a):
    from .linear.swollen import osmotic_stability

    out = osmotic_stability(_axon(a, a.mu), a.osmotic, a.k, a.m)
    if a.json:
        print(json.dumps(out))
        return
    for key, value in out.items():
        if isinstance(value, dict):
            for sub, v in value.items():
                print(f"{key}.{sub} = {v}")
        else:
            print(f"{key} = {value}")


def cmd_postbuckle_figures(a):
    from .workflows.postbuckle import postbuckle_figures

    files, runs = postbuckle_figures(a.runs, a.out)
    for run in runs:
        b = run.branch
        print(f"{run.label}: at mu = {b['mu'][-1]:.5g}, cortex thickness {b['cortex_bulge'][-1]:.4f} at the bulge, "
              f"{b['cortex_neck'][-1]:.4f} at the neck (reference {1 - run.summary['rho']:.4f})")
    _wrote(files)


def cmd_reproduce(a):
    from tqdm import tqdm

    from .workflows.reproduce import FULL, QUICK, expected_duration, reproduce

    plan = QUICK if a.quick else FULL
    print(f"axonbeading reproduce ({plan.name}): expected duration {expected_duration(plan)}; "
          f"output in {a.out} (run again to continue an interrupted reproduction)", flush=True)

    def bar(name, total):
        if total is None:  # a continuation: progress in log(mu) and the current point
            b = _continuation_bar(name, plan.mu_max)
            tick = b.tick
        else:
            b = tqdm(total=total, desc=name, file=sys.stderr, bar_format="{l_bar}{bar}| {elapsed}")

            def tick(*_):
                b.update(1)
        tick.close = b.close
        return tick

    reproduce(a.out, plan, log=lambda text: tqdm.write(text, file=sys.stdout), bar=bar)
    print(f"report: {a.out / 'report.md'} and {a.out / 'report.html'}")


def cmd_bloch(a):
    from .fem.forms import Discretisation
    from .workflows.bloch import THETAS, run_bloch

    ms = list(dict.fromkeys(a.m or ([0] if a.neutral else [0, 1, 2])))  # each m once
    if a.run is not None and a.k is not None:
        raise ParameterError("--run takes the run's own k, mesh and axon: leave out --k")
    if a.straight and a.mu is None and not a.neutral:
        raise ParameterError("--straight needs --mu (the spectrum at mu) or --neutral (the mu where it reaches zero)")
    summary = run_bloch(_axon(a), a.out, mu=a.mu, k=a.k, thetas=_flat(a.theta) or list(THETAS), ms=tuple(ms),
                        disc=Discretisation(h=a.h), run=a.run, straight=a.straight, neutral=a.neutral, torsion=a.torsion,
                        check_mesh=a.check_mesh)
    if a.json:
        print(json.dumps(summary))
        return
    ms += ["torsion"] if a.torsion else []
    per_m = {m: summary["m"][str(m)] if "m" in summary else summary for m in ms}
    if a.neutral:
        for m, d in per_m.items():
            for t, fem_mu, lin in zip(summary["theta"], d["neutral_mu"], d["linear_neutral_mu"]):
                print(f"m = {m}  theta = {t:.6g}  neutral_mu = {_fmt(fem_mu)}  linear = {_fmt(lin)}")
        return
    print(f"k = {summary['k']:.10g}  mu = {summary['mu']:.10g}  delta_r = {summary['delta_r']:.6g}  stable = {summary['stable']}")
    for m, d in per_m.items():
        for t, lam, neg in zip(summary["theta"], d["min_eigenvalue"], d["negative_directions"]):
            print(f"m = {m}  theta = {t:.6g}  min_eigenvalue = {lam:.8g}  negative_directions = {neg}")
    check = summary.get("mesh_check")
    for m, d in (check or {}).get("families", {}).items():
        print(f"m = {m} on h = {check['h']:.6g}: negative_directions = {d['negative_directions']}  {d['verdict']}")


def cmd_check3d(a):
    from .workflows.check3d import run_check3d

    summary = run_check3d(_axon(a), a.out, mu=a.mu, k=a.k, h=a.h)
    if a.json:
        print(json.dumps(summary))
        return
    print(f"k = {summary['k']:.10g}  mu = {summary['mu']:.10g}  delta_r = {summary['delta_r']:.6g}  3-D dofs = {summary['dofs_3d']}"
          f"  negative directions: 3-D {summary['negative_directions_3d']}, axisymmetric {summary['negative_directions_axisymmetric']}")
    for row in summary["pairs"]:
        print(f"3-D {row['eigenvalue_3d']:.8g}  m = {row['m']}  axisymmetric {_fmt(row['eigenvalue_axisymmetric'])}"
              f"  relative difference {_fmt(row['relative_difference'])}")
    print(f"agreement (largest relative difference) = {_fmt(summary['agreement'])}")


def cmd_balloon(a):
    from .fem.forms import Discretisation
    from .workflows.balloon import run_balloon
    from .workflows.bloch import THETAS

    def progress(row):
        if not a.json:
            print(f"k = {row['k']:.6g}  mu = {row['mu']:.6g}  delta_r = {row['delta_r']:.4g}  stable = {row['stable']}", flush=True)

    if a.radius is not None:
        from .units import quantity

        quantity(a.radius, "length", "radius")  # a bad radius is one line before anything runs
    summary = run_balloon(_axon(a), _flat(a.k), a.out, mu_max=a.mu_max, disc=Discretisation(h=a.h), thetas=_flat(a.theta) or list(THETAS),
                          ms=tuple(dict.fromkeys(a.m)), states=a.states, band_at=tuple(a.band_at), resume=a.resume, radius=a.radius,
                          progress=progress)
    if a.json:
        print(json.dumps(summary))
        return
    for mu, band in summary["bands"].items():
        if band["k_min"] is None:
            print(f"mu = {mu}: no Bloch-stable beaded state among k = {band['k_analysed']}")
        else:
            um = f"  ({band['spacing_um'][0]:.4g} - {band['spacing_um'][1]:.4g} um)" if "spacing_um" in band else ""
            print(f"mu = {mu}: stable k in [{band['k_min']:.4g}, {band['k_max']:.4g}], spacings "
                  f"{band['spacing_min']:.4g} - {band['spacing_max']:.4g} Ro{um}; Datar et al. 11.78 +- 0.71 Ro")
    print(f"balloon.csv, balloon.json, balloon.png in {a.out}")


def cmd_units(a):
    from .model import active_strain
    from .units import WATER_VISCOSITY, predict

    active_strain(a.lambda_a, a.lambda_theta, a.lambda_z, names=STRAIN_FLAGS)  # the rule in the options' words
    r = predict(a.radius, a.cortex, lambda_a=a.lambda_a, mu_axoplasm=a.mu_axoplasm, mu_cortex=a.mu_cortex, mu_ratio=a.mu_ratio,
                tension=a.tension, lambda_theta=a.lambda_theta, lambda_z=a.lambda_z, permeability=a.permeability,
                viscosity=a.viscosity or WATER_VISCOSITY)
    if a.json:
        print(json.dumps(r.to_dict()))
        return
    strain_text = ", ".join(f"{k} = {v:g}" for k, v in r.strain.items())
    print(f"radius {r.radius_um:g} um, cortex {r.cortex_thickness_nm:g} nm: rho = {r.rho:.6g}, {strain_text}"
          + (f", Gamma = gamma/(mu_i Ro) = {r.gamma:.6g}" if r.gamma else ""))
    if r.k_cr is None:
        print("the straight axon is stable for every stiffness ratio: no beads")
    else:
        print(f"k_cr = {r.k_cr:.8g}, mu_cr = {r.mu_cr:.8g} (beads form when mu_o/mu_i exceeds mu_cr)")
        print(f"bead spacing = {r.bead_spacing_um:.6g} um")
        if r.critical_axoplasm_modulus_Pa is not None:
            print(f"critical axoplasm modulus = {r.critical_axoplasm_modulus_Pa:.6g} Pa (beads form below it)")
        if r.critical_cortex_modulus_Pa is not None:
            print(f"critical cortex modulus = {r.critical_cortex_modulus_Pa:.6g} Pa (beads form above it)")
    if r.mu_long_wave is not None:
        print(f"capillary: the membrane tension also destabilises long waves for mu < {r.mu_long_wave:.6g}")
    if r.critical_tension_pN_per_um is not None:
        wl = "infinite (long-wave, a localised bulge)" if r.tension_regime == "long-wave" else f"{r.tension_spacing_um:.6g} um"
        print(f"critical membrane tension = {r.critical_tension_pN_per_um:.6g} pN/um (Gamma_cr = {r.gamma_cr:.6g}); "
              f"regime {r.tension_regime}, spacing {wl}")
    if r.stable is not None:
        print(f"mu = {r.mu:.6g}: {'stable (straight)' if r.stable else 'unstable: ' + r.mechanism}")
    if r.poroelastic_time_s is not None:
        print(f"poroelastic time tau = eta Ro^2/(k_perm mu_i) = {r.poroelastic_time_s:.6g} s (the time unit of `poro`)")


def cmd_sweep(a):
    from tqdm import tqdm

    from .workflows.sweep import STRINGS, SweepSpec, check_tasks, run_sweep

    grid_of = {key[5:]: texts for key, texts in vars(a).items() if key.startswith("grid_") and texts is not None}
    spec = SweepSpec(a.task, {name: texts if name in STRINGS else [v for text in texts for v in grid(text, name)]
                              for name, texts in grid_of.items()}, tuple(a.delta_r_at))
    check_tasks(spec)  # bad input: one line, before anything starts
    bars = []

    def started(pending, done):  # the bar once the cluster is there: a failure to connect is one line
        bars.append(tqdm(total=pending + done, initial=done, desc=f"sweep {a.task}", file=sys.stderr, disable=a.no_progress,
                         unit="task"))

    def progress(record):
        bars[0].set_postfix_str(f"{record['task']}: {record['status']}", refresh=False)
        bars[0].update(1)

    try:
        summary = run_sweep(spec, a.out, scheduler=a.scheduler, workers=a.workers, threads_per_worker=a.threads_per_worker,
                            resume=a.resume, progress=progress, timeout=a.timeout, started=started)
    finally:
        for bar in bars:
            bar.close()
    if a.json:
        print(json.dumps(summary))
        return
    print(f"{summary['tasks']} tasks: {summary['ok']} ok, {summary['failed']} failed, {summary['skipped']} done before")
    for tid, error in summary["failures"].items():
        print(f"failed {tid}: {error}")
    print(f"sweep_csv = {summary['sweep_csv']}")
    if summary["figures"]:
        print(f"figures = {', '.join(summary['figures'])}")


#: name -> (help, options, command)
COMMANDS = {
    "critical": ("critical wave number and stiffness ratio (or surface tension)", _linear_options, cmd_critical),
    "marginal": ("marginal stability curve mu(k) (or Gamma(k))", _marginal_options, cmd_marginal),
    "map": ("critical points over a grid of two parameters (Fig. 4: rho x lambda_a)", _map_options, cmd_map),
    "postbuckle": ("finite-element post-buckling by continuation in mu (Sec. IV)", _postbuckle_options, cmd_postbuckle),
    "criticality": ("the normal form at the onset of one cell (FEM): supercritical (continuous) or subcritical (abrupt), "
                    "and C of Delta r ~ C sqrt(mu/mu_c - 1)", _criticality_options, cmd_criticality),
    "track": ("the FEM onset of one cell along a second parameter (lambda_a, rho, gamma or k as a range), against the linear "
              "threshold; --normal-form: its criticality along it", _track_options, cmd_track),
    "states": ("every state of a tethered axon at a given mu (deflated continuation, FEM): beads, energy, stability",
               _states_options, cmd_states),
    "tricritical": ("where the onset of beading turns abrupt: the tricritical tension Gamma_t(lambda_a) of the cell's normal "
                    "form (FEM), with the phase diagram", _tricritical_options, cmd_tricritical),
    "capillary": ("the capillary regime: a long tethered axon continued in the surface tension Gamma", _capillary_options,
                  cmd_capillary),
    "damage": ("a damaged stretch: a tethered axon whose axoplasm softens along it (deepen or advance)", _damage_options,
               cmd_damage),
    "postbuckle-figures": ("Figs. 5-8 and the animation from postbuckle run folders", _postbuckle_figures_options,
                           cmd_postbuckle_figures),
    "figures": ("Fig. 3, the critical mode shapes and the non-axisymmetric modes", _figures_options, cmd_figures),
    "reproduce": ("every figure and table of the paper and a report checking its statements", _reproduce_options, cmd_reproduce),
    "sweep": ("a parameter sweep on Dask (local cluster or --scheduler): one run folder per task, sweep.csv, phase diagrams",
              _sweep_options, cmd_sweep),
    "bloch": ("Bloch-Floquet stability of a beaded (or the straight) state on a long axon, any theta and azimuthal number m",
              _bloch_options, cmd_bloch),
    "check3d": ("the 3-D check of the azimuthal analysis: one cell's smallest eigenvalues in 3-D against those of m = 0, "
                "torsion, 1, 2, 3", _check3d_options, cmd_check3d),
    "balloon": ("the stability balloon: beaded branches at several k with their Bloch stability, the band of stable bead "
                "spacings", _balloon_options, cmd_balloon),
    "units": ("bead spacing, critical moduli and stability of an axon in physical units", _units_options, cmd_units),
    "poro": ("the poroelastic axoplasm in time: one cell from its undrained to its drained response (FEM, backward Euler)",
             _poro_options, cmd_poro),
    "osmotic": ("the straight axon in an osmotic bath: its swelling, the largest step it holds and the step that beads it "
                "(drained, collocation)", _osmotic_options, cmd_osmotic),
}


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="axonbeading", description="Mechanics of axonal beading (Riccobelli, PRE 2021).")
    parser.add_argument("--version", action="version", version=f"axonbeading {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, (text, options, _) in COMMANDS.items():
        options(sub.add_parser(name, help=text))
    return parser


def main(argv=None) -> int:
    import warnings

    try:
        args = build_parser().parse_args(argv)
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)
            COMMANDS[args.command][2](args)
    except SystemExit as exc:
        return int(exc.code or 0)
    except (ParameterError, ValueError, FloatingPointError, RuntimeError, OverflowError) as exc:
        return _fail(str(exc) or exc.__class__.__name__)
    except MemoryError:
        return _fail("out of memory: reduce the grid or the k range")
    except OSError as exc:
        return _fail(f"{exc.strerror or exc}: {exc.filename}" if exc.filename else str(exc))
    except KeyboardInterrupt:
        return _fail("interrupted")
    return 0


if __name__ == "__main__":
    sys.exit(main())
