"""Numba kernels: every per-step operation of `hybrid`.

Kernels take arrays and scalars only, write into output arrays passed last and return
nothing (reductions return a scalar where that is the whole point).  ``cache=True``
everywhere, so a second run starts without compiling.
"""
