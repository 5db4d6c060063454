"""The finite-element axon as a continuation problem (``continuation.ContinuationProblem``).

Composes the parts: ``geometry`` (domain, mesh, imperfection), ``forms`` (one Lagrangian),
``constraints`` (axis, section or ends, periodicity, by a prolongation ``P``), ``solver``
(MUMPS LDL^T), ``eigen`` (inertia, SLEPc), ``observables`` and ``output``.  The engine sees
reduced PETSc vectors as opaque residuals and state-space numpy arrays (the local part of the
mixed function, ghosts included) as states and corrections.

Constraints by domain: a periodic cell ties ``Z = L`` to ``Z = 0`` and fixes ``u_Z = 0`` on the
section ``Z = 0`` (translation and phase; mirror-symmetric modes only); a tethered axon has
sliding ends ``u_Z = 0`` at ``Z = 0, L`` (no phase mode: the ends pin the pattern); both
have ``u_R = 0`` on the axis.
"""

from __future__ import annotations

import functools

import numpy as np

import basix.ufl
import dolfinx.fem.petsc
import dolfinx.mesh
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from ..basestate import BaseState
from ..continuation import Parameter, Stability
from ..model import Axon
from . import constraints
from .eigen import nearest_eigenvalues, unstable_directions
from .forms import AxonForms, Discretisation, modulus_field
from .geometry import Domain, Imperfection, build_mesh
from .observables import SurfaceCurves, assemble_energy, cortex_thickness, delta_r
from .output import write_xdmf
from .solver import LDLSolver

__all__ = ["AxonProblem"]


#: The parameters an axon can be continued in: the stiffness ratio (log scale) and the surface tension (linear).
PARAMETERS = {"mu": Parameter("mu", scale="log"), "gamma": Parameter("gamma", scale="linear"),
              "mu_damaged": Parameter("mu_damaged", scale="log"), "front": Parameter("front", scale="linear")}

#: The second parameters of a two-parameter problem (``continuation.fold``, ``continuation.branchpoint``): those the forms
#: hold as constants on a fixed mesh (``rho`` and ``k`` change the mesh).
SECOND_PARAMETERS = {"gamma": Parameter("gamma", scale="linear"), "lambda_a": Parameter("lambda_a", scale="linear"),
                     "mu": Parameter("mu", scale="log")}


