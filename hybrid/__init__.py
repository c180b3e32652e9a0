"""hybrid: grain-scale abrasive wear, explicit FEM + meshfree grains + rigid polygon DEM.

>>> import hybrid
>>> case = hybrid.load_case("cases/flat_impact.toml")   # doctest: +SKIP
>>> result = hybrid.run(case, out="flat.h5")             # doctest: +SKIP
"""

__version__ = "0.1.0"

from ._kernel_cache import configure as _configure_kernel_cache  # noqa: E402

_configure_kernel_cache()  # before any kernel is compiled: a cache per version of their sources

from .case import Case, load_case  # noqa: E402
from .errors import CaseError  # noqa: E402

__all__ = ["Case", "CaseError", "load_case", "run", "build_scene", "__version__"]


def run(case, out=None, **kwargs):
    """Run a case (path, dict or Case) to its end; see :func:`hybrid.runner.run`."""
    from .runner import run as _run

    return _run(case, out, **kwargs)


def build_scene(case):
    """Build the Model and initial State of a case (path, dict or Case)."""
    from .scene import build_scene as _build

    if not isinstance(case, Case):
        case = load_case(case)
    return _build(case)
