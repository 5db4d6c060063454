"""axonbeading: mechanics of axonal beading (Riccobelli, Phys. Rev. E 2021).

Layers (``docs/architecture.md``):

* ``model``, ``constitutive``, ``basestate`` -- the axon (one validated object), its energy
  (one source for the analytic and the UFL side) and the exact straight state (Sec. II);
* ``linear``        -- linear stability: Stroh, impedance, marginal curves, critical points (Sec. III);
* ``continuation``  -- a generic continuation engine (knows no physics) and its run store;
* ``fem``           -- the finite-element axon in parts (DOLFINx), implementing the engine's protocol;
* ``workflows``     -- post-buckling runs, onset checks, the reproduction report;
* ``plotting``, ``units``, ``io``, ``cli`` -- figures, physical units, atomic files, the command line.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("axonbeading")
except PackageNotFoundError:  # pragma: no cover - source tree without install
    __version__ = "0.0.0"

from .model import Axon, Mode, ParameterError  # noqa: E402
from .linear import critical_map, critical_point, marginal_curve, marginal_mu, mode_shape  # noqa: E402

__all__ = ["Axon", "Mode", "ParameterError", "critical_point", "critical_map", "marginal_curve", "marginal_mu", "mode_shape",
           "__version__"]
