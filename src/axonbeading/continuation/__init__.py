"""Generic continuation: a protocol a problem implements, an engine that knows no physics, a run store.

``protocol`` (``ContinuationProblem``, ``Parameter``, ``Stability``, ``ConvergenceError``),
``newton`` (Newton and bordered correctors), ``engine`` (``continuation``, ``Settings``,
``Branch``, ``Event``), ``store`` (``branch.csv``, checkpoints, resume), ``fold`` (``FoldCurve``: the folds of a
two-parameter problem continued in its second parameter, the cusp as an event), ``branchpoint``
(``BranchPointCurve``: a pitchfork or a bifurcation from a trivial branch likewise, the degenerate point as an event), ``normalform`` (``normal_form``: the
reduced equation at a simple bifurcation, its criticality), ``deflation`` (``Deflation``, ``deflated_newton``,
``find_solutions``: Newton that cannot return to the solutions it knows), ``defcon`` (``deflated_continuation``:
every branch over a list of parameter values, those not connected to the start included).
"""

from .engine import Branch, ContinuationError, Event, Settings, before_issue_20, continuation
from .branchpoint import BranchPointCurve
from .defcon import DeflatedBranches, deflated_continuation
from .deflation import Deflation, deflated_newton, find_solutions
from .fold import FoldCurve
from .newton import NewtonSettings
from .normalform import NormalForm, normal_form
from .protocol import ContinuationProblem, ConvergenceError, Parameter, Stability
from .store import checkpoint_path, checkpointed_rows, has_checkpoint, read_rows

__all__ = ["Branch", "BranchPointCurve", "DeflatedBranches", "Deflation", "deflated_continuation", "deflated_newton", "find_solutions", "ContinuationError", "Event", "Settings", "before_issue_20", "continuation", "FoldCurve", "NewtonSettings", "NormalForm", "normal_form", "ContinuationProblem",
           "ConvergenceError", "Parameter", "Stability", "checkpoint_path", "checkpointed_rows", "has_checkpoint", "read_rows"]
