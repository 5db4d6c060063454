"""A damaged stretch of axon: an axoplasm modulus that varies along the axon (issue 9, the model layer).

Microtubule disruption softens the axoplasm where it acts.  The cortex is unchanged (modulus
``mu_h`` in units of the *healthy* axoplasm modulus); the axoplasm modulus is

    mu_i(Z) = 1 - (1 - mu_h / mu_d) H(Z),        so that   mu(Z) = mu_o / mu_i(Z) = mu_h / mu_i(Z)

runs from ``mu_h`` where the axon is healthy (``H = 0``) to ``mu_d`` where it is fully damaged
(``H = 1``).  The damage shape ``H`` in ``[0, 1]``:

* ``uniform``: ``H = 1`` (a homogeneous axon at ``mu = mu_d``);
* ``front``: ``H = (1 + tanh((Z - Z_f) / w)) / 2`` (healthy for ``Z < Z_f``, damaged towards the
  growth cone at ``Z = L``);
* ``ramp``: ``H`` linear from 0 at ``Z_1`` to 1 at ``Z_2``, constant outside;
* ``lesion``: ``H = exp(-(Z - Z_c)^2 / (2 w^2))``, a Gaussian dip of the axoplasm modulus;
* any callable ``H(Z)`` (numpy), in the Python API.

The straight axon stays an exact equilibrium: the axoplasm pressure follows the modulus,
``p = mu_i(Z) + mu_h A log(rho) + Gamma`` (``BaseState.axoplasm_pressure``), and its energy is that
of the homogeneous axon (the axoplasm is undeformed).  The same expression serves numpy and UFL: ``damage`` takes a
*backend* (``tanh``, ``exp``, ``clip01``), numpy's here, UFL's in ``fem.forms``, where the field enters the energy.

``Depolymerisation`` is the same softening in time rather than along the axon: the network modulus of a poroelastic
axoplasm falls by a law ``mu_i(t)/mu_i(0) = m(t)`` (issue 23, ``fem.poro``), so that ``mu(t) = mu/m(t)``.

``find_beads`` reads the beads of a deformed outer surface ``r(z)``: the bulges and necks whose prominence within the
axon exceeds a threshold, a bead or neck at a sliding end (a symmetry plane) counted as a half.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .model import check_mu
from .parameters import PARAMETERS, ParameterError, check_finite

__all__ = ["PROFILES", "CONTINUED", "NUMPY", "DamageProfile", "Depolymerisation", "Beads", "find_beads", "bead_rows",
           "bead_history"]

PROFILES = PARAMETERS["profile"].choices
#: The profile parameter each continuation of a damaged axon varies: deepen the damaged level, or advance the front.
CONTINUED = {"deepen": "mu_damaged", "advance": "front"}


class NUMPY:
    """The numpy backend of ``DamageProfile.damage`` (``fem.forms`` has the UFL one)."""

    tanh, exp = staticmethod(np.tanh), staticmethod(np.exp)

    @staticmethod
    def clip01(x):
        return np.clip(x, 0.0, 1.0)


@dataclass(frozen=True)
class DamageProfile:
    """The damage shape ``H(Z)`` of an axon of ``length``, with the healthy and damaged stiffness ratios.

    ``kind`` in ``PROFILES`` (``front``: ``position`` = Z_f, ``width`` = w; ``ramp``: ``position`` = Z_1,
    ``end`` = Z_2; ``lesion``: ``position`` = Z_c, ``width`` = w) or ``shape``, a callable ``H(Z)``.
    Validated on construction (one-line ``ParameterError``).
    """

    length: float
    mu_healthy: float
    mu_damaged: float
    kind: str = "front"
    position: float | None = None
    width: float | None = None
    end: float | None = None
    shape: Callable | None = field(default=None, compare=False)

    def __post_init__(self):
        L = check_finite("length", self.length)
        if not L > 0:
            raise ParameterError(f"length must be > 0 (units of Ro), got {L:g}")
        check_mu(self.mu_healthy, "mu_healthy")
        check_mu(self.mu_damaged, "mu_damaged")
        if self.shape is not None:
            H = np.asarray(self.shape(np.linspace(0.0, L, 1001)), dtype=float)
            if not (np.all(np.isfinite(H)) and H.min() >= 0.0 and H.max() <= 1.0):
                raise ParameterError("the damage shape H(Z) must be finite and in [0, 1] along the axon")
            return
        if self.kind not in PROFILES:
            raise ParameterError(f"profile must be one of {', '.join(PROFILES)}, got {self.kind!r}")
        if self.kind in ("front", "lesion", "ramp"):
            if self.position is None:
                raise ParameterError(f"the {self.kind} profile needs a position (--front / --centre)")
            z = check_finite("position", self.position)
            if not 0.0 <= z <= L:
                raise ParameterError(f"the {self.kind} position must lie on the axon, in [0, {L:g}], got {z:g}")
        if self.kind in ("front", "lesion"):
            w = check_finite("width", self.width if self.width is not None else float("nan"))
            if not w > 0:
                raise ParameterError(f"width must be > 0, got {w:g}")
        if self.kind == "ramp":
            z2 = check_finite("end", self.end if self.end is not None else float("nan"))
            if not float(self.position) < z2 <= L:
                raise ParameterError(f"the ramp end must lie in ({float(self.position):g}, {L:g}], got {z2:g}")

    @classmethod
    def from_parameters(cls, params: dict, length: float | None = None) -> "DamageProfile":
        """The profile of a parameter dict (the command line's options, a sweep task's, a run folder's): ``profile``,
        ``mu_healthy``, ``mu_damaged``, the position (``front``, or ``centre`` for a lesion, or the run folder's
        ``position``), ``width``, ``end``; ``length`` (default ``params["length"]``)."""
        kind = params.get("profile", PARAMETERS["profile"].default)
        if params.get("mu_damaged") is None:
            raise ParameterError(f"the {kind} profile needs mu_damaged (--mu-damaged)")
        position = params.get("position", params.get("centre") if kind == "lesion" else params.get("front"))
        length = params.get("length") if length is None else length
        return cls(length, params["mu_healthy"], params["mu_damaged"], kind, position=position, width=params.get("width"),
                   end=params.get("end"))

    def damage(self, Z, backend=NUMPY, front=None):
        """``H(Z)`` in ``[0, 1]`` (numpy arrays, or UFL with ``fem.forms``' backend; ``front`` may be a UFL constant)."""
        if self.shape is not None:
            return self.shape(Z)
        if self.kind == "uniform":
            return 0.0 * Z + 1.0
        if self.kind == "front":
            z_f = self.position if front is None else front
            return 0.5 * (1.0 + backend.tanh((Z - z_f) / self.width))
        if self.kind == "ramp":
            return backend.clip01((Z - self.position) / (self.end - self.position))
        return backend.exp(-((Z - self.position) ** 2) / (2.0 * self.width**2))

    def axoplasm_modulus(self, Z, backend=NUMPY, mu_damaged=None, front=None):
        """``mu_i(Z) = 1 - (1 - mu_h / mu_d) H(Z)`` in units of the healthy axoplasm (``mu_damaged``, ``front`` may be UFL)."""
        mu_d = self.mu_damaged if mu_damaged is None else mu_damaged
        return 1.0 - (1.0 - self.mu_healthy / mu_d) * self.damage(Z, backend, front)

    def parameters(self) -> dict:
        """The profile's parameters a continuation can vary, with their values: ``mu_damaged``, and ``front`` (Z_f)."""
        out = {"mu_damaged": float(self.mu_damaged)}
        if self.shape is None and self.kind == "front":
            out["front"] = float(self.position)
        return out

    def mu(self, Z):
        """The local stiffness ratio ``mu(Z) = mu_h / mu_i(Z)`` (numpy)."""
        return self.mu_healthy / self.axoplasm_modulus(np.asarray(Z, dtype=float))


@dataclass(frozen=True)
class Depolymerisation:
    """The network modulus of a poroelastic axoplasm in time, ``m(t) = mu_i(t)/mu_i(0)`` (docs/derivations.md, "A
    network depolymerising in time"): ``law`` "exponential", ``m = f + (1 - f) exp(-r t)``, or "ramp",
    ``m = max(f, 1 - r t)``; ``rate`` ``r`` in ``1/tau`` (``tau`` of the initial modulus; 0: no depolymerisation),
    ``floor`` ``f`` the fraction left (the ramp needs ``f > 0``: its network would vanish at ``t = 1/r``).  Validated on
    construction (``parameters.PARAMETERS``)."""

    rate: float = 0.0
    floor: float = 0.0
    law: str = "exponential"

    def __post_init__(self):
        for attribute, name in (("rate", "depolymerisation_rate"), ("floor", "modulus_floor"), ("law", "law")):
            object.__setattr__(self, attribute, PARAMETERS[name].check(getattr(self, attribute)))
        if self.law == "ramp" and self.rate > 0 and not self.floor > 0:
            raise ParameterError("modulus_floor must be > 0 with the ramp law (its network would vanish at t = 1/rate)")

    @classmethod
    def from_parameters(cls, params: dict) -> "Depolymerisation":
        """From a parameter dict (``depolymerisation_rate``, ``modulus_floor``, ``law``; absent or None: the defaults)."""
        def get(name):
            return PARAMETERS[name].default if params.get(name) is None else params[name]
        return cls(get("depolymerisation_rate"), get("modulus_floor"), get("law"))

    def modulus(self, t: float) -> float:
        """``m(t) = mu_i(t)/mu_i(0)`` (1 for ``t <= 0``)."""
        t = max(float(t), 0.0)
        if self.law == "ramp":
            return max(self.floor, 1.0 - self.rate * t)
        return float(self.floor + (1.0 - self.floor) * np.exp(-self.rate * t))

    def time_to(self, mu: float, mu_target: float) -> float | None:
        """When ``mu/m(t)`` (``mu`` the initial stiffness ratio) reaches ``mu_target``: 0 if it is there already, None
        if it never does (``m`` stays above ``mu/mu_target``)."""
        q = float(mu) / float(mu_target)  # the modulus fraction at which the target is reached
        return self.time_of_modulus(q)

    def time_of_modulus(self, m: float) -> float | None:
        """When ``m(t)`` falls to ``m`` (0 for ``m >= 1``; None if it never does: below the floor, or no rate)."""
        if m >= 1.0:
            return 0.0
        if self.rate == 0.0 or m < self.floor or (m == self.floor and self.law == "exponential"):
            return None
        if self.law == "ramp":
            return (1.0 - m) / self.rate
        return float(-np.log((m - self.floor) / (1.0 - self.floor)) / self.rate)

    def settled_time(self) -> float:
        """When the modulus has done 99 % of its fall (the ramp: reached its floor); ``inf`` without a rate."""
        if self.rate == 0.0:
            return float("inf")
        return (1.0 - self.floor) / self.rate if self.law == "ramp" else float(np.log(100.0) / self.rate)

    def parameters(self) -> dict:
        return {"depolymerisation_rate": self.rate, "modulus_floor": self.floor, "law": self.law}


@dataclass(frozen=True)
class Beads:
    """Beads of an outer surface ``r(z)``: positions and radii of the bulges and of the necks, spacings, amplitudes.

    A bead at an end of the axon (a sliding end, a symmetry plane) is half a bead: ``half`` marks it, and ``count``
    counts it as one; ``full`` is the number of whole beads."""

    positions: np.ndarray  # current z of each bead (a local maximum of r)
    radii: np.ndarray
    necks: np.ndarray  # current z of each neck (a local minimum of r between two beads, or at an end)
    neck_radii: np.ndarray
    spacings: np.ndarray  # distances between neighbouring beads
    spacing_positions: np.ndarray  # where each spacing is measured (the midpoint of the two beads)
    delta_r: np.ndarray  # each bead's radius minus the mean radius of the necks on either side
    half: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))  # the bead sits at an end

    @property
    def count(self) -> int:
        return int(self.positions.size)

    @property
    def full(self) -> int:
        """The beads that are not halves at an end."""
        return int(self.count - np.count_nonzero(self.half))


