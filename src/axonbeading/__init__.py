"""axonbeading: mechanics of axonal beading (Riccobelli, Phys. Rev. E 2021).

Analytic layer (pure numpy/scipy):

* ``model``       -- parameters and the exact base state (Sec. II);
* ``stroh``       -- Stroh matrix of the incremental problem, any m (App. A);
* ``axoplasm``    -- regular Bessel solutions in the core (eq. 14);
* ``impedance``   -- the Riccati equation for the cortex impedance (eq. A8);
* ``stability``   -- bifurcation condition, marginal curves, critical points;
* ``collocation`` -- an independent Chebyshev check of the thresholds.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("axonbeading")
except PackageNotFoundError:  # pragma: no cover - source tree without install
    __version__ = "0.0.0"

from .model import Axon, ParameterError  # noqa: E402
from .stability import critical_map, critical_point, marginal_curve, marginal_mu, mode_shape  # noqa: E402

__all__ = ["Axon", "ParameterError", "critical_point", "critical_map", "marginal_curve", "marginal_mu", "mode_shape", "__version__"]
