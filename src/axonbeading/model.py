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
(``linear.impedance.surface_impedance``) and the finite-element energy (``fem.forms``).
``poisson`` is the drained Poisson ratio ``nu`` of a poroelastic axoplasm (issue 23): ``None`` is the
paper's incompressible (undrained) axoplasm; a number in ``[0, 1/2)`` makes the linear stability
(``linear``) that of the drained, long-time axon, whose core is incrementally a compressible solid
(docs/derivations.md, "The drained axoplasm").  The finite elements model the undrained axon only.  An
axoplasm modulus that varies along ``Z`` is a further field of this object (see
``docs/architecture.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .parameters import PARAMETERS, ParameterError

__all__ = ["ParameterError", "Axon", "Mode", "active_strain", "check_rho", "check_stretch", "check_lambda_a", "check_mu",
           "check_gamma", "check_poisson", "check_k", "check_m"]

_STRAIN = ("lambda_a", "lambda_theta", "lambda_z")


def check_rho(rho) -> float:
    """The aspect ratio ``rho = Ri/Ro`` in the open interval (0, 1)."""
    return PARAMETERS["rho"].check(rho)


def check_stretch(value, name: str = "lambda_a") -> float:
    """An active stretch in (0, 1] (1: no contraction); ``name`` is the one the message gives."""
    return PARAMETERS["lambda_a"].check(value, name)


def check_lambda_a(lambda_a) -> float:
    """The isotropic active stretch ``lambda_a`` in (0, 1]."""
    return check_stretch(lambda_a, "lambda_a")


def check_mu(mu, name: str = "mu") -> float:
    """The stiffness ratio ``mu = mu_o/mu_i > 0``."""
    return PARAMETERS["mu"].check(mu, name)


def check_gamma(gamma) -> float:
    """The dimensionless surface tension ``Gamma = gamma/(mu_i Ro) >= 0``."""
    return PARAMETERS["gamma"].check(gamma)


def check_poisson(poisson) -> float | None:
    """The drained Poisson ratio of the axoplasm in ``[0, 1/2)``, or ``None`` (the undrained, incompressible axoplasm)."""
    return None if poisson is None else PARAMETERS["poisson"].check(poisson)


def check_k(k) -> np.ndarray:
    """Wave numbers ``k > 0`` (units of 1/Ro), returned as a float array."""
    return PARAMETERS["k"].check_array(k)


def check_m(m) -> int:
    """The azimuthal number, an integer ``m >= 0``."""
    return PARAMETERS["m"].check(m)


def active_strain(lambda_a=None, lambda_theta=None, lambda_z=None, names=None) -> tuple:
    """``(lambda_theta, lambda_z)`` of eq. (1) from ``lambda_a`` (isotropic), or both ``lambda_theta`` and ``lambda_z``
    (either defaults to ``lambda_a`` when given with it); the one rule of the active strain for every layer.
    ``names`` maps the three to the words of the message (e.g. the command line's options).

    >>> active_strain(0.5)
    (0.5, 0.5)
    >>> active_strain(lambda_theta=0.5)
    Traceback (most recent call last):
    ...
    axonbeading.parameters.ParameterError: the active strain needs lambda_a, or both lambda_theta and lambda_z (each in (0, 1])
    """
    words = dict(zip(_STRAIN, _STRAIN)) | (names or {})
    if lambda_a is not None and lambda_theta is not None and lambda_z is not None:
        raise ParameterError(f"give {words['lambda_a']} or ({words['lambda_theta']}, {words['lambda_z']}), not all three")
    lt = lambda_a if lambda_theta is None else lambda_theta
    lz = lambda_a if lambda_z is None else lambda_z
    if lt is None or lz is None:
        raise ParameterError(f"the active strain needs {words['lambda_a']}, or both {words['lambda_theta']} and "
                             f"{words['lambda_z']} (each {PARAMETERS['lambda_a'].range})")
    return (check_stretch(lt, words["lambda_theta" if lambda_theta is not None else "lambda_a"]),
            check_stretch(lz, words["lambda_z" if lambda_z is not None else "lambda_a"]))


@dataclass(frozen=True, init=False)
class Axon:
    """An axon: geometry ``rho``, active strain ``(lambda_theta, lambda_z)``, stiffness ratio ``mu``, tension ``gamma``,
    drained Poisson ratio ``poisson`` of the axoplasm (``None``: undrained).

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
    poisson: float | None

    def __init__(self, rho, lambda_a=None, *, lambda_theta=None, lambda_z=None, mu=None, gamma=0.0, poisson=None):
        lt, lz = active_strain(lambda_a, lambda_theta, lambda_z)
        object.__setattr__(self, "rho", check_rho(rho))
        object.__setattr__(self, "lambda_theta", lt)
        object.__setattr__(self, "lambda_z", lz)
        object.__setattr__(self, "mu", None if mu is None else check_mu(mu))
        object.__setattr__(self, "gamma", check_gamma(gamma))
        object.__setattr__(self, "poisson", check_poisson(poisson))

    @classmethod
    def from_parameters(cls, params: dict, mu=None, names=None) -> "Axon":
        """The axon of a parameter dict (a run folder's, a sweep task's, the command line's): ``rho``, ``lambda_a`` or
        ``lambda_theta`` and ``lambda_z``, optionally ``gamma`` and ``poisson``; ``mu`` (default ``params["mu"]`` if any).  ``names``:
        the words of the messages (``active_strain``)."""
        lt, lz = active_strain(*(params.get(n) for n in _STRAIN), names=names)
        mu = params.get("mu") if mu is None else mu
        return cls(params["rho"], lambda_theta=lt, lambda_z=lz, mu=mu, gamma=params.get("gamma") or 0.0,
                   poisson=params.get("poisson"))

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
                  "gamma": self.gamma, "poisson": self.poisson}
        if "lambda_a" in changes:
            la = changes.pop("lambda_a")
            fields["lambda_theta"] = fields["lambda_z"] = la
        unknown = set(changes) - set(fields)
        if unknown:
            raise TypeError(f"Axon has no parameter {', '.join(sorted(unknown))}")
        fields.update(changes)
        return Axon(fields.pop("rho"), **fields)

    def require_undrained(self, what: str) -> Axon:
        """``ParameterError`` for a drained axoplasm (``poisson``) where ``what`` models only the undrained one."""
        if self.poisson is not None:
            raise ParameterError(f"{what} models the undrained (incompressible) axoplasm: poisson = {self.poisson:g} is for the "
                                 "linear stability only (leave poisson out)")
        return self

    def affine_in(self, name: str) -> bool:
        """Whether the incremental problem is affine in the parameter ``name``.

        Every cortex modulus and the base pressure are proportional to ``mu`` when ``gamma = 0``
        (``basestate``): the interface condition is then a polynomial in ``mu`` (the fast path of
        ``linear.marginal``).  A surface tension adds a ``mu``-independent pressure and breaks it.  A drained
        axoplasm (``poisson``) keeps it: its moduli do not depend on ``mu``, and its pore pressure ``mu A log(rho)``
        enters the interface tractions linearly (docs/derivations.md, "The drained axoplasm").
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
        if self.poisson is not None:
            out["poisson"] = self.poisson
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

