"""Sweeps: many runs of one case with some keys changed, on dask.distributed (docs/sweeps.md).

``run_points(points, folder)`` runs ``(name, case)`` pairs, one result file each;
``point_summary(path)`` gives the scalar results of one; ``load_sweep`` / ``run_sweep``
read and run a sweep file (a base case and axes of values); ``fit_power_law`` fits the
steady wear rate with ``a x^b``.  Imports here are light (``hybrid --help`` reads them);
dask, numpy and h5py are imported where they are used.
"""

from .names import point_name
from .points import run_points
from .summary import point_summary

__all__ = ["run_points", "point_summary", "point_name"]
