"""Domains and meshes of the axisymmetric axon in the reference coordinates ``(Z, R)`` (``x[0] = Z``, ``x[1] = R``).

* ``Domain.cell(mode, cells=1)``: ``cells`` periodic wavelengths ``2 pi/k`` (one cell is the
  paper's computational domain; N cells a supercell);
* ``Domain.tethered(length)``: a finite axon of the given length whose ends slide (``u_Z = 0``
  at ``Z = 0`` and ``Z = L``, ``u_R`` free).

The mesh is structured (right triangles, a grid line on the interface ``R = rho``, cell
diameter ``<= h``).  The imperfection, a reference radius ``R (1 + A cos(k Z))``, is applied
to the coordinates once everything that is located by reference coordinates (constraints,
the cortex indicator, the surface curves) has been found on the unperturbed mesh: its formula
lives in ``Imperfection.factor`` only.

``cylinder_mesh``: the same axon in 3-D (tetrahedra, Cartesian ``x = (X, Y, Z)``), for the 3-D check of the
azimuthal analysis (``fem.solid3d``): a cross-section of concentric rings (``disc_mesh``) extruded along Z.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import basix.ufl
import numpy as np
from dolfinx import mesh

from ..model import Mode

__all__ = ["Domain", "Imperfection", "radial_cells", "build_mesh", "disc_mesh", "cylinder_mesh"]


@dataclass(frozen=True)
class Domain:
    """The axial extent: ``length``, periodic or tethered ends, and the pattern wave number ``k`` of a periodic domain."""

    length: float
    periodic: bool = True
    k: float | None = None

    @classmethod
    def cell(cls, mode: Mode, cells: int = 1) -> "Domain":
        """``cells`` wavelengths of the mode, periodic in Z."""
        if int(cells) < 1:
            raise ValueError(f"cells must be >= 1, got {cells}")
        return cls(int(cells) * 2.0 * math.pi / float(mode.k), True, float(mode.k))

    @classmethod
    def tethered(cls, length: float) -> "Domain":
        """A finite axon with sliding ends."""
        if not length > 0:
            raise ValueError(f"length must be > 0, got {length}")
        return cls(float(length), False, None)


@dataclass(frozen=True)
class Imperfection:
    """A small geometric imperfection: reference radii scaled by ``1 + amplitude cos(k Z)`` (paper Sec. IV); ``k`` may
    be a tuple of wave numbers, each with that amplitude and a sign of a fixed random sequence (a tethered axon's
    admissible waves: the signs keep them from adding up at the ends)."""

    amplitude: float
    k: float | tuple

    def factor(self, Z):
        Z, k = np.asarray(Z, dtype=float), np.atleast_1d(self.k)
        signs = np.ones(1) if k.size == 1 else np.random.default_rng(0).choice([-1.0, 1.0], size=k.size)
        return 1.0 + self.amplitude * np.tensordot(signs, np.cos(np.multiply.outer(k, Z)), axes=1)

    def apply(self, msh) -> None:
        """Move the mesh coordinates onto the imperfect reference configuration."""
        if self.amplitude:
            x = msh.geometry.x
            x[:, 1] *= self.factor(x[:, 0])


def radial_cells(rho: float, h: float, cortex_cells: int = 2) -> tuple:
    """``(n_in, n_out)``: the cells across the axoplasm and across the cortex of a mesh of size ``h``, spacing
    ``<= h / sqrt(2)``, at least ``cortex_cells`` (>= 2) across the cortex (with one quadratic cell the cortex base
    state is 50x less exact, ``E_num/E_th``; 4 for accurate onsets, ``Discretisation``)."""
    d = h / math.sqrt(2.0)
    return max(1, math.ceil(rho / d)), max(2, int(cortex_cells), math.ceil((1.0 - rho) / d))


def build_mesh(comm, rho: float, domain: Domain, h: float, cortex_cells: int = 2):
    """Structured triangles over ``(0, L) x (0, 1)`` with a grid line on ``R = rho`` and cell diameter ``<= h``, at
    least ``cortex_cells`` (>= 2) cells across the cortex.

    Cells are right triangles of sides ``dz, dr`` with ``sqrt(dz^2 + dr^2) <= h`` and ``dz ~ dr``;
    an even number of cells along Z (a vertex at ``Z = L/2``).  A periodic domain of ``N`` cells of the pattern
    (``Domain.cell(mode, N)``) is ``N`` copies of the one-cell mesh along Z, so that a supercell holds the cell's
    state exactly (``fem.bloch``).
    """
    d = h / math.sqrt(2.0)
    n_in, n_out = radial_cells(rho, h, cortex_cells)
    cells = 1
    if domain.periodic and domain.k:
        cells = max(1, round(domain.length * domain.k / (2.0 * math.pi)))
    nz = cells * 2 * max(1, math.ceil(domain.length / cells / d / 2))
    ny = n_in + n_out
    msh = mesh.create_rectangle(comm, [np.array([0.0, 0.0]), np.array([domain.length, 1.0])], [nz, ny], mesh.CellType.triangle,
                                diagonal=mesh.DiagonalType.right)
    x = msh.geometry.x
    s = x[:, 1] * ny  # grid index along R
    x[:, 1] = np.where(s <= n_in, s / n_in * rho, rho + (s - n_in) / n_out * (1.0 - rho))
    return msh


def disc_mesh(rho: float, h: float, cortex_cells: int = 2):
    """``(points, triangles)``: the unit disc as concentric rings, the radial grid of ``build_mesh`` (``n_in`` rings in
    the axoplasm, ``n_out >= cortex_cells`` across the cortex, one ring on ``R = rho``).  The ``j``-th ring of the
    axoplasm has ``6 j`` points (triangles of sides ~ the radial spacing), every cortex ring as many as ``R = rho``;
    neighbouring rings are joined by the strip that advances along the ring whose next point comes first in angle."""
    n_in, n_out = radial_cells(rho, h, cortex_cells)
    radii = [rho * j / n_in for j in range(n_in + 1)] + [rho + (1.0 - rho) * i / n_out for i in range(1, n_out + 1)]
    counts = [1] + [6 * j for j in range(1, n_in + 1)] + [6 * n_in] * n_out
    start = np.concatenate([[0], np.cumsum(counts)])
    angles = [2.0 * math.pi * np.arange(n) / n for n in counts]
    points = np.concatenate([np.column_stack([r * np.cos(a), r * np.sin(a)]) for r, a in zip(radii, angles)])
    triangles = []
    for ring in range(1, len(radii)):
        na, nb, sa, sb = counts[ring - 1], counts[ring], start[ring - 1], start[ring]
        i = j = 0
        while i < na or j < nb:  # the next point of ring a at angle (i + 1)/na of a turn, of ring b at (j + 1)/nb
            if na > 1 and i < na and (j >= nb or (i + 1) * nb < (j + 1) * na):
                triangles.append((sa + i % na, sb + j % nb, sa + (i + 1) % na))
                i += 1
            else:
                triangles.append((sa + i % na, sb + j % nb, sb + (j + 1) % nb))
                j += 1
            if na == 1:
                i = na
    return points, np.array(triangles, dtype=np.int64)


def cylinder_mesh(comm, rho: float, length: float, h: float, cortex_cells: int = 2, degree: int = 2):
    """Tetrahedra filling ``X^2 + Y^2 <= 1``, ``0 <= Z <= length``: ``disc_mesh`` extruded in an even number of layers of
    thickness ``<= h / sqrt(2)``, each prism cut into three tetrahedra by the diagonals from the lower-numbered bottom
    vertex to the higher-numbered top one (the cut of neighbouring prisms agrees on their common face).  ``degree``
    2 (default): quadratic cells whose edges between two nodes of one radius bend onto that cylinder, so that the outer
    surface and the interface ``R = rho`` are round to third order (the polygonal ones, ``degree = 1``, lose
    ``(pi/n)^2/3`` of the area of a ring of ``n`` points: 1.1 % at h = 0.4).  Built on rank 0 and distributed."""
    if degree not in (1, 2):
        raise ValueError(f"degree must be 1 or 2, got {degree!r}")
    points, triangles = disc_mesh(rho, h, cortex_cells)
    nz = 2 * max(1, math.ceil(length / (h / math.sqrt(2.0)) / 2))
    nv = len(points)
    if comm.rank == 0:
        z = np.linspace(0.0, length, nz + 1)
        x = np.column_stack([np.tile(points, (nz + 1, 1)), np.repeat(z, nv)])
        a, b, c = np.sort(triangles, axis=1).T
        layer = (np.arange(nz) * nv)[:, None]
        a0, b0, c0 = ((v[None, :] + layer).ravel() for v in (a, b, c))
        a1, b1, c1 = (v + nv for v in (a0, b0, c0))
        cells = np.concatenate([np.column_stack(t) for t in ((a0, b0, c0, c1), (a0, b0, b1, c1), (a0, a1, b1, c1))])
        if degree == 2:  # the edge nodes, in basix's order of a tetrahedron's edges
            edges = np.stack([np.sort(cells[:, e], axis=1) for e in ((2, 3), (1, 3), (1, 2), (0, 3), (0, 2), (0, 1))], axis=1)
            unique, index = np.unique(edges.reshape(-1, 2), axis=0, return_inverse=True)
            mid = 0.5 * (x[unique[:, 0]] + x[unique[:, 1]])
            r0, r1 = (np.hypot(x[unique[:, i], 0], x[unique[:, i], 1]) for i in (0, 1))
            round_ = (np.abs(r0 - r1) < 1e-12) & (r0 > 0)
            scale = np.ones(len(mid))
            scale[round_] = r0[round_] / np.hypot(mid[round_, 0], mid[round_, 1])
            mid[:, :2] *= scale[:, None]
            cells = np.concatenate([cells, len(x) + index.reshape(-1, 6)], axis=1)
            x = np.concatenate([x, mid])
    else:
        x, cells = np.zeros((0, 3)), np.zeros((0, 4 if degree == 1 else 10), dtype=np.int64)
    element = basix.ufl.element("Lagrange", "tetrahedron", degree, shape=(3,))
    return mesh.create_mesh(comm, cells, element, x)
