"""The coupling module: detection, pair geometry and contact laws between any two bodies."""

__all__ = ["Interface"]


def __getattr__(name):
    # lazy: the kernels import the laws of this package, the Interface imports the kernels
    if name == "Interface":
        from .core import Interface

        return Interface
    raise AttributeError(name)
