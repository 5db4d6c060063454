"""The onset of an axon whose stiffness ratio varies along it (a damage profile, ``damage.DamageProfile``): the
frozen-coefficient and the amplitude-equation (envelope) predictions of the linear theory (docs/derivations.md,
"Where a damaged axon first buckles: frozen coefficients and the envelope").

* frozen coefficients: the onset is where the largest local ``mu(Z) = mu_h / mu_i(Z)`` first reaches the homogeneous
  tethered axon's threshold ``min_n mu(n pi / L)`` (``critical.tethered_threshold``);
* envelope: the critical wave ``cos(k_cr Z)`` under a slowly varying envelope ``A(Z)``; confining it where ``mu(Z)`` is
  largest costs ``(a/2) A''`` with ``a`` the curvature of ``log mu(k)`` at its minimum, and the onset is where the largest
  eigenvalue of ``(a/2) d^2/dZ^2 + log(mu(Z) / mu_cr)`` (``A' = 0`` at the sliding ends) reaches 0.

Both are functions of the continued profile parameter (``mu_damaged``, or the front position ``front``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..damage import DamageProfile
from ..model import Axon
from .critical import critical_point
from .general import critical_newton

__all__ = ["frozen_prediction", "envelope_prediction"]


def _first_root(profile: DamageProfile, name: str, stop: float, g, samples: int = 200) -> float | None:
    """The first value of the profile's parameter ``name`` (``mu_damaged`` or ``front``) from its start (``mu_h``, or
    the front's position) towards ``stop`` where ``g(profile at that value)`` changes sign from negative (a scan,
    logarithmic in ``mu_d``, then ``brentq``); ``None`` if it stays negative."""
    from scipy.optimize import brentq

    field = "mu_damaged" if name == "mu_damaged" else "position"
    start = profile.mu_healthy * (1 + 1e-9) if name == "mu_damaged" else profile.position
    values = np.geomspace(start, stop, samples) if name == "mu_damaged" else np.linspace(start, stop, samples)

    def f(v):
        return g(dataclasses.replace(profile, **{field: float(v)}))

    prev = None
    for v in values:
        fv = f(v)
        if fv >= 0:
            if prev is None:
                return float(v)
            return float(brentq(f, prev, v, xtol=1e-12 * max(abs(prev), abs(v), profile.length), rtol=1e-13))
        prev = v
    return None


def frozen_prediction(profile: DamageProfile, threshold: float, name: str = "mu_damaged", stop: float | None = None) -> float | None:
    """The frozen-coefficient prediction: the value of the continued parameter (``mu_damaged``, up to ``stop``, default
    1e6; or ``front``, down to ``stop``, default 0) at which the largest local ``mu(Z) = mu_h / mu_i(Z)`` first
    reaches ``threshold`` (the homogeneous tethered axon's ``min_n mu(n pi / L)``)."""
    z = np.linspace(0.0, profile.length, 4001)
    stop = (1e6 if name == "mu_damaged" else 0.0) if stop is None else stop
    return _first_root(profile, name, stop, lambda p: float(np.max(p.mu(z))) / threshold - 1.0)


def envelope_prediction(axon: Axon, profile: DamageProfile, name: str = "mu_damaged", stop: float | None = None,
                        n: int = 4000) -> float | None:
    """The amplitude-equation (WKB) prediction of the onset, which keeps what the frozen-coefficient one drops: the
    envelope ``A(Z)`` of the critical wave ``cos(k_cr Z)`` costs ``(1/2) a A''`` where the local threshold rises as
    ``log mu_n(k) = log mu_cr + (a/2) (k - k_cr)^2`` (``a`` the curvature of the homogeneous marginal curve at its
    minimum).  Onset: the largest eigenvalue of ``(a/2) d^2/dZ^2 + log(mu(Z) / mu_cr)`` with ``A' = 0`` at the sliding
    ends (symmetry planes) reaches 0 (second-order differences on ``n`` points, ``scipy.linalg.eigh_tridiagonal``).
    About a parabolic peak ``log mu = log mu_max - (b/2) Z^2`` it is the oscillator ground state,
    ``log(mu_max / mu_cr) = sqrt(a b) / 2``: the excess over the frozen prediction falls like ``1 / width``.
    It is measured against the infinite axon's ``mu_cr``, the frozen one against the tethered ``min_n mu(n pi/L)``
    (higher by at most ``(a/2)(pi/2L)^2`` in ``log mu``): for a nearly flat profile the envelope onset can lie below the
    frozen one by that much.  ``None`` where the root cannot be bracketed."""
    from scipy.linalg import eigh_tridiagonal


    cp = critical_point(axon.replace(mu=None))
    newton = critical_newton(axon.replace(mu=None), 0, "mu", cp.k_cr, cp.mu_cr) if cp.k_cr else None
    if newton is None:
        return None
    a = newton[2]  # d^2 log mu / dk^2 at the minimum (exact derivatives of the determinant)
    z = np.linspace(0.0, profile.length, n)
    c = 0.5 * a / (z[1] - z[0]) ** 2
    off = np.full(n - 1, c)

    def top(p):
        diag = np.log(p.mu(z) / cp.mu_cr) - 2 * c
        diag[[0, -1]] += c  # A' = 0: a ghost value equal to the end value (first order; negligible at n = 4000)
        return float(eigh_tridiagonal(diag, off, select="i", select_range=(n - 1, n - 1), eigvals_only=True)[0])

    stop = (1e6 if name == "mu_damaged" else 0.0) if stop is None else stop
    return _first_root(profile, name, stop, top)
