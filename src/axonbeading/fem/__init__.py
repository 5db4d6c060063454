"""Finite-element layer (DOLFINx), in parts: ``geometry``, ``forms``, ``constraints``, ``solver``, ``eigen``,
``observables``, ``output``, and ``problem`` (the axon as a continuation problem).  It imports the
analytic layer, never the other way round."""

import dolfinx_solver  # noqa: F401,E402  (loads the bundled libmpi before any dolfinx import in the submodules)
