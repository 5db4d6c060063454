"""Finite-element layer (DOLFINx): imports the analytic layer, never the other way round."""
