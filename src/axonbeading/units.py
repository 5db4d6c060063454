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

from .linear import critical_point
from .model import Axon, ParameterError, check_mu

__all__ = ["ureg", "quantity", "BeadingPrediction", "predict"]

ureg = pint.UnitRegistry()


def quantity(value, kind: str, name: str) -> pint.Quantity:
    """``value`` (a string like ``"400nm"`` or a pint quantity) as a quantity of ``kind``
    (``"length"``, ``"pressure"`` or ``"tension"``, a force per length); ``ParameterError`` if it has
    no unit, the wrong one, or is not a finite positive number."""
    dim = {"length": "[length]", "pressure": "[pressure]", "tension": "[force]/[length]"}[kind]
    example = {"length": "400nm", "pressure": "100Pa", "tension": "50pN/um"}[kind]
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

    def to_dict(self) -> dict:
        return asdict(self)


def predict(radius, cortex_thickness, lambda_a=None, mu_axoplasm=None, mu_cortex=None, mu_ratio=None, tension=None,
            lambda_theta=None, lambda_z=None) -> BeadingPrediction:
    """Bead spacing, critical moduli and stability of an axon (see the module docstring).

    ``radius`` is the outer radius ``Ro`` and ``cortex_thickness`` the cortex thickness
    ``Ro - Ri``; moduli are shear moduli (``mu_i`` of the axoplasm, ``mu_o`` of the cortex), or
    ``mu_ratio = mu_o/mu_i``.  ``tension`` is the membrane tension ``gamma`` (force per length),
    made dimensionless as ``Gamma = gamma/(mu_i Ro)``: it needs ``mu_i`` (given, or from ``mu_o``
    and the ratio).  Raises ``ParameterError`` for inconsistent input.
    """
    Ro = quantity(radius, "length", "radius")
    t = quantity(cortex_thickness, "length", "cortex thickness")
    if t >= Ro:
        raise ParameterError(f"the cortex ({t:~P}) must be thinner than the radius ({Ro:~P})")
    rho = float((1 - t / Ro).to("dimensionless").magnitude)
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
    gamma, tension_q = 0.0, None
    if tension is not None:
        tension_q = quantity(tension, "tension", "tension")
        if mu_i is None:
            raise ParameterError("tension needs the axoplasm modulus (--mu-axoplasm, or --mu-cortex with --mu-ratio): "
                                 "Gamma = gamma/(mu_i Ro)")
        gamma = float((tension_q / (mu_i * Ro)).to("dimensionless").magnitude)
    axon = Axon(rho, lambda_a, lambda_theta=lambda_theta, lambda_z=lambda_z, gamma=gamma)
    cp = critical_point(axon, mu_min=0.0)
    Ro_um, mu_cr = float(Ro.to("um").magnitude), cp.mu_cr  # mu_cr None: stable for every mu
    tension_fields = {}
    if mu is not None and mu_i is not None and (tension is not None):
        tcp = critical_point(axon.replace(gamma=0.0, mu=mu), solve_for="gamma")
        g_cr = tcp.gamma_cr
        tension_fields = dict(
            gamma_cr=g_cr, tension_regime=tcp.regime,
            critical_tension_pN_per_um=None if g_cr is None else float((g_cr * mu_i * Ro).to("pN/um").magnitude),
            tension_spacing_um=None if not tcp.k_cr else 2 * math.pi * Ro_um / tcp.k_cr)
    unstable_active = mu is not None and mu_cr is not None and mu > mu_cr
    unstable_capillary = mu is not None and cp.mu_long_wave is not None and mu < cp.mu_long_wave
    return BeadingPrediction(
        radius_um=Ro_um, cortex_thickness_nm=float(t.to("nm").magnitude), rho=axon.rho,
        lambda_a=axon.lambda_theta if axon.isotropic else None,
        k_cr=cp.k_cr, mu_cr=mu_cr, bead_spacing_um=None if mu_cr is None else 2 * math.pi * Ro_um / cp.k_cr, mu=mu,
        critical_axoplasm_modulus_Pa=None if mu_o is None or mu_cr is None else float((mu_o / mu_cr).to("Pa").magnitude),
        critical_cortex_modulus_Pa=None if mu_i is None or mu_cr is None else float((mu_i * mu_cr).to("Pa").magnitude),
        stable=None if mu is None else not (unstable_active or unstable_capillary),
        strain={k: v for k, v in axon.parameters().items() if k.startswith("lambda")},
        tension_pN_per_um=None if tension_q is None else float(tension_q.to("pN/um").magnitude), gamma=gamma,
        mu_long_wave=cp.mu_long_wave,
        mechanism=None if mu is None else ("capillary" if unstable_capillary else "active" if unstable_active else None),
        **tension_fields,
    )
