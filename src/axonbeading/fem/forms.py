"""The weak forms of the axisymmetric axon, all derived from one Lagrangian (paper Sec. IV).

Displacement ``u = (u_Z, u_R)`` in P2, pressure unknown ``q`` in P0.  In the reference
cylindrical basis (R, Theta, Z)::

    F = [[1 + du_R/dR, 0, du_R/dZ], [0, 1 + u_R/R, 0], [du_Z/dR, 0, 1 + du_Z/dZ]],   J = det F,

and the Lagrangian per radian (``constitutive.strain_energy`` with the cortex indicator ``chi``
blending the layers: modulus ``1 + chi (mu - 1)``, metric ``1 + chi (B_a - 1)``)::

    Pi(u, q; mu, Gamma) = int [ W(F) + (c mu / 2) (J - 1)^2 - p (J - 1) ] R dR dZ + Gamma int_{R=1} r |F t| dZ,
    p = p_base(R; mu, Gamma) + q,

with ``p_base`` the exact base pressure (``BaseState``: ``C1`` in the axoplasm, ``mu (A log R +
B_RR) + Gamma`` in the cortex) and the surface energy of the tension on the current area, so that the straight axon is a discrete solution (``E_num/E_th = 1`` up
to quadrature error), and the augmented-Lagrangian term ``(c mu/2)(J - 1)^2``, zero with its
first variation on every isochoric state, which removes the spurious negative modes that
P2/P0 otherwise develops after onset under the axoplasm's large pressure (``p ~ 0.9 mu >> mu_i``;
``c = 0`` gives up to 54 negative eigenvalues at h = 0.1; ``c`` in [0.5, 10] none; ``c = 1`` the
default, measured in the issue 3 note).

Residual ``dPi/dw``, Jacobian ``d^2 Pi/dw^2`` (``ufl.derivative``) and the derivative of the
residual in every model parameter (``ufl.diff`` on the parameter as a ``ufl.variable``) come
from this one expression; the parameters are ``fem.Constant``s that the continuation sets.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import dolfinx.mesh
import ufl
from dolfinx import fem
from petsc4py import PETSc

from ..basestate import BaseState
from ..constitutive import AXOPLASM_METRIC, AXOPLASM_MODULUS, active_metric, strain_energy
from ..model import Axon
from ..parameters import DEFAULT_H

__all__ = ["Discretisation", "Density", "AxonForms", "UFL", "modulus_field", "mass_form", "parameter_derivative"]


@dataclass(frozen=True)
class Discretisation:
    """``h`` (largest cell diameter; default ``parameters.DEFAULT_H``, the paper's mesh ``paper.PAPER_H``), imperfection amplitude,
    quadrature degree, augmentation ``c`` (0: the paper's plain P2/P0), ``cortex_cells``: at least this many cells across the
    cortex (``geometry.build_mesh``).  Default (None): 4 on meshes with ``h <= DEFAULT_H`` (the thin cortex's
    radial resolution dominates their onset error: rho = 0.9, h = 0.1, k = 0.6, the onset -7.9e-5 off the linear one
    with 2, +4.5e-6 with 4, for 13 % more dofs), 2 on the coarser quick-look meshes (the rule before issue 11, where
    4 would make cells up to 14 times longer than thick)."""

    h: float = DEFAULT_H
    imperfection: float = 2.5e-5
    quadrature_degree: int = 4
    augmentation: float = 1.0
    cortex_cells: int | None = None

    def __post_init__(self):
        if not (self.h > 0 and np.isfinite(self.h)):
            raise ValueError(f"h must be a finite number > 0, got {self.h}")
        if not (self.imperfection >= 0 and self.augmentation >= 0):
            raise ValueError("imperfection and augmentation must be >= 0")
        if self.cortex_cells is None:
            object.__setattr__(self, "cortex_cells", 4 if self.h <= DEFAULT_H * (1 + 1e-9) else 2)
        if int(self.cortex_cells) != self.cortex_cells or self.cortex_cells < 1:
            raise ValueError(f"cortex_cells must be an integer >= 1, got {self.cortex_cells!r}")


class UFL:
    """The UFL backend of ``damage.DamageProfile.damage`` (numpy's is ``damage.NUMPY``)."""

    tanh, exp = staticmethod(ufl.tanh), staticmethod(ufl.exp)

    @staticmethod
    def clip01(x):
        return ufl.min_value(ufl.max_value(x, 0.0), 1.0)


def modulus_field(profile, x, variables=None, msh=None):
    """The axoplasm modulus ``mu_i(Z) = 1 - (1 - mu_h / mu_d) H(Z)`` of a damage profile (``damage.DamageProfile``) as a
    UFL expression of the spatial coordinate ``x = (Z, R)``; ``variables`` maps names of ``profile.parameters()`` to UFL
    variables that replace their values.  A callable shape is interpolated into the quadratic Lagrange space of the
    mesh ``msh``: the energy and the base pressure share that field, so the straight axon stays exact."""
    variables = variables or {}
    if profile.shape is None:
        return profile.axoplasm_modulus(x[0], UFL, variables.get("mu_damaged"), variables.get("front"))
    if msh is None:
        raise ValueError("a callable damage shape needs the mesh to be interpolated on")
    H = fem.Function(fem.functionspace(msh, ("Lagrange", 2)))
    H.interpolate(lambda X: np.broadcast_to(np.asarray(profile.shape(X[0]), dtype=float), X[0].shape).copy())
    mu_d = variables.get("mu_damaged", profile.mu_damaged)
    return 1.0 - (1.0 - profile.mu_healthy / mu_d) * H


def mass_form(trial, test, R, dx):
    """The R-weighted L2 mass of the displacement parts of the mixed trial and test functions: the metric of the
    eigenproblems (``eigen``, ``bloch``)."""
    du, _ = ufl.split(trial)
    vu, _ = ufl.split(test)
    return fem.form(ufl.inner(du, vu) * R * dx)


class _Compiled(dict):
    """UFL forms by name, each compiled (``fem.form``) at its first lookup: a problem continued in ``mu`` never compiles
    the derivatives in the other parameters."""

    def __getitem__(self, name):
        form = super().__getitem__(name)
        if isinstance(form, ufl.Form):
            form = fem.form(form)
            self[name] = form
        return form


def parameter_derivative(form: ufl.Form, variable) -> ufl.Form:
    """``d form / d variable`` for a ``ufl.variable`` (integral by integral, measures and metadata kept)."""
    return ufl.Form([itg.reconstruct(integrand=ufl.diff(itg.integrand(), variable)) for itg in form.integrals()])


def kinematics(u, R):
    """``F`` (3x3, basis R, Theta, Z) and ``J`` of the axisymmetric displacement ``u = (u_Z, u_R)``."""
    g = ufl.grad(u)  # g[i, j] = d u_i / d x_j with x = (Z, R)
    F = ufl.as_matrix([[1 + g[1, 1], 0, g[1, 0]], [0, 1 + u[1] / R, 0], [g[0, 1], 0, 1 + g[0, 0]]])
    J = (F[0, 0] * F[2, 2] - F[0, 2] * F[2, 0]) * F[1, 1]
    return F, J


def surface_area(u, msh, ds):
    """Current area per radian of the boundary ``ds``: ``int r |F t| dS`` (``t`` the unit tangent in (Z, R), ``r = R + u_R``)."""
    n = ufl.FacetNormal(msh)
    t = ufl.as_vector([n[1], -n[0]])
    Ft = (ufl.Identity(2) + ufl.grad(u)) * t
    return (ufl.SpatialCoordinate(msh)[1] + u[1]) * ufl.sqrt(ufl.inner(Ft, Ft)) * ds


class Density:
    """The Lagrangian per unit reference volume of the two-layer axon (paper eqs. 2, 8-9, Sec. IV)::

        L(F, q) = W(F) + (c mu/2)(J - 1)^2 - (p_base(R) + q)(J - 1),

    for any ``F`` (3x3 in the cylindrical basis: rows current R, Theta, Z, columns reference R, Theta, Z) with
    ``J = det F``; ``W`` is ``constitutive.strain_energy`` with the layers blended by the cortex indicator ``chi``
    (modulus ``mu_i + chi (mu - mu_i)``, metric ``1 + chi (B_a - 1)``), ``p_base`` the exact base pressure
    (``BaseState``: ``C1`` in the axoplasm, ``mu (A log R + B_RR) + Gamma`` in the cortex), ``c`` the augmentation.
    ``R`` is the reference radius as a UFL expression: the axisymmetric forms (``AxonForms``), their
    non-axisymmetric second variation (``fem.bloch``) and the 3-D cell (``fem.solid3d``) share this one density."""

    def __init__(self, rho, metric, chi, R, mu, gamma, mu_i=AXOPLASM_MODULUS, augmentation: float = 1.0):
        base = BaseState(rho, tuple(metric), mu, gamma)
        self.base_pressure = (1 - chi) * base.axoplasm_pressure(mu_i) + chi * base.cortex_pressure(R, log=ufl.ln)
        self.metric = tuple(a + chi * (b - a) for a, b in zip(AXOPLASM_METRIC, metric))
        self.modulus = mu_i + chi * (mu - mu_i)
        self.augmentation = augmentation * mu

    def elastic(self, F):
        """``W(F)`` of the blended layers."""
        return strain_energy(F, self.metric, self.modulus)

    def __call__(self, F, J, q):
        return self.elastic(F) + 0.5 * self.augmentation * (J - 1) ** 2 - (self.base_pressure + q) * (J - 1)


class AxonForms:
    """The compiled forms of one axon on the mixed space ``W`` (P2 x P0) with cortex indicator ``chi``.

    ``constants`` maps each model parameter the continuation may vary (``"mu"``, ``"gamma"``) to its ``fem.Constant``;
    ``dF[name]`` is the compiled derivative of the residual in it (compiled at its first use).  ``variable_strain``: the
    cortex metric ``B`` as three constants (``set_strain``; a second parameter ``lambda_a``, whose derivative no one needs:
    the two-parameter systems take differences of the residual) instead of numbers folded into the kernels.  The
    surface tension acts on the current area of the outer surface, the facets ``outer_facets``
    (located on the unperturbed mesh)::

        Pi += Gamma int_{R=1} r |F t| dS,

    and enters the base pressure (``BaseState``: ``+ Gamma`` in both layers), so that the straight
    axon stays an exact discrete solution.  ``axoplasm_modulus``: a field ``mu_i(Z)`` instead of the
    unit (a damaged stretch); the base pressure follows it (``BaseState.axoplasm_pressure``), so the
    straight axon stays exact.  It is a callable ``(x, variables, mesh) -> UFL`` (``modulus_field`` of a damage profile);
    ``field_parameters`` (``{name: value}``) become further constants, passed to it as UFL variables, with their ``dF``.
    """

    def __init__(self, W, axon: Axon, chi, outer_facets, quadrature_degree: int = 4, augmentation: float = 1.0,
                 axoplasm_modulus=None, field_parameters=None, variable_strain: bool = False):
        axon.require_undrained("the finite elements")
        msh = W.mesh
        self.w = fem.Function(W)
        self.constants = {"mu": fem.Constant(msh, PETSc.ScalarType(1.0 if axon.mu is None else axon.mu)),
                          "gamma": fem.Constant(msh, PETSc.ScalarType(axon.gamma))}
        for name, value in (field_parameters or {}).items():  # parameters of the modulus field (e.g. a damage level)
            self.constants[name] = fem.Constant(msh, PETSc.ScalarType(value))
        variables = {name: ufl.variable(c) for name, c in self.constants.items()}
        mu, gamma = variables["mu"], variables["gamma"]
        u, q = ufl.split(self.w)
        R = ufl.SpatialCoordinate(msh)[1]
        F, J = kinematics(u, R)
        metric = active_metric(axon.lambda_theta, axon.lambda_z)
        if variable_strain:  # the cortex metric as constants that set_strain changes (numbers otherwise: 2.3x faster kernels)
            self.metric = tuple(fem.Constant(msh, PETSc.ScalarType(b)) for b in metric)
            metric = self.metric
        # the axoplasm modulus: 1 (the unit), or a field mu_i(Z) (a UFL expression of the coordinates; ``damage``)
        field_vars = {name: variables[name] for name in (field_parameters or {})}
        mu_i = AXOPLASM_MODULUS if axoplasm_modulus is None else axoplasm_modulus(ufl.SpatialCoordinate(msh), field_vars, msh)
        self.density = Density(axon.rho, metric, chi, R, mu, gamma, mu_i, augmentation)
        meta = {"quadrature_degree": quadrature_degree} if quadrature_degree > 0 else {}
        dx = ufl.Measure("dx", domain=msh, metadata=meta)
        fdim = msh.topology.dim - 1
        facets = np.unique(np.asarray(outer_facets, dtype=np.int32))
        tags = dolfinx.mesh.meshtags(msh, fdim, facets, np.ones(facets.size, dtype=np.int32))
        ds_outer = ufl.Measure("ds", domain=msh, subdomain_data=tags, metadata=meta)(1)
        self.dx, self.ds_outer, self.gamma = dx, ds_outer, gamma
        elastic = self.density.elastic(F) * R * dx
        area = surface_area(u, msh, ds_outer)
        Pi = self.density(F, J, q) * R * dx + gamma * area
        v, dw = ufl.TestFunction(W), ufl.TrialFunction(W)
        residual = ufl.derivative(Pi, self.w, v)
        self.F = fem.form(residual)
        self.J = fem.form(ufl.derivative(residual, self.w, dw))
        self.dF = _Compiled({name: parameter_derivative(residual, var) for name, var in variables.items()})
        self.elastic_energy = fem.form(elastic)
        self.lagrangian = fem.form(Pi)  # whose derivative the residual is (the pairing's check)
        self.area = fem.form(area)
        self.M = mass_form(dw, v, R, dx)

    def set_strain(self, lambda_theta: float, lambda_z: float) -> None:
        """The active strain of the cortex (``variable_strain`` forms only): its metric ``B`` (eq. 8)."""
        for c, b in zip(self.metric, active_metric(lambda_theta, lambda_z)):
            c.value = b
