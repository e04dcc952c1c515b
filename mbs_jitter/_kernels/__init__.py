"""Compiled kernels (numba): plain arrays and scalars in, plain arrays out; they import only numpy, numba and each other (an import-linter contract)."""
