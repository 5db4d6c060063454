"""Command line: a thin shell over the library (argparse, tqdm): it parses, builds the model objects, calls
the API (``linear``, ``workflows``, ``units``) and prints or saves.

Every failure is one line on stderr, ``axonbeading: error: ...``, and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from . import __version__
from .paper import DEFAULT_H, H_MAX, PAPER_H
from .model import Axon, Mode, ParameterError, check_gamma, check_k, check_lambda_a, check_m, check_mu, check_rho, check_stretch

MAX_GRID = 10_000
RANGES = {"rho": "(0, 1)", "lambda_a": "(0, 1]", "lambda_theta": "(0, 1]", "lambda_z": "(0, 1]", "k": "> 0",
          "m": "an integer >= 0", "gamma": ">= 0", "mu": "> 0"}
CHECKS = {"rho": check_rho, "lambda_a": check_lambda_a, "lambda_theta": lambda v: check_stretch(v, "lambda_theta"),
          "lambda_z": lambda v: check_stretch(v, "lambda_z"), "k": lambda v: float(check_k(v)), "m": check_m,
          "gamma": check_gamma, "mu": check_mu}


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise SystemExit(_fail(message))


def _fail(message: str) -> int:
    print(f"axonbeading: error: {message}", file=sys.stderr)
    return 2


def _param(name):
    """argparse type for a named model parameter, with its valid range in the message."""

    def conv(text):
        try:
            return CHECKS[name](text)
        except ParameterError as exc:
            raise argparse.ArgumentTypeError(f"{exc} (valid: {name} {RANGES[name]})") from None

    conv.__name__ = name
    return conv


def _positive(name, allow_zero=False):
    def conv(text):
        try:
            x = float(text)
        except ValueError:
            x = float("nan")
        if not np.isfinite(x) or x < 0 or (x == 0 and not allow_zero):
            raise argparse.ArgumentTypeError(f"{name} must be a finite number {'>= 0' if allow_zero else '> 0'}, got {text!r}")
        return x

    conv.__name__ = name
    return conv


def _folder(text):
    """argparse type for an output folder: a path that is a folder or does not exist yet."""
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"{text} exists and is not a folder (give a new or an existing folder)")
    return path




def _mesh_size(text):
    """argparse type for ``--h``: in ``(0, H_MAX]``."""
    try:
        h = float(text)
    except ValueError:
        h = float("nan")
    if not 0 < h <= H_MAX:
        raise argparse.ArgumentTypeError(f"h must be in (0, {H_MAX:g}] (the cell diameter in Ro; {H_MAX:g}: half the radius), got {text!r}")
    return h


def _nonnegative(name):
    return _positive(name, allow_zero=True)


def _grid_values(text: str) -> list:
    """A number or ``start:stop:count`` (``1 <= count <= MAX_GRID``) as a list of floats; ValueError otherwise."""
    parts = text.split(":")
    if len(parts) == 1:
        return [float(parts[0])]
    if len(parts) == 3 and 1 <= int(parts[2]) <= MAX_GRID:
        return np.linspace(float(parts[0]), float(parts[1]), int(parts[2])).tolist()
    raise ValueError(text)


def _grid(name):
    """argparse type for ``start:stop:count`` grids (or a single value)."""

    def conv(text):
        try:
            values = _grid_values(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{name} grid must be start:stop:count (1 <= count <= {MAX_GRID}) or a number, got {text!r}") from None
        try:
            return [CHECKS[name](v) for v in values]
        except ParameterError as exc:
            raise argparse.ArgumentTypeError(f"{exc} (valid: {name} {RANGES[name]})") from None

    conv.__name__ = f"{name} grid"
    return conv


def _values(name, lo, hi):
    """argparse type for a list of values in ``[lo, hi]``: a number or ``start:stop:count``."""

    def conv(text):
        try:
            values = _grid_values(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be numbers or start:stop:count, got {text!r}") from None
        if not all(np.isfinite(v) and lo <= v <= hi for v in values):
            top = "inf" if hi == math.inf else f"{hi:.6g}"
            raise argparse.ArgumentTypeError(f"{name} must be in [{lo:g}, {top}], got {text!r}")
        return values

    conv.__name__ = name
    return conv


def _flat(lists):
    return None if lists is None else [v for part in lists for v in part]


def _strain(p, grid=False):
    """``--lambda-a`` or ``--lambda-theta`` and ``--lambda-z`` (either defaults to ``--lambda-a``), and ``--gamma``."""
    conv = _grid if grid else _param
    what = "start:stop:count or a number" if grid else "in (0, 1]"
    p.add_argument("--lambda-a", dest="lambda_a", type=conv("lambda_a"), help=f"isotropic active stretch, {what}")
    p.add_argument("--lambda-theta", dest="lambda_theta", type=conv("lambda_theta"),
                   help=f"hoop active stretch, {what} (default: --lambda-a)")
    p.add_argument("--lambda-z", dest="lambda_z", type=conv("lambda_z"), help=f"axial active stretch, {what} (default: --lambda-a)")
    p.add_argument("--gamma", type=conv("gamma"), default=[0.0] if grid else 0.0,
                   help="surface tension Gamma = gamma/(mu_i Ro) >= 0 on the outer surface (default 0)")


def _solve_for(p):
    p.add_argument("--solve-for", dest="solve_for", choices=["mu", "gamma"], default="mu",
                   help="the threshold to compute: mu at the given --gamma (default), or gamma at the given --mu")
    p.add_argument("--mu", type=_param("mu"), help="stiffness ratio mu_o/mu_i > 0 (needed with --solve-for gamma)")


def _common(p, json_flag=True):
    p.add_argument("--rho", type=_param("rho"), required=True, help="aspect ratio Ri/Ro in (0, 1)")
    _strain(p)
    p.add_argument("--m", type=_param("m"), default=0, help="azimuthal number (default 0, axisymmetric)")
    p.add_argument("--mu-min", dest="mu_min", type=_nonnegative("mu-min"), default=1.0,
                   help="marginal mu is the smallest neutral mu above this (default 1)")
    if json_flag:
        p.add_argument("--json", action="store_true", help="one JSON object on stdout")


def _run_folder(p, h: float, ds: float):
    """Mesh, step and run-folder options of a finite-element continuation command."""
    p.add_argument("--h", type=_mesh_size, default=h, help=f"maximum cell diameter (default {h:g})")
    p.add_argument("--ds", type=_positive("ds"), default=ds, help=f"arclength step (default {ds:g})")
    p.add_argument("--out", type=_folder, required=True, help="run folder")
    p.add_argument("--resume", action="store_true", help="continue an interrupted run in --out")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="axonbeading", description="Mechanics of axonal beading (Riccobelli, PRE 2021).")
    parser.add_argument("--version", action="version", version=f"axonbeading {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("critical", help="critical wave number and stiffness ratio (or surface tension)")
    _common(p)
    _solve_for(p)

    p = sub.add_parser("marginal", help="marginal stability curve mu(k) (or Gamma(k))")
    _common(p)
    _solve_for(p)
    p.add_argument("--k", type=_param("k"), nargs="+", help="wave numbers (default: 200 points on (0, 2] and a plot)")
    p.add_argument("--out", type=_folder, default=Path("results"), help="folder for the plot (default: results)")

    p = sub.add_parser("map", help="critical points over a grid of two parameters (Fig. 4: rho x lambda_a)")
    p.add_argument("--rho", type=_grid("rho"), required=True, help="start:stop:count, or a number")
    _strain(p, grid=True)
    p.add_argument("--mu", type=_grid("mu"), help="stiffness ratio (with --solve-for gamma): a number")
    p.add_argument("--solve-for", dest="solve_for", choices=["mu", "gamma"], default="mu",
                   help="mu_cr at each point (default), or the capillary threshold gamma_cr at the given --mu")
    p.add_argument("--m", type=_param("m"), default=0, help="azimuthal number (default 0, axisymmetric)")
    p.add_argument("--mu-min", dest="mu_min", type=_nonnegative("mu-min"), default=1.0,
                   help="the critical mu is the smallest neutral mu above this (default 1)")
    p.add_argument("--out", type=_folder, required=True, help="output folder")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")

    p = sub.add_parser("postbuckle", help="finite-element post-buckling by continuation in mu (Sec. IV)")
    p.add_argument("--rho", type=_param("rho"), required=True, help="aspect ratio Ri/Ro in (0, 1)")
    _strain(p)
    p.add_argument("--k", type=_param("k"), help="wave number (default: k_cr of the linear analysis)")
    p.add_argument("--h", type=_mesh_size, default=DEFAULT_H,
                   help=f"maximum cell diameter (default {DEFAULT_H:g}: Delta r within 1e-3 of the finest mesh; the paper's mesh: "
                        f"--h {PAPER_H:g})")
    p.add_argument("--mu-max", dest="mu_max", type=_positive("mu-max"), default=2000.0,
                   help="end of the continuation in mu, > 1 (it starts at mu = 1; default 2000)")
    p.add_argument("--mu-min", dest="mu_min", type=_nonnegative("mu-min"), default=1.0,
                   help="the linear threshold is the smallest neutral mu above this (default 1)")
    p.add_argument("--imperfection", type=_nonnegative("imperfection"), default=2.5e-5,
                   help="amplitude of the cosine imperfection of the radii (default 2.5e-5, as the paper; 0: none, with branch "
                        "switching at the located onset)")
    p.add_argument("--ds", type=_positive("ds"), default=0.2, help="largest step (default 0.2, in log(mu) and displacement norm)")
    p.add_argument("--method", choices=["arclength", "natural"], default="arclength", help="continuation (default arclength)")
    p.add_argument("--eigenvalues-every", dest="eigenvalue_every", type=_count("eigenvalues-every"), default=1, metavar="N",
                   help="the smallest eigenvalues at every N-th point only, the inertia (stability) at every point (default 1; "
                        "N > 1 saves about 8 %% at h = 0.1 and leaves the eigenvalue columns empty between)")
    p.add_argument("--save-at", dest="save_at", type=_positive("save-at"), nargs="+", default=[], metavar="MU",
                   help="also write the fields to state_mu<MU>.xdmf when the branch reaches these mu")
    p.add_argument("--out", type=_folder, required=True, help="run folder")
    p.add_argument("--resume", action="store_true", help="continue an interrupted run in --out")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")

    p = sub.add_parser("capillary", help="the capillary regime: a long tethered axon continued in the surface tension Gamma")
    p.add_argument("--rho", type=_param("rho"), required=True, help="aspect ratio Ri/Ro in (0, 1)")
    _strain(p)
    p.add_argument("--mu", type=_param("mu"), required=True, help="stiffness ratio mu_o/mu_i > 0 (fixed)")
    p.add_argument("--length", type=_positive("length"), default=30.0, help="axon length in Ro (default 30)")
    p.add_argument("--gamma-max", dest="gamma_max", type=_positive("gamma-max"), required=True, help="end of the continuation")
    p.add_argument("--gamma-start", dest="gamma_start", type=_positive("gamma-start"),
                   help="start (default 0.9 x the linear onset of the tethered axon)")
    _run_folder(p, h=0.2, ds=0.05)

    p = sub.add_parser("damage", help="a damaged stretch: a tethered axon whose axoplasm softens along it (deepen or advance)")
    p.add_argument("--rho", type=_param("rho"), required=True, help="aspect ratio Ri/Ro in (0, 1)")
    _strain(p)
    p.add_argument("--profile", choices=["uniform", "front", "ramp", "lesion"], default="front",
                   help="damage shape: uniform, front (tanh, damaged towards Z = L), ramp (linear), lesion (Gaussian); default front")
    p.add_argument("--mu-healthy", dest="mu_healthy", type=_param("mu"), required=True, help="mu where the axon is healthy")
    p.add_argument("--mu-damaged", dest="mu_damaged", type=_param("mu"), help="mu where it is damaged (deepen: the end)")
    p.add_argument("--mu-max", dest="mu_max", type=_param("mu"), help="uniform profile: the end of the deepening")
    p.add_argument("--front", type=_nonnegative("front"), help="front position Z_f (front), or the ramp's start")
    p.add_argument("--centre", type=_nonnegative("centre"), help="lesion centre")
    p.add_argument("--end", type=_nonnegative("end"), help="the ramp's end")
    p.add_argument("--width", type=_positive("width"), help="front or lesion width")
    p.add_argument("--length", type=_positive("length"),
                   help="axon length in Ro (default: 12 critical wavelengths 2 pi / k_cr of the homogeneous axon)")
    p.add_argument("--continue", dest="mode", choices=["deepen", "advance"], default="deepen",
                   help="deepen: mu_d rises from mu_h at a fixed profile (default); advance: the front moves towards Z = 0")
    p.add_argument("--front-stop", dest="front_stop", type=_nonnegative("front-stop"), default=0.0,
                   help="advance: the front moves to this position (default 0)")
    p.add_argument("--neck-first", dest="neck_first", action="store_true",
                   help="switch onto the other half of the bifurcated branch: a neck, not a bead, where the critical mode is largest")
    p.add_argument("--views", type=float, nargs="+", metavar="VALUE",
                   help="values of the continued parameter (mu_d or Z_f) for the revolved views (default: 3 past the onset)")
    p.add_argument("--widths", type=_positive("widths"), nargs="+", metavar="W",
                   help="front or lesion widths of a width study (deepen runs in DIR/width_W): the report's spacing table")
    _run_folder(p, h=0.1, ds=0.1)

    p = sub.add_parser("postbuckle-figures", help="Figs. 5-8 and the animation from postbuckle run folders")
    p.add_argument("runs", type=Path, nargs="+", help="run folders (e.g. rho = 0.8 and 0.9)")
    p.add_argument("--out", type=_folder, required=True, help="output folder")

    p = sub.add_parser("figures", help="Fig. 3, the critical mode shapes and the non-axisymmetric modes")
    p.add_argument("--out", type=_folder, required=True, help="output folder")
    p.add_argument("--gamma", type=_param("gamma"), default=0.0, help="surface tension Gamma >= 0 (default 0: the paper)")
    p.add_argument("--lambda-theta", dest="lambda_theta", type=_param("lambda_theta"),
                   help="fix the hoop active stretch; the figures' lambda_a values become lambda_z")
    p.add_argument("--lambda-z", dest="lambda_z", type=_param("lambda_z"),
                   help="fix the axial active stretch; the figures' lambda_a values become lambda_theta")

    p = sub.add_parser("reproduce", help="every figure and table of the paper and a report checking its statements")
    p.add_argument("--out", type=_folder, required=True, help="output folder (an interrupted run continues in it)")
    p.add_argument("--quick", action="store_true", help="coarse mesh and grids: a few minutes")

    _sweep_parser(sub)

    p = sub.add_parser("bloch", help="Bloch-Floquet stability of a beaded (or the straight) state on a long axon, any theta "
                                     "and azimuthal number m")
    p.add_argument("--rho", type=_param("rho"), required=True, help="aspect ratio Ri/Ro in (0, 1)")
    _strain(p)
    p.add_argument("--k", type=_param("k"), help="wave number of the cell (default: k_cr; with --run: the run's)")
    p.add_argument("--mu", type=_param("mu"), help="stiffness ratio of the state (a beaded state: needed)")
    p.add_argument("--theta", type=_values("theta", 0.0, 2 * math.pi), nargs="+", default=None, metavar="THETA",
                   help="Bloch phases in [0, 2 pi]: values or start:stop:count (default 0:3.14159:9)")
    p.add_argument("--m", type=_param("m"), nargs="+", default=[0], help="azimuthal numbers (default 0; e.g. --m 0 1 2 3)")
    p.add_argument("--h", type=_mesh_size, default=DEFAULT_H, help=f"maximum cell diameter (default {DEFAULT_H:g})")
    p.add_argument("--run", type=Path, help="a postbuckle run folder: its state nearest --mu (Newton-corrected at --mu)")
    p.add_argument("--straight", action="store_true", help="the straight axon (no beads) on the cell of wave number --k")
    p.add_argument("--neutral", action="store_true", help="with --straight: the mu at which lambda_min(theta) reaches zero")
    p.add_argument("--out", type=_folder, required=True, help="output folder (bloch.json, bloch.csv, bloch.png)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")

    p = sub.add_parser("balloon", help="the stability balloon: beaded branches at several k with their Bloch stability, "
                                       "the band of stable bead spacings")
    p.add_argument("--rho", type=_param("rho"), required=True, help="aspect ratio Ri/Ro in (0, 1)")
    _strain(p)
    p.add_argument("--k", type=_values("k", 1e-6, math.inf), nargs="+", required=True, metavar="K",
                   help="wave numbers: values or start:stop:count (e.g. 0.45:0.9:10)")
    p.add_argument("--mu-max", dest="mu_max", type=_positive("mu-max"), default=2000.0, help="end of each branch (default 2000)")
    p.add_argument("--band-at", dest="band_at", type=_positive("band-at"), nargs="+", default=[1000.0, 2000.0], metavar="MU",
                   help="the stiffness ratios of the band of stable spacings (branch points; default 1000 2000)")
    p.add_argument("--theta", type=_values("theta", 0.0, 2 * math.pi), nargs="+", default=None, metavar="THETA",
                   help="Bloch phases (default 0:3.14159:9)")
    p.add_argument("--m", type=_param("m"), nargs="+", default=[0], help="azimuthal numbers (default 0)")
    p.add_argument("--states", type=_count("states"), default=8,
                   help="beaded states analysed per k: the branch points nearest a log-spaced grid past the onset (default 8), "
                        "and those at --band-at")
    p.add_argument("--radius", help="outer radius Ro with a unit (e.g. 0.5um): the spacings in um too")
    p.add_argument("--h", type=_mesh_size, default=DEFAULT_H, help=f"maximum cell diameter (default {DEFAULT_H:g})")
    p.add_argument("--out", type=_folder, required=True, help="output folder")
    p.add_argument("--resume", action="store_true", help="continue an interrupted balloon in --out")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")

    p = sub.add_parser("units", help="bead spacing, critical moduli and stability of an axon in physical units")
    p.add_argument("--radius", required=True, help="outer radius Ro with a unit, e.g. 400nm or 0.4um")
    p.add_argument("--cortex", required=True, help="cortex thickness with a unit, e.g. 80nm")
    _strain(p)
    p.add_argument("--tension", help="membrane tension gamma with a unit, e.g. 50pN/um (needs the axoplasm modulus)")
    p.add_argument("--mu-axoplasm", dest="mu_axoplasm", help="axoplasm shear modulus mu_i with a unit, e.g. 10Pa")
    p.add_argument("--mu-cortex", dest="mu_cortex", help="cortex shear modulus mu_o with a unit, e.g. 5kPa")
    p.add_argument("--mu-ratio", dest="mu_ratio", type=_positive("mu-ratio"), help="mu_o/mu_i instead of one of the moduli")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    return parser


SWEEP_HELP = {"rho": "aspect ratio Ri/Ro in (0, 1)", "lambda_a": "isotropic active stretch in (0, 1]",
              "lambda_theta": "hoop active stretch in (0, 1]", "lambda_z": "axial active stretch in (0, 1]",
              "gamma": "surface tension Gamma >= 0", "m": "azimuthal number (critical)", "mu_min": "lower end of the mu search",
              "k": "wave number (postbuckle; default k_cr)", "h": f"maximum cell diameter in (0, {H_MAX:g}] (default {DEFAULT_H:g})",
              "mu_max": "end of the continuation in mu (postbuckle)", "imperfection": "imperfection amplitude (postbuckle)",
              "ds": "largest continuation step", "profile": "damage profile: uniform, front, ramp, lesion",
              "mu_healthy": "mu where the axon is healthy (damage)", "mu_damaged": "mu where it is damaged (damage)",
              "front": "front position (damage)", "centre": "lesion centre (damage)", "end": "the ramp's end (damage)",
              "width": "front or lesion width (damage)", "length": "axon length in Ro (damage; default 12 wavelengths)",
              "continue": "deepen or advance (damage)", "front_stop": "where an advancing front stops (damage)",
              "states": "beaded states analysed per k (bloch; default 8)"}


def _sweep_parser(sub):
    from .workflows.sweep import TASKS

    p = sub.add_parser("sweep", help="a parameter sweep on Dask (local cluster or --scheduler): one run folder per task, "
                                     "sweep.csv, phase diagrams")
    p.add_argument("--task", choices=list(TASKS), required=True, help="what each task runs: " +
                   "; ".join(f"{name}: {kind.describe}" for name, kind in TASKS.items()))
    names = list(dict.fromkeys(name for kind in TASKS.values() for name in kind.parameters))
    for name in names:
        p.add_argument(f"--{name.replace('_', '-')}", dest=f"grid_{name}", nargs="+", metavar="V",
                       help=f"{SWEEP_HELP[name]}: values or start:stop:count")
    p.add_argument("--delta-r-at", dest="delta_r_at", type=_positive("delta-r-at"), nargs="+", default=[], metavar="MU",
                   help="postbuckle: also report Delta r at these mu (a column and a map each)")
    p.add_argument("--out", type=_folder, required=True, help="sweep folder: sweep.json, tasks/<id>/, sweep.csv, figures")
    p.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. tcp://host:8786 (default: a local cluster)")
    p.add_argument("--workers", type=_count("workers"), default=2, help="local cluster: worker processes (default 2)")
    p.add_argument("--threads-per-worker", dest="threads_per_worker", type=_count("threads-per-worker"), default=1,
                   help="local cluster: threads per worker (default 1: one task per process, no oversubscription)")
    p.add_argument("--timeout", type=_positive("timeout"), default=10.0,
                   help="seconds to wait for --scheduler before giving up (default 10)")
    p.add_argument("--resume", action="store_true", help="continue the sweep in --out: skip finished tasks, resume the others")
    p.add_argument("--no-progress", dest="no_progress", action="store_true", help="hide the progress bar")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")


def _count(name):
    def conv(text):
        try:
            n = int(text)
        except ValueError:
            n = 0
        if n < 1:
            raise argparse.ArgumentTypeError(f"{name} must be an integer >= 1, got {text!r}")
        return n

    conv.__name__ = name
    return conv


def _sweep_values(name: str, texts: list) -> list:
    """The values of a sweep option: numbers, ``start:stop:count`` grids (count >= 1), or words (profile, continue)."""
    from .workflows.sweep import STRINGS

    values = []
    for text in texts:
        if name in STRINGS:
            values.append(text)
            continue
        parts = text.split(":")
        try:
            if len(parts) == 3:
                count = int(parts[2])
                if count < 1 or count > MAX_GRID:
                    raise ParameterError(f"{name}: the grid {text} has no points" if count < 1 else f"{name}: more than {MAX_GRID} points")
                values += np.linspace(float(parts[0]), float(parts[1]), count).tolist()
            elif len(parts) == 1:
                values.append(float(text))
            else:
                raise ValueError
        except ValueError as exc:
            if isinstance(exc, ParameterError):
                raise
            raise ParameterError(f"{name} must be numbers or start:stop:count (count >= 1), got {text!r}") from None
    return values


def cmd_sweep(a):
    from tqdm import tqdm

    from .workflows.sweep import SweepSpec, check_tasks, run_sweep

    grid = {key[5:]: _sweep_values(key[5:], v) for key, v in vars(a).items() if key.startswith("grid_") and v is not None}
    spec = SweepSpec(a.task, grid, tuple(a.delta_r_at))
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
    else:
        print(f"{summary['tasks']} tasks: {summary['ok']} ok, {summary['failed']} failed, {summary['skipped']} done before")
        for tid, error in summary["failures"].items():
            print(f"failed {tid}: {error}")
        print(f"sweep_csv = {summary['sweep_csv']}")
        if summary["figures"]:
            print(f"figures = {', '.join(summary['figures'])}")


def _fmt(x, spec=".10g"):
    return "none" if x is None else format(x, spec)


def _strain_kwargs(lambda_a, lambda_theta, lambda_z) -> dict:
    """The active strain of the command line: ``--lambda-a``, or ``--lambda-theta`` and ``--lambda-z``."""
    if lambda_a is not None and lambda_theta is not None and lambda_z is not None:
        raise ParameterError("give --lambda-a or (--lambda-theta, --lambda-z), not all three")
    if lambda_a is None and (lambda_theta is None or lambda_z is None):
        raise ParameterError("the active strain needs --lambda-a, or both --lambda-theta and --lambda-z (each in (0, 1])")
    return {"lambda_a": lambda_a, "lambda_theta": lambda_theta, "lambda_z": lambda_z}


def _axon(a, mu=None) -> Axon:
    s = _strain_kwargs(a.lambda_a, a.lambda_theta, a.lambda_z)
    return Axon(a.rho, s["lambda_a"], lambda_theta=s["lambda_theta"], lambda_z=s["lambda_z"], gamma=a.gamma, mu=mu)


def _solved_axon(a) -> Axon:
    """The axon of ``critical`` / ``marginal``: with ``mu`` when solving for ``gamma``."""
    if a.solve_for == "gamma":
        if a.mu is None:
            raise ParameterError("--solve-for gamma needs --mu (the stiffness ratio mu_o/mu_i > 0)")
        if a.gamma:
            raise ParameterError("--solve-for gamma computes Gamma: do not give --gamma with it")
    return _axon(a, a.mu if a.solve_for == "gamma" else None)


REGIME_WORDS = {"finite-wavelength": "finite wavelength: periodic beads (the active mechanism)",
                "long-wave": "long-wave (capillary, Rayleigh-Plateau): k_cr = 0, infinite wavelength; a localised bulge, "
                             "not periodic beads"}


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

    axon = _solved_axon(a)
    cp = critical_point(axon, a.m, a.mu_min, solve_for=a.solve_for)
    if a.json:
        print(json.dumps(cp.to_dict()))
    else:
        print(f"{cp.axon.label()}, m = {cp.m}")
        _print_critical(cp, a.solve_for)


def cmd_marginal(a):
    from .io import save_figure, write_json
    from .linear import critical_point, marginal_curve, mode_shape
    from .linear.marginal import DEFAULT_K
    from .plotting.linear import plot_marginal_curves, plot_mode_shape

    axon = _solved_axon(a)
    sf = a.solve_for
    curve = marginal_curve(axon, Mode(DEFAULT_K if a.k is None else a.k, a.m), a.mu_min, solve_for=sf)
    if a.k is not None:
        if a.json:
            print(json.dumps(curve.to_dict()))
        else:
            for k, v in zip(curve.k, curve.values):
                print(f"k = {k:<10g} {sf} = {_fmt(v if np.isfinite(v) else None)}")
        return
    cp = critical_point(axon, a.m, a.mu_min, solve_for=sf)
    strain = "_".join(f"{key.replace('lambda_', 'l')}{val:g}" for key, val in axon.parameters().items() if key != "rho")
    stem = f"marginal_{sf}_rho{a.rho:g}_{strain}_m{a.m}" if sf == "gamma" or axon.gamma or not axon.isotropic else \
        f"marginal_rho{a.rho:g}_la{axon.lambda_a:g}_m{a.m}"
    title = rf"$\rho={a.rho:g}$, m = {a.m}"
    fig = plot_marginal_curves({title: [curve]}, {title: [cp]})
    files = [save_figure(fig, a.out / f"{stem}.{ext}") for ext in ("png", "pdf")]
    files.append(write_json(a.out / f"{stem}.json", {**curve.to_dict(), "critical": cp.to_dict()}))
    if cp.mode is not None:
        tense = axon.replace(gamma=cp.gamma_cr) if sf == "gamma" else axon
        fig = plot_mode_shape(mode_shape(tense, cp.mode, cp.mu_cr))
        files += [save_figure(fig, a.out / f"mode_{stem[9:]}.{ext}") for ext in ("png", "pdf")]
    if a.json:
        print(json.dumps({**curve.to_dict(), "critical": cp.to_dict(), "files": [str(f) for f in files]}))
        return
    print(f"{axon.label()}, m = {a.m}")
    _print_critical(cp, sf)
    for f in files:
        print(f"wrote {f}")


def _map_axes(a):
    """``(rows, columns, fixed)`` of ``map``: the parameters given as grids (at most two) are the axes."""
    from .linear.critical import MAP_AXES

    _strain_kwargs(a.lambda_a and a.lambda_a[0], a.lambda_theta and a.lambda_theta[0], a.lambda_z and a.lambda_z[0])
    given = {name: getattr(a, name) for name in MAP_AXES if getattr(a, name) is not None}
    if not given.get("gamma") or given["gamma"] == [0.0]:
        given.pop("gamma", None)
    if a.solve_for == "gamma":
        if "mu" not in given:
            raise ParameterError("--solve-for gamma needs --mu (the stiffness ratio mu_o/mu_i > 0)")
        if "gamma" in given:
            raise ParameterError("--solve-for gamma computes Gamma: do not give --gamma with it")
    elif "mu" in given:
        raise ParameterError("--mu is the fixed stiffness ratio of --solve-for gamma; a map of mu_cr takes no --mu")
    varying = [n for n in MAP_AXES if n in given and len(given[n]) > 1]
    if len(varying) > 2:
        raise ParameterError(f"a map has two axes; {', '.join('--' + n.replace('_', '-') for n in varying)} are all grids")
    if len(varying) < 2:
        first = [n for n in ("lambda_a", "lambda_theta", "lambda_z", "gamma") if n in given]
        pair = ["rho"] + [n for n in varying if n != "rho"]
        for n in first:
            if len(pair) == 2:
                break
            if n not in pair:
                pair.append(n)
        varying = pair
    rows, cols = varying
    fixed = {n: v[0] for n, v in given.items() if n not in varying}
    return (rows, given[rows]), (cols, given[cols]), fixed


def cmd_map(a):
    from tqdm import tqdm

    from .io import save_figure, write_csv
    from .linear.critical import parameter_map
    from .plotting.linear import plot_critical_map

    rows, cols, fixed = _map_axes(a)
    total = len(rows[1]) * len(cols[1])
    with tqdm(total=total, unit="pt", desc="critical map", disable=a.no_progress, file=sys.stderr) as bar:
        result = parameter_map(rows, cols, fixed, a.m, a.solve_for, progress=bar.update, mu_min=a.mu_min)
    files = [write_csv(a.out / "critical_map.csv", result.rows(), result.columns)]
    stem = "fig4_critical_map" if (rows[0], cols[0]) == ("rho", "lambda_a") and a.solve_for == "mu" else \
        f"map_{a.solve_for}_{rows[0]}_{cols[0]}"
    fig = plot_critical_map(result)
    files += [save_figure(fig, a.out / f"{stem}.{ext}") for ext in ("png", "pdf")]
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
    for f in files:
        print(f"wrote {f}")


def cmd_figures(a):
    from . import paper
    from .io import save_figure
    from .linear.marginal import DEFAULT_K
    from .plotting.linear import plot_azimuthal, plot_marginal_curves
    from .workflows.figures import azimuthal_k, azimuthal_roots, azimuthal_stem, marginal_panels, mode_figures

    if a.lambda_theta is not None and a.lambda_z is not None:
        raise ParameterError("figures: fix at most one of --lambda-theta, --lambda-z (the other takes the figures' lambda_a values)")
    fixed = {"gamma": a.gamma, "lambda_theta": a.lambda_theta, "lambda_z": a.lambda_z}
    figures = {"fig3_marginal_curves": plot_marginal_curves(*marginal_panels(DEFAULT_K, **fixed)), **mode_figures(**fixed)}
    axon, kk = paper.fem_axon(0.8, **fixed), azimuthal_k(150)
    figures[azimuthal_stem(axon)] = plot_azimuthal(kk, azimuthal_roots(axon, kk), axon)
    files = [save_figure(fig, a.out / f"{stem}.{ext}") for stem, fig in figures.items() for ext in ("png", "pdf")]
    for f in files:
        print(f"wrote {f}")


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


def cmd_postbuckle(a):
    from mpi4py import MPI

    from .fem.forms import Discretisation
    from .workflows.postbuckle import run_postbuckle

    rank0 = MPI.COMM_WORLD.rank == 0
    bars = []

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
    if not rank0:
        return
    if a.json:
        print(json.dumps(summary))
    else:
        for key in ("k", "onset_mu", "linear_mu", "relative_difference", "mu_reached", "delta_r_final", "branch_csv"):
            print(f"{key} = {summary[key]}")
    if summary["error"]:
        raise RuntimeError(summary["error"])


def _point_printer(a, name):
    """A progress callback printing one line per branch point on rank 0 (silent with --json), and whether this is rank 0."""
    from mpi4py import MPI

    rank0 = MPI.COMM_WORLD.rank == 0

    def progress(row):
        if rank0 and not a.json:
            print(f"{name} = {row[name]:.6g}  delta_r = {row['delta_r']:.4g}  unstable = {row['negative_eigenvalues']}", flush=True)

    return progress, rank0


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
    from .io import save_figure
    from .workflows.capillary import run_capillary

    if a.gamma:
        raise ParameterError("capillary continues in gamma: give --gamma-start / --gamma-max, not --gamma")
    progress, rank0 = _point_printer(a, "gamma")
    summary = run_capillary(_axon(a, a.mu), a.out, a.length, a.gamma_max, a.gamma_start, a.h, a.ds, a.resume, progress)
    if not rank0:
        return
    if summary["points"]:
        from .plotting.capillary import plot_capillary

        fig = plot_capillary(a.out)
        summary["figures"] = [str(save_figure(fig, a.out / f"capillary.{ext}")) for ext in ("png", "pdf")]
    _print_summary(a, summary, ("onset_gamma", "linear_onset_gamma", "fold_gamma", "convexity_threshold", "gamma_reached",
                                "radius_bulge", "radius_neck", "radius_bulge_error", "radius_neck_error", "branch_csv"))


def cmd_damage(a):
    from .damage import DamageProfile
    from .workflows.damage import PARAMETER, default_length, run_damage, width_study, write_report

    if a.gamma:
        raise ParameterError("damage: surface tension is not supported here yet (omit --gamma)")
    if a.profile == "uniform":
        if a.mu_max is None:
            raise ParameterError("--profile uniform takes --mu-max (the end of the deepening), not --mu-damaged")
        mu_d = a.mu_max
    else:
        if a.mu_damaged is None:
            raise ParameterError(f"--profile {a.profile} needs --mu-damaged")
        mu_d = a.mu_damaged
    position = a.centre if a.profile == "lesion" else a.front
    length = default_length(_axon(a)) if a.length is None else a.length
    profile = DamageProfile(length, a.mu_healthy, mu_d, a.profile, position=position, width=a.width, end=a.end)
    if a.widths and (a.mode != "deepen" or a.profile not in ("front", "lesion")):
        raise ParameterError("--widths: a width study deepens a front or a lesion (--continue deepen, --profile front|lesion)")
    progress, rank0 = _point_printer(a, PARAMETER[a.mode])
    stop = mu_d if a.mode == "deepen" else a.front_stop
    axon = _axon(a, a.mu_healthy)
    summary = run_damage(axon, profile, a.out, a.mode, stop, a.h, a.ds, a.resume, progress, neck_first=a.neck_first)
    if rank0 and summary["points"]:  # the run's own outputs first: a failing width run cannot cost them
        from .io import save_figure
        from .plotting.damage import animate_damage, plot_kymograph, plot_revolved_points, plot_spacing

        figures = {"kymograph": plot_kymograph(a.out), "spacing": plot_spacing(a.out), "revolved": plot_revolved_points(a.out, a.views)}
        summary["figures"] = [str(save_figure(fig, a.out / f"{stem}.{ext}")) for stem, fig in figures.items() for ext in ("png", "pdf")]
        import matplotlib.pyplot as plt

        for fig in figures.values():
            plt.close(fig)
        summary["figures"].append(str(animate_damage(a.out, a.out / "animation.gif")))
        summary["report"] = [str(p) for p in write_report(a.out, summary, summary["figures"])]
    if a.widths and not summary["error"]:
        summary["widths"] = width_study(axon, profile, a.widths, a.out, a.h, a.ds, a.resume, progress, done=summary,
                                        neck_first=a.neck_first)
        if rank0 and summary["points"]:
            write_report(a.out, summary, summary["figures"], summary["widths"])
    if not rank0:
        return
    _print_summary(a, summary, ("onset", "onset_position", "linear_onset", "envelope_onset", "n_beads", "bead_positions",
                                "bead_spacings", "branch_csv", "beads_csv", "figures", "report"))


def cmd_postbuckle_figures(a):
    from .plotting.postbuckling import load_run, write_figures

    runs = []
    for path in a.runs:
        try:
            runs.append(load_run(path))
        except (OSError, KeyError, ValueError) as exc:
            raise ValueError(f"{path} is not a readable postbuckle run folder ({exc.__class__.__name__}: {exc})") from None
    files = write_figures(runs, a.out)
    for run in runs:
        b = run.branch
        print(f"{run.label}: at mu = {b['mu'][-1]:.5g}, cortex thickness {b['cortex_bulge'][-1]:.4f} at the bulge, "
              f"{b['cortex_neck'][-1]:.4f} at the neck (reference {1 - run.summary['rho']:.4f})")
    for f in files:
        print(f"wrote {f}")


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

    thetas = _flat(a.theta) or list(THETAS)
    a.m = list(dict.fromkeys(a.m))  # each m once
    if a.run is not None and a.k is not None:
        raise ParameterError("--run takes the run's own k, mesh and axon: leave out --k")
    if a.straight and a.mu is None and not a.neutral:
        raise ParameterError("--straight needs --mu (the spectrum at mu) or --neutral (the mu where it reaches zero)")
    summary = run_bloch(_axon(a), a.out, mu=a.mu, k=a.k, thetas=thetas, ms=tuple(a.m), disc=Discretisation(h=a.h), run=a.run,
                        straight=a.straight, neutral=a.neutral)
    if a.json:
        print(json.dumps(summary))
        return
    if a.neutral:
        for m in a.m:
            d = summary["m"][str(m)] if "m" in summary else summary
            for t, fem_mu, lin in zip(summary["theta"], d["neutral_mu"], d["linear_neutral_mu"]):
                print(f"m = {m}  theta = {t:.6g}  neutral_mu = {_fmt(fem_mu)}  linear = {_fmt(lin)}")
        return
    print(f"k = {summary['k']:.10g}  mu = {summary['mu']:.10g}  delta_r = {summary['delta_r']:.6g}  stable = {summary['stable']}")
    for m in a.m:
        d = summary["m"][str(m)] if "m" in summary else summary
        for t, lam, neg in zip(summary["theta"], d["min_eigenvalue"], d["negative_directions"]):
            print(f"m = {m}  theta = {t:.6g}  min_eigenvalue = {lam:.8g}  negative_directions = {neg}")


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
    a.m = list(dict.fromkeys(a.m))
    summary = run_balloon(_axon(a), _flat(a.k), a.out, mu_max=a.mu_max, disc=Discretisation(h=a.h), thetas=_flat(a.theta) or list(THETAS),
                          ms=tuple(a.m), states=a.states, band_at=tuple(a.band_at), resume=a.resume, radius=a.radius, progress=progress)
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
    from .units import predict

    strain = _strain_kwargs(a.lambda_a, a.lambda_theta, a.lambda_z)
    r = predict(a.radius, a.cortex, mu_axoplasm=a.mu_axoplasm, mu_cortex=a.mu_cortex, mu_ratio=a.mu_ratio, tension=a.tension,
                **strain)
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


COMMANDS = {"critical": cmd_critical, "marginal": cmd_marginal, "map": cmd_map, "postbuckle": cmd_postbuckle, "capillary": cmd_capillary,
            "damage": cmd_damage, "sweep": cmd_sweep,
            "postbuckle-figures": cmd_postbuckle_figures, "figures": cmd_figures, "reproduce": cmd_reproduce, "units": cmd_units,
            "bloch": cmd_bloch, "balloon": cmd_balloon}


def main(argv=None) -> int:
    import warnings

    try:
        args = build_parser().parse_args(argv)
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)
            COMMANDS[args.command](args)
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
