"""The coupling module: detection, pair geometry and contact laws between any two bodies.

The laws themselves are the leaf package ``hybrid.laws``; the kernels in ``hybrid/kernels/``.
"""

from .core import Interface

__all__ = ["Interface"]
