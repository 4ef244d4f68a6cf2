"""Solvers: the robust method's convex programs and the certified design."""
