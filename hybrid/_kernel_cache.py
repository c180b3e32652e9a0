"""Where numba keeps the compiled kernels: a folder per version of the kernels' sources.

Numba's on-disk cache checks only the source file of the function it compiled.  A kernel
that inlines a function of another module (``contact_forces.mohr_coulomb_forces`` inlines
``contact_geometry.tributary``) keeps its old machine code when only that other module
changes, so an updated checkout can step with a mix of old and new code.  ``configure``
(called by ``import hybrid``, before any kernel module is imported) points numba's cache
at ``<root>/kernels-<hash>``, the hash taken over every module of the package that compiles
with numba: any change of any of them starts a fresh cache.  ``<root>`` is
``$NUMBA_CACHE_DIR`` when the user set it, else ``$XDG_CACHE_HOME/hybrid`` (default
``~/.cache/hybrid``).  A folder that cannot be made leaves numba's own default in place.
"""

import hashlib
import os
import sys

__all__ = ["kernel_source_hash", "configure"]

PACKAGE = os.path.dirname(os.path.abspath(__file__))


def kernel_source_hash(root=PACKAGE):
    """SHA-1 (hex, 16 digits) of every ``.py`` file under ``root`` that uses numba, by
    relative path and content."""
    h = hashlib.sha1()
    for folder, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        for name in sorted(files):
            if not name.endswith(".py"):
                continue
            path = os.path.join(folder, name)
            with open(path, "rb") as f:
                data = f.read()
            if b"numba" not in data:
                continue
            h.update(os.path.relpath(path, root).replace(os.sep, "/").encode())
            h.update(b"\0")
            h.update(data)
            h.update(b"\0")
    return h.hexdigest()[:16]


def configure(root=PACKAGE):
    """Point numba's cache at the folder of this version of the kernels.

    Sets ``NUMBA_CACHE_DIR`` (read by numba when it is imported, and inherited by worker
    processes, whose own ``import hybrid`` keeps it), and ``numba.config.CACHE_DIR`` if numba
    is already imported. numba itself is not imported here: a worker process sets its thread
    count in the environment after ``import hybrid`` and before numba starts.

    Returns the folder, or None when it could not be made (numba's default is then kept).
    """
    name = "kernels-" + kernel_source_hash(root)
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "hybrid")
    path = base if os.path.basename(os.path.normpath(base)) == name else os.path.join(base, name)
    try:
        os.makedirs(path, exist_ok=True)
    except OSError:
        return None
    os.environ["NUMBA_CACHE_DIR"] = path
    config = sys.modules.get("numba.core.config")
    if config is not None:
        config.CACHE_DIR = path
    return path
