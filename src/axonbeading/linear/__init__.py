"""Linear stability of the straight axon (paper Sec. III, App. A): pure numpy/scipy, no FEM.

Layers, bottom up: ``stroh`` (the incremental equations as ``R eta' = N eta``), ``axoplasm``
(Bessel solutions of the core), ``impedance`` (the Riccati equation for the cortex),
``condition`` (the interface condition, its affine-in-mu pencil), ``marginal`` (neutral
values, marginal curves), ``critical`` (critical points and maps, with a status per point),
``modes`` (mode shapes); ``collocation`` is an independent check sharing only the base state.
Every public function takes an ``Axon`` and a ``Mode``.
"""

from .condition import RiccatiError
from .critical import BelowMuMinError, CriticalMap, CriticalPoint, critical_map, critical_point, critical_points, k_max
from .impedance import DEFAULT_RICCATI, RiccatiSettings, StiffnessError
from .marginal import MarginalCurve, marginal_curve, marginal_mu, marginal_slope, neutral_mus, neutral_values, printed_marginal_mu
from .modes import ModeShape, mode_shape

__all__ = ["RiccatiError", "StiffnessError", "BelowMuMinError", "RiccatiSettings", "DEFAULT_RICCATI", "CriticalMap", "CriticalPoint",
           "critical_map", "critical_point", "critical_points", "k_max", "MarginalCurve", "marginal_curve", "marginal_mu",
           "marginal_slope", "neutral_mus", "neutral_values", "printed_marginal_mu", "ModeShape", "mode_shape"]