def _extrema(r, threshold: float) -> np.ndarray:
    """Indices of the local maxima of ``r`` whose prominence exceeds ``threshold``: interior ones measured within the
    axon (``scipy.signal.find_peaks``), and an end counted when it is a maximum of the profile mirrored about that end
    (a sliding end is a symmetry plane; the mirror about one end reaches back into the axon only)."""
    from scipy.signal import find_peaks

    n = r.size
    found = list(find_peaks(r, prominence=threshold)[0])
    if n > 1:
        for end, mirrored in ((0, np.concatenate([r[:0:-1], r])), (n - 1, np.concatenate([r, r[-2::-1]]))):
            if n - 1 in find_peaks(mirrored, prominence=threshold)[0]:  # the end sits at index n - 1 of both
                found.append(end)
    return np.array(sorted(set(found)), dtype=np.int64)


def find_beads(z, r, threshold: float = 1e-3, relative: float = 0.1) -> Beads:
    """The beads of a surface ``(z, r)`` (sorted by ``z``): local maxima of ``r`` whose topographic prominence within the
    axon exceeds ``max(threshold, relative (max r - min r))`` (``threshold`` in units of Ro, default 1e-3: far above
    the rounding of a straight axon; ``relative``, default 0.1: the ripples that a bead train sends into a healthy
    stretch, and the shoulder where a front meets it, do not count), with the necks the local minima of the same
    prominence.  A bead or a neck at an end is judged on the profile mirrored about that end; such a bead is a half
    (``Beads.half``).

    >>> z = np.linspace(0.0, 30.0, 601)
    >>> b = find_beads(z, 1.0 + 0.1 * np.cos(2 * np.pi * z / 10.0))
    >>> b.positions.round(6).tolist(), b.half.tolist(), b.full
    ([0.0, 10.0, 20.0, 30.0], [True, False, False, True], 2)
    """
    z, r = np.asarray(z, dtype=float), np.asarray(r, dtype=float)
    if not threshold > 0 or not 0 <= relative < 1:
        raise ParameterError(f"the bead threshold must be > 0 and the relative one in [0, 1), got {threshold:g}, {relative:g}")
    threshold = max(threshold, relative * float(np.ptp(r))) if r.size else threshold
    peaks, troughs = _extrema(r, threshold), _extrema(-r, threshold)
    pz, nz = z[peaks], z[troughs]
    dr = np.empty(peaks.size)
    for i, p in enumerate(peaks):
        sides = [r[troughs[troughs < p][-1]]] if np.any(troughs < p) else []
        sides += [r[troughs[troughs > p][0]]] if np.any(troughs > p) else []
        dr[i] = r[p] - (np.mean(sides) if sides else r.min())
    half = (peaks == 0) | (peaks == r.size - 1)
    return Beads(pz, r[peaks], nz, r[troughs], np.diff(pz), 0.5 * (pz[1:] + pz[:-1]), dr, half)


