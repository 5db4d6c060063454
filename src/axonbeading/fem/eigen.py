"""Eigenvalues of the constrained Hessian nearest 0, by SLEPc shift-and-invert on the existing factorisation.

``[K B^T; B 0] x = sigma [M 0; 0 0] x`` (reduced by the constraints), ``M`` the R-weighted L2
mass of the displacement: the eigenvalues ``sigma`` are those of the Hessian on the
incompressible subspace; the pressure block makes the infinite eigenvalues invisible
(purification on).  The shift-and-invert at 0 applies the Newton solver's LDL^T
factorisation through a python shell preconditioner, so that SLEPc never resets the Newton
solver (that would discard MUMPS's symbolic analysis and triple the cost of the next
factorisation).  The number of negative eigenvalues is exact from the inertia: the
saddle-point matrix has exactly (number of pressure unknowns) more negative pivots than
``K`` on ``ker B``.
"""

from __future__ import annotations

import numpy as np
from petsc4py import PETSc

__all__ = ["nearest_eigenvalues", "unstable_directions"]


class _FactorisedInverse:
    """PETSc python preconditioner applying ``A^-1`` with an already factorised solver."""

    def __init__(self, solver):
        self.solver = solver

    def apply(self, pc, x, y):
        self.solver.ksp.solve(x, y)


def unstable_directions(solver, n_pressure: int) -> int:
    """Negative eigenvalues of the Hessian on the incompressible subspace, from the inertia of the last factorisation."""
    return solver.inertia()[0] - n_pressure


def nearest_eigenvalues(solver, M, comm, n: int = 2, tol: float = 1e-8, ncv: int = 8, vectors: bool = False,
                        shift: float = 0.0, operator=None):
    """``(eigenvalues, eigenvector)``: the ``n`` eigenvalues nearest ``shift`` (0; sorted ascending) and the eigenvector
    of the smallest of them (a reduced PETSc vector; None if none converged); ``vectors=True``: all the eigenvectors, in
    the same order, as numpy arrays (one process).  The pencil is ``(operator, M)``, ``operator`` by default the solver's
    own; ``solver`` holds the factorisation of ``operator - shift M``."""
    from slepc4py import SLEPc

    A = solver.operator if operator is None else operator
    eps = SLEPc.EPS().create(comm)
    eps.setOperators(A, M)
    eps.setProblemType(SLEPc.EPS.ProblemType.GHEP)
    eps.setPurify(True)
    eps.setDimensions(n, ncv)
    eps.setTarget(shift)
    eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_MAGNITUDE)
    st = eps.getST()
    st.setType(SLEPc.ST.Type.SINVERT)
    st.setShift(shift)
    st.setMatMode(SLEPc.ST.MatMode.SHELL)
    ksp = PETSc.KSP().create(comm)
    ksp.setType("preonly")
    pc = ksp.getPC()
    pc.setType("python")
    pc.setPythonContext(_FactorisedInverse(solver))
    st.setKSP(ksp)
    eps.setTolerances(tol, 200)
    eps.solve()
    nconv = min(n, eps.getConverged())
    vals = np.array([eps.getEigenvalue(i).real for i in range(nconv)])
    order = np.argsort(vals)
    vec = None
    if vectors:
        vec = []
        for i in order:
            v = A.createVecRight()
            eps.getEigenvector(int(i), v)
            vec.append(v.getArray().copy())
            v.destroy()
    elif nconv:
        vec = A.createVecRight()
        eps.getEigenvector(int(order[0]), vec)
    eps.destroy()
    ksp.destroy()
    return vals[order], vec
