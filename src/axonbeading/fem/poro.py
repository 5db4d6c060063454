"""The poroelastic axoplasm in time (issue 23): between the undrained (instantaneous) and the drained (long-time) axon.

docs/derivations.md, "The poroelastic axoplasm in time".  In the reference configuration ``(Z, R)``, per radian:

* equilibrium ``Div P = 0``, ``P = dW/dF - p J F^-T`` in both layers: ``W`` the network's ``W_net`` (``Lambda``,
  ``mu_i = 1``; ``constitutive.network_energy``) in the axoplasm, the active neo-Hookean cortex as in ``forms``;
  ``p`` the pore pressure in the axoplasm, the incompressibility multiplier in the cortex;
* the water's balance ``dJ/dt + Div Q = 0``, Darcy ``Q = -kappa J C^-1 Grad p`` in the axoplasm; the cortex holds no
  water (``kappa = 0``) and stays incompressible (``J = 1``);
* a depolymerising network (``depolymerisation``, ``damage.Depolymerisation``): ``W_net`` times ``m(t)``, the modulus
  in units of its initial value, evaluated at the end of each step (backward Euler), or where a damage shape ``H(Z)``
  localises it, ``1 - H(Z) (1 - m(t))``; the base state is unchanged (docs/derivations.md, "A network depolymerising
  in time");
* an osmotic bath (``bath = dpi``, docs/derivations.md, "An osmotic bath"): from ``t = 0+`` the axoplasm's water
  crosses the interface ``R = rho`` (the cortex, which holds none, and the membrane) at the rate
  ``Q . N = ell (p - p_b)`` per unit reference area, ``p_b = p_w + dpi`` the bath's potential, ``ell`` the membrane's
  conductance (``membrane``); without a bath no water crosses it;

Backward Euler from the last state ``w_n``: with the tests ``(v, q)`` of ``(u, p)`` the residual is

    d/dw [ int (W(F) - p (J - 1)) R dx + Gamma area + P0 int_{R=1} u_R R dS ] . (v, q)
      + int_axoplasm [ (J_n - 1) q - dt kappa J C^-1 Grad p . Grad q ] R dx - dt ell int_{R=rho} (p - p_b) q R dS,

i.e. the Lagrangian of ``forms`` (without its augmentation) plus, in the pressure rows of the axoplasm, the old
volume and the Darcy flux: ``-(J - J_n) - dt Div-weak(Q)``, the balance times ``-dt``.  ``dt -> 0`` is the undrained
axon (``J = J_n``), ``dt -> infinity`` the drained one (``Grad p = 0``).  The pressure is ``p = p_base(R) + p_h``:
``p_base`` the exact base state (``BaseState.pore_pressure`` in the axoplasm, ``cortex_pressure`` in the cortex), so
that the straight axon is an exact discrete solution at all times.  ``pressure="jump"`` (default): ``p_h`` is two P1
fields, one on the closed axoplasm and one on the closed cortex, free to differ at ``R = rho`` (the pore pressure and
the cortex's multiplier are different physical fields: the interface carries the jump of their perturbations, and no
water crosses it); ``"continuous"``: one P1 field over the whole domain (Taylor-Hood everywhere; the jump at the
interface is then approximated by a layer one cell wide).  Displacements are P2 (Taylor-Hood in each layer).

The Jacobian (``ufl.derivative``) is not symmetric (the flux depends on ``u``): MUMPS LU.  The stepping is generic
(``continuation.timestep.march``): the problem gives the step's residual and solves in ``dt``.
"""

from __future__ import annotations

import math

import basix.ufl
import dolfinx.fem.petsc
import dolfinx.mesh
import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from ..basestate import BaseState
from ..constitutive import active_metric, lame_lambda, network_energy
from ..model import Axon
from . import constraints
from .forms import Density, Discretisation, kinematics, surface_area
from .geometry import Domain, Imperfection, build_mesh
from .observables import SurfaceCurves, delta_r
from .solver import LDLSolver

__all__ = ["LU_OPTIONS", "PRESSURES", "PoroProblem"]