class AxonProblem:
    """Mixed P2/P0 axisymmetric axon on ``domain``, continued in ``mu`` (log scale, default) or ``gamma`` (linear).

    The parameter that is not continued is the axon's (``Axon.gamma``; ``Axon.mu``, required
    when continuing in ``gamma``).  ``axoplasm_modulus``: a damage profile (``damage.DamageProfile``, its
    ``parameters()`` and the UFL field ``forms.modulus_field``) giving the axoplasm modulus ``mu_i(Z)``; its
    parameters can be continued too (``mu_damaged``, log scale; ``front``, linear).  Default: the unit.
    """

    #: the layout of branch.csv after the parameter: the observables and the engine's columns
    COLUMNS = ("delta_r", "energy_ratio", "min_eigenvalue", "stable", "negative_eigenvalues", "cortex_bulge", "cortex_neck",
               "newton_iterations", "step", "eigenvalues")

    def __init__(self, axon: Axon, domain: Domain, disc: Discretisation = Discretisation(), comm=None, prefix: str = "axon_",
                 parameter: str = "mu", axoplasm_modulus=None, mode_sign: int = 1, second: str | None = None):
        if parameter not in PARAMETERS:
            raise ValueError(f"parameter must be one of {', '.join(PARAMETERS)}, got {parameter!r}")
        if second is not None and (second not in SECOND_PARAMETERS or second == parameter):
            raise ValueError(f"second must be one of {', '.join(set(SECOND_PARAMETERS) - {parameter})}, got {second!r}")
        if second == "lambda_a" and axon.lambda_theta != axon.lambda_z:
            raise ValueError("the second parameter lambda_a needs an isotropic active strain (lambda_theta = lambda_z)")
        if parameter != "mu" and axon.mu is None:
            raise ValueError(f"continuing in {parameter} needs the stiffness ratio: set Axon.mu (--mu)")
        fields = {} if axoplasm_modulus is None else axoplasm_modulus.parameters()
        if parameter in ("mu_damaged", "front") and parameter not in fields:
            raise ValueError(f"continuing in {parameter} needs a damage profile that has it")
        self.parameter = PARAMETERS[parameter]
        self.columns = (parameter, *self.COLUMNS)
        self.axon, self.domain, self.disc = axon, domain, disc
        self.comm = comm = MPI.COMM_WORLD if comm is None else comm
        self.mesh = msh = build_mesh(comm, axon.rho, domain, disc.h, disc.cortex_cells)
        msh.topology.create_connectivity(msh.topology.dim - 1, msh.topology.dim)
        outer = dolfinx.mesh.locate_entities_boundary(msh, msh.topology.dim - 1, lambda x: np.isclose(x[1], 1.0))
        P2 = basix.ufl.element("Lagrange", msh.basix_cell(), 2, shape=(2,))
        P0 = basix.ufl.element("DG", msh.basix_cell(), 0)
        self.W = W = fem.functionspace(msh, basix.ufl.mixed_element([P2, P0]))
        # located on the unperturbed mesh: constraints, cortex indicator, surface curves
        self.chi = fem.Function(fem.functionspace(msh, ("DG", 0)))
        self.chi.interpolate(lambda x: (x[1] > axon.rho).astype(float))
        self.disp = constraints.Displacement(W)
        if mode_sign not in (1, -1):
            raise ValueError(f"mode_sign must be 1 or -1, got {mode_sign!r}")
        self.mode_sign = mode_sign
        L = domain.length
        self._corner = self.disp.locate(1, lambda x: np.isclose(x[0], L) & np.isclose(x[1], 1.0))[0]  # u_R at (L, 1)
        self.red = self._reduction()
        self.curves = SurfaceCurves(self.disp, {"outer": 1.0, "interface": axon.rho}, comm)
        if domain.periodic:
            Imperfection(disc.imperfection, domain.k).apply(msh)
            self.curves.record()
        elif disc.imperfection:
            raise ValueError("a tethered axon takes no cosine imperfection (imperfection = 0)")
        # a damaged axoplasm: the field mu_i(Z) and its continuable parameters (damage.DamageProfile)
        modulus = None if axoplasm_modulus is None else functools.partial(modulus_field, axoplasm_modulus)
        self.forms = AxonForms(W, axon, self.chi, outer, disc.quadrature_degree, disc.augmentation, modulus, fields,
                               variable_strain=second == "lambda_a")
        self.w = self.forms.w
        self.mu, self.gamma = self.forms.constants["mu"], self.forms.constants["gamma"]
        self.value = self.forms.constants[parameter]  # the continued parameter
        if second is not None:
            self.second = SECOND_PARAMETERS[second]
        self.solver = LDLSolver(comm, prefix)
        self.J = dolfinx.fem.petsc.create_matrix(self.forms.J)
        self._F = dolfinx.fem.petsc.create_vector(W)
        self._dx = dolfinx.fem.petsc.create_vector(W)
        M = dolfinx.fem.petsc.assemble_matrix(self.forms.M)
        M.assemble()
        self.M = self.red.reduce_matrix(M, "M")
        self.n_pressure = msh.topology.index_map(msh.topology.dim).size_global
        self._weights = self._arclength_weights()

    # -- parts ------------------------------------------------------------------------------
    def _reduction(self):
        W, L, d = self.W, self.domain.length, self.disp
        if self.domain.periodic:
            fixed = [constraints.axis(d), constraints.section(d, 0.0)]
            return constraints.Reduction(W, constraints.periodic_faces(d, L), np.concatenate(fixed), L)
        fixed = [constraints.axis(d), constraints.section(d, 0.0), constraints.section(d, L)]
        return constraints.Reduction(W, [], np.concatenate(fixed), L)

    def _arclength_weights(self) -> np.ndarray:
        """``1/n_u`` on owned displacement dofs (the arclength norm is the RMS displacement), 0 on pressures and ghosts."""
        w = np.zeros(self.w.x.array.size)
        w[self.disp.all_dofs] = 1.0
        w[self.W.dofmap.index_map.size_local * self.W.dofmap.index_map_bs:] = 0.0
        return w / self.comm.allreduce(float(w.sum()))

    @property
    def dofs(self) -> int:
        return self.W.dofmap.index_map.size_global

    # -- the continuation protocol ------------------------------------------------------------
    def get_state(self) -> np.ndarray:
        return self.w.x.array.copy()

    def set_state(self, x: np.ndarray) -> None:
        self.w.x.array[:] = x
        self.w.x.scatter_forward()

    def weights(self) -> np.ndarray:
        return self._weights

    def interpolate_from(self, other: "AxonProblem") -> None:
        """This problem's state set to ``other``'s (the same axon on another mesh of the same domain: a state found on
        a coarse mesh carried to a finer one), each field interpolated at this mesh's points: the P2 displacement at its
        nodes, the P0 pressure at the cell midpoints (the layers' interface is a mesh line of both).  One process."""
        cells = np.arange(self.mesh.topology.index_map(self.mesh.topology.dim).size_local, dtype=np.int32)
        for i in range(2):
            V_to, to_dofs = self.W.sub(i).collapse()
            V_from, from_dofs = other.W.sub(i).collapse()
            source, target = fem.Function(V_from), fem.Function(V_to)
            source.x.array[:] = other.w.x.array[from_dofs]
            target.interpolate_nonmatching(source, cells, fem.create_interpolation_data(V_to, V_from, cells, padding=1e-10))
            self.w.x.array[to_dofs] = target.x.array
        self.w.x.scatter_forward()

    def allreduce(self, value: float) -> float:
        return self.comm.allreduce(value)

    def residual_scale(self, value: float) -> float:
        """The residual scales like ``mu`` (the cortex stresses) and ``Gamma``: Newton's absolute tolerance follows them."""
        self.value.value = value
        return max(1.0, float(self.mu.value), float(self.gamma.value))

    def _assemble_reduced(self, form):
        vec = self._F
        with vec.localForm() as f:
            f.set(0.0)
        dolfinx.fem.petsc.assemble_vector(vec, form)
        vec.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        return self.red.reduce_vector(vec)

    def residual(self, value: float):
        self.value.value = value
        return self._assemble_reduced(self.forms.F)

    def norm(self, r) -> float:
        return r.norm()

    def jacobian(self, value: float):
        """The reduced Jacobian ``P^T J P`` at the current state."""
        self.value.value = value
        self.J.zeroEntries()
        dolfinx.fem.petsc.assemble_matrix(self.J, self.forms.J)
        self.J.assemble()
        A = self.red.reduce_matrix(self.J, "J")
        A.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        return A

    def factorize(self, value: float) -> None:
        if self.comm.size > 1:
            # petsc4py destroys a PETSc object shared by several processes that Python dropped (the reduced residuals
            # and parameter derivatives, the eigenvectors, SLEPc's spectral transforms) only at garbage_cleanup on its
            # communicator: without this they piled up, one reduced vector per evaluation, on the mesh's duplicate of
            # comm (cleaning up comm alone frees none of them).  Collective, as the factorisation is; serial frees at once.
            PETSc.garbage_cleanup(self.mesh.comm)
            PETSc.garbage_cleanup(self.comm)
        self.solver.factorize(self.jacobian(value))

    def _state(self, x_r) -> np.ndarray:
        """A reduced vector ``x_r`` as a state-space array (``P x_r``: the local part, ghosts included)."""
        self.red.expand(x_r, self._dx)
        with self._dx.localForm() as loc:
            return loc.array.copy()

    def solve(self, r) -> np.ndarray:
        x_r = self.red.vector()
        self.solver.solve(r, x_r)
        return self._state(x_r)

    def parameter_derivative(self, value: float):
        self.value.value = value
        return self._assemble_reduced(self.forms.dF[self.parameter.name])

    def pairing(self, r, dx: np.ndarray) -> float:
        """``r . dx``: the reduced residual ``r = P^T F`` applied to a state increment ``dx = P dx_r`` that satisfies the
        constraints, i.e. ``F . dx`` (the energy's derivative along ``dx``).  ``dx_r`` is ``P^T`` of ``dx`` with its
        periodic copies (the slave dofs) zeroed: every reduced dof has one master row of ``P``, of value 1."""
        n_owned = self.W.dofmap.index_map.size_local * self.W.dofmap.index_map_bs
        with self._dx.localForm() as loc:
            loc.array[:] = 0.0
            loc.array[:n_owned] = np.where(self.red.is_slave[:n_owned], 0.0, dx[:n_owned])
        dx_r = self.red.vector()
        self.red.P.multTranspose(self._dx, dx_r)
        return float(r.dot(dx_r))

    def observables(self) -> dict:
        outer, inner = self.curve("outer"), self.curve("interface")
        bulge, neck = cortex_thickness(outer, inner)
        return {"delta_r": delta_r(outer), "energy_ratio": self.energy() / self.reference_energy(),
                "cortex_bulge": bulge, "cortex_neck": neck}

    def inertia(self) -> int:
        """The number of unstable directions at the last factorisation (its inertia; no eigen solve)."""
        return unstable_directions(self.solver, self.n_pressure)

    def stability(self) -> Stability:
        """Inertia of the last factorisation and the two eigenvalues nearest 0, with the critical mode:
        the displacement part of the eigenvector of the smaller, scaled to ``max |u_R| = 1`` (Newton recovers the pressure;
        the whole vector is kept as ``eigenvector``).

        Its sign is fixed (an eigen solver's is arbitrary, and the two halves of a bifurcated branch may be different
        stable states, e.g. a bead or a neck at the growth-cone end of a damaged axon): ``u_R`` is ``+1`` where
        ``|u_R|`` is largest (the first bead forms where the mode is largest), or, when the two signs' largest values
        are equal to 1e-6, ``u_R > 0`` at ``(Z, R) = (L, 1)``; times ``mode_sign`` (-1: a neck there)."""
        n_neg = unstable_directions(self.solver, self.n_pressure)
        vals, vec = nearest_eigenvalues(self.solver, self.M, self.comm)
        mode = self.eigenvector = None
        if vec is not None:
            v = self._state(vec)
            self.eigenvector = v  # the whole eigenvector (pressure too), state layout: the null vector at a bifurcation
            top, bottom = (self.comm.allreduce(float(np.max(sgn * v[self.disp.dofs[1]], initial=-np.inf)), op=MPI.MAX)
                           for sgn in (1.0, -1.0))
            peak = max(top, bottom)
            if abs(top - bottom) > 1e-6 * peak:
                sign = 1.0 if top > bottom else -1.0
            else:
                corner = self.comm.allreduce(float(np.max(v[self._corner], initial=-np.inf)), op=MPI.MAX)
                sign = 1.0 if corner >= 0 else -1.0
            mode = np.zeros_like(v)
            mode[self.disp.all_dofs] = self.mode_sign * sign * v[self.disp.all_dofs] / peak
        return Stability(vals, n_neg, mode)

    def unstable_modes(self, count: int) -> list:
        """The eigenvectors (state layout, pressure too) of the ``count`` smallest eigenvalues of the last
        factorisation's Hessian, ascending (the optional protocol method ``continuation.defcon`` seeds its searches
        with: a branch bifurcating from an unstable state leaves along one of them).  One process."""
        _, vecs = nearest_eigenvalues(self.solver, self.M, self.comm, n=count, ncv=max(8, 3 * count + 2), vectors=True)
        out = []
        for vec in vecs or []:
            r = self.red.vector()
            r.setArray(vec)
            out.append(self._state(r))
        return out

    # -- measurements -------------------------------------------------------------------------
    def curve(self, name: str = "outer") -> np.ndarray:
        """Current ``(z, r)`` of the vertices of the outer surface or the interface (gathered, sorted by Z)."""
        return self.curves.curve(self.w.x.array, name)

    def delta_r(self) -> float:
        return delta_r(self.curve("outer"))

    def energy(self) -> float:
        """Energy per radian of the current state: elastic, plus ``Gamma`` times the current outer area."""
        elastic = assemble_energy(self.forms.elastic_energy, self.comm)
        gamma = float(self.gamma.value)
        return elastic + gamma * assemble_energy(self.forms.area, self.comm) if gamma else elastic

    def set_second(self, value: float) -> None:
        """The second parameter (``second=``) set to ``value``: the forms' constants (``lambda_a``: both stretches) and
        the axon the reference energy is of."""
        name, value = self.second.name, float(value)
        if name == "lambda_a":
            self.forms.set_strain(value, value)
            self.axon = self.axon.replace(lambda_a=value)
        else:
            self.forms.constants[name].value = value
            self.axon = self.axon.replace(**{name: value})

    def reference_energy(self) -> float:
        """Energy of the straight axon at the current parameters (``BaseState.reference_energy``)."""
        state = BaseState.of(self.axon.replace(gamma=float(self.gamma.value)), mu=float(self.mu.value))
        return state.reference_energy(self.domain.length)

    def write_xdmf(self, path, value: float):
        """The current fields to ``path``, labelled with the continued parameter's ``value`` at the state."""
        return write_xdmf(self.w, path, value, self.comm)
