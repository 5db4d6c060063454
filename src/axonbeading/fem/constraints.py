"""Constraints of the axon: which dofs are fixed or tied, and the prolongation matrix that imposes them (works under MPI).

The constraint sets, located on the unperturbed reference mesh:

* ``axis``: ``u_R = 0`` on ``R = 0`` (regularity);
* ``section(Z0)``: ``u_Z = 0`` on the cross-section ``Z = Z0`` -- on a periodic cell it removes
  the rigid translation and the phase of the pattern (whose zero mode would make the
  Jacobian singular on the beaded branch), restricting the problem to deformations
  mirror-symmetric about ``Z0``; on a tethered axon it is a sliding end;
* ``periodic_faces``: the dofs on ``Z = 0`` and ``Z = L``, tied component by component.

DOLFINx has no periodic constraint of its own.  Here the free unknowns are the
full degrees of freedom less (a) the slaves on ``Z = L``, each tied to its
master on ``Z = 0`` with the same ``R`` and component, and (b) the Dirichlet
dofs (value 0).  A rectangular PETSc matrix ``P`` (full x reduced, one unit
entry per row, a zero row for a constrained-to-zero dof) maps reduced vectors
to full ones, so that a Newton step solves

    (P^T J P) du_r = -P^T F,     du = P du_r,

and an eigenproblem uses ``P^T A P`` and ``P^T M P``.  Masters are exchanged by
one ``allgather`` of the (small) set of dofs on ``Z = 0``; everything else is
local, so the reduction is the same on any number of processes.
"""

from __future__ import annotations

import numpy as np
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

__all__ = ["Reduction", "Displacement", "collapse", "axis", "section", "periodic_faces", "pair_by_radius"]


def collapse(sub):
    """``(V, dofs)``: the collapsed subspace and its dofs in the parent space, as an index array."""
    V, m = sub.collapse()
    return V, np.asarray(m[0] if len(m) == 1 and np.ndim(m[0]) else m)


class Displacement:
    """The displacement subspaces of the mixed space ``W``, collapsed once: component ``c`` (0: u_Z, 1: u_R)
    as ``sub(c)``, its collapsed space ``V[c]`` and parent dofs ``dofs[c]``; all displacement dofs ``all_dofs``."""

    def __init__(self, W):
        self.W = W
        self.V, self.dofs = zip(*(collapse(W.sub(0).sub(c)) for c in range(2)))
        self.all_dofs = collapse(W.sub(0))[1]

    def sub(self, c):
        return self.W.sub(0).sub(c)

    def locate(self, c, marker) -> tuple:
        """``(parent dofs, collapsed dofs)`` of component ``c`` where ``marker(x)`` holds."""
        return fem.locate_dofs_geometrical((self.sub(c), self.V[c]), marker)


def axis(disp: Displacement) -> np.ndarray:
    """Local dofs of ``u_R`` on the axis ``R = 0``."""
    return disp.locate(1, lambda x: np.isclose(x[1], 0.0))[0]


def section(disp: Displacement, Z0: float) -> np.ndarray:
    """Local dofs of ``u_Z`` on the cross-section ``Z = Z0``."""
    return disp.locate(0, lambda x: np.isclose(x[0], Z0))[0]


def periodic_faces(disp: Displacement, L: float) -> list:
    """Per displacement component, ``(dofs, coordinates)`` of the dofs on ``Z = 0`` and ``Z = L``."""
    out = []
    for c in range(2):
        wd, vd = disp.locate(c, lambda x: np.isclose(x[0], 0.0) | np.isclose(x[0], L))
        out.append((wd, disp.V[c].tabulate_dof_coordinates()[vd]))
    return out


def pair_by_radius(master_R, slave_R, tol: float = 1e-8) -> np.ndarray:
    """For each radius of ``slave_R`` (dofs on ``Z = L``) the index in ``master_R`` (dofs of the same component on
    ``Z = 0``) of the master at the same radius; ``ValueError`` if one has none within ``tol``."""
    master_R, slave_R = np.asarray(master_R, dtype=float), np.asarray(slave_R, dtype=float)
    if not master_R.size:
        raise ValueError("no periodic masters on Z = 0")
    order = np.argsort(master_R, kind="stable")
    ordered = master_R[order]
    right = np.clip(np.searchsorted(ordered, slave_R), 0, ordered.size - 1)
    left = np.clip(right - 1, 0, ordered.size - 1)
    j = order[np.where(np.abs(slave_R - ordered[left]) < np.abs(ordered[right] - slave_R), left, right)]
    bad = np.abs(master_R[j] - slave_R) > tol
    if bad.any():
        raise ValueError(f"no periodic master for a dof at R = {slave_R[bad][0]:g}")
    return j


