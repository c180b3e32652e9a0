"""The coupling module: detection, pair geometry and contact laws between any two bodies."""

from .core import Interface

__all__ = ["Interface"]
