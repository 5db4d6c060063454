"""Bloch-Floquet and azimuthal stability of an axisymmetric state on one periodic cell (``docs/derivations.md``,
"Bloch-Floquet and azimuthal perturbations").

A state of the cell (length ``L``) is an equilibrium of the infinite axon repeated with period
``L``.  Its second variation on the infinite axon decouples by the Bloch (Floquet) phase
``theta`` and the azimuthal number ``m``: perturbations

    u_R = U_R(Z, R) cos m Theta,  u_Theta = U_Theta(Z, R) sin m Theta,  u_Z = U_Z(Z, R) cos m Theta,
    p = p_0 + q(Z, R) cos m Theta,     U(Z + L) = exp(i theta) U(Z),

with ``theta`` in ``[0, pi]`` (``-theta`` is the complex conjugate).  ``theta = 2 pi j / N`` are
exactly the perturbations of a supercell of ``N`` cells.

* ``m = 0``: the problem's own axisymmetric Hessian (``forms.J``, the mixed P2/P0 space).
* ``m >= 1``: the same Lagrangian (``AxonForms.density``) evaluated on
  ``F = F_0 + dF_m(U)``, ``J = det F`` (the 3x3 determinant), with ``dF_m`` the perturbation's
  gradient in the cylindrical basis with its Theta factors dropped: the Theta-average of the
  second variation, since the cross terms of the cos and sin parts vanish for an untwisted
  axisymmetric ``F_0`` (the reflection ``Theta -> -Theta``).  The surface tension acts on
  the current area ``|cof(F) N|``.  Regularity on the axis: ``U_R = 0`` (m = 0; ``U_Theta``
  is absent), ``U_Z = 0`` and ``U_Theta = -U_R`` (m = 1: a rigid transverse translation is
  ``U_R = 1, U_Theta = -1``), all zero (m >= 2).  For m = 1 a smooth field has
  ``U_R + U_Theta = O(R^2)``, which P2 with the tie on the axis nodes alone does not give
  (``U_R + U_Theta = O(R)``, so ``(U_R + U_Theta)/R = O(1)`` on the axis): ``axis_layer`` (the default for
  m = 1) ties ``U_Theta = -U_R`` on every node of the cells touching the axis (issue 24: without
  it, the beaded state at mu = 2000 has spurious negative directions on the axis nodes at the neck).  The torsion
  (``u_Theta = U_Theta(Z, R)`` at m = 0) is ``R phi`` with ``phi`` smooth, even in ``R``: P2 with ``U_Theta = 0`` on the
  axis leaves ``phi`` a cone there (``U_Theta ~ R^2``); its ``axis_layer`` (the default) sets ``U_Theta / r``
  (``r = R + u_R``, so that the rotation of the current configuration stays in the space) equal on the first two rows
  of nodes off the axis (on the structured mesh, ``R = dR/2`` and ``dR``) in every column.

The Bloch condition ties the dofs on ``Z = L`` to those on ``Z = 0`` with the factor
``exp(i theta)``: a complex prolongation ``P``.  The DOLFINx build is real, so the Hermitian
reduced problem ``P^H K P`` is solved as the real symmetric matrix ``[[A, -B], [B, A]]``
(``A + i B = P^H K P``), whose eigenvalues are those of the Hermitian one, each twice; at
``theta = 0`` and ``pi``, ``P`` is real and one copy is solved.

Zero modes at ``theta = 0``: the rigid translation (axial for m = 0, transverse for m = 1) is an
exact null vector of the discrete Hessian; it is removed by the constraint ``t^T M u = 0`` (a
bordered row, a Lagrange multiplier).  The translation of the pattern (the phase,
``-dU/dZ`` of a beaded state) is an eigenvector only up to the discretisation: it is identified
among the computed eigenvectors by its M-overlap with ``dU/dZ``, reported as
``phase_eigenvalue`` and excluded from ``min_eigenvalue`` and ``negative_directions``.

Counting: the LDL^T inertia of the reduced saddle-point matrix has one negative pivot per
pressure unknown and per bordered constraint more than the Hessian on the constrained
incompressible subspace (Sylvester), so ``negative_directions`` is exact, and the smallest
eigenvalues (SLEPc shift-and-invert at 0 on the same factorisation) are computed, doubling their
number up to ``4 (negative + n + 2)``, until every negative one is found; if some are still missing
(far below 0: the nearest to 0 are positive), the smallest ``negative + n`` are computed by
shift-and-invert at a shift below them all, found by the inertia of ``A - sigma B``
(``BlochSpectrum.complete`` says whether every negative one was found: if not, ``min_eigenvalue`` is
the smallest found, not the smallest).  One process (the matrices are gathered as SciPy matrices).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

import basix.ufl
import dolfinx.fem.petsc
import ufl
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from .constraints import collapse, pair_by_radius
from .eigen import nearest_eigenvalues
from .forms import kinematics, mass_form
from .solver import LDLSolver

__all__ = ["BlochSpectrum", "BlochProblem", "perturbation_gradient", "replicate_state", "to_scipy", "to_petsc"]


def perturbation_gradient(U, R, m: int):
    """``dF_m``: the gradient of ``(U_R cos m Theta, U_Theta sin m Theta, U_Z cos m Theta)`` in the cylindrical basis
    (rows current R, Theta, Z; columns reference R, Theta, Z) with the Theta factors dropped; ``U = (U_Z, U_R, U_Theta)``
    over ``x = (Z, R)``::

        [[dU_R/dR, -(m U_R + U_Theta)/R, dU_R/dZ], [dU_Theta/dR, (m U_Theta + U_R)/R, dU_Theta/dZ],
         [dU_Z/dR, -m U_Z/R, dU_Z/dZ]].
    """
    g = ufl.grad(U)  # g[i, 0] = d U_i/dZ, g[i, 1] = d U_i/dR
    UZ, UR, UT = U[0], U[1], U[2]
    return ufl.as_matrix([[g[1, 1], -(m * UR + UT) / R, g[1, 0]],
                          [g[2, 1], (m * UT + UR) / R, g[2, 0]],
                          [g[0, 1], -m * UZ / R, g[0, 0]]])


@dataclass
class BlochSpectrum:
    """The stability of one state to perturbations of Bloch phase ``theta`` and azimuthal number ``m``.

    ``eigenvalues``: the smallest eigenvalues of the constrained Hessian (ascending, the phase mode excluded, each
    once); ``negative_directions``: the exact count of negative ones (inertia); ``phase_eigenvalue``: the phase
    mode's (theta = 0, m = 0 on a beaded state), else None, with ``phase_overlap``, the M-cosine of its eigenvector
    with ``dU/dZ``; ``complete``: every negative eigenvalue was found (else ``eigenvalues`` holds those found)."""

    theta: float
    m: int
    eigenvalues: np.ndarray
    negative_directions: int
    phase_eigenvalue: float | None = None
    constraints: tuple = field(default_factory=tuple)
    phase_overlap: float | None = None
    complete: bool = True

    @property
    def min_eigenvalue(self) -> float:
        return float(self.eigenvalues[0]) if len(self.eigenvalues) else math.nan

    @property
    def stable(self) -> bool:
        return self.negative_directions == 0


class BlochProblem:
    """The Bloch-Floquet problems of azimuthal number ``m`` about the current state of ``problem`` (an
    ``AxonProblem`` on a periodic cell, one process).

    ``assemble()`` takes the Hessian and the mass at the problem's current state and parameters; ``spectrum(theta)``
    solves one Bloch phase.  ``three_d=True`` with ``m = 0`` uses the 3-component route (a check of it against the
    axisymmetric forms).  For the m >= 1 forms only: ``penalty`` adds ``penalty mu (dJ)^2`` (zero on the continuum's
    isochoric perturbations: a discrete stabilisation, off by default), ``quadrature_degree`` replaces the
    problem's.  ``axis_layer`` (m = 1 and the torsion; default on): m = 1: ``U_Theta = -U_R`` on every node of the
    cells touching the axis, not only on the axis (``U_R + U_Theta = O(R^2)``); the torsion: ``U_Theta / r`` equal on
    the two rows of nodes next to the axis (``d(U_Theta/r)/dR = 0`` there); off: the axis nodes alone.  ``torsion`` (m = 0): the
    torsional family ``u_Theta = U_Theta(Z, R)`` instead (isochoric to first order, so without the pressure; its null
    vector at theta = 0 is the rotation about the axis, ``U_Theta = R + u_R``): with ``m = 0`` and the ``m >= 1``
    problems (each twice, ``cos`` and ``sin``) it completes the 3-D spectrum (``fem.solid3d``)."""

    def __init__(self, problem, m: int = 0, three_d: bool = False, prefix: str = "bloch_", penalty: float = 0.0,
                 quadrature_degree: int | None = None, axis_layer: bool = True, torsion: bool = False):
        if problem.comm.size > 1:
            raise ValueError("the Bloch analysis runs on one process (run it without mpirun)")
        if not problem.domain.periodic:
            raise ValueError("the Bloch analysis needs a periodic cell (Domain.cell), not a tethered axon")
        if int(m) != m or m < 0:
            raise ValueError(f"m must be an integer >= 0, got {m!r}")
        if torsion and m != 0:
            raise ValueError("torsion is a family of m = 0")
        self.problem, self.m, self.torsion = problem, int(m), bool(torsion)
        three_d = three_d or self.torsion
        self.axis_layer = bool(axis_layer) and (self.m == 1 or self.torsion)
        self.L = problem.domain.length
        forms = problem.forms
        msh = problem.mesh
        R = ufl.SpatialCoordinate(msh)[1]
        if self.m == 0 and not three_d:
            self.W, self.n_components = problem.W, 2
            self.hessian, self.mass = forms.J, forms.M
        else:
            P2 = basix.ufl.element("Lagrange", msh.basix_cell(), 2, shape=(3,))
            P0 = basix.ufl.element("DG", msh.basix_cell(), 0)
            self.W, self.n_components = fem.functionspace(msh, basix.ufl.mixed_element([P2, P0])), 3
            z = fem.Function(self.W)  # the perturbation, 0: the forms below are its second variation at the state
            U, dq = ufl.split(z)
            u0, q0 = ufl.split(problem.w)
            F0, _ = kinematics(u0, R)
            F = F0 + perturbation_gradient(U, R, self.m)
            n = ufl.FacetNormal(msh)
            N = ufl.as_vector([n[1], 0, n[0]])  # the reference outer normal in (R, Theta, Z)
            cN = ufl.cofac(F) * N
            J = ufl.det(F)
            dx = forms.dx if quadrature_degree is None else ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": quadrature_degree})
            Pi = forms.density(F, J, q0 + dq) * R * dx + forms.gamma * ufl.sqrt(ufl.inner(cN, cN)) * R * forms.ds_outer
            v, dw = ufl.TestFunction(self.W), ufl.TrialFunction(self.W)
            H = ufl.derivative(ufl.derivative(Pi, z, v), z, dw)
            if penalty:
                C0 = ufl.cofac(F0)
                dJ = lambda w: ufl.inner(C0, perturbation_gradient(ufl.split(w)[0], R, self.m))  # noqa: E731
                H += penalty * forms.constants["mu"] * dJ(dw) * dJ(v) * R * dx
            self.hessian = fem.form(H)
            self.mass = mass_form(dw, v, R, dx)
        self._classify()
        self.prefix, self._solvers = prefix, {}
        self.K = self.M = self.phase = None

    def _solver(self, size: int) -> LDLSolver:
        """One LDL^T solver per matrix size (a KSP keeps its sizes): the real and the doubled problems, bordered or not."""
        if size not in self._solvers:
            self._solvers[size] = LDLSolver(MPI.COMM_SELF, self.prefix)
        return self._solvers[size]

    # -- the dofs and the Bloch prolongation -------------------------------------------------
    def _classify(self):
        W, L, m = self.W, self.L, self.m
        n = W.dofmap.index_map.size_local * W.dofmap.index_map_bs
        self.n = n
        comps, self.spaces = [], []
        for c in range(self.n_components):
            V, dofs = collapse(W.sub(0).sub(c))
            comps.append((np.asarray(dofs, dtype=np.int64), V.tabulate_dof_coordinates()[:, :2]))
            self.spaces.append(V)
        self.components = comps
        self.pressure = np.asarray(collapse(W.sub(1))[1], dtype=np.int64)
        fixed = np.zeros(n, dtype=bool)
        tie = np.full(n, -1, dtype=np.int64)  # tied to this dof with the factor ``factor``
        factor = np.full(n, -1.0)  # m = 1: U_Theta = -U_R at the same node
        axis = [np.isclose(x[:, 1], 0.0) for _, x in comps]
        if m == 0 and self.torsion:  # u_Theta = U_Theta(Z, R) alone: no change of volume, so no pressure either
            fixed[comps[0][0]] = fixed[comps[1][0]] = fixed[self.pressure] = True
            fixed[comps[2][0][axis[2]]] = True
            if self.axis_layer:  # U_Theta / r equal on the first two rows of nodes off the axis, on every column
                dofs, x = comps[2]
                order = np.lexsort((x[:, 1], np.round(x[:, 0], 10)))  # by Z, then R
                z = np.round(x[order, 0], 10)
                first = np.flatnonzero(np.r_[True, z[1:] != z[:-1]])  # each column's node on the axis
                inner, outer = order[first + 1], order[first + 2]
                if not np.allclose(x[outer, 1], 2 * x[inner, 1], rtol=1e-2):
                    raise RuntimeError("the torsion's axis layer needs the structured mesh (rows of nodes at R = j dR / 2)")
                r = self._current_radius()  # U_Theta / r: the rotation of the current configuration stays in the space
                tie[dofs[inner]] = dofs[outer]
                factor[dofs[inner]] = r[inner] / r[outer]
        elif m == 0:
            fixed[comps[1][0][axis[1]]] = True
            if self.n_components == 3:
                fixed[comps[2][0]] = True  # u_Theta = U sin(0) = 0
        elif m == 1:
            fixed[comps[0][0][axis[0]]] = True
            tied = [a.copy() for a in axis]  # the nodes where U_Theta = -U_R
            if self.axis_layer:
                for c in (1, 2):
                    tied[c][self._axis_cell_dofs(self.spaces[c])] = True
            theta_dofs, r_dofs = comps[2][0][tied[2]], comps[1][0][tied[1]]
            order_t = np.lexsort(comps[2][1][tied[2]].T)
            order_r = np.lexsort(comps[1][1][tied[1]].T)
            if not np.allclose(comps[2][1][tied[2]][order_t], comps[1][1][tied[1]][order_r]):
                raise RuntimeError("the tied nodes of U_R and U_Theta differ")
            tie[theta_dofs[order_t]] = r_dofs[order_r]
        else:
            for c in range(3):
                fixed[comps[c][0][axis[c]]] = True
        slave = np.full(n, -1, dtype=np.int64)  # on Z = L: its master on Z = 0
        tol = 1e-8 * max(1.0, L)
        for dofs, x in comps:
            left, right = np.abs(x[:, 0]) < tol, np.abs(x[:, 0] - L) < tol
            if left.sum() != right.sum():
                raise RuntimeError("the dofs on Z = 0 and Z = L do not match")
            slave[dofs[right]] = dofs[left][pair_by_radius(x[left, 1], x[right, 1], 1e-10)]
        free = ~fixed & (tie < 0) & (slave < 0)
        self.free = np.flatnonzero(free)
        self.n_free_pressure = int(free[self.pressure].sum())
        index = np.full(n, -1, dtype=np.int64)
        index[self.free] = np.arange(self.free.size)
        # every constrained dof as (free column, coefficient without the Bloch factor, carries the Bloch factor)
        rows, cols, coef, bloch = [self.free], [np.arange(self.free.size)], [np.ones(self.free.size)], [np.zeros(self.free.size, bool)]

        def resolve(d):  # a dof on Z < L: its free column and factor (-1 if fixed)
            if fixed[d]:
                return -1, 0.0
            if tie[d] >= 0:
                t = tie[d]
                return (index[t], factor[d]) if not fixed[t] else (-1, 0.0)
            return index[d], 1.0

        for d in np.flatnonzero(tie >= 0):
            if slave[d] < 0 and not fixed[d]:
                c, f = resolve(d)
                if c >= 0:
                    rows.append([d]), cols.append([c]), coef.append([f]), bloch.append([False])
        for d in np.flatnonzero(slave >= 0):
            if fixed[d]:
                continue
            c, f = resolve(slave[d])
            if c >= 0:
                rows.append([d]), cols.append([c]), coef.append([f]), bloch.append([True])
        self._P = tuple(np.concatenate(a) for a in (rows, cols, coef, bloch))

    def _current_radius(self) -> np.ndarray:
        """``r = R + u_R`` of the problem's current state at the nodes of ``U_Theta``."""
        f = fem.Function(self.spaces[2])
        R = ufl.SpatialCoordinate(self.problem.mesh)[1]
        f.interpolate(fem.Expression(R + self.problem.w.sub(0)[1], self.spaces[2].element.interpolation_points))
        return f.x.array.copy()

    @staticmethod
    def _axis_cell_dofs(V) -> np.ndarray:
        """The dofs of the collapsed scalar space ``V`` on the cells with a vertex on the axis ``R = 0``."""
        msh = V.mesh
        nodes, x = msh.geometry.dofmaps[0], msh.geometry.x  # the geometry nodes of each cell (affine: its vertices)
        cells = np.flatnonzero(np.isclose(x[nodes, 1], 0.0).any(axis=1)[:msh.topology.index_map(2).size_local])
        return np.unique(np.concatenate([V.dofmap.cell_dofs(int(c)) for c in cells])) if cells.size else np.zeros(0, dtype=np.int32)

    def prolongation(self, theta: float):
        """``(Pr, Pi)``: the real and imaginary parts of the Bloch prolongation (full x free), sparse."""
        rows, cols, coef, bloch = self._P
        shape = (self.n, self.free.size)
        c, s = math.cos(theta), math.sin(theta)
        Pr = sp.csr_matrix((np.where(bloch, c * coef, coef), (rows, cols)), shape=shape)
        Pi = sp.csr_matrix((np.where(bloch, s * coef, 0.0), (rows, cols)), shape=shape)
        Pi.eliminate_zeros()
        return Pr, Pi

    # -- the matrices at the state -----------------------------------------------------------
    def assemble(self):
        """The Hessian ``K`` and mass ``M`` (full space, SciPy) at the problem's current state and parameters, the
        rigid translation and the phase field ``dU/dZ`` (m = 0) in the full space."""
        self.K, self.M = to_scipy(self.hessian), to_scipy(self.mass)
        self.rigid = np.zeros(self.n)
        if self.torsion:  # the rotation about the axis of the current configuration: U_Theta = R + u_R
            if self.axis_layer:
                self._classify()  # the layer's ties follow the current radius
            self.rigid[self.components[2][0]] = self._current_radius()
        elif self.m == 0:
            self.rigid[self.components[0][0]] = 1.0
        elif self.m == 1:
            self.rigid[self.components[1][0]] = 1.0
            self.rigid[self.components[2][0]] = -1.0
        else:
            self.rigid = None
        self.phase = self._phase_field() if self.m == 0 and not self.torsion else None
        return self

    def _phase_field(self):
        """``dU/dZ`` of the state's displacement (P2, interpolated), in this space; None on a straight state."""
        prob = self.problem
        u = prob.w.sub(0)
        out = np.zeros(self.n)
        for c in range(2):
            f = fem.Function(self.spaces[c])
            f.interpolate(fem.Expression(ufl.grad(u)[c, 0], self.spaces[c].element.interpolation_points))
            out[self.components[c][0]] = f.x.array
        return out

    def spectrum(self, theta: float, n: int = 4, tol: float = 1e-10) -> BlochSpectrum:
        """The Bloch phase ``theta``: the ``n`` smallest eigenvalues (more if there are more negative ones) and the
        exact number of negative directions."""
        if self.K is None:
            self.assemble()
        theta = float(theta)
        Pr, Pi = self.prolongation(theta)
        real = abs(math.sin(theta)) < 1e-12
        if real:
            P, copies = Pr, 1
        else:
            P, copies = sp.bmat([[Pr, -Pi], [Pi, Pr]], format="csr"), 2
        K = self.K if copies == 1 else sp.block_diag((self.K, self.K), format="csr")
        M = self.M if copies == 1 else sp.block_diag((self.M, self.M), format="csr")
        A = (P.T @ K @ P).tocsr()
        B = (P.T @ M @ P).tocsr()
        constraints = []
        at_zero = real and math.cos(theta) > 0
        if at_zero and self.rigid is not None:
            t = self.rigid[self.free]
            constraints.append(("rigid rotation" if self.torsion else "rigid translation", B @ t))
        k = len(constraints)
        if k:
            C = sp.csr_matrix(np.column_stack([c for _, c in constraints]))
            A = sp.bmat([[A, C], [C.T, None]], format="csr")
            B = sp.bmat([[B, None], [None, sp.csr_matrix((k, k))]], format="csr")
        n_pressure = copies * self.n_free_pressure + k
        Ap, Bp = to_petsc(A), to_petsc(B)
        Ap.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        solver = self._solver(A.shape[0])
        solver.factorize(Ap)
        negative = solver.inertia()[0] - n_pressure
        # doubled: each direction twice; an odd count is a pair at 0 to rounding (split by the pivoting), counted neutral
        negative //= copies
        phase_vec = None
        if at_zero and self.phase is not None:
            phi = self.phase[self.free]
            if self.problem.delta_r() > 1e-6:  # a pattern to translate (the straight state: Delta r ~ 1e-9, rounding)
                phase_vec = np.concatenate([phi, np.zeros(k)])
        want = copies * (max(n, negative + 1) + (phase_vec is not None))
        while True:
            vals, vecs = nearest_eigenvalues(solver, Bp, MPI.COMM_SELF, n=want, tol=tol, ncv=max(2 * want + 1, 16),
                                             vectors=phase_vec is not None)
            complete = (vals < 0).sum() >= copies * negative
            if complete or want >= 4 * (negative + n + 2) * copies or len(vals) < want:
                break
            want *= 2
        if not complete:  # negative ones far below 0 (shift-and-invert at 0 finds the nearest): from below the spectrum
            low = self._lowest(A, B, Ap, Bp, n_pressure, copies * (negative + n + (phase_vec is not None)), tol,
                               min(vals.min(initial=-1.0), -1.0), phase_vec is not None)
            if low is not None:
                vals, vecs = low
                complete = (vals < 0).sum() >= copies * negative
        phase_value = overlap = None
        if phase_vec is not None and len(vals):
            Bs = B @ phase_vec
            overlaps = [abs(v @ Bs) / math.sqrt(abs(v @ (B @ v)) * abs(phase_vec @ Bs)) for v in vecs]
            j = int(np.argmax(overlaps))
            if overlaps[j] > 0.5:
                phase_value, overlap = float(vals[j]), float(overlaps[j])
                vals = np.delete(vals, j)
                if phase_value < 0:
                    negative -= 1
        if copies == 2:
            vals = vals[::2]
        Ap.destroy(), Bp.destroy()
        return BlochSpectrum(theta, self.m, np.asarray(vals), int(negative), phase_value, tuple(name for name, _ in constraints),
                             overlap, bool(complete))

    def _lowest(self, A, B, Ap, Bp, offset: int, count: int, tol: float, start: float, vectors: bool):
        """The ``count`` smallest eigenvalues of the pencil ``(A, B)`` (SciPy; ``Ap``, ``Bp`` the same as PETSc
        matrices) (and their vectors if ``vectors``): shift-and-invert
        at a shift ``sigma`` below them all, found by the inertia of ``A - sigma B`` (no negative pivot beyond the
        ``offset`` of the pressure and the constraints), ``sigma`` from ``2 start`` by factors of 10; None if none is found
        within 1e12."""
        sigma = 2.0 * start
        solver = LDLSolver(MPI.COMM_SELF, self.prefix + "low_")
        while abs(sigma) < 1e12:
            S = to_petsc((A - sigma * B).tocsr())
            S.setOption(PETSc.Mat.Option.SYMMETRIC, True)
            solver.factorize(S)
            if solver.inertia()[0] - offset == 0:
                out = nearest_eigenvalues(solver, Bp, MPI.COMM_SELF, n=count, tol=tol, ncv=max(2 * count + 1, 16),
                                          vectors=vectors, shift=sigma, operator=Ap)
                S.destroy()
                return out
            S.destroy()
            sigma *= 10.0
        return None


