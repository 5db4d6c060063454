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

Quantities are ``pint`` quantities or strings such as ``"400 nm"``, ``"0.4um"``, ``"2 kPa"``.
The threshold is the smallest neutral ``mu`` above 0 (a cortex softer than the axoplasm,
``mu < 1``, is allowed here).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from tokenize import TokenError  # pint's parser may raise it on malformed strings

import pint

from .linear import critical_point
from .model import Axon, ParameterError, check_mu

__all__ = ["ureg", "quantity", "BeadingPrediction", "predict"]

ureg = pint.UnitRegistry()


def quantity(value, kind: str, name: str) -> pint.Quantity:
    """``value`` (a string like ``"400nm"`` or a pint quantity) as a quantity of ``kind``
    (``"length"`` or ``"pressure"``); ``ParameterError`` if it has no unit, the wrong one, or is
    not a finite positive number."""
    dim = {"length": "[length]", "pressure": "[pressure]"}[kind]
    example = {"length": "400nm", "pressure": "100Pa"}[kind]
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
    """Linear-stability prediction for one axon, in SI-friendly units (um, Pa)."""

    radius_um: float
    cortex_thickness_nm: float
    rho: float
    lambda_a: float
    k_cr: float | None  # None: the straight axon is stable for every mu
    mu_cr: float | None
    bead_spacing_um: float | None
    mu: float | None  # mu_o/mu_i if known
    critical_axoplasm_modulus_Pa: float | None  # beads form once mu_i falls below this (needs mu_o)
    critical_cortex_modulus_Pa: float | None  # beads form once mu_o exceeds this (needs mu_i)
    stable: bool | None  # None if mu is not known

    def to_dict(self) -> dict:
        return asdict(self)


def predict(radius, cortex_thickness, lambda_a, mu_axoplasm=None, mu_cortex=None, mu_ratio=None) -> BeadingPrediction:
    """Bead spacing, critical moduli and stability of an axon (see the module docstring).

    ``radius`` is the outer radius ``Ro`` and ``cortex_thickness`` the cortex thickness
    ``Ro - Ri``; moduli are shear moduli (``mu_i`` of the axoplasm, ``mu_o`` of the cortex), or
    ``mu_ratio = mu_o/mu_i``.  Raises ``ParameterError`` for inconsistent input.
    """
    Ro = quantity(radius, "length", "radius")
    t = quantity(cortex_thickness, "length", "cortex thickness")
    if t >= Ro:
        raise ParameterError(f"the cortex ({t:~P}) must be thinner than the radius ({Ro:~P})")
    axon = Axon(float((1 - t / Ro).to("dimensionless").magnitude), lambda_a)
    mu_i = None if mu_axoplasm is None else quantity(mu_axoplasm, "pressure", "axoplasm modulus")
    mu_o = None if mu_cortex is None else quantity(mu_cortex, "pressure", "cortex modulus")
    mu = None if mu_ratio is None else check_mu(mu_ratio)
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
    cp = critical_point(axon, mu_min=0.0)
    Ro_um, mu_cr = float(Ro.to("um").magnitude), cp.mu_cr  # mu_cr None: stable for every mu
    return BeadingPrediction(
        radius_um=Ro_um, cortex_thickness_nm=float(t.to("nm").magnitude), rho=axon.rho, lambda_a=axon.lambda_a,
        k_cr=cp.k_cr, mu_cr=mu_cr, bead_spacing_um=None if mu_cr is None else 2 * math.pi * Ro_um / cp.k_cr, mu=mu,
        critical_axoplasm_modulus_Pa=None if mu_o is None or mu_cr is None else float((mu_o / mu_cr).to("Pa").magnitude),
        critical_cortex_modulus_Pa=None if mu_i is None or mu_cr is None else float((mu_i * mu_cr).to("Pa").magnitude),
        stable=None if mu is None else bool(mu_cr is None or mu < mu_cr),
    )
