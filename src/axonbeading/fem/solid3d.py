"""One periodic cell of the axon in 3-D: the independent check of the azimuthal (m >= 1) analysis (issue 24).

The axisymmetric route (``fem.bloch``) reduces the Hessian of a periodic state by the azimuthal number
``m``; here nothing is reduced.  The cell ``0 <= Z <= L``, ``X^2 + Y^2 <= 1`` is meshed with
tetrahedra (``geometry.cylinder_mesh``: concentric rings, a ring on ``R = rho``), the displacement
``u = (u_X, u_Y, u_Z)`` is P2 and the pressure unknown ``q`` P0 (the pair of the axisymmetric forms, stable
in 3-D as in 2-D), and the Lagrangian is the one density of the axisymmetric forms (``forms.Density``)::

    Pi(u, q) = int [ W(F Q) + (c mu/2)(J - 1)^2 - (p_base(R) + q)(J - 1) ] dV + Gamma int_{R=1} |cof(F) N| dA,

with ``F = I + grad u`` (Cartesian), ``J = det F``, ``R = (X^2 + Y^2)^(1/2)`` and ``Q = [e_R, e_Theta, e_Z]`` the
reference cylindrical basis as columns: ``W`` weights the columns ``|F e_a|^2`` by the cortex metric ``B_a``
(eq. 2), so ``F Q`` is ``F`` in the reference basis (its rows may be in any orthonormal basis).  ``Pi`` is
``2 pi`` times the axisymmetric Lagrangian per radian on an axisymmetric state, and its Hessian and the 3-D
mass ``int u . v dV`` are ``2 pi`` (``m = 0``) or ``pi`` (``m >= 1``) times the azimuthal ones on the field
of an azimuthal number: the eigenvalues are the same.

Periodicity ``u(Z + L) = u(Z)`` is a prolongation ``P`` (each dof on ``Z = L`` is its twin on ``Z = 0``,
paired by ``(X, Y)``).  The periodic Hessian has four exact null vectors, the translations along X, Y, Z and the
rotation about the axis of the current configuration, ``e_Z x (X + u)``; they are removed by bordered rows
``t^T M du = 0`` in the Newton steps (``equilibrate``) and in the eigenproblem (``spectrum``), which is
``Theta``-independent, ``theta = 0`` in the Bloch sense.  A state comes from the axisymmetric problem
(``revolve``: ``u_X = u_R X/R``, ``u_Y = u_R Y/R``, ``u_Z``, and ``q`` at the cell centroids), on the same
imperfect reference configuration, and is re-equilibrated in 3-D.

Each 3-D eigenvector is sorted by azimuthal number (``azimuthal_content``): its cylindrical components on a
regular grid in ``(Z, R, Theta)``, Fourier-transformed in ``Theta``.  ``m = 0`` splits into the axisymmetric
family (``u_R``, ``u_Z``: ``bloch``'s ``m = 0``) and the torsional one (``u_Theta``), ``m >= 1`` fields come in
pairs (``cos m Theta`` and ``sin m Theta``, one eigenvalue twice).  One process.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

import basix.ufl
import dolfinx.fem.petsc
import dolfinx.geometry
import dolfinx.mesh
import ufl
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from ..constitutive import active_metric
from ..model import Axon, Mode
from .bloch import to_petsc, to_scipy
from .constraints import collapse
from .eigen import nearest_eigenvalues
from .forms import Density, Discretisation
from .geometry import Domain, Imperfection, cylinder_mesh
from .solver import OPTIONS, LDLSolver

__all__ = ["Cell3D", "Spectrum3D", "OPTIONS_3D"]

#: MUMPS on the 3-D saddle point: METIS, and the ordering on the graph compressed by the 2x2 pivots of a weighted
#: matching (ICNTL(12) = 2, ICNTL(6) = 5).  One factorisation at h = 0.4 (48k unknowns, k = 1.5): 13 s, 52 delayed
#: pivots, against 25-146 s (AMF, AMD, PORD, SCOTCH, METIS alone), the fill alike (46M entries against 75M).
OPTIONS_3D = {**OPTIONS, "mat_mumps_icntl_7": 5, "mat_mumps_icntl_12": 2, "mat_mumps_icntl_6": 5}


class Spectrum3D:
    """The smallest eigenvalues of the 3-D Hessian of a periodic state (ascending, the phase mode excluded),
    ``negative_directions`` (the exact count, by inertia), ``content``: for each eigenvalue, the fraction of its
    field in each azimuthal number (``Cell3D.azimuthal_content``), ``phase_eigenvalue`` (a beaded state's translation
    of the pattern, identified by its overlap with ``du/dZ``)."""

    def __init__(self, eigenvalues, negative_directions, content, phase_eigenvalue=None):
        self.eigenvalues = np.asarray(eigenvalues, dtype=float)
        self.negative_directions = int(negative_directions)
        self.content = list(content)
        self.phase_eigenvalue = phase_eigenvalue

    def labels(self) -> list:
        """The azimuthal number of each eigenvector: the key of its largest content (``"0"``, ``"torsion"``, ``"1"``, ...)."""
        return [max(c, key=c.get) for c in self.content]


class Cell3D:
    """The 3-D periodic cell of ``axon`` for the pattern ``mode`` (length ``2 pi / k``), P2/P0 on ``cylinder_mesh``.

    ``disc``: the mesh size ``h``, the cortex cells, the quadrature degree, the augmentation and the imperfection
    of the axisymmetric problem it is compared with (the same reference configuration).  ``set_mu`` and ``set_gamma``
    set the parameters; ``revolve(problem)`` takes an axisymmetric state; ``equilibrate()`` is Newton's method in
    3-D; ``spectrum(n)`` the ``n`` smallest eigenvalues."""

    def __init__(self, axon: Axon, mode: Mode, disc: Discretisation = Discretisation(h=0.3), prefix: str = "cell3d_"):
        self.axon, self.mode, self.disc = axon.require_undrained("the 3-D cell"), mode, disc
        self.domain = Domain.cell(mode)
        L = self.L = self.domain.length
        comm = self.comm = MPI.COMM_SELF
        self.mesh = msh = cylinder_mesh(comm, axon.rho, L, disc.h, disc.cortex_cells)
        tdim = msh.topology.dim
        msh.topology.create_connectivity(tdim - 1, tdim)
        outer = dolfinx.mesh.locate_entities_boundary(msh, tdim - 1, lambda x: np.isclose(np.hypot(x[0], x[1]), 1.0))
        P2 = basix.ufl.element("Lagrange", msh.basix_cell(), 2, shape=(3,))
        P0 = basix.ufl.element("DG", msh.basix_cell(), 0)
        self.W = W = fem.functionspace(msh, basix.ufl.mixed_element([P2, P0]))
        self.chi = fem.Function(fem.functionspace(msh, ("DG", 0)))
        self.chi.interpolate(lambda x: (np.hypot(x[0], x[1]) > axon.rho).astype(float))  # at the centroids
        self.spaces, self.components = [], []
        for c in range(3):
            V, dofs = collapse(W.sub(0).sub(c))
            self.spaces.append(V)
            self.components.append(dofs.astype(np.int64))
        self.pressure = collapse(W.sub(1))[1].astype(np.int64)
        self.x0 = self.spaces[0].tabulate_dof_coordinates().copy()  # the unperturbed reference nodes (one per P2 node)
        self._periodic()
        factor = Imperfection(disc.imperfection, mode.k).factor
        x = msh.geometry.x
        x[:, :2] *= factor(x[:, 2])[:, None]
        self.nodes = self.spaces[0].tabulate_dof_coordinates().copy()  # on the imperfect reference configuration

        self.w = fem.Function(W)
        self.constants = {"mu": fem.Constant(msh, PETSc.ScalarType(1.0 if axon.mu is None else axon.mu)),
                          "gamma": fem.Constant(msh, PETSc.ScalarType(axon.gamma))}
        u, q = ufl.split(self.w)
        X = ufl.SpatialCoordinate(msh)
        R = ufl.sqrt(X[0] ** 2 + X[1] ** 2)
        Q = ufl.as_matrix([[X[0] / R, -X[1] / R, 0], [X[1] / R, X[0] / R, 0], [0, 0, 1]])
        F = ufl.Identity(3) + ufl.grad(u)
        J = ufl.det(F)
        metric = active_metric(axon.lambda_theta, axon.lambda_z)
        density = Density(axon.rho, metric, self.chi, R, self.constants["mu"], self.constants["gamma"],
                          augmentation=disc.augmentation)
        # Xiao-Gimbutas: every point inside the cell (basix's default rule of degree 4 on a tetrahedron has points on
        # its faces, which on a face through the axis are at R = 0, where e_R is 0/0)
        meta = {"quadrature_degree": disc.quadrature_degree if disc.quadrature_degree > 0 else 4,
                "quadrature_rule": "xiao_gimbutas"}
        dx = ufl.Measure("dx", domain=msh, metadata=meta)
        outer = np.unique(outer).astype(np.int32)
        tags = dolfinx.mesh.meshtags(msh, tdim - 1, outer, np.ones(outer.size, dtype=np.int32))
        ds = ufl.Measure("ds", domain=msh, subdomain_data=tags, metadata=meta)(1)
        cN = ufl.cofac(F) * ufl.FacetNormal(msh)
        Pi = density(F * Q, J, q) * dx + self.constants["gamma"] * ufl.sqrt(ufl.inner(cN, cN)) * ds
        v, dw = ufl.TestFunction(W), ufl.TrialFunction(W)
        residual = ufl.derivative(Pi, self.w, v)
        self.forms = {"F": fem.form(residual), "J": fem.form(ufl.derivative(residual, self.w, dw)),
                      "M": fem.form(ufl.inner(ufl.split(dw)[0], ufl.split(v)[0]) * dx),
                      "elastic": fem.form(density.elastic(F * Q) * dx), "area": fem.form(ufl.sqrt(ufl.inner(cN, cN)) * ds)}
        self.prefix, self._solvers, self._sampler = prefix, {}, (None,)

    # -- the periodic prolongation and the null vectors ----------------------------------------------------------
    def _periodic(self):
        """``P`` (full x free, SciPy): every displacement dof on ``Z = L`` is its twin on ``Z = 0`` (same component,
        same ``(X, Y)``)."""
        n = self.W.dofmap.index_map.size_local * self.W.dofmap.index_map_bs
        tol = 1e-8 * max(1.0, self.L)
        slave = np.full(n, -1, dtype=np.int64)
        for V, dofs in zip(self.spaces, self.components):
            x = V.tabulate_dof_coordinates()
            left, right = np.flatnonzero(np.abs(x[:, 2]) < tol), np.flatnonzero(np.abs(x[:, 2] - self.L) < tol)
            dist, j = cKDTree(x[left, :2]).query(x[right, :2])
            if left.size != right.size or (dist > 1e-10).any():
                raise RuntimeError("the dofs on Z = 0 and Z = L do not match")
            slave[dofs[right]] = dofs[left[j]]
        free = np.flatnonzero(slave < 0)
        index = np.full(n, -1, dtype=np.int64)
        index[free] = np.arange(free.size)
        rows = np.concatenate([free, np.flatnonzero(slave >= 0)])
        cols = np.concatenate([np.arange(free.size), index[slave[slave >= 0]]])
        self.n, self.free = n, free
        self.P = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(n, free.size))

    def null_vectors(self) -> np.ndarray:
        """The four null vectors of the periodic Hessian at an equilibrium (full space, columns): the translations
        along X, Y, Z and the rotation about the axis of the current configuration, ``e_Z x (X + u)``."""
        out = np.zeros((self.n, 4))
        for c in range(3):
            out[self.components[c], c] = 1.0
        current = self.nodes[:, :2] + np.column_stack([self.w.x.array[self.components[c]] for c in range(2)])
        out[self.components[0], 3] = -current[:, 1]
        out[self.components[1], 3] = current[:, 0]
        return out

    # -- parameters and states ----------------------------------------------------------------------------------
    def set_mu(self, mu: float) -> None:
        self.constants["mu"].value = float(mu)

    def set_gamma(self, gamma: float) -> None:
        self.constants["gamma"].value = float(gamma)

    def revolve(self, problem) -> None:
        """The state of the axisymmetric ``problem`` (an ``AxonProblem`` on the same cell, one process) revolved about
        the axis: ``u_R(Z, R)`` and ``u_Z(Z, R)`` at every P2 node, ``q`` at every cell's centroid; and its parameters."""
        if abs(problem.domain.length - self.L) > 1e-12 * self.L or not problem.domain.periodic:
            raise ValueError("the axisymmetric state must be on the same periodic cell")
        if problem.disc.imperfection != self.disc.imperfection:
            raise ValueError(f"the axisymmetric state has the imperfection {problem.disc.imperfection:g}, this cell "
                             f"{self.disc.imperfection:g}: the reference configurations must be the same")
        uZ, uR = _evaluate(problem.w.sub(0).collapse(), self._planar(self.nodes)).T
        R = np.hypot(self.nodes[:, 0], self.nodes[:, 1])
        cos, sin = (np.divide(self.nodes[:, c], R, out=np.zeros_like(R), where=R > 0) for c in (0, 1))
        arr = self.w.x.array
        for c, values in enumerate((uR * cos, uR * sin, uZ)):
            arr[self.components[c]] = values
        centroids = self._centroids()
        arr[self.pressure] = _evaluate(problem.w.sub(1).collapse(), self._planar(centroids))
        self.w.x.scatter_forward()
        self.set_mu(float(problem.mu.value))
        self.set_gamma(float(problem.gamma.value))

    def _centroids(self) -> np.ndarray:
        """The centroids of the cells, in the order of the pressure dofs."""
        V = self.W.sub(1).collapse()[0]
        return V.tabulate_dof_coordinates()

    @staticmethod
    def _planar(x) -> np.ndarray:
        """3-D points as the axisymmetric mesh's ``(Z, R, 0)``."""
        return np.column_stack([x[:, 2], np.hypot(x[:, 0], x[:, 1]), np.zeros(len(x))])

    # -- Newton and the eigenproblem ----------------------------------------------------------------------------
    def _solver(self, size: int) -> LDLSolver:
        if size not in self._solvers:
            self._solvers[size] = LDLSolver(self.comm, f"{self.prefix}{len(self._solvers)}_", OPTIONS_3D)
        return self._solvers[size]

    def pins(self) -> np.ndarray:
        """Four displacement dofs whose zero removes the null vectors from Newton's steps (free columns of ``P``):
        ``u_X, u_Y, u_Z`` at the axis node on ``Z = 0`` (the translations) and ``u_Y`` at ``(X, Y, Z) = (1, 0, 0)``
        (the rotation).  At an equilibrium the reactions there vanish (the residual is orthogonal to the null
        vectors), so the pinned solution is the periodic one."""
        def node(X, Y):
            return int(np.argmin(np.hypot(self.x0[:, 0] - X, self.x0[:, 1] - Y) + np.abs(self.x0[:, 2])))
        axis, rim = node(0.0, 0.0), node(1.0, 0.0)
        full = [self.components[c][axis] for c in range(3)] + [self.components[1][rim]]
        column = np.full(self.n, -1, dtype=np.int64)
        column[self.free] = np.arange(self.free.size)
        return column[np.array(full)]

    def residual_norm(self) -> float:
        """``|P^T F|``, the periodic residual's norm."""
        return float(np.linalg.norm(self.P.T @ _vector(self.forms["F"])))

    def equilibrate(self, atol: float = 1e-9, max_iterations: int = 25, line_search: int = 10, log=None) -> list:
        """Newton's method on the periodic 3-D problem, the null vectors removed by ``pins``, with a backtracking
        line search on ``|P^T F|`` (at most ``line_search`` halvings), to ``|P^T F| <= atol max(1, mu, Gamma)``; returns
        the residual norms.  ``RuntimeError`` if it does not converge."""
        scale = max(1.0, float(self.constants["mu"].value), float(self.constants["gamma"].value))
        keep = np.setdiff1d(np.arange(self.free.size), self.pins())
        Pk = self.P[:, keep]
        history = []
        for _ in range(max_iterations):
            r = self.P.T @ _vector(self.forms["F"])
            history.append(float(np.linalg.norm(r)))
            if log is not None:
                log(f"3-D Newton: |F| = {history[-1]:.3e}")
            if history[-1] <= atol * scale:
                return history
            A = to_petsc((Pk.T @ to_scipy(self.forms["J"]) @ Pk).tocsr())
            A.setOption(PETSc.Mat.Option.SYMMETRIC, True)
            solver = self._solver(A.getSize()[0])
            solver.factorize(A)
            rhs, sol = A.createVecRight(), A.createVecRight()
            rhs.setArray(-r[keep])
            solver.solve(rhs, sol)
            step, x0 = Pk @ sol.getArray(), self.w.x.array.copy()
            for t in 0.5 ** np.arange(line_search + 1):  # backtracking on |P^T F|
                self.w.x.array[:] = x0 + t * step
                self.w.x.scatter_forward()
                if self.residual_norm() < (1 - 1e-4 * t) * history[-1]:
                    break
            A.destroy()
        raise RuntimeError(f"the 3-D Newton did not converge in {max_iterations} iterations (|F| = {history})")

    def spectrum(self, n: int = 8, tol: float = 1e-10, shift: float | None = None) -> Spectrum3D:
        """The ``n`` smallest eigenvalues of the periodic Hessian with the L2 mass, without the four null vectors
        (``null_vectors``: the eigenvectors within an M-angle of 60 degrees of their span are dropped), their azimuthal
        content, and the exact number of negative ones: the inertia of ``A - shift B`` (``shift`` just below 0, so that
        the null vectors are not singular: default ``-1e-8 max(1, mu, Gamma)``, the scale of the stresses) less the
        pressure unknowns."""
        if shift is None:
            shift = -1e-8 * max(1.0, float(self.constants["mu"].value), float(self.constants["gamma"].value))
        M = to_scipy(self.forms["M"])
        A = (self.P.T @ to_scipy(self.forms["J"]) @ self.P).tocsr()
        B = (self.P.T @ M @ self.P).tocsr()
        S = to_petsc((A - shift * B).tocsr())
        S.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        Ap, Bp = to_petsc(A), to_petsc(B)
        solver = self._solver(A.shape[0])
        solver.factorize(S)
        negative = solver.inertia()[0] - self.pressure.size
        phase = self._phase_field()
        want = max(n, negative + 1) + 4 + (phase is not None)
        vals, vecs = nearest_eigenvalues(solver, Bp, self.comm, n=want, tol=tol, ncv=max(2 * want + 1, 24), vectors=True,
                                         shift=shift, operator=Ap)
        full = [self.P @ v for v in vecs]
        T = self.null_vectors()
        Q = np.linalg.cholesky(T.T @ (M @ T))
        keep = []
        for f in full:  # the M-norm of the projection on span(T), against the norm of f
            c = np.linalg.solve(Q, T.T @ (M @ f))
            keep.append(c @ c < 0.25 * (f @ (M @ f)))
        vals, full = vals[np.array(keep, dtype=bool)], [f for f, k in zip(full, keep) if k]
        phase_value = None
        if phase is not None and len(vals):
            Mp = M @ phase
            overlaps = [abs(f @ Mp) / math.sqrt(abs(f @ (M @ f)) * abs(phase @ Mp)) for f in full]
            j = int(np.argmax(overlaps))
            if overlaps[j] > 0.5:
                phase_value = float(vals[j])
                vals, full = np.delete(vals, j), full[:j] + full[j + 1:]
                negative -= phase_value < shift
        S.destroy(), Ap.destroy(), Bp.destroy()
        return Spectrum3D(vals, negative, [self.azimuthal_content(f) for f in full], phase_value)

    def _phase_field(self):
        """``du/dZ`` of a beaded state at the P2 nodes (full space); None on a straight one."""
        arr = self.w.x.array
        uR = np.hypot(arr[self.components[0]], arr[self.components[1]])
        if np.ptp(uR[np.isclose(np.hypot(self.x0[:, 0], self.x0[:, 1]), 1.0)]) < 1e-6:
            return None
        out = np.zeros(self.n)
        u = self.w.sub(0)
        for c in range(3):
            f = fem.Function(self.spaces[c])
            f.interpolate(fem.Expression(ufl.grad(u)[c, 2], self.spaces[c].element.interpolation_points))
            out[self.components[c]] = f.x.array
        return out

    def azimuthal_content(self, vector, n_theta: int = 16, n_z: int = 16, n_r: int = 8) -> dict:
        """The fraction of the field ``vector`` (full space) in each azimuthal number: its cylindrical components
        ``(u_R, u_Theta, u_Z)`` at ``n_z x n_r x n_theta`` points (uniform in Z and Theta, mid-intervals in R), weighted
        by ``R``, Fourier-transformed in Theta; keys ``"0"`` (u_R, u_Z at m = 0), ``"torsion"`` (u_Theta at m = 0),
        ``"1"``, ..., ``str(n_theta // 2)``."""
        key = (n_theta, n_z, n_r)
        if self._sampler[0] != key:  # the grid, its cells and the displacement space, once
            Z = (np.arange(n_z) + 0.5) * self.L / n_z
            R = (np.arange(n_r) + 0.5) / n_r
            T = 2 * math.pi * np.arange(n_theta) / n_theta
            zz, rr, tt = np.meshgrid(Z, R, T, indexing="ij")
            rr = rr * Imperfection(self.disc.imperfection, self.mode.k).factor(zz)  # on the imperfect reference
            points = np.column_stack([(rr * np.cos(tt)).ravel(), (rr * np.sin(tt)).ravel(), zz.ravel()])
            V, dofs = self.W.sub(0).collapse()
            self._sampler = (key, points, _locate(self.mesh, points), fem.Function(V), np.asarray(dofs), R, tt)
        _, points, cells, f, dofs, R, tt = self._sampler
        f.x.array[:] = np.asarray(vector)[dofs]
        values = f.eval(points, cells).reshape(n_z, n_r, n_theta, 3)
        c, s = np.cos(tt), np.sin(tt)
        uR = values[..., 0] * c + values[..., 1] * s
        uT = -values[..., 0] * s + values[..., 1] * c
        uZ = values[..., 2]
        weight = np.sqrt(R)[None, :, None]
        spectra = [np.abs(np.fft.rfft(weight * g, axis=2)) ** 2 for g in (uR, uT, uZ)]
        power = {str(m): float(sum(sp_[..., m].sum() for sp_ in spectra)) for m in range(1, n_theta // 2 + 1)}
        power["0"] = float(spectra[0][..., 0].sum() + spectra[2][..., 0].sum())
        power["torsion"] = float(spectra[1][..., 0].sum())
        total = sum(power.values()) or 1.0
        return {key: value / total for key, value in power.items()}

    def energy(self) -> float:
        """The energy of the cell, elastic plus ``Gamma`` times the current outer area (``2 pi`` times the axisymmetric
        energy per radian on a revolved state)."""
        gamma = float(self.constants["gamma"].value)
        area = float(fem.assemble_scalar(self.forms["area"])) if gamma else 0.0
        return float(fem.assemble_scalar(self.forms["elastic"])) + gamma * area


def _vector(form) -> np.ndarray:
    """The assembled linear ``form`` as a numpy array (one process)."""
    b = dolfinx.fem.petsc.assemble_vector(form)
    out = b.getArray().copy()
    b.destroy()
    return out


def _locate(msh, points) -> np.ndarray:
    """The cell of ``msh`` holding each of ``points`` (N x 3); a point on the boundary is found within 1e-9."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    tree = dolfinx.geometry.bb_tree(msh, msh.topology.dim, padding=1e-9)
    cells = dolfinx.geometry.compute_colliding_cells(msh, dolfinx.geometry.compute_collisions_points(tree, points), points)
    index = np.array([cells.links(i)[0] if len(cells.links(i)) else -1 for i in range(len(points))], dtype=np.int32)
    if (index < 0).any():
        raise RuntimeError(f"{(index < 0).sum()} points lie outside the mesh (the first at {points[index < 0][0]})")
    return index


def _evaluate(f, points) -> np.ndarray:
    """``f`` (a collapsed DOLFINx function) at ``points`` (N x 3): one row per point (squeezed for a scalar)."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    return f.eval(points, _locate(f.function_space.mesh, points)).reshape(len(points), -1).squeeze()
