"""Every parameter of the toolkit, described once: its name, meaning, valid range, default, plot label and scale.

The model (``model``), the command line (``cli``: option names, types, help texts and one-line errors), the sweeps
(``workflows.sweep``: checks and help), the plots (axis labels), the continuation (``Parameter`` scales) and the
general linear path (the default search interval of a solved parameter) read this table; adding a parameter is one
entry here.  Units: lengths in ``Ro``, moduli in ``mu_i`` (the axoplasm's), tensions in ``mu_i Ro``.

>>> PARAMETERS["rho"].check("0.8")
0.8
>>> PARAMETERS["rho"].range
'in (0, 1)'
>>> PARAMETERS["h"].check(2.0)
Traceback (most recent call last):
...
axonbeading.parameters.ParameterError: h must be in (0, 0.5], got 2
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["ParameterError", "Spec", "PARAMETERS", "spec", "check_finite", "DEFAULT_H", "H_MAX", "PORO_DEFAULTS"]


class ParameterError(ValueError):
    """A parameter outside its valid range (one-line message naming it and its range)."""


def check_finite(name: str, value) -> float:
    """``value`` as a finite float; ``ParameterError`` naming ``name`` otherwise."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise ParameterError(f"{name} must be finite, got {value!r}")
    return x


@dataclass(frozen=True)
class Spec:
    """One parameter: ``help`` (a phrase, units included), the range ``(low, high)`` with open or closed ends,
    ``integer`` or ``choices`` (words), a ``default`` (None: none), its TeX ``label``, the ``scale`` it is stepped
    and gridded in (``"log"`` or ``"linear"``), and ``solve``: the default search interval of the general linear
    path when it is solved for, ``(low, high, grid scale)`` (None: not solvable)."""

    name: str
    help: str
    low: float = -math.inf
    high: float = math.inf
    low_open: bool = True
    high_open: bool = False
    integer: bool = False
    choices: tuple = ()
    default: Any = None
    label: str = ""
    scale: str = "linear"
    solve: tuple | None = None
    option: str | None = None  # the command-line option when it is not the name's (``flag``)

    @property
    def flag(self) -> str:
        """The command-line option, e.g. ``--lambda-a``."""
        return self.option or "--" + self.name.replace("_", "-")

    @property
    def tex(self) -> str:
        """The plot label (the name when no label is given)."""
        return self.label or self.name

    @property
    def range(self) -> str:
        """The valid range as words: ``in (0, 1)``, ``> 0``, ``an integer >= 1``, ``one of a, b``."""
        if self.choices:
            return "one of " + ", ".join(self.choices)
        lo, hi = _g(self.low), _g(self.high)
        if math.isfinite(self.low) and math.isfinite(self.high):
            text = f"in {'(' if self.low_open else '['}{lo}, {hi}{']' if not self.high_open else ')'}"
        elif math.isfinite(self.low):
            text = f"{'>' if self.low_open else '>='} {lo}"
        elif math.isfinite(self.high):
            text = f"{'<' if self.high_open else '<='} {hi}"
        else:
            text = "finite"
        return f"an integer {text}" if self.integer else text

    def describe(self) -> str:
        """``help``, the valid range and the default, for help texts."""
        default = "" if self.default is None else f"; default {_g(self.default) if isinstance(self.default, float) else self.default}"
        return f"{self.help}, {self.range}{default}"

    def inside(self, x: float) -> bool:
        """Whether the number ``x`` lies in the range."""
        lo = x > self.low if self.low_open else x >= self.low
        hi = x < self.high if self.high_open else x <= self.high
        return lo and hi

    def check(self, value, name: str | None = None):
        """``value`` converted (a float, an int, or a word) and checked; ``ParameterError`` naming ``name`` (default the
        parameter's) and the range otherwise."""
        name = self.name if name is None else name
        if self.choices:
            if value not in self.choices:
                raise ParameterError(f"{name} must be {self.range}, got {value!r}")
            return value
        if self.integer:
            try:
                ok = not isinstance(value, bool) and float(value) == int(float(value))
            except (TypeError, ValueError, OverflowError):
                ok = False
            if not ok or not self.inside(int(float(value))):
                raise ParameterError(f"{name} must be {self.range}, got {value!r}")
            return int(float(value))
        x = check_finite(name, value)
        if not self.inside(x):
            raise ParameterError(f"{name} must be {self.range}, got {x:g}")
        return x

    def check_array(self, values, name: str | None = None) -> np.ndarray:
        """An array of values (e.g. wave numbers of a scan), each checked; a float array."""
        name = self.name if name is None else name
        try:
            arr = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(f"{name} must be numbers, got {values!r}") from None
        if not np.all(np.isfinite(arr)):
            raise ParameterError(f"{name} must be finite")
        lo = arr > self.low if self.low_open else arr >= self.low
        hi = arr < self.high if self.high_open else arr <= self.high
        bad = arr[~(lo & hi)]
        if bad.size:
            raise ParameterError(f"{name} must be {self.range}, got {float(bad.min()):g}")
        return arr


