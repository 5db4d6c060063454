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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from dolfinx import mesh

from ..model import Mode

__all__ = ["Domain", "Imperfection", "build_mesh"]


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
    """A small geometric imperfection: reference radii scaled by ``1 + amplitude cos(k Z)`` (paper Sec. IV)."""

    amplitude: float
    k: float

    def factor(self, Z):
        return 1.0 + self.amplitude * np.cos(self.k * Z)

    def apply(self, msh) -> None:
        """Move the mesh coordinates onto the imperfect reference configuration."""
        if self.amplitude:
            x = msh.geometry.x
            x[:, 1] *= self.factor(x[:, 0])


def build_mesh(comm, rho: float, domain: Domain, h: float, cortex_cells: int = 2):
    """Structured triangles over ``(0, L) x (0, 1)`` with a grid line on ``R = rho`` and cell diameter ``<= h``, at
    least ``cortex_cells`` (>= 2) cells across the cortex.

    Cells are right triangles of sides ``dz, dr`` with ``sqrt(dz^2 + dr^2) <= h`` and ``dz ~ dr``;
    an even number of cells along Z (a vertex at ``Z = L/2``).  A periodic domain of ``N`` cells of the pattern
    (``Domain.cell(mode, N)``) is ``N`` copies of the one-cell mesh along Z, so that a supercell holds the cell's
    state exactly (``fem.bloch``).
    """
    d = h / math.sqrt(2.0)
    n_in = max(1, math.ceil(rho / d))
    # with one quadratic cell the cortex base state is 50x less exact (E_num/E_th); 4 for accurate onsets (Discretisation)
    n_out = max(2, int(cortex_cells), math.ceil((1.0 - rho) / d))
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
