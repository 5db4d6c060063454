"""The fully non-linear axisymmetric axon on DOLFINx (paper Sec. IV).

Domain ``(Z, R) in (0, L) x (0, 1)`` (``x[0] = Z``, ``x[1] = R``), periodic in
``Z``; displacement ``u = (u_Z, u_R)`` in P2, pressure in P0.  In the reference
cylindrical basis::

    F = [[1 + du_R/dR, du_R/dZ, 0], [du_Z/dR, 1 + du_Z/dZ, 0], [0, 0, 1 + u_R/R]]   (R, Z, Theta)

and, with ``Fe = F Fa^-1`` (``Fa^-1 = diag(la^2, 1/la, 1/la)`` in the cortex, ``I``
in the axoplasm), the Lagrangian per radian is::

    Pi(u, p) = int [ mu/2 (tr(Fe^T Fe) - 3) - p (det F - 1) ] R dR dZ,

whose first variation is the residual and second the Jacobian (UFL
derivatives).  The pressure is ``p = p_base(R; mu) + q`` with the exact base
pressure of eq. (9) and ``q`` the P0 unknown, so that the straight axon is a
discrete solution (no O(h^2) drift of the base state).  Constraints: ``u_R = 0`` on the axis,
``u_Z = 0`` on the cross-section ``Z = 0`` (and so ``Z = L``), periodicity in Z; the total length is
fixed by periodicity over a fixed period.  The ``u_Z`` constraint removes the rigid translation
and the phase of the pattern (the periodic problem is invariant under axial shifts of the
beads, whose zero mode would make the Jacobian singular on the bifurcated branch): it restricts
the problem to deformations mirror-symmetric about ``Z = 0``, as the beading branch is, so the
stability counts only such modes (an antisymmetric mode, e.g. ``sin 2kZ``, would not be seen).  The residual is affine in ``mu``:
``F = F_0 + mu F_1``, so ``dF/dmu = F_1``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import dolfinx_solver  # noqa: F401  (loads libmpi before dolfinx)
import basix.ufl
import dolfinx
import dolfinx.fem.petsc
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI
from petsc4py import PETSc

from ..io import atomic_write_text
from .periodic import PeriodicReduction

__all__ = ["AxonFEM", "FEMParams"]


@dataclass(frozen=True)
class FEMParams:
    """Discretisation: ``h`` maximum cell diameter, imperfection amplitude, quadrature degree."""

    rho: float
    lambda_a: float
    k: float
    h: float = 0.0354
    imperfection: float = 2.5e-5
    quadrature_degree: int = 4
    augmentation: float = 1.0  # kappa = augmentation * mu in the augmented Lagrangian (see _forms)

    @property
    def length(self) -> float:
        return 2.0 * math.pi / self.k


def collapse(sub):
    """``(V, dofs)``: the collapsed subspace and its dofs in the parent space, as an index array."""
    V, m = sub.collapse()
    return V, np.asarray(m[0] if len(m) == 1 and np.ndim(m[0]) else m)


def build_mesh(comm, p: FEMParams):
    """Structured triangles, a grid line on ``R = rho``, cell diameter ``<= h``.

    Cells are right triangles of sides ``dz, dr`` with ``sqrt(dz^2 + dr^2) <= h``
    and ``dz ~ dr``; the imperfection ``R -> R (1 + A cos(k Z))`` is applied to
    the coordinates.
    """
    d = p.h / math.sqrt(2.0)
    n_in = max(1, math.ceil(p.rho / d))
    n_out = max(1, math.ceil((1.0 - p.rho) / d))
    nz = 2 * max(1, math.ceil(p.length / d / 2))  # even: a vertex at Z = L/2
    ny = n_in + n_out
    msh = mesh.create_rectangle(comm, [np.array([0.0, 0.0]), np.array([p.length, 1.0])], [nz, ny], mesh.CellType.triangle,
                                diagonal=mesh.DiagonalType.right)
    x = msh.geometry.x
    s = x[:, 1] * ny  # grid index along R
    x[:, 1] = np.where(s <= n_in, s / n_in * p.rho, p.rho + (s - n_in) / n_out * (1.0 - p.rho))
    x[:, 1] *= 1.0 + p.imperfection * np.cos(p.k * x[:, 0])
    return msh


class _FactorisedInverse:
    """PETSc python preconditioner applying ``A^-1`` with an already factorised direct solver."""

    def __init__(self, ksp):
        self.ksp = ksp

    def apply(self, pc, x, y):
        self.ksp.solve(x, y)


class AxonFEM:
    """Mixed P2/P0 discretisation with periodic reduction and Newton solver."""

    #: chord (frozen-Jacobian) iterations go on while the residual falls by at least this factor
    chord_rate = 0.3


    def __init__(self, params: FEMParams, comm=MPI.COMM_WORLD, petsc_prefix: str = "axon_"):
        self.p = params
        self.comm = comm
        self.mesh = msh = build_mesh(comm, params)
        P2 = basix.ufl.element("Lagrange", msh.basix_cell(), 2, shape=(2,))
        P0 = basix.ufl.element("DG", msh.basix_cell(), 0)
        self.W = W = fem.functionspace(msh, basix.ufl.mixed_element([P2, P0]))
        self.w = fem.Function(W)
        self.mu = fem.Constant(msh, PETSc.ScalarType(1.0))
        # cortex indicator (cell-wise), from the reference cell midpoints
        Q = fem.functionspace(msh, ("DG", 0))
        self.chi = fem.Function(Q)
        self.chi.interpolate(lambda x: (x[1] > params.rho * (1 + params.imperfection * np.cos(params.k * x[0]))).astype(float))
        self._forms()
        self._constraints()
        self._solver_setup(petsc_prefix)
        self.n_pressure = msh.topology.index_map(msh.topology.dim).size_global

    # -- forms -------------------------------------------------------------------------------
    def _kinematics(self, u):
        x = ufl.SpatialCoordinate(self.mesh)
        R = x[1]
        g = ufl.grad(u)
        F_RR, F_RZ, F_ZR, F_ZZ, F_TT = 1 + g[1, 1], g[1, 0], g[0, 1], 1 + g[0, 0], 1 + u[1] / R
        return R, (F_RR, F_RZ, F_ZR, F_ZZ, F_TT)

    def _psi(self, u, chi, la):
        """``tr(Fe^T Fe) - 3`` with ``Fa^-1 = diag(la^2, 1/la, 1/la)`` where ``chi = 1``."""
        _, (F_RR, F_RZ, F_ZR, F_ZZ, F_TT) = self._kinematics(u)
        a = 1 + chi * (la**4 - 1)  # factor on the R column of F
        b = 1 + chi * (la**-2 - 1)  # factor on the Z and Theta columns
        return a * (F_RR**2 + F_ZR**2) + b * (F_RZ**2 + F_ZZ**2 + F_TT**2) - 3

    def _forms(self):
        u, q = ufl.split(self.w)
        R, (F_RR, F_RZ, F_ZR, F_ZZ, F_TT) = self._kinematics(u)
        J = (F_RR * F_ZZ - F_RZ * F_ZR) * F_TT
        chi, la = self.chi, self.p.lambda_a
        psi = self._psi(u, chi, la)
        meta = {"quadrature_degree": self.p.quadrature_degree} if self.p.quadrature_degree > 0 else {}
        dx = ufl.Measure("dx", domain=self.mesh, metadata=meta)
        stiff = 1 + chi * (self.mu - 1)
        # p = p_base(R; mu) + q: the exact base pressure (eq. 9) plus the P0 unknown q, so that
        # the reference configuration solves the discrete problem up to quadrature error
        A = (la**6 - 1) / la**2
        p1 = chi * (A * ufl.ln(R) + la**4) + (1 - chi) * A * math.log(self.p.rho)
        p = (1 - chi) + self.mu * p1 + q
        self.elastic_energy = 0.5 * stiff * psi * R * dx
        # augmented Lagrangian: (kappa/2) (J - 1)^2 with kappa = c mu vanishes on the exact solution
        # (J = 1 pointwise) and removes the spurious modes that P2/P0 admits when the large pressure
        # of the compressed axoplasm (p ~ 0.9 mu >> mu_i) meets fields isochoric only cell by cell.
        # c = 0 gives up to 54 negative eigenvalues after onset (h = 0.1); c = 0.5 ... 10 none. Larger c
        # stiffens the discrete problem: c = 1 converges in fewer, larger steps than c = 10, with
        # Delta r(2000) nearer the fine-mesh value (benchmarks/bench_continuation.py, issue 3 note)
        c = self.p.augmentation
        Pi = self.elastic_energy + (0.5 * c * self.mu * (J - 1) ** 2 - p * (J - 1)) * R * dx
        v = ufl.TestFunction(self.W)
        dw = ufl.TrialFunction(self.W)
        F = ufl.derivative(Pi, self.w, v)
        self.F_form = fem.form(F)
        self.J_form = fem.form(ufl.derivative(F, self.w, dw))
        self.dF_dmu_form = fem.form(ufl.derivative((0.5 * chi * psi + 0.5 * c * (J - 1) ** 2 - p1 * (J - 1)) * R * dx, self.w, v))
        self.energy_form = fem.form(self.elastic_energy)
        self.volume_change_form = fem.form((J - 1) ** 2 * R * dx)
        du_, _ = ufl.split(dw)
        v_, _ = ufl.split(v)
        self.M_form = fem.form(ufl.inner(du_, v_) * R * dx)


    # -- constraints ---------------------------------------------------------------------------
    def _constraints(self):
        W, L = self.W, self.p.length
        comps, dirichlet = [], []
        for c in range(2):
            Vc, _ = W.sub(0).sub(c).collapse()
            wd, vd = fem.locate_dofs_geometrical((W.sub(0).sub(c), Vc), lambda x: np.isclose(x[0], 0.0) | np.isclose(x[0], L))
            coords = Vc.tabulate_dof_coordinates()[vd]
            comps.append((wd, coords))
            if c == 1:  # u_R = 0 on the axis
                dirichlet.append(fem.locate_dofs_geometrical((W.sub(0).sub(1), Vc), lambda x: np.isclose(x[1], 0.0))[0])
            else:  # u_Z = 0 on the cross-section Z = 0: no rigid translation, no phase drift (module docstring)
                dirichlet.append(fem.locate_dofs_geometrical(
                    (W.sub(0).sub(0), Vc), lambda x: np.isclose(x[0], 0.0))[0])
        self.red = PeriodicReduction(W, comps, np.concatenate(dirichlet), L)
        # vertices on the outer surface and on the interface (mesh vertices, not mid-edge P2 nodes)
        self._curves = {name: self._vertex_dofs(R0) for name, R0 in (("outer", 1.0), ("interface", self.p.rho))}

    def _vertex_dofs(self, R0):
        """Owned (u_Z, u_R) dofs and reference (Z, R) of the mesh vertices on ``R = R0 (1 + A cos kZ)``."""
        W = self.W
        n_owned = W.dofmap.index_map.size_local * W.dofmap.index_map_bs
        verts = {(round(a, 9), round(b, 9)) for a, b in self.mesh.geometry.x[:, :2]}
        out = []
        for c in range(2):
            Vc, m = collapse(W.sub(0).sub(c))
            xv = Vc.tabulate_dof_coordinates()
            on = np.isclose(xv[:, 1], R0 * (1.0 + self.p.imperfection * np.cos(self.p.k * xv[:, 0])), atol=1e-10)
            idx = [i for i in np.flatnonzero(on) if (round(xv[i, 0], 9), round(xv[i, 1], 9)) in verts and m[i] < n_owned]
            idx = sorted(idx, key=lambda i: xv[i, 0])
            out.append((m[idx], xv[idx, :2]))
        (dz, xz), (dr, xr) = out
        assert np.allclose(xz, xr)
        return dz, dr, xz

    def _solver_setup(self, prefix):
        self.J = dolfinx.fem.petsc.create_matrix(self.J_form)
        self.Fvec = dolfinx.fem.petsc.create_vector(self.W)
        self.dx_full = dolfinx.fem.petsc.create_vector(self.W)
        self.ksp = PETSc.KSP().create(self.comm)
        self.ksp.setOptionsPrefix(prefix)
        opts = PETSc.Options()
        # LDL^T (symmetric indefinite) factorisation: its inertia counts the unstable directions
        for key, val in {"ksp_type": "preonly", "pc_type": "cholesky", "pc_factor_mat_solver_type": "mumps",
                         "mat_mumps_icntl_14": 200, "mat_mumps_icntl_24": 1}.items():
            opts[prefix + key] = val
        self.ksp.setFromOptions()

    # -- assembly and solve -------------------------------------------------------------------
    def residual(self):
        with self.Fvec.localForm() as f:
            f.set(0.0)
        dolfinx.fem.petsc.assemble_vector(self.Fvec, self.F_form)
        self.Fvec.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        return self.red.reduce_vector(self.Fvec)

    def jacobian(self):
        self.J.zeroEntries()
        dolfinx.fem.petsc.assemble_matrix(self.J, self.J_form)
        self.J.assemble()
        A = self.red.reduce_matrix(self.J, "J")
        A.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        return A

    def solve(self, mu: float, atol: float = 1e-9, rtol: float = 1e-12, max_it: int = 25):
        """Newton's method at ``mu`` from the current state, with a backtracking line search on
        the residual norm; returns the number of iterations, raises ``RuntimeError`` on failure."""
        self.mu.value = mu
        r = self.residual()
        rn = r0 = r.norm()
        tol = max(atol * max(1.0, mu), rtol * r0)
        self._factor_stale = True
        if rn <= tol:
            return 0
        x = self.w.x.petsc_vec
        for it in range(1, max_it + 1):
            A = self.jacobian()
            self.ksp.setOperators(A)
            self._factor_stale = False
            dx_r = self.red.vector()
            self.ksp.solve(r, dx_r)
            if self.ksp.getConvergedReason() < 0:
                raise RuntimeError("linear solver failed")
            self.red.expand(dx_r, self.dx_full)
            step, x_old = 1.0, x.copy()
            for _ in range(8):
                x.waxpy(-step, self.dx_full, x_old)
                self.w.x.scatter_forward()
                r = self.residual()
                rn_new = r.norm()
                if np.isfinite(rn_new) and rn_new < (1.0 - 1e-4 * step) * rn:
                    break
                step *= 0.5
            else:
                raise RuntimeError(f"Newton line search failed (residual {rn:.3e})")
            rn = rn_new
            if rn <= tol:
                return it
        raise RuntimeError(f"Newton did not converge in {max_it} iterations (residual {rn:.3e})")

    def state_weights(self) -> np.ndarray:
        """Weights of the arclength norm: ``1/n_u`` on owned displacement dofs (the norm is the RMS
        displacement), 0 on pressures and ghosts."""
        if not hasattr(self, "_weights"):
            _, m = collapse(self.W.sub(0))
            w = np.zeros(self.w.x.array.size)
            w[m] = 1.0
            w[self.W.dofmap.index_map.size_local * self.W.dofmap.index_map_bs:] = 0.0
            self._weights = w / self.comm.allreduce(float(w.sum()))
        return self._weights

    def solve_arclength(self, x_n, s_n: float, tau_x, tau_s: float, delta: float, s_pred: float | None = None,
                        atol: float = 1e-9, max_it: int = 15):
        """Pseudo-arclength corrector from the current state (the predictor) in ``(x, s = log mu)``.

        Solves ``F(x, e^s) = 0`` with ``<w tau_x, x - x_n> + tau_s (s - s_n) = delta`` by Newton on
        the bordered system, eliminated by two solves with one factorisation:
        ``J a = F``, ``J b = dF/ds``, ``ds = (t.a - N)/(tau_s - t.b)``, ``dx = -a - b ds``, with
        ``t = P^T (w tau_x)``.  Returns ``(iterations, s)``; raises ``RuntimeError`` on failure.
        """
        comm, w = self.comm, self.state_weights()
        x = self.w.x.petsc_vec
        t_full = dolfinx.fem.petsc.create_vector(self.W)
        t_full.array[:] = (w * tau_x)[: t_full.array.size]
        t_r = self.red.vector()
        self.red.P.multTranspose(t_full, t_r)
        s = s_n + delta * tau_s if s_pred is None else s_pred

        def constraint(s_):
            local = float(np.dot(w * tau_x, self.w.x.array - x_n))
            return comm.allreduce(local) + tau_s * (s_ - s_n) - delta

        def merit(s_):
            self.mu.value = math.exp(s_)
            r_ = self.residual()
            n_ = constraint(s_)
            return r_, n_, math.hypot(r_.norm(), n_)

        r, N, m = merit(s)
        self._factor_stale = True
        refactor = True
        for it in range(1, max_it + 1):
            if refactor:  # chord iterations: refactorise only when convergence slows down
                self.ksp.setOperators(self.jacobian())
                self._factor_stale = False
            a_r, b_r = self.red.vector(), self.red.vector()
            self.ksp.solve(r, a_r)
            g_s = self.parameter_derivative()
            g_s.scale(float(self.mu.value))
            self.ksp.solve(g_s, b_r)
            ds = (t_r.dot(a_r) - N) / (tau_s - t_r.dot(b_r))
            dx_r = a_r.copy()
            dx_r.axpy(ds, b_r)  # dx = -(a + b ds)
            self.red.expand(dx_r, self.dx_full)
            step, x_old, s_old = 1.0, x.copy(), s
            for _ in range(8):
                x.waxpy(-step, self.dx_full, x_old)
                self.w.x.scatter_forward()
                s = s_old + step * ds
                r_new, N_new, m_new = merit(s)
                if np.isfinite(m_new) and m_new < (1.0 - 1e-4 * step) * m:
                    break
                step *= 0.5
            else:
                if not refactor:  # a stale factorisation: retry this iteration with a fresh one
                    x_old.copy(x)
                    self.w.x.scatter_forward()
                    s = s_old
                    refactor = True
                    continue
                raise RuntimeError(f"arclength Newton line search failed (residual {m:.3e})")
            refactor = m_new > self.chord_rate * m or step < 1.0
            r, N, m = r_new, N_new, m_new
            if r.norm() <= atol * max(1.0, float(self.mu.value)) and abs(N) <= 1e-9 * max(1.0, abs(delta)):
                return it, s  # stability() uses the step's last factorisation (an iterate of this point)
        raise RuntimeError(f"arclength Newton did not converge in {max_it} iterations (residual {m:.3e})")

    # -- observables --------------------------------------------------------------------------
    def curve(self, name: str = "outer"):
        """Current ``(z, r)`` of the vertices of a reference curve, gathered on every rank, sorted by Z."""
        dz, dr, X = self._curves[name]
        a = self.w.x.array
        local = np.column_stack([X[:, 0], X[:, 0] + a[dz], X[:, 1] + a[dr]])
        allp = np.concatenate(self.comm.allgather(local))
        allp = allp[np.argsort(allp[:, 0], kind="stable")]
        return allp[:, 1:]

    def delta_r(self) -> float:
        """``max_Z r(1, Z) - min_Z r(1, Z)`` at the outer-surface mesh vertices."""
        r = self.curve("outer")[:, 1]
        return float(r.max() - r.min())

    def cortex_thickness(self):
        """Cortex thickness ``r_outer - r_interface`` at the bulge (max r) and at the neck (min r)."""
        out, inner = self.curve("outer"), self.curve("interface")
        t = out[:, 1] - inner[:, 1]
        return float(t[np.argmax(out[:, 1])]), float(t[np.argmin(out[:, 1])])

    def write_xdmf(self, path):
        """Displacement (interpolated to P1) and pressure ``q`` of the current state, for ParaView."""
        from dolfinx.io import XDMFFile

        V1 = fem.functionspace(self.mesh, ("Lagrange", 1, (2,)))
        u1 = fem.Function(V1, name="displacement (u_Z, u_R)")
        u1.interpolate(self.w.sub(0).collapse())
        q = self.w.sub(1).collapse()
        q.name = "pressure perturbation q"
        path = Path(path)
        tmp = path.with_name(f".{path.stem}.tmp.xdmf")
        with XDMFFile(self.comm, str(tmp), "w") as f:
            f.write_mesh(self.mesh)
            f.write_function(u1, float(self.mu.value))
            f.write_function(q, float(self.mu.value))
        if self.comm.rank == 0:  # the .h5 first, then the .xdmf that refers to it by name
            text = tmp.read_text().replace(tmp.with_suffix(".h5").name, path.with_suffix(".h5").name)
            os.replace(tmp.with_suffix(".h5"), path.with_suffix(".h5"))
            atomic_write_text(path, text)
            tmp.unlink()

    def energy(self) -> float:
        return self.comm.allreduce(fem.assemble_scalar(self.energy_form), op=MPI.SUM)

    def reference_energy(self) -> float:
        from ..model import reference_energy

        return reference_energy(self.p.rho, self.p.lambda_a, float(self.mu.value), self.p.length)

    # -- continuation interface ---------------------------------------------------------------
    def observables(self) -> dict:
        bulge, neck = self.cortex_thickness()
        return {"delta_r": self.delta_r(), "energy_ratio": self.energy() / self.reference_energy(),
                "cortex_bulge": bulge, "cortex_neck": neck}

    def stability(self):
        """``(smallest eigenvalues, number of negative eigenvalues)`` of the last Newton Jacobian
        (factorised afresh if Newton took no iteration at this state)."""
        if getattr(self, "_factor_stale", True):
            self.ksp.setOperators(self.jacobian())
            self.ksp.setUp()
            self._factor_stale = False
        n_neg = self.negative_eigenvalues()
        return self.smallest_eigenvalues(), n_neg

    def get_state(self) -> np.ndarray:
        return self.w.x.array.copy()

    def set_state(self, x: np.ndarray):
        self.w.x.array[:] = x
        self.w.x.scatter_forward()

    def parameter_derivative(self):
        """``dF/dmu`` reduced (the residual is affine in mu)."""
        vec = dolfinx.fem.petsc.create_vector(self.W)
        with vec.localForm() as f:
            f.set(0.0)
        dolfinx.fem.petsc.assemble_vector(vec, self.dF_dmu_form)
        vec.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        return self.red.reduce_vector(vec)

    def negative_eigenvalues(self) -> int:
        """Number of negative eigenvalues of the constrained Hessian at the last factorisation.

        By Sylvester's law of inertia the saddle-point matrix [K B^T; B 0] has exactly
        (number of pressure unknowns) more negative eigenvalues than K on ker B; MUMPS's
        LDL^T factorisation of the Newton Jacobian gives its inertia at no extra cost.
        """
        nneg = self.ksp.getPC().getFactorMatrix().getInertia()[0]
        return int(nneg) - self.n_pressure

    def smallest_eigenvalues(self, n: int = 2, tol: float = 1e-8, ncv: int = 8):
        """Eigenvalues nearest 0 of the Hessian on the incompressible subspace (sorted).

        ``[K B^T; B 0] x = sigma [M 0; 0 0] x`` (reduced by the constraints), by SLEPc
        shift-and-invert at 0 with the Newton solver's LDL^T factorisation reused (the
        Jacobian of the last Newton iterate) through a shell preconditioner, so that SLEPc
        never resets the Newton solver (that would discard MUMPS's symbolic analysis and
        triple the cost of the next factorisation).  The pressure block makes the infinite
        eigenvalues invisible (purification on).  ``M`` is the R-weighted L2 mass of the
        displacement.
        """
        from slepc4py import SLEPc

        if not hasattr(self, "_M"):  # constant: assembled and reduced once
            M_full = dolfinx.fem.petsc.assemble_matrix(self.M_form)
            M_full.assemble()
            self._M = self.red.reduce_matrix(M_full, "M")
        M = self._M
        A = self.ksp.getOperators()[0]
        eps = SLEPc.EPS().create(self.comm)
        eps.setOperators(A, M)
        eps.setProblemType(SLEPc.EPS.ProblemType.GHEP)
        eps.setPurify(True)
        eps.setDimensions(n, ncv)
        eps.setTarget(0.0)
        eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_MAGNITUDE)
        st = eps.getST()
        st.setType(SLEPc.ST.Type.SINVERT)
        st.setShift(0.0)
        st.setMatMode(SLEPc.ST.MatMode.SHELL)
        ksp = PETSc.KSP().create(self.comm)
        ksp.setType("preonly")
        pc = ksp.getPC()
        pc.setType("python")
        pc.setPythonContext(_FactorisedInverse(self.ksp))
        st.setKSP(ksp)
        eps.setTolerances(tol, 200)
        eps.solve()
        nconv = min(n, eps.getConverged())
        vals = np.array([eps.getEigenvalue(i).real for i in range(nconv)])
        order = np.argsort(vals)
        if nconv:
            vr = A.createVecRight()
            eps.getEigenvector(int(order[0]), vr)
            full = dolfinx.fem.petsc.create_vector(self.W)
            self.red.expand(vr, full)
            self._critical = full.array.copy()
        eps.destroy()
        ksp.destroy()
        return vals[order]

    def critical_mode(self) -> np.ndarray:
        """Displacement part of the eigenvector of the smallest eigenvalue last computed, scaled
        to max |u_R| = 1 (the pressure part is dropped: Newton recovers it)."""
        v = np.zeros_like(self.w.x.array)
        v[: self._critical.size] = self._critical
        _, m1 = collapse(self.W.sub(0).sub(1))
        peak = self.comm.allreduce(float(np.max(np.abs(v[m1]))), op=MPI.MAX)
        _, mu_ = collapse(self.W.sub(0))
        out = np.zeros_like(v)
        out[mu_] = v[mu_] / peak
        return out
