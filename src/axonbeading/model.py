"""The model object: one validated description of an axon, and one of an incremental mode.

Riccobelli (2021), Sec. II, made dimensionless with the outer radius ``Ro = 1`` and the
axoplasm's shear modulus ``mu_i = 1``: an incompressible neo-Hookean bilayer whose cortex
``rho <= R < 1`` (shear modulus ``mu = mu_o/mu_i``) contracts by the active strain

    Fa = diag(1/(lambda_theta lambda_z), lambda_theta, lambda_z)      (R, Theta, Z), eq. (1),

``lambda_theta = lambda_z = lambda_a`` being the paper's isotropic model.  ``Axon`` carries
these parameters through every layer (linear stability, finite elements, workflows); it is
frozen and validated once, on construction.  ``Mode`` is an incremental mode ``(k, m)``:
axial wave number ``k`` (units 1/Ro; a float, or an array for a scan) and azimuthal number
``m``.

``gamma`` is the surface tension ``Gamma = gamma/(mu_i Ro)`` of the outer surface, acting on
its current area: it enters the base state (``basestate``), the incremental boundary condition
(``linear.impedance.surface_impedance``) and the finite-element energy (``fem.forms``).  An
axoplasm modulus that varies along ``Z`` is a further field of this object (see
``docs/architecture.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ParameterError", "Axon", "Mode", "check_rho", "check_stretch", "check_lambda_a", "check_mu", "check_gamma",
           "check_k", "check_m"]


class ParameterError(ValueError):
    """A model parameter outside its physical range (one-line message naming it and its range)."""


def _finite(name: str, value) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise ParameterError(f"{name} must be finite, got {value!r}")
    return x


def check_rho(rho) -> float:
    """The aspect ratio ``rho = Ri/Ro`` in the open interval (0, 1)."""
    x = _finite("rho", rho)
    if not 0.0 < x < 1.0:
        raise ParameterError(f"rho must be in (0, 1), got {x:g}")
    return x


def check_stretch(value, name: str = "lambda_a") -> float:
    """An active stretch in (0, 1] (1: no contraction)."""
    x = _finite(name, value)
    if not 0.0 < x <= 1.0:
        raise ParameterError(f"{name} must be in (0, 1], got {x:g}")
    return x


def check_lambda_a(lambda_a) -> float:
    """The isotropic active stretch ``lambda_a`` in (0, 1]."""
    return check_stretch(lambda_a, "lambda_a")


def check_mu(mu) -> float:
    """The stiffness ratio ``mu = mu_o/mu_i > 0``."""
    x = _finite("mu", mu)
    if not x > 0.0:
        raise ParameterError(f"mu must be > 0, got {x:g}")
    return x


def check_gamma(gamma) -> float:
    """The dimensionless surface tension ``Gamma = gamma/(mu_i Ro) >= 0``."""
    x = _finite("gamma", gamma)
    if x < 0.0:
        raise ParameterError(f"gamma must be >= 0, got {x:g}")
    return x


def check_k(k) -> np.ndarray:
    """Wave numbers ``k > 0`` (units of 1/Ro), returned as a float array."""
    try:
        arr = np.asarray(k, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"k must be numbers, got {k!r}") from None
    if not np.all(np.isfinite(arr)):
        raise ParameterError("k must be finite")
    if not np.all(arr > 0.0):
        raise ParameterError(f"k must be > 0, got {float(arr.min()):g}")
    return arr


def check_m(m) -> int:
    """The azimuthal number, an integer ``m >= 0``."""
    try:
        ok = float(m) == int(m)
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok or int(m) < 0:
        raise ParameterError(f"m must be an integer >= 0, got {m!r}")
    return int(m)


@dataclass(frozen=True, init=False)
class Axon:
    """An axon: geometry ``rho``, active strain ``(lambda_theta, lambda_z)``, stiffness ratio ``mu``, tension ``gamma``.

    ``Axon(rho, lambda_a)`` is the paper's isotropic model; ``Axon(rho, lambda_theta=...,
    lambda_z=...)`` an anisotropic one (either stretch defaults to ``lambda_a`` when both are
    given).  ``mu`` may be left ``None`` where it is the unknown (a marginal ``mu``) or the
    continuation parameter (post-buckling).  Invalid values raise ``ParameterError``.
    """

    rho: float
    lambda_theta: float
    lambda_z: float
    mu: float | None
    gamma: float

    def __init__(self, rho, lambda_a=None, *, lambda_theta=None, lambda_z=None, mu=None, gamma=0.0):
        if lambda_a is not None and lambda_theta is not None and lambda_z is not None:
            raise ParameterError("give lambda_a or (lambda_theta, lambda_z), not all three")
        lt = lambda_a if lambda_theta is None else lambda_theta
        lz = lambda_a if lambda_z is None else lambda_z
        if lt is None or lz is None:
            raise ParameterError("the active strain needs lambda_a, or both lambda_theta and lambda_z")
        object.__setattr__(self, "rho", check_rho(rho))
        object.__setattr__(self, "lambda_theta", check_stretch(lt, "lambda_theta" if lambda_theta is not None else "lambda_a"))
        object.__setattr__(self, "lambda_z", check_stretch(lz, "lambda_z" if lambda_z is not None else "lambda_a"))
        object.__setattr__(self, "mu", None if mu is None else check_mu(mu))
        object.__setattr__(self, "gamma", check_gamma(gamma))

    @property
    def isotropic(self) -> bool:
        """``lambda_theta == lambda_z``: the paper's model."""
        return self.lambda_theta == self.lambda_z

    @property
    def lambda_a(self) -> float:
        """The isotropic active stretch (``ParameterError`` for an anisotropic axon)."""
        if not self.isotropic:
            raise ParameterError(f"lambda_a is undefined for an anisotropic axon (lambda_theta = {self.lambda_theta:g}, "
                                 f"lambda_z = {self.lambda_z:g})")
        return self.lambda_theta

    def replace(self, **changes) -> "Axon":
        """A copy with some fields changed (validated; ``lambda_a=`` sets both stretches)."""
        fields = {"rho": self.rho, "lambda_theta": self.lambda_theta, "lambda_z": self.lambda_z, "mu": self.mu,
                  "gamma": self.gamma}
        if "lambda_a" in changes:
            la = changes.pop("lambda_a")
            fields["lambda_theta"] = fields["lambda_z"] = la
        unknown = set(changes) - set(fields)
        if unknown:
            raise TypeError(f"Axon has no parameter {', '.join(sorted(unknown))}")
        fields.update(changes)
        return Axon(fields.pop("rho"), **fields)

    def affine_in(self, name: str) -> bool:
        """Whether the incremental problem is affine in the parameter ``name``.

        Every cortex modulus and the base pressure are proportional to ``mu`` when ``gamma = 0``
        (``basestate``): the interface condition is then a polynomial in ``mu`` (the fast path of
        ``linear.marginal``).  A surface tension adds a ``mu``-independent pressure and breaks it.
        """
        return name == "mu" and self.gamma == 0.0

    def parameters(self, include_mu: bool = False) -> dict:
        """The defining parameters as a dict (``lambda_a`` for an isotropic axon), for tables and JSON."""
        out = {"rho": self.rho}
        if self.isotropic:
            out["lambda_a"] = self.lambda_theta
        else:
            out["lambda_theta"], out["lambda_z"] = self.lambda_theta, self.lambda_z
        if self.gamma:
            out["gamma"] = self.gamma
        if include_mu and self.mu is not None:
            out["mu"] = self.mu
        return out

    def label(self) -> str:
        """A short human-readable description, e.g. ``rho = 0.8, lambda_a = 0.5``."""
        return ", ".join(f"{k} = {v:g}" for k, v in self.parameters(include_mu=True).items())


@dataclass(frozen=True, eq=False)
class Mode:
    """An incremental mode ``u ~ exp(i m Theta) exp(i k Z)``: wave number ``k > 0`` and azimuthal number ``m >= 0``.

    ``k`` is a float, or an array of wave numbers of one azimuthal number (a scan, e.g. a
    marginal curve); it is validated once.
    """

    k: float | np.ndarray
    m: int = 0

    def __post_init__(self):
        k = check_k(self.k)
        object.__setattr__(self, "k", float(k) if k.ndim == 0 else k)
        object.__setattr__(self, "m", check_m(self.m))

    @property
    def wavelength(self):
        """``2 pi / k`` in units of Ro."""
        return 2.0 * math.pi / self.k

    @property
    def ks(self) -> np.ndarray:
        """The wave numbers as an array (at least 1-D)."""
        return np.atleast_1d(np.asarray(self.k, dtype=float))

    def __eq__(self, other):
        return isinstance(other, Mode) and self.m == other.m and np.array_equal(self.k, other.k)

    def __hash__(self):
        return hash((self.m, np.asarray(self.k).tobytes()))

