"""Studies: each writes its tables (CSV) and figures (PNG) into a folder it names.

``hybrid study NAME [options]`` runs one.  A study is a module of this package that sets
``NAME`` (the command's word) and ``HELP`` (one line) and offers ``add_arguments(parser)``
(its options, argparse) and ``main(args)`` (runs it, returns the exit status); `studies`
finds them.  Modules whose names start with ``_`` are helpers, not studies.  The points of
a study run through `hybrid.sweep`.
"""

import importlib
import pkgutil

__all__ = ["studies"]


def studies():
    """{name: module} of every study of this package, sorted by name."""
    found = {}
    for info in pkgutil.iter_modules(__path__):
        if info.name.startswith("_"):
            continue
        mod = importlib.import_module(f"{__name__}.{info.name}")
        if hasattr(mod, "NAME"):
            found[mod.NAME] = mod
    return dict(sorted(found.items()))