class Reduction:
    """Prolongation ``P`` from the constrained (reduced) space to the full mixed space.

    ``components`` is a list of ``(W_sub_dofs, coords)`` per displacement component (empty: no periodicity):
    local dof indices in the full space (owned and ghost) with their dof
    coordinates; ``dirichlet`` the local full-space dofs fixed to zero; ``L`` the
    period in ``x[0]``.
    """

    def __init__(self, W, components, dirichlet, L: float, tol: float = 1e-8):
        comm = W.mesh.comm
        im = W.dofmap.index_map
        bs = W.dofmap.index_map_bs
        n_owned = im.size_local * bs
        n_local = (im.size_local + im.num_ghosts) * bs
        glob = _local_to_global(im, bs, n_local)
        is_dir = np.zeros(n_local, dtype=bool)
        is_dir[np.asarray(dirichlet, dtype=np.int64)] = True
        is_slave = np.zeros(n_local, dtype=bool)
        slave_key = {}
        master_rows = []  # (component, R, global full index, dirichlet)
        for c, (dofs, coords) in enumerate(components):
            dofs = np.asarray(dofs, dtype=np.int64)
            on_left = np.abs(coords[:, 0]) < tol
            on_right = np.abs(coords[:, 0] - L) < tol
            for d, y in zip(dofs[on_right], coords[on_right, 1]):
                is_slave[d] = True
                slave_key[int(d)] = (c, y)
            own = dofs < n_owned
            for d, y in zip(dofs[on_left & own], coords[on_left & own, 1]):
                master_rows.append((c, y, glob[d], is_dir[d]))
        # reduced numbering of owned free dofs
        free = ~is_slave[:n_owned] & ~is_dir[:n_owned]
        n_red = int(free.sum())
        offset = comm.exscan(n_red) or 0
        red = np.full(n_owned, -1, dtype=np.int64)
        red[free] = offset + np.arange(n_red)
        # masters: global reduced index, exchanged among all ranks
        mine = [(c, y, int(red[g - glob[0]]) if not dr else -1) for c, y, g, dr in master_rows]
        table = [row for part in comm.allgather(mine) for row in part]
        lookup = {}
        for c, y, r in table:
            lookup.setdefault(c, []).append((y, r))
        lookup = {c: (np.array([a for a, _ in v]), np.array([b for _, b in v])) for c, v in lookup.items()}
        cols = red.copy()
        for c, (ys, rs) in lookup.items():
            slaves = np.array([d for d in np.flatnonzero(is_slave[:n_owned]) if slave_key[int(d)][0] == c], dtype=np.int64)
            if slaves.size:
                cols[slaves] = rs[pair_by_radius(ys, np.array([slave_key[int(d)][1] for d in slaves]), tol)]
        N_red = comm.allreduce(n_red, op=MPI.SUM)
        P = PETSc.Mat().createAIJ(((n_owned, im.size_global * bs), (n_red, N_red)), nnz=(1, 1), comm=comm)
        P.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, False)
        rows = np.flatnonzero(cols >= 0)
        for i in rows:
            P.setValue(int(glob[0] + i), int(cols[i]), 1.0)
        P.assemble()
        self.P = P
        self.is_slave, self.is_dirichlet = is_slave, is_dir
        self._PtAP = {}
        # without periodic copies P selects the free dofs (in order): P^T A P is the submatrix on them, the same entries,
        # extracted in half the time of the product (issue 20: 0.06 s against 0.10 s a Jacobian at 282k unknowns)
        periodic = comm.allreduce(int(is_slave.any()), op=MPI.MAX)  # collective: every process takes the same path
        self._free = None if periodic else PETSc.IS().createGeneral((glob[0] + rows).astype(PETSc.IntType), comm=comm)

    def vector(self):
        """A reduced vector."""
        return self.P.createVecRight()

    def reduce_vector(self, F, out=None):
        """``P^T F`` (F a full-space PETSc vector, ghosts already accumulated)."""
        out = self.vector() if out is None else out
        self.P.multTranspose(F, out)
        return out

    def reduce_matrix(self, A, key="J"):
        """``P^T A P``; the symbolic product (or the submatrix's structure) is kept per ``key`` and reused."""
        prev = self._PtAP.get(key)
        if self._free is not None:
            prev = A.createSubMatrix(self._free, self._free, submat=prev)
        elif prev is None:
            prev = A.PtAP(self.P)
        else:
            A.PtAP(self.P, result=prev)
        self._PtAP[key] = prev
        return prev

    def expand(self, x_r, out):
        """``out = P x_r`` into a full-space vector (ghosts updated)."""
        self.P.mult(x_r, out)
        out.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        return out


def _local_to_global(im, bs, n_local):
    blocks = im.local_to_global(np.arange(im.size_local + im.num_ghosts, dtype=np.int32))
    return (np.repeat(blocks * bs, bs) + np.tile(np.arange(bs), len(blocks)))[:n_local]
