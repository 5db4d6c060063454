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
of the homogeneous axon (the axoplasm is undeformed).  The same expression serves numpy and UFL.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .model import ParameterError, _finite, check_mu

__all__ = ["PROFILES", "DamageProfile", "Beads", "find_beads"]

PROFILES = ("uniform", "front", "ramp", "lesion")


class _Numpy:
    tanh, exp = staticmethod(np.tanh), staticmethod(np.exp)

    @staticmethod
    def clip01(x):
        return np.clip(x, 0.0, 1.0)


class _UFL:
    @staticmethod
    def tanh(x):
        import ufl

        return ufl.tanh(x)

    @staticmethod
    def exp(x):
        import ufl

        return ufl.exp(x)

    @staticmethod
    def clip01(x):
        import ufl

        return ufl.min_value(ufl.max_value(x, 0.0), 1.0)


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
        L = _finite("length", self.length)
        if not L > 0:
            raise ParameterError(f"length must be > 0 (units of Ro), got {L:g}")
        check_mu(self.mu_healthy)
        check_mu(self.mu_damaged)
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
            z = _finite("position", self.position)
            if not 0.0 <= z <= L:
                raise ParameterError(f"the {self.kind} position must lie on the axon, in [0, {L:g}], got {z:g}")
        if self.kind in ("front", "lesion"):
            w = _finite("width", self.width if self.width is not None else float("nan"))
            if not w > 0:
                raise ParameterError(f"width must be > 0, got {w:g}")
        if self.kind == "ramp":
            z2 = _finite("end", self.end if self.end is not None else float("nan"))
            if not float(self.position) < z2 <= L:
                raise ParameterError(f"the ramp end must lie in ({float(self.position):g}, {L:g}], got {z2:g}")

    def damage(self, Z, backend=_Numpy, front=None):
        """``H(Z)`` in ``[0, 1]`` (numpy arrays, or UFL with ``backend=_UFL``; ``front`` may be a UFL constant)."""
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

    def axoplasm_modulus(self, Z, backend=_Numpy, mu_damaged=None, front=None):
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

    def ufl_modulus(self, x, variables=None, msh=None):
        """``mu_i`` as a UFL expression of the spatial coordinate ``x = (Z, R)`` (for ``fem.AxonProblem``);
        ``variables`` maps names of ``parameters()`` to UFL variables that replace their values.  A callable shape
        is interpolated into the quadratic Lagrange space of the mesh ``msh``: the energy and the base pressure
        share that field, so the straight axon stays exact."""
        variables = variables or {}
        if self.shape is None:
            return self.axoplasm_modulus(x[0], _UFL, variables.get("mu_damaged"), variables.get("front"))
        if msh is None:
            raise ParameterError("a callable damage shape needs the mesh to be interpolated on")
        from dolfinx import fem

        H = fem.Function(fem.functionspace(msh, ("Lagrange", 2)))
        H.interpolate(lambda X: np.broadcast_to(np.asarray(self.shape(X[0]), dtype=float), X[0].shape).copy())
        mu_d = variables.get("mu_damaged", self.mu_damaged)
        return 1.0 - (1.0 - self.mu_healthy / mu_d) * H


@dataclass(frozen=True)
class Beads:
    """Beads of an outer surface ``r(z)``: positions and radii of the bulges and of the necks, spacings, amplitudes."""

    positions: np.ndarray  # current z of each bead (a local maximum of r)
    radii: np.ndarray
    necks: np.ndarray  # current z of each neck (a local minimum of r between two beads, or at an end)
    neck_radii: np.ndarray
    spacings: np.ndarray  # distances between neighbouring beads
    spacing_positions: np.ndarray  # where each spacing is measured (the midpoint of the two beads)
    delta_r: np.ndarray  # each bead's radius minus the mean radius of the necks on either side

    @property
    def count(self) -> int:
        return int(self.positions.size)


def find_beads(z, r, threshold: float = 1e-3, relative: float = 0.1) -> Beads:
    """The beads of a surface ``(z, r)`` (sorted by ``z``): local maxima of ``r`` whose topographic prominence exceeds
    ``max(threshold, relative (max r - min r))`` (``threshold`` in units of Ro, default 1e-3: far above the rounding of
    a straight axon; ``relative``, default 0.1: the ripples that a bead train sends into a healthy stretch do not
    count), with the necks the local minima of the same prominence (``scipy.signal.find_peaks``)."""
    from scipy.signal import find_peaks

    z, r = np.asarray(z, dtype=float), np.asarray(r, dtype=float)
    if not threshold > 0 or not 0 <= relative < 1:
        raise ParameterError(f"the bead threshold must be > 0 and the relative one in [0, 1), got {threshold:g}, {relative:g}")
    threshold = max(threshold, relative * float(np.ptp(r))) if r.size else threshold
    # mirrored about both ends (sliding ends are symmetry planes), so that a bead or a neck at an end is found
    n = r.size
    rp = np.concatenate([r[:0:-1], r, r[-2::-1]]) if n > 1 else r
    shift = n - 1 if n > 1 else 0
    peaks = find_peaks(rp, prominence=threshold)[0] - shift
    troughs = find_peaks(-rp, prominence=threshold)[0] - shift
    peaks, troughs = peaks[(peaks >= 0) & (peaks < r.size)], troughs[(troughs >= 0) & (troughs < r.size)]
    pz, nz = z[peaks], z[troughs]
    dr = np.empty(peaks.size)
    for i, p in enumerate(peaks):
        sides = [r[troughs[troughs < p][-1]]] if np.any(troughs < p) else []
        sides += [r[troughs[troughs > p][0]]] if np.any(troughs > p) else []
        dr[i] = r[p] - (np.mean(sides) if sides else r.min())
    return Beads(pz, r[peaks], nz, r[troughs], np.diff(pz), 0.5 * (pz[1:] + pz[:-1]), dr)
