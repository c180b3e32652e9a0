"""Contact laws: pure traction functions of one bond or contact, and their parameter tables.

A leaf package: it imports numpy and numba only, never the kernels or the interface, which
both import it (``hybrid/kernels/bonds.py``, ``hybrid/kernels/contact_forces.py``,
``hybrid/interface/core.py``).

``czm``: triangular cohesive zone law with fatigue (paper Eqs. 1-3).
``mohr_coulomb``: penalty contact with a Coulomb-capped tangential spring.
"""

__all__ = ["czm", "mohr_coulomb"]
