"""What a problem must provide to be continued: a small protocol, and the data it returns.

The engine knows no physics.  A problem names its continuation parameter (``Parameter``),
exposes its state as a numpy array, and supplies a linear-solve interface: the residual at
the current state, a factorisation of the Jacobian there, solves with it, and the
derivative of the residual in the parameter.  The engine does the predictor, the Newton and
bordered (pseudo-arclength) correctors, step control, event detection and location, branch
switching, and the run store.

Residual vectors (``residual``, ``parameter_derivative``) are opaque to the engine: it only
passes them to ``norm`` and ``solve``.  Corrections returned by ``solve`` are state-space
numpy arrays (same layout as ``get_state``), so the engine can combine and weigh them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

__all__ = ["Parameter", "Stability", "ConvergenceError", "ContinuationProblem", "weighted_dot"]


class ConvergenceError(RuntimeError):
    """A corrector did not converge (Newton, line search, or a failed linear solve): the engine shrinks the step.

    Problems raise it for their own solver failures; any other exception propagates.
    """


@dataclass(frozen=True)
class Parameter:
    """The continued parameter: its name (the first column of ``branch.csv``) and how steps are measured.

    ``scale="log"`` steps in ``s = log(value)`` (a parameter that spans decades, > 0);
    ``scale="linear"`` in ``s = value``.
    """

    name: str
    scale: str = "linear"

    def __post_init__(self):
        if self.scale not in ("linear", "log"):
            raise ValueError(f"Parameter.scale must be 'linear' or 'log', got {self.scale!r}")

    def to_s(self, value: float) -> float:
        return math.log(value) if self.scale == "log" else float(value)

    def from_s(self, s: float) -> float:
        return math.exp(s) if self.scale == "log" else float(s)

    def dvalue_ds(self, s: float) -> float:
        """``d value / d s`` (the chain rule of the bordered corrector)."""
        return math.exp(s) if self.scale == "log" else 1.0


@dataclass(frozen=True)
class Stability:
    """A stability report at a state: the eigenvalues computed (e.g. those nearest 0, sorted), the
    exact number of unstable directions if known (e.g. from the inertia of a factorisation), and the
    direction to switch along at a primary bifurcation (the eigenvector of the smallest computed
    eigenvalue, in state space), if the problem computed it."""

    eigenvalues: np.ndarray = field(default_factory=lambda: np.empty(0))
    n_unstable: int | None = None
    mode: np.ndarray | None = field(default=None, repr=False)

    @property
    def min_eigenvalue(self) -> float:
        return float(np.min(self.eigenvalues)) if len(self.eigenvalues) else math.nan

    def unstable_count(self, zero_tol: float) -> int | None:
        """``n_unstable``, or the number of computed eigenvalues below ``-zero_tol`` when unknown."""
        if self.n_unstable is not None:
            return int(self.n_unstable)
        return int(np.sum(self.eigenvalues < -zero_tol)) if len(self.eigenvalues) else None

    def is_stable(self, zero_tol: float) -> bool | None:
        """No unstable direction (None when nothing is known)."""
        n = self.unstable_count(zero_tol)
        return None if n is None else n == 0


@runtime_checkable
class ContinuationProblem(Protocol):
    """The interface the engine drives (see the module docstring).

    Optional methods: ``residual_scale(value) -> float`` (the absolute Newton tolerance is
    ``atol * residual_scale``; default 1), ``allreduce(x) -> float`` (a global sum for
    distributed states; default the identity), ``inertia() -> int`` (the number of unstable directions of the last
    factorisation, without eigenvalues) and ``pairing(r, dx) -> float`` (a residual applied to a state increment: the
    energy's derivative along ``dx`` when the residual is its gradient; ``normalform`` needs it).
    """

    parameter: Parameter

    def get_state(self) -> np.ndarray: ...

    def set_state(self, x: np.ndarray) -> None: ...

    def weights(self) -> np.ndarray:
        """Weights of the arclength norm ``sum_i w_i x_i^2`` over the local state (0 on duplicated entries)."""

    def residual(self, value: float) -> Any:
        """``F(x, value)`` at the current state."""

    def norm(self, r: Any) -> float:
        """The (global) 2-norm of a residual vector."""

    def factorize(self, value: float) -> None:
        """Assemble and factorise the Jacobian ``dF/dx`` at the current state."""

    def solve(self, r: Any) -> np.ndarray:
        """``J^-1 r`` with the last factorisation, as a state-space array; ``ConvergenceError`` if the solve fails."""

    def parameter_derivative(self, value: float) -> Any:
        """``dF/dvalue`` at the current state."""

    def observables(self) -> dict:
        """Scalar functionals of the current state (the columns of the branch table after the parameter)."""

    def stability(self) -> Stability:
        """Stability at the last factorisation (the engine refactorises first when it is stale)."""


def weighted_dot(problem, u: np.ndarray, v: np.ndarray) -> float:
    """The arclength inner product of two state vectors, ``sum_i w_i u_i v_i`` over all processes (``weights``, and
    ``allreduce`` when the problem has it)."""
    s = float(np.dot(problem.weights() * u, v))
    return float(problem.allreduce(s)) if hasattr(problem, "allreduce") else s
