"""Rigid polygon bodies (the debris, the workpiece, fixed walls)."""

from .component import RigidComponent

__all__ = ["RigidComponent"]
