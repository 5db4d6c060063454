"""The direct solver: MUMPS LDL^T of the reduced saddle-point Jacobian, with its inertia.

PETSc options as one prefixed dictionary.  The factorisation of the symmetric indefinite
Jacobian ``[K B^T; B 0]`` serves three purposes: the Newton and bordered solves, the number
of unstable directions (its inertia, Sylvester's law; ``eigen``), and the shift-and-invert of
the eigen solver.
"""

from __future__ import annotations

from petsc4py import PETSc

from ..continuation import ConvergenceError

__all__ = ["LDLSolver", "OPTIONS"]

#: LDL^T (symmetric indefinite) by MUMPS: its inertia counts the unstable directions.  The ordering is the approximate
#: minimum fill (ICNTL(7) = 2): on these long thin meshes its factors are about 10 % faster to compute and to solve with
#: than METIS's (the default choice), and its analysis 3.5 times faster (issue 20: 94k and 282k unknowns, one process);
#: under MPI too: the analysis stays sequential (ICNTL(28) = 1, read back from the factor), so AMF orders there as well
#: (INFOG(7) = 2).
OPTIONS = {"ksp_type": "preonly", "pc_type": "cholesky", "pc_factor_mat_solver_type": "mumps",
           "mat_mumps_icntl_14": 200, "mat_mumps_icntl_24": 1, "mat_mumps_icntl_7": 2}


class LDLSolver:
    """``factorize(A)``, ``solve(b, x)``, ``inertia()`` on one KSP (prefix ``prefix``)."""

    def __init__(self, comm, prefix: str = "axon_", options: dict | None = None):
        self.ksp = PETSc.KSP().create(comm)
        self.ksp.setOptionsPrefix(prefix)
        opts = PETSc.Options()
        opts["options_left"] = 0  # no report of unused options at exit (e.g. MUMPS's, when a run stops before a solve)
        for key, val in (OPTIONS if options is None else options).items():
            opts[prefix + key] = val
        self.ksp.setFromOptions()

    def factorize(self, A) -> None:
        self.ksp.setOperators(A)
        self.ksp.setUp()

    @property
    def operator(self):
        return self.ksp.getOperators()[0]

    def solve(self, b, x) -> None:
        """``x = A^-1 b``; ``ConvergenceError`` if the factorisation failed (e.g. a singular matrix)."""
        self.ksp.solve(b, x)
        if self.ksp.getConvergedReason() < 0:
            raise ConvergenceError("linear solver failed")

    def inertia(self) -> tuple:
        """``(negative, zero, positive)`` pivots of the last LDL^T factorisation."""
        return tuple(int(v) for v in self.ksp.getPC().getFactorMatrix().getInertia())