def _g(x) -> str:
    return f"{x:g}"


#: The default mesh and the coarsest one accepted (largest cell diameter in Ro).  Default chosen against the paper's
#: mesh (``paper.PAPER_H``): Delta r(mu) within 1e-3 Ro of the finest mesh (h = 0.025) along the whole branch
#: mu = 1 -> 2000 at rho = 0.8 and 0.9 (the issue 12 note; benchmarks/bench_continuation.py).  The coarsest: cells no
#: larger than half the radius (>= 18 cells per critical wavelength).
DEFAULT_H = 0.1
H_MAX = 0.5
#: The defaults of a poroelastic run (``poro``, the sweep's poro task) that differ from the parameters' own: the
#: network's Poisson ratio (compressible enough for the drained threshold to lie far below the undrained one: 26.6
#: against 361.5 at rho 0.8, lambda_a 0.5) and the mesh (a march takes tens to hundreds of Newton solves).
PORO_DEFAULTS = {"poisson": 0.3, "h": 0.2}

_SPECS = [
    # the model (Sec. II): geometry, active strain, stiffness ratio, tension; an incremental mode
    Spec("rho", "aspect ratio Ri/Ro", 0.0, 1.0, high_open=True, label=r"$\rho = R_i/R_o$"),
    Spec("lambda_a", "isotropic active stretch (1: no contraction)", 0.0, 1.0, label=r"$\lambda_a$", solve=(0.02, 1.0, "linear")),
    Spec("lambda_theta", "hoop active stretch", 0.0, 1.0, label=r"$\lambda_\theta$", solve=(0.02, 1.0, "linear")),
    Spec("lambda_z", "axial active stretch", 0.0, 1.0, label=r"$\lambda_z$", solve=(0.02, 1.0, "linear")),
    Spec("mu", "stiffness ratio mu_o/mu_i", 0.0, label=r"$\mu = \mu_o/\mu_i$", scale="log", solve=(1e-3, 1e8, "log")),
    Spec("gamma", "surface tension Gamma = gamma/(mu_i Ro) on the outer surface", 0.0, low_open=False, default=0.0,
         label=r"$\Gamma = \gamma/(\mu_i R_o)$", solve=(1e-6, 1e6, "log")),
    Spec("poisson", "drained Poisson ratio nu of the axoplasm's network (absent: the incompressible, undrained axoplasm)", 0.0,
         0.5, low_open=False, high_open=True, label=r"$\nu$"),
    Spec("k", "axial wave number (units 1/Ro)", 0.0, label="k"),
    Spec("kappa", "permeability of the axoplasm, in units of k_perm (time in tau = eta Ro^2/(k_perm mu_i))", 0.0, default=1.0,
         label=r"$\kappa$", scale="log"),
    Spec("t_end", "end of the march in time, in units of tau = eta Ro^2/(k_perm mu_i)", 0.0, default=10.0, label=r"$t/\tau$"),
    Spec("osmotic", "osmotic step dpi of the bath at t = 0: its water potential less the axon's initial one, in units of "
         "mu_i (> 0: a hypo-osmotic bath, water flows in and the axoplasm swells; < 0: it shrinks)", -1000.0, 1000.0,
         low_open=False, label=r"$\Delta\pi/\mu_i$"),
    Spec("membrane", "hydraulic conductance ell of the membrane (and the cortex) to the bath's water, per unit reference "
         "area of R = rho, in units of k_perm/(eta Ro)", 0.0, default=1.0, label=r"$\ell$", scale="log"),
    Spec("depolymerisation_rate", "rate r of the network's depolymerisation, in 1/tau: mu_i(t)/mu_i(0) = f + (1 - f) "
         "exp(-r t) (exponential) or max(f, 1 - r t) (ramp); 0: none", 0.0, low_open=False, default=0.0, label=r"$r \tau$",
         scale="log", option="--rate"),
    Spec("modulus_floor", "the fraction f of the network's modulus that the depolymerisation leaves", 0.0, 1.0, low_open=False,
         high_open=True, default=0.0, label="f", option="--floor"),
    Spec("law", "the depolymerisation's law in time", choices=("exponential", "ramp"), default="exponential"),
    Spec("frames", "frames of the animation in time (0: none)", 0, low_open=False, integer=True, default=24),
    Spec("onset_delta_r", "the onset time is when Delta r first reaches this (Ro)", 0.0, default=0.01),
    Spec("m", "azimuthal number", 0, low_open=False, integer=True, default=0, label="m"),
    # the linear analysis
    Spec("mu_min", "the threshold is the smallest neutral mu above this", 0.0, low_open=False, default=1.0),
    Spec("solve_for", "the threshold to compute: mu at the given gamma, or gamma at the given mu", choices=("mu", "gamma"),
         default="mu"),
    # the finite elements and the continuation
    Spec("h", "maximum cell diameter in Ro (0.5: half the radius)", 0.0, H_MAX, default=DEFAULT_H, label="h"),
    Spec("imperfection", "amplitude of the cosine imperfection of the radii (0: none, with branch switching)", 0.0,
         low_open=False, default=2.5e-5),
    Spec("ds", "largest continuation step", 0.0),
    Spec("mu_max", "end of the continuation in mu (it starts at mu = 1)", 1.0, default=2000.0),
    Spec("method", "continuation method", choices=("arclength", "natural"), default="arclength"),
    Spec("eigenvalue_every", "the smallest eigenvalues at every N-th point only, the inertia at every point", 1,
         low_open=False, integer=True, default=1, option="--eigenvalues-every"),
    Spec("save_at", "values of mu at which the fields are also written", 0.0),
    # a tethered axon: capillary regime, damage
    Spec("length", "axon length in Ro", 0.0, label="L"),
    Spec("gamma_max", "end of the continuation in gamma", 0.0),
    Spec("gamma_start", "start of the continuation in gamma", 0.0),
    Spec("profile", "damage shape", choices=("uniform", "front", "ramp", "lesion"), default="front"),
    Spec("mu_healthy", "mu where the axon is healthy", 0.0, label=r"$\mu_h$", scale="log"),
    Spec("mu_damaged", "mu where the axon is damaged", 0.0, label=r"damaged level $\mu_d$", scale="log"),
    Spec("front", "front position Z_f in Ro (or the ramp's start)", 0.0, low_open=False, label=r"front position $Z_f$ ($R_o$)"),
    Spec("centre", "lesion centre in Ro", 0.0, low_open=False),
    Spec("end", "the ramp's end in Ro", 0.0, low_open=False),
    Spec("width", "front or lesion width in Ro", 0.0, label="width"),
    Spec("continue", "deepen: mu_d rises from mu_h at a fixed profile; advance: the front moves towards Z = 0",
         choices=("deepen", "advance"), default="deepen"),
    Spec("front_stop", "advance: the front moves to this position", 0.0, low_open=False, default=0.0),
    # Bloch-Floquet analysis
    Spec("theta", "Bloch phase", 0.0, 2 * math.pi, low_open=False, label=r"$\theta$"),
    Spec("states", "beaded states analysed per wave number", 1, low_open=False, integer=True, default=8),
    Spec("seed", "displacement (RMS, Ro) of the deflated searches' sources along each unstable direction", 0.0, default=0.05),
    Spec("search", "where deflated continuation seeks new states: from every state at every value (every), or only where a "
                   "state's number of unstable directions changes (changes: the branches bifurcating from known ones)",
         choices=("every", "changes"), default="every"),
    Spec("search_h", "mesh size of the deflated searches (coarser than h; every branch found there is followed on h)", 0.0,
         H_MAX),
    Spec("band_at", "stiffness ratios of the band of stable spacings", 0.0),
    # sweeps and physical units
    Spec("delta_r_at", "values of mu at which Delta r is reported", 1.0),
    Spec("workers", "worker processes of a local cluster", 1, low_open=False, integer=True, default=2),
    Spec("threads_per_worker", "threads per worker of a local cluster", 1, low_open=False, integer=True, default=1),
    Spec("timeout", "seconds to wait for a scheduler", 0.0, default=10.0),
    Spec("mu_ratio", "mu_o/mu_i instead of one of the moduli", 0.0),
]

#: name -> Spec
PARAMETERS: dict[str, Spec] = {s.name: s for s in _SPECS}


def spec(name: str) -> Spec:
    """The description of the parameter ``name`` (``KeyError`` naming the known ones)."""
    try:
        return PARAMETERS[name]
    except KeyError:
        raise KeyError(f"no parameter {name!r} (known: {', '.join(PARAMETERS)})") from None
