"""Verification drivers: analytic cases run through the code users run, measured.

`impacts.py` (rigid DEM impacts), `fem.py` (Flamant, Hertz on FEM blocks), `meshfree.py`
(Hertz on a meshfree block), `hertz.py` (the Hertz measurement both use).  Used by
tests/verification/ and the work-precision benchmarks; a scene never imports them.
"""

__all__ = []
