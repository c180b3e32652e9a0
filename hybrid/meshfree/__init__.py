"""Deformable meshfree grains: MLS shape functions, total Lagrangian, neo-Hookean.

Imported by the scene builder only when a body has ``model = "meshfree"``.
"""

from hybrid.meshfree.component import MeshfreeComponent

__all__ = ["MeshfreeComponent"]
