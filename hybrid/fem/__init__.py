"""FEM bodies (scikit-fem elements P1, P2, Q1; explicit, lumped mass).

Importing this package imports scikit-fem; a scene imports it only when a case declares a
``model = "fem"`` body.
"""

from hybrid.fem.component import FemComponent
from hybrid.fem.solve import lowest_omega, relax

__all__ = ["FemComponent", "relax", "lowest_omega"]
