"""Predictions in physical units: bead spacing, critical moduli and stability of a given axon.

The model is scale free: lengths are in units of the outer radius ``Ro`` and moduli in units
of the axoplasm modulus ``mu_i``.  For an axon of radius ``Ro`` with a cortex of thickness
``t``, ``rho = (Ro - t)/Ro``; the linear analysis gives ``(k_cr, mu_cr)`` at ``(rho, lambda_a)``
and then

* bead spacing (critical wavelength) ``2 pi Ro / k_cr``;
* critical axoplasm modulus ``mu_o / mu_cr``: the straight axon beads once the axoplasm is
  softer than this (microtubule disruption lowers ``mu_i``);
* critical cortex modulus ``mu_i mu_cr``;
* the axon is stable iff ``mu = mu_o/mu_i < mu_cr``.

Quantities are ``pint`` quantities or strings such as ``"400 nm"``, ``"0.4um"``, ``"2 kPa"``.  This module converts
(``quantity``, ``moduli``, ``dimensionless_tension``) and calls the linear analysis once (``linear.critical.thresholds``).
The threshold is the smallest neutral ``mu`` above 0 (a cortex softer than the axoplasm,
``mu < 1``, is allowed here).  A membrane tension ``gamma`` (``--tension 50pN/um``) enters as
``Gamma = gamma/(mu_i Ro)``: it shifts ``mu_cr``, may destabilise long waves (the capillary
mechanism, below ``mu_long_wave``), and with ``mu`` known its critical value ``gamma_cr`` and
regime (periodic beads or a long-wave bulge) are reported.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from tokenize import TokenError  # pint's parser may raise it on malformed strings

import pint

from .linear.critical import thresholds
from .model import Axon, check_mu
from .parameters import ParameterError

__all__ = ["ureg", "quantity", "moduli", "dimensionless_tension", "BeadingPrediction", "predict"]

ureg = pint.UnitRegistry()


def quantity(value, kind: str, name: str) -> pint.Quantity:
    """``value`` (a string like ``"400nm"`` or a pint quantity) as a quantity of ``kind``
    (``"length"``, ``"pressure"``, ``"tension"``, a force per length, ``"permeability"``, an area, or ``"viscosity"``);
    ``ParameterError`` if it has no unit, the wrong one, or is not a finite positive number."""
    dim = {"length": "[length]", "pressure": "[pressure]", "tension": "[force]/[length]", "permeability": "[length]**2",
           "viscosity": "[pressure]*[time]"}[kind]
    example = {"length": "400nm", "pressure": "100Pa", "tension": "50pN/um", "permeability": "1e-17m^2",
               "viscosity": "1mPa*s"}[kind]
    if isinstance(value, pint.Quantity):
        q = value
    else:
        try:
            q = ureg.Quantity(str(value).strip())
        except (pint.errors.PintError, ValueError, TypeError, AttributeError, SyntaxError, TokenError):
            raise ParameterError(f"{name}: cannot read {value!r} as a {kind} (e.g. {example})") from None
    if not isinstance(q, pint.Quantity) or q.dimensionless:
        raise ParameterError(f"{name} needs a unit of {kind}, got {value!r} (e.g. {example})")
    if not q.check(dim):
        raise ParameterError(f"{name} must be a {kind}, got {value!r} with units of {q.dimensionality} (e.g. {example})")
    magnitude = float(q.magnitude)
    if not math.isfinite(magnitude) or magnitude <= 0:
        raise ParameterError(f"{name} must be positive and finite, got {value!r}")
    return q


@dataclass(frozen=True)
class BeadingPrediction:
    """Linear-stability prediction for one axon, in SI-friendly units (um, Pa, pN/um)."""

    radius_um: float
    cortex_thickness_nm: float
    rho: float
    lambda_a: float | None  # None for an anisotropic active strain (see strain)
    k_cr: float | None  # None: the straight axon is stable for every mu
    mu_cr: float | None
    bead_spacing_um: float | None
    mu: float | None  # mu_o/mu_i if known
    critical_axoplasm_modulus_Pa: float | None  # beads form once mu_i falls below this (needs mu_o)
    critical_cortex_modulus_Pa: float | None  # beads form once mu_o exceeds this (needs mu_i)
    stable: bool | None  # None if mu is not known
    strain: dict = field(default_factory=dict)  # lambda_a, or lambda_theta and lambda_z
    tension_pN_per_um: float | None = None  # the membrane tension gamma, if given
    gamma: float = 0.0  # Gamma = gamma/(mu_i Ro)
    mu_long_wave: float | None = None  # with the tension: also unstable at long waves for mu below this (capillary)
    gamma_cr: float | None = None  # the capillary threshold in Gamma at the axon's mu (needs mu and mu_i)
    critical_tension_pN_per_um: float | None = None  # gamma_cr mu_i Ro
    tension_regime: str | None = None  # of the tension threshold: finite-wavelength or long-wave
    tension_spacing_um: float | None = None  # its spacing (None: long-wave)
    mechanism: str | None = None  # if unstable: "active" (finite-wavelength beads) or "capillary" (long-wave)
    poroelastic_time_s: float | None = None  # tau = eta Ro^2/(k_perm mu_i), the poroelastic axoplasm's time unit (poro)

    def to_dict(self) -> dict:
        return asdict(self)


def moduli(mu_axoplasm=None, mu_cortex=None, mu_ratio=None) -> tuple:
    """``(mu_i, mu_o, mu)``: the axoplasm and cortex moduli (quantities or None) and their ratio (None if unknown), from
    any two of the three (or one); ``ParameterError`` if all three are given and disagree."""
    mu_i = None if mu_axoplasm is None else quantity(mu_axoplasm, "pressure", "axoplasm modulus")
    mu_o = None if mu_cortex is None else quantity(mu_cortex, "pressure", "cortex modulus")
    mu = None if mu_ratio is None else check_mu(mu_ratio, "mu ratio")
    if mu_i is not None and mu_o is not None:
        from_moduli = float((mu_o / mu_i).to("dimensionless").magnitude)
        if mu is not None and not math.isclose(mu, from_moduli, rel_tol=1e-6):
            raise ParameterError(f"inconsistent input: mu ratio {mu:g} but mu_o/mu_i = {from_moduli:g}; give two of the three")
        mu = from_moduli
    elif mu is not None:  # ratio and one modulus: the other modulus follows
        if mu_i is not None:
            mu_o = mu * mu_i
        elif mu_o is not None:
            mu_i = mu_o / mu
    return mu_i, mu_o, mu


#: The viscosity of the axoplasm's water by default: water at 37 C (0.69 mPa s).
WATER_VISCOSITY = "0.69mPa*s"


def poroelastic_time(radius, permeability, mu_axoplasm, viscosity=WATER_VISCOSITY) -> float:
    """``tau = eta Ro^2 / (k_perm mu_i)`` in seconds: the unit of time of the poroelastic axoplasm (``fem.poro``,
    ``axonbeading poro``; docs/derivations.md, "The poroelastic axoplasm in time"), from the radius, the permeability
    of the axoplasm's network (an area), its drained shear modulus and the water's viscosity.

    >>> round(poroelastic_time("1um", "1e-16m^2", "10Pa", "1mPa*s"), 12)
    1.0
    """
    Ro = quantity(radius, "length", "radius")
    k = quantity(permeability, "permeability", "permeability")
    mu_i = quantity(mu_axoplasm, "pressure", "axoplasm modulus")
    eta = quantity(viscosity, "viscosity", "viscosity")
    return float((eta * Ro ** 2 / (k * mu_i)).to("s").magnitude)


def dimensionless_tension(tension, mu_i, Ro) -> tuple:
    """``(Gamma, gamma)``: ``Gamma = gamma/(mu_i Ro)`` of a membrane tension (0 and None without one)."""
    if tension is None:
        return 0.0, None
    gamma = quantity(tension, "tension", "tension")
    if mu_i is None:
        raise ParameterError("tension needs the axoplasm modulus (--mu-axoplasm, or --mu-cortex with --mu-ratio): "
                             "Gamma = gamma/(mu_i Ro)")
    return float((gamma / (mu_i * Ro)).to("dimensionless").magnitude), gamma


def predict(radius, cortex_thickness, lambda_a=None, mu_axoplasm=None, mu_cortex=None, mu_ratio=None, tension=None,
            lambda_theta=None, lambda_z=None, permeability=None, viscosity=WATER_VISCOSITY) -> BeadingPrediction:
    """Bead spacing, critical moduli and stability of an axon (see the module docstring).

    Parameters
    ----------
    radius, cortex_thickness : str or pint.Quantity
        The outer radius ``Ro`` and the cortex thickness ``Ro - Ri`` (lengths, e.g. ``"400nm"``).
    lambda_a, lambda_theta, lambda_z : float
        The active stretch: ``lambda_a``, or both ``lambda_theta`` and ``lambda_z``.
    mu_axoplasm, mu_cortex : str or pint.Quantity, optional
        The shear moduli ``mu_i`` and ``mu_o`` (pressures, e.g. ``"10Pa"``); or one of them with ``mu_ratio = mu_o/mu_i``.
    tension : str or pint.Quantity, optional
        The membrane tension ``gamma`` (a force per length, e.g. ``"50pN/um"``), made dimensionless as
        ``Gamma = gamma/(mu_i Ro)``: it needs ``mu_i`` (given, or from ``mu_o`` and the ratio).
    permeability, viscosity : str or pint.Quantity, optional
        The permeability of a poroelastic axoplasm (an area, e.g. ``"1e-17m^2"``) and its water's viscosity (default
        ``WATER_VISCOSITY``): with ``mu_i``, the time unit ``poroelastic_time`` of ``axonbeading poro``.

    Returns
    -------
    BeadingPrediction
        In um, nm, Pa and pN/um.  ``ParameterError`` for inconsistent input.

    Examples
    --------
    >>> r = predict("400nm", "80nm", 0.5)
    >>> round(r.rho, 6), round(r.mu_cr, 4), round(r.bead_spacing_um, 4)
    (0.8, 361.4875, 3.6343)
    """
    Ro = quantity(radius, "length", "radius")
    t = quantity(cortex_thickness, "length", "cortex thickness")
    if t >= Ro:
        raise ParameterError(f"the cortex ({t:~P}) must be thinner than the radius ({Ro:~P})")
    rho = float((1 - t / Ro).to("dimensionless").magnitude)
    mu_i, mu_o, mu = moduli(mu_axoplasm, mu_cortex, mu_ratio)
    gamma, tension_q = dimensionless_tension(tension, mu_i, Ro)
    axon = Axon(rho, lambda_a, lambda_theta=lambda_theta, lambda_z=lambda_z, gamma=gamma, mu=mu)
    found = thresholds(axon, tension=mu is not None and mu_i is not None and tension is not None)
    cp, tcp = found.critical, found.tension
    Ro_um, mu_cr = float(Ro.to("um").magnitude), cp.mu_cr  # mu_cr None: stable for every mu
    tension_fields = {}
    if permeability is not None:
        if mu_i is None:
            raise ParameterError("permeability needs the axoplasm modulus (--mu-axoplasm, or --mu-cortex with --mu-ratio): "
                                 "tau = eta Ro^2/(k_perm mu_i)")
        tension_fields["poroelastic_time_s"] = poroelastic_time(Ro, permeability, mu_i, viscosity)
    if tcp is not None:
        g_cr = tcp.gamma_cr
        tension_fields = dict(
            gamma_cr=g_cr, tension_regime=tcp.regime,
            critical_tension_pN_per_um=None if g_cr is None else float((g_cr * mu_i * Ro).to("pN/um").magnitude),
            tension_spacing_um=None if not tcp.k_cr else 2 * math.pi * Ro_um / tcp.k_cr)
    return BeadingPrediction(
        radius_um=Ro_um, cortex_thickness_nm=float(t.to("nm").magnitude), rho=axon.rho,
        lambda_a=axon.lambda_theta if axon.isotropic else None,
        k_cr=cp.k_cr, mu_cr=mu_cr, bead_spacing_um=None if mu_cr is None else 2 * math.pi * Ro_um / cp.k_cr, mu=mu,
        critical_axoplasm_modulus_Pa=None if mu_o is None or mu_cr is None else float((mu_o / mu_cr).to("Pa").magnitude),
        critical_cortex_modulus_Pa=None if mu_i is None or mu_cr is None else float((mu_i * mu_cr).to("Pa").magnitude),
        stable=None if mu is None else found.mechanism(mu) is None,
        strain={k: v for k, v in axon.parameters().items() if k.startswith("lambda")},
        tension_pN_per_um=None if tension_q is None else float(tension_q.to("pN/um").magnitude), gamma=gamma,
        mu_long_wave=cp.mu_long_wave, mechanism=None if mu is None else found.mechanism(mu), **tension_fields,
    )