def to_scipy(form):
    """The assembled bilinear ``form`` as a SciPy CSR matrix (one process)."""
    A = dolfinx.fem.petsc.assemble_matrix(form)
    A.assemble()
    indptr, indices, data = A.getValuesCSR()
    out = sp.csr_matrix((data, indices, indptr), shape=A.getSize())
    A.destroy()
    return out


def to_petsc(A):
    A = A.tocsr()
    A.sort_indices()
    return PETSc.Mat().createAIJ(size=A.shape, csr=(A.indptr.astype(PETSc.IntType), A.indices.astype(PETSc.IntType), A.data),
                                 comm=MPI.COMM_SELF)


def replicate_state(cell, supercell) -> None:
    """Set the state of ``supercell`` (an ``AxonProblem`` on ``N`` cells, ``Domain.cell(mode, N)``) to ``N`` copies of
    ``cell``'s state (same mode, mesh rule and imperfection: its mesh is ``N`` copies of the cell's), dof by dof through
    the coordinates (Z modulo the cell's length, R); also sets its parameters to the cell's."""
    L = cell.domain.length
    dst = np.zeros(supercell.w.x.array.size)
    for (Vc, dc), (Vs, ds) in zip(_subspaces(cell.W), _subspaces(supercell.W)):
        xc, xs = Vc.tabulate_dof_coordinates()[:, :2], Vs.tabulate_dof_coordinates()[:, :2]
        key = {_key(z, r, L): d for (z, r), d in zip(xc, dc)}
        try:
            dst[ds] = cell.w.x.array[[key[_key(z, r, L)] for z, r in xs]]
        except KeyError as exc:
            raise ValueError("the supercell's mesh is not copies of the cell's (same h, rho, k and imperfection?)") from exc
    supercell.set_state(dst)
    for name, c in cell.forms.constants.items():
        supercell.forms.constants[name].value = float(c.value)


def _subspaces(W):
    """``(collapsed space, parent dofs)`` of each displacement component and of the pressure."""
    return [collapse(W.sub(0).sub(c)) for c in range(2)] + [collapse(W.sub(1))]


def _key(z, r, L):
    z = z - L * math.floor(z / L + 1e-9)
    return (round(z if z < L * (1 - 1e-9) else 0.0, 7), round(r, 7))
