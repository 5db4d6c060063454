"""Generic continuation: a protocol a problem implements, an engine that knows no physics, a run store.

``protocol`` (``ContinuationProblem``, ``Parameter``, ``Stability``, ``ConvergenceError``),
``newton`` (Newton and bordered correctors), ``engine`` (``continuation``, ``Settings``,
``Branch``, ``Event``), ``store`` (``branch.csv``, checkpoints, resume).
"""

from .engine import Branch, ContinuationError, Event, Settings, before_issue_20, continuation
from .newton import NewtonSettings
from .protocol import ContinuationProblem, ConvergenceError, Parameter, Stability
from .store import checkpoint_path, checkpointed_rows, has_checkpoint, read_rows

__all__ = ["Branch", "ContinuationError", "Event", "Settings", "before_issue_20", "continuation", "NewtonSettings", "ContinuationProblem",
           "ConvergenceError", "Parameter", "Stability", "checkpoint_path", "checkpointed_rows", "has_checkpoint", "read_rows"]