#: MUMPS LU: the step's Jacobian is not symmetric.
LU_OPTIONS = {"ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps", "mat_mumps_icntl_14": 200,
              "mat_mumps_icntl_7": 2}

#: The pressure discretisations (see the module).
PRESSURES = ("jump", "continuous")


class PoroProblem:
    """A poroelastic axoplasm (``poisson = nu``, permeability ``kappa``) in an active cortex, marched in time.

    Build it with ``PoroProblem.cell`` (the axon's periodic cell) or ``PoroProblem.cylinder`` (a homogeneous
    poroelastic cylinder, the consolidation check).  The time-step protocol of ``continuation.timestep``:
    ``residual(dt)``, ``factorize(dt)``, ``solve``, ``accept(dt)``, ``get_state``/``set_state``, ``observables``.
    """

    def __init__(self, msh, rho: float, metric, mu: float, gamma: float, poisson: float, *, kappa: float = 1.0,
                 period: float | None = None, drained: bool = False, axial_fixed: bool = False, traction: float = 0.0,
                 pressure: str = "jump", quadrature_degree: int = 4, imperfection: Imperfection | None = None,
                 depolymerisation=None, sliding_ends: float | None = None, where=None, bath: float | None = None,
                 membrane: float = 1.0, prefix: str = "poro_"):
        """On the mesh ``msh`` of ``(Z, R)`` in ``[0, L] x [0, 1]`` (the cortex ``R > rho``; ``rho = 1``: none), with
        the cortex metric ``metric``, ``mu``, ``gamma`` and the network's ``poisson``.  ``period``: ``Z = L`` tied to
        ``Z = 0`` (every field) and ``u_Z = 0`` on ``Z = 0``; ``axial_fixed``: ``u_Z = 0`` everywhere instead;
        ``drained``: ``p = p_base`` on ``R = 1`` (where the core reaches it; no flux otherwise); ``traction``: a dead
        radial pressure on ``R = 1``; ``imperfection``: applied to the mesh after everything located on it;
        ``depolymerisation``: the network's modulus in time (``damage.Depolymerisation``; None: constant); ``where``: the
        damage shape ``H(Z)`` that localises it (a ``damage.DamageProfile``, its ``damage``; None: everywhere);
        ``sliding_ends``: the length ``L`` of a tethered axon, ``u_Z = 0`` on ``Z = 0`` and ``Z = L``; ``bath``: the
        osmotic step ``dpi`` of a bath the axoplasm exchanges water with through ``R = rho`` (None: no exchange),
        ``membrane`` the conductance ``ell`` of that exchange."""
        if pressure not in PRESSURES:
            raise ValueError(f"pressure must be one of {', '.join(PRESSURES)}, got {pressure!r}")
        from ..parameters import PARAMETERS

        kappa, poisson = PARAMETERS["kappa"].check(kappa), PARAMETERS["poisson"].check(poisson)
        if bath is not None:
            bath, membrane = PARAMETERS["osmotic"].check(bath), PARAMETERS["membrane"].check(membrane)
            if rho >= 1.0:
                raise ValueError("an osmotic bath needs a cortex (rho < 1): the water crosses R = rho")
        self.mesh, self.comm, self.rho = msh, msh.comm, float(rho)
        self.pressure_kind, self.time = pressure, 0.0
        self.depolymerisation = depolymerisation
        msh.topology.create_connectivity(msh.topology.dim - 1, msh.topology.dim)
        P2 = basix.ufl.element("Lagrange", msh.basix_cell(), 2, shape=(2,))
        P1 = basix.ufl.element("Lagrange", msh.basix_cell(), 1)
        self.W = W = fem.functionspace(msh, basix.ufl.mixed_element([P2, P1, P1]))
        self.chi = fem.Function(fem.functionspace(msh, ("DG", 0)))  # the cortex indicator, on the unperturbed mesh
        self.chi.interpolate(lambda x: (x[1] > rho).astype(float))
        self.disp = constraints.Displacement(W)
        self.pressures = [constraints.collapse(W.sub(i)) for i in (1, 2)]  # (V, dofs) of p_axoplasm, p_cortex
        self.red = self._reduction(period, drained, axial_fixed, sliding_ends)
        self.curves = SurfaceCurves(self.disp, {"outer": 1.0, "interface": min(rho, 1.0)}, self.comm)
        self._axis_pressure = self._locate_pressure(lambda x: np.isclose(x[1], 0.0) & np.isclose(x[0], 0.0))
        # the interface's facets (the bath's exchange), on the unperturbed mesh
        interface = dolfinx.mesh.locate_entities(msh, msh.topology.dim - 1, lambda x: np.isclose(x[1], rho))
        if imperfection is not None:
            imperfection.apply(msh)
            self.curves.record()
        outer = dolfinx.mesh.locate_entities_boundary(msh, msh.topology.dim - 1, lambda x: np.isclose(x[1], 1.0, atol=1e-6)
                                                      if imperfection is None else np.isclose(x[1], imperfection.factor(x[0])))
        self.bath, self.membrane = bath, membrane
        self._forms(metric, mu, gamma, poisson, kappa, traction, quadrature_degree, outer, where, interface)
        self.solver = LDLSolver(self.comm, prefix, LU_OPTIONS)
        self.J = dolfinx.fem.petsc.create_matrix(self.J_form)
        self._F = dolfinx.fem.petsc.create_vector(W)
        self._dx = dolfinx.fem.petsc.create_vector(W)
        # the residual's scale (Newton's absolute tolerance): the stresses, mu in the cortex, the load in the cylinder
        self.scale = abs(traction) if traction else max(1.0, mu)

    # -- construction ---------------------------------------------------------------------------
    @classmethod
    def cell(cls, axon: Axon, domain: Domain, disc: Discretisation | None = None, kappa: float = 1.0,
             pressure: str = "jump", comm=None, prefix: str = "poro_", depolymerisation=None, bath: float | None = None,
             membrane: float = 1.0) -> PoroProblem:
        """The periodic cell ``domain`` of ``axon`` (``axon.poisson`` the network's, ``axon.mu`` set: the initial
        stiffness ratio) with the cosine imperfection of ``disc``; no water crosses ``R = 1`` (the cortex holds none)
        unless a ``bath`` (the osmotic step) exchanges it through the membrane (conductance ``membrane``)."""
        disc = Discretisation() if disc is None else disc
        if axon.poisson is None or axon.mu is None:
            raise ValueError("the poroelastic axon needs the network's Poisson ratio (poisson) and mu")
        if not domain.periodic:
            raise ValueError("PoroProblem.cell takes a periodic cell (Domain.cell)")
        msh = build_mesh(MPI.COMM_WORLD if comm is None else comm, axon.rho, domain, disc.h, disc.cortex_cells)
        self = cls(msh, axon.rho, active_metric(axon.lambda_theta, axon.lambda_z), axon.mu, axon.gamma, axon.poisson,
                   kappa=kappa, period=domain.length, pressure=pressure, quadrature_degree=disc.quadrature_degree,
                   imperfection=Imperfection(disc.imperfection, domain.k) if disc.imperfection else None,
                   depolymerisation=depolymerisation, bath=bath, membrane=membrane, prefix=prefix)
        self.axon, self.domain = axon, domain
        return self

    @classmethod
    def tethered(cls, axon: Axon, length: float, disc: Discretisation | None = None, k: float | None = None,
                 kappa: float = 1.0, depolymerisation=None, where=None, comm=None, prefix: str = "poro_",
                 bath: float | None = None, membrane: float = 1.0) -> PoroProblem:
        """A tethered axon of ``length`` (sliding ends, ``Domain.tethered``) with the imperfection of ``disc`` along
        ``cos(k Z)`` (default: every wave ``cos(n pi Z/L)`` the ends allow up to ``n pi/L = 3``, each of that
        amplitude, so that no wave starts from round-off), its network depolymerising (``depolymerisation``) where
        ``where`` (a ``damage.DamageProfile``) says; no water crosses its surface or its ends (unless a ``bath``:
        ``cell``)."""
        disc = Discretisation() if disc is None else disc
        if axon.poisson is None or axon.mu is None:
            raise ValueError("the poroelastic axon needs the network's Poisson ratio (poisson) and mu")
        domain = Domain.tethered(length)
        if k is None:
            k = tuple(n * math.pi / length for n in range(1, max(2, math.ceil(3.0 * length / math.pi)) + 1))
        msh = build_mesh(MPI.COMM_WORLD if comm is None else comm, axon.rho, domain, disc.h, disc.cortex_cells)
        self = cls(msh, axon.rho, active_metric(axon.lambda_theta, axon.lambda_z), axon.mu, axon.gamma, axon.poisson,
                   kappa=kappa, sliding_ends=length, pressure="jump", quadrature_degree=disc.quadrature_degree,
                   imperfection=Imperfection(disc.imperfection, k) if disc.imperfection else None,
                   depolymerisation=depolymerisation, where=where, bath=bath, membrane=membrane, prefix=prefix)
        self.axon, self.domain = axon, domain
        return self

    @classmethod
    def cylinder(cls, poisson: float, h: float, length: float | None = None, traction: float = 1e-4, kappa: float = 1.0,
                 comm=None, prefix: str = "cyl_") -> PoroProblem:
        """A homogeneous poroelastic cylinder ``R <= 1`` (no cortex), axially constrained (``u_Z = 0``), drained at
        ``R = 1`` (``p = 0``), under the dead radial pressure ``traction`` from ``t = 0+`` (Terzaghi's step load, in a
        cylinder: ``linear.consolidation``).  A strip of ``length`` along Z (default: one column of cells; the
        solution does not depend on Z)."""
        length = h / math.sqrt(2.0) if length is None else length
        n = max(1, math.ceil(1.0 / (h / math.sqrt(2.0))))
        nz = max(1, math.ceil(length / (h / math.sqrt(2.0))))
        comm = MPI.COMM_WORLD if comm is None else comm
        msh = dolfinx.mesh.create_rectangle(comm, [np.array([0.0, 0.0]), np.array([length, 1.0])], [nz, n],
                                            dolfinx.mesh.CellType.triangle, diagonal=dolfinx.mesh.DiagonalType.right)
        return cls(msh, 1.0, (1.0, 1.0, 1.0), 1.0, 0.0, poisson, kappa=kappa, drained=True, axial_fixed=True,
                   traction=traction, prefix=prefix)

    def _locate_pressure(self, marker, which: int = 0) -> np.ndarray:
        sub = self.W.sub(1 + which)
        return fem.locate_dofs_geometrical((sub, self.pressures[which][0]), marker)[0]

    def _reduction(self, period, drained, axial_fixed, sliding_ends=None):
        d, rho, tol = self.disp, self.rho, 1e-9
        fixed = [constraints.axis(d)]
        if axial_fixed:
            fixed.append(d.locate(0, lambda x: np.full(x.shape[1], True))[0])
        elif period is not None:
            fixed.append(constraints.section(d, 0.0))
        elif sliding_ends is not None:
            fixed += [constraints.section(d, 0.0), constraints.section(d, float(sliding_ends))]
        # each pressure field lives on its layer's closed domain: its dofs elsewhere are fixed (they enter no cell)
        if self.pressure_kind == "jump":
            fixed.append(self._locate_pressure(lambda x: x[1] > rho + tol, 0))
            fixed.append(self._locate_pressure(lambda x: (x[1] < rho - tol) | (rho >= 1.0), 1))
        else:  # one continuous field: the axoplasm's, over the whole domain
            fixed.append(self._locate_pressure(lambda x: np.full(x.shape[1], True), 1))
        if drained:  # p = p_base (the drained outer surface)
            fixed.append(self._locate_pressure(lambda x: np.isclose(x[1], 1.0), 0))
        components = []
        if period is not None:
            L = period
            components = constraints.periodic_faces(d, L)
            for i, (V, _) in enumerate(self.pressures):
                wd, vd = fem.locate_dofs_geometrical((self.W.sub(1 + i), V),
                                                     lambda x: np.isclose(x[0], 0.0) | np.isclose(x[0], L))
                components.append((wd, V.tabulate_dof_coordinates()[vd]))
        self.period = period
        return constraints.Reduction(self.W, components, np.concatenate(fixed), 1.0 if period is None else period)

    def _forms(self, metric, mu, gamma, poisson, kappa, traction, quadrature_degree, outer, where=None, interface=()):
        msh, W, chi = self.mesh, self.W, self.chi
        const = lambda value: fem.Constant(msh, PETSc.ScalarType(value))
        self.constants = {"mu": const(mu), "gamma": const(gamma), "dt": const(1.0), "kappa": const(kappa),
                          "traction": const(traction), "modulus": const(self.modulus(0.0)),
                          "bath": const(self.bath or 0.0), "membrane": const(self.membrane)}
        mu_c, gamma_c, dt, kappa_c, traction_c = (self.constants[n] for n in ("mu", "gamma", "dt", "kappa", "traction"))
        self.Lambda = lame_lambda(poisson)
        self.w, self.w_n = fem.Function(W), fem.Function(W)
        u, p_a, p_c = ufl.split(self.w)
        R = ufl.SpatialCoordinate(msh)[1]
        F, J = kinematics(u, R)
        _, J_n = kinematics(ufl.split(self.w_n)[0], R)
        base = BaseState(self.rho, tuple(metric), mu_c, gamma_c)
        self.base_pressure = (1 - chi) * base.pore_pressure() + chi * base.cortex_pressure(R, log=ufl.ln)
        split = chi if self.pressure_kind == "jump" else 0.0
        p = self.base_pressure + (1 - split) * p_a + split * p_c
        density = Density(self.rho, metric, chi, R, mu_c, gamma_c, augmentation=0.0)
        # the blended cortex energy, and in the axoplasm the network's (its modulus m(t), or 1 - H(Z)(1 - m), times W_net)
        modulus = self.constants["modulus"]
        if where is not None:
            from .forms import UFL

            modulus = 1.0 - where.damage(ufl.SpatialCoordinate(msh)[0], UFL) * (1.0 - modulus)
        W_net = modulus * network_energy(F, J, self.Lambda, ufl.ln)
        W_el = density.elastic(F) + (1 - chi) * (W_net - density.elastic(F))
        meta = {"quadrature_degree": quadrature_degree} if quadrature_degree > 0 else {}
        dx = ufl.Measure("dx", domain=msh, metadata=meta)
        facets = np.unique(np.asarray(outer, dtype=np.int32))
        tags = dolfinx.mesh.meshtags(msh, msh.topology.dim - 1, facets, np.ones(facets.size, dtype=np.int32))
        ds = ufl.Measure("ds", domain=msh, subdomain_data=tags, metadata=meta)(1)
        Pi = (W_el - p * (J - 1)) * R * dx + gamma_c * surface_area(u, msh, ds) + traction_c * u[1] * R * ds
        v, dw = ufl.TestFunction(W), ufl.TrialFunction(W)
        q = ufl.split(v)[1]
        Finv = ufl.inv(F)
        mobility = kappa_c * J * Finv * Finv.T  # kappa J C^-1
        def grad3(f):
            g = ufl.grad(f)
            return ufl.as_vector([g[1], 0, g[0]])
        flow = (1 - chi) * ((J_n - 1) * q - dt * ufl.inner(mobility * grad3(p_a), grad3(q))) * R * dx
        if self.bath is not None:  # the membrane's flux ell (p - p_b), p - p_b = p_a - dpi (p_base is p_w there)
            facets = np.unique(np.asarray(interface, dtype=np.int32))
            itags = dolfinx.mesh.meshtags(msh, msh.topology.dim - 1, facets, np.full(facets.size, 2, dtype=np.int32))
            dS = ufl.Measure("dS", domain=msh, subdomain_data=itags, metadata=meta)(2)
            ell, dpi = self.constants["membrane"], self.constants["bath"]
            flow -= dt * ell * (p_a("+") - dpi) * q("+") * R("+") * dS
        residual = ufl.derivative(Pi, self.w, v) + flow
        self.F_form = fem.form(residual)
        self.J_form = fem.form(ufl.derivative(residual, self.w, dw))
        self._history = ufl.derivative(residual, self.w_n, dw)  # d residual / d w_n (growth_rates; compiled there)
        axoplasm = (1 - chi) * R
        self._volume = {name: fem.form(form * dx) for name, form in {
            "axoplasm": axoplasm, "cortex": chi * R, "water": (J - 1) * axoplasm,
            "water_moved": ufl.max_value(J - 1, 0.0) * axoplasm,
            "axoplasm_dJ2": (J - 1) ** 2 * axoplasm, "cortex_dJ2": (J - 1) ** 2 * chi * R}.items()}
        self._sizes = {name: self._integral(name) for name in ("axoplasm", "cortex")}
        # J at the three Gauss points of each cell of the axoplasm (its range: how far the network swells and drains;
        # interior points: F_TT = 1 + u_R/R is 0/0 on the axis)
        tdim = msh.topology.dim
        cells = np.arange(msh.topology.index_map(tdim).size_local, dtype=np.int32)
        self._core_cells = cells[chi.x.array[cells] < 0.5]
        self._J_gauss = fem.Expression(J, np.array([[1 / 6, 1 / 6], [2 / 3, 1 / 6], [1 / 6, 2 / 3]]))

    # -- the time-step protocol -------------------------------------------------------------------
    def get_state(self) -> np.ndarray:
        return self.w.x.array.copy()

    def set_state(self, x: np.ndarray) -> None:
        self.w.x.array[:] = x
        self.w.x.scatter_forward()

    def residual_scale(self, dt: float) -> float:
        return self.scale

    def _assemble_reduced(self, form):
        with self._F.localForm() as f:
            f.set(0.0)
        dolfinx.fem.petsc.assemble_vector(self._F, form)
        self._F.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        return self.red.reduce_vector(self._F)

    def modulus(self, t: float) -> float:
        """The network's modulus ``m(t) = mu_i(t)/mu_i(0)`` (1 without a depolymerisation)."""
        return 1.0 if self.depolymerisation is None else self.depolymerisation.modulus(t)

    def _at(self, dt: float, t: float) -> None:
        """The step's constants: ``dt`` and the modulus at the time ``t``."""
        self.constants["dt"].value = dt
        self.constants["modulus"].value = self.modulus(t)

    def residual(self, dt: float):
        """The residual of the step ``dt`` from the last state (backward Euler: the modulus at its end)."""
        self._at(dt, self.time + dt)
        return self._assemble_reduced(self.F_form)

    def norm(self, r) -> float:
        return r.norm()

    def jacobian(self, dt: float, t: float | None = None):
        """The step's Jacobian (the modulus at ``t``, default the step's end)."""
        self._at(dt, self.time + dt if t is None else t)
        self.J.zeroEntries()
        dolfinx.fem.petsc.assemble_matrix(self.J, self.J_form)
        self.J.assemble()
        return self.red.reduce_matrix(self.J, "J")

    def factorize(self, dt: float) -> None:
        self.solver.factorize(self.jacobian(dt))

    def solve(self, r) -> np.ndarray:
        x_r = self.red.vector()
        self.solver.solve(r, x_r)
        self.red.expand(x_r, self._dx)
        with self._dx.localForm() as loc:
            return loc.array.copy()

    def accept(self, dt: float) -> None:
        """The current state becomes the last one (``w_n``); the time advances by ``dt``."""
        self.w_n.x.array[:] = self.w.x.array
        self.w_n.x.scatter_forward()
        self.time += dt

    def restore(self, state: np.ndarray, t: float) -> None:
        """Back at an accepted state ``state`` (the current and the last one) at the time ``t`` (a resume)."""
        self.set_state(state)
        self.w_n.x.array[:] = self.w.x.array
        self.w_n.x.scatter_forward()
        self.time = float(t)

    def set_load(self, traction: float) -> None:
        self.constants["traction"].value = traction

    def set_bath(self, dpi: float) -> None:
        """The bath's osmotic step (the problem must have been built with a ``bath``)."""
        if self.bath is None:
            raise ValueError("this problem has no bath: build it with bath=dpi")
        self.bath = float(dpi)
        self.constants["bath"].value = self.bath

    # -- the linearised growth -------------------------------------------------------------------------
    def growth_rates(self, n: int = 6, sigma=1.0) -> np.ndarray:
        """The ``n`` growth rates ``s`` nearest ``sigma`` of perturbations ``exp(s t) phi`` of the current state, taken as
        an equilibrium of the time-continuous problem (SciPy on one process, SLEPc on several).  ``sigma`` may be a
        sequence: the union of the rates nearest each (``leading_growth_rate`` probes a ladder of them).

        Backward Euler is ``R(w; w_n, dt) = C(w) - (H(w) - H(w_n)) - dt D(w)``: ``C`` the mechanics and the cortex's
        constraint, ``H`` the axoplasm's volume ``int (J - 1) q``, ``D`` its Darcy flux and the membrane's (the last two
        in the axoplasm's pressure rows only, which may be divided by ``dt``).  Linearised, ``(C' - D') phi = s H' phi``
        with ``H' = dR/dw_n`` and ``C' - D' = dR/dw`` at ``dt = 1`` plus ``H'``.  Sorted by decreasing real part, without
        the neutral mode of the water content, ``|s| < 1e-9`` (closed axons: ``s = 0`` exactly, the constant pressure
        test makes ``int (J - 1)`` a conserved quantity and a uniform swelling at another water content is a drained
        equilibrium too; with a bath that mode relaxes and is not neutral)."""
        import scipy.sparse as sp
        import scipy.sparse.linalg as spla

        if isinstance(self._history, ufl.Form):
            self._history = fem.form(self._history)
        if self.comm.size > 1:
            return self._sorted_rates(self._growth_rates_slepc(n, np.atleast_1d(sigma)))

        def scipy_matrix(A):
            indptr, indices, values = A.getValuesCSR()
            return sp.csr_matrix((values, indices, indptr), shape=A.getSize())

        H = dolfinx.fem.petsc.assemble_matrix(self._history)
        H.assemble()
        Hr = scipy_matrix(self.red.reduce_matrix(H, "H"))
        A = scipy_matrix(self.jacobian(1.0, self.time)) + Hr  # the network's modulus of the current time
        found = []
        start = np.random.default_rng(0).standard_normal(A.shape[0])  # ARPACK's start: fixed, so that a run repeats itself
        for shift in np.atleast_1d(sigma):
            lu = spla.splu((A - shift * Hr).tocsc())
            op = spla.LinearOperator(A.shape, matvec=lambda x, lu=lu: lu.solve(Hr @ x), dtype=float)
            nu = spla.eigs(op, k=n + 1, which="LM", return_eigenvectors=False, ncv=max(2 * n + 1, 20), v0=start)
            found.extend(shift + 1.0 / nu)
        return self._sorted_rates(found)

    @staticmethod
    def _sorted_rates(found) -> np.ndarray:
        """By decreasing real part, without the water content's neutral mode (``|s| < 1e-9``), one copy of a rate found
        from several shifts."""
        s = np.array(found)
        s = s[np.abs(s) > 1e-9]
        s = s[np.argsort(-s.real)]
        keep = np.ones(s.size, dtype=bool)
        for i in range(1, s.size):
            keep[i] = np.min(np.abs(s[i] - s[:i][keep[:i]])) > 1e-8 * max(1.0, abs(s[i]))
        return s[keep]

    def _growth_rates_slepc(self, n: int, shifts) -> list:
        """``growth_rates`` on several processes: SLEPc's shift-and-invert on ``(A - sigma H')^-1 H'`` (a non-Hermitian
        generalized problem, MUMPS LU), the same pencil as the SciPy route of one process."""
        from slepc4py import SLEPc

        H = dolfinx.fem.petsc.assemble_matrix(self._history)
        H.assemble()
        Hr = self.red.reduce_matrix(H, "H").copy()
        A = self.jacobian(1.0, self.time).copy()
        A.axpy(1.0, Hr, structure=PETSc.Mat.Structure.DIFFERENT_NONZERO_PATTERN)
        found = []
        for shift in shifts:
            eps = SLEPc.EPS().create(self.comm)
            eps.setOperators(A, Hr)
            eps.setProblemType(SLEPc.EPS.ProblemType.GNHEP)
            eps.setDimensions(n + 1, max(2 * n + 1, 20))
            eps.setTarget(float(shift))
            eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_MAGNITUDE)
            eps.setTolerances(1e-12, 500)
            st = eps.getST()
            st.setType(SLEPc.ST.Type.SINVERT)
            st.setShift(float(shift))
            ksp = st.getKSP()
            ksp.setType("preonly")
            pc = ksp.getPC()
            pc.setType("lu")
            pc.setFactorSolverType("mumps")
            eps.solve()
            found.extend(complex(eps.getEigenvalue(i)) for i in range(eps.getConverged()))
            eps.destroy()
        return found

    #: the shifts ``leading_growth_rate`` probes: the rates span the diffusive -1/(drainage time) to the undrained
    #: threshold's infinity
    SHIFTS = (0.3, 3.0, 30.0, 300.0, 3000.0)

    def leading_growth_rate(self, n: int = 4) -> float:
        """The largest real growth rate found from the shifts ``SHIFTS`` (``growth_rates``): nearest one shift only,
        a fast unstable mode can hide behind slow diffusive ones (at mu = 340 the three rates nearest 0.3 are all
        negative)."""
        return float(self.growth_rates(n, self.SHIFTS)[0].real)

    # -- measurements ----------------------------------------------------------------------------------
    def _integral(self, name) -> float:
        return self.comm.allreduce(fem.assemble_scalar(self._volume[name]), op=MPI.SUM)

    def curve(self, name: str = "outer") -> np.ndarray:
        return self.curves.curve(self.w.x.array, name)

    def observables(self) -> dict:
        """``delta_r`` (the beading amplitude), ``modulus`` (the network's, ``m(t)``), ``water`` (``int (J - 1)`` over
        the axoplasm: 0 while no water leaves), ``water_moved`` (``int max(J - 1, 0)`` over the axoplasm, a fraction of
        its volume: the water gathered where it swells, the bulges, which the drained parts lost), ``dJ_axoplasm``,
        ``dJ_cortex`` (RMS of ``J - 1`` in each layer), ``p_axis`` (the pore pressure's perturbation on the axis at
        ``Z = 0``), ``J_min``, ``J_max`` (``J`` at the Gauss points of the axoplasm's cells)."""
        out = {"delta_r": delta_r(self.curve("outer")), "modulus": self.modulus(self.time), "water": self._integral("water"),
               "water_moved": self._integral("water_moved") / self._sizes["axoplasm"] if self._sizes["axoplasm"] > 0 else 0.0}
        for layer in ("axoplasm", "cortex"):
            size = self._sizes[layer]
            out[f"dJ_{layer}"] = math.sqrt(self._integral(f"{layer}_dJ2") / size) if size > 0 else 0.0
        J = self._J_gauss.eval(self.mesh, self._core_cells)
        out["J_min"] = self.comm.allreduce(float(J.min(initial=np.inf)), op=MPI.MIN)
        out["J_max"] = self.comm.allreduce(float(J.max(initial=-np.inf)), op=MPI.MAX)
        values = self.w.x.array[self._axis_pressure]
        out["p_axis"] = self.comm.allreduce(float(values[0]) if values.size else -np.inf, op=MPI.MAX)
        return out

    def pore_pressure(self, which: int = 0):
        """``(R, Z, p_h)`` of the pressure dofs of the axoplasm (``which = 0``) or of the cortex (1), owned ones."""
        V, dofs = self.pressures[which]
        n_owned = V.dofmap.index_map.size_local
        X = V.tabulate_dof_coordinates()[:n_owned]
        return X[:, 1], X[:, 0], self.w.x.array[dofs[:n_owned]]

    def radial_displacement(self, R0: float = 1.0) -> np.ndarray:
        """``u_R`` at the vertices of the curve ``R = R0`` (``"outer"`` for 1)."""
        curve = self.curve("outer" if R0 == 1.0 else "interface")
        return curve[:, 1] - R0