def bead_rows(values, outers, name: str) -> list[dict]:
    """``beads.csv`` rows: one per point and bead (``point``, the parameter, ``bead``, ``z``, ``r``, ``delta_r``,
    ``spacing`` to the next bead, ``half``: a half-bead at an end)."""
    rows = []
    for i, (v, outer) in enumerate(zip(values, outers)):
        b = find_beads(outer[:, 0], outer[:, 1])
        for j in range(b.count):
            rows.append({"point": i, name: float(v), "bead": j, "z": float(b.positions[j]), "r": float(b.radii[j]),
                         "delta_r": float(b.delta_r[j]), "spacing": float(b.spacings[j]) if j < b.spacings.size else "",
                         "half": bool(b.half[j])})
    return rows


def bead_history(values, outers, name: str) -> list[dict]:
    """The points where the number of beads changes along a run: the parameter, the counts before and after, the
    positions of the beads that are new (farther than half a spacing from every bead of the point before) and the
    largest displacement of the beads that persist between the two points (``nan`` if none): do beads appear one
    after another, move, merge or split?"""
    events, before = [], None
    for v, outer in zip(values, outers):
        b = find_beads(outer[:, 0], outer[:, 1])
        if before is not None and b.count != before.count:
            spacings = b.spacings if b.spacings.size else before.spacings
            half = 0.5 * float(np.mean(spacings)) if spacings.size else np.inf
            near = [float(np.min(np.abs(before.positions - z))) if before.count else np.inf for z in b.positions]
            new = [float(z) for z, d in zip(b.positions, near) if not d <= half or not before.count]
            moved = [d for d in near if d <= half and before.count]
            events.append({name: float(v), "count_before": before.count, "count": b.count, "new_beads": new,
                           "largest_move": max(moved) if moved else float("nan")})
        before = b
    return events
