"""Test fixtures of architectures beyond the first three: one module each, with its random
robots (``random_robot(rng, count, location)``), which the generic tests draw from."""
