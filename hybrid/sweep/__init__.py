"""Sweeps: many runs of one case with some keys changed, on dask.distributed (docs/sweeps.md).

``run_points(points, folder)`` runs ``(name, case)`` pairs, one result file each;
``point_summary(path)`` gives the scalar results of one; ``load_sweep`` / ``run_sweep``
read and run a sweep file (a base case and axes of values) and write ``summary.csv``;
``fit_power_law`` / ``fit_summary`` fit the steady wear rate with ``a x^b``.  Imports here
are light (``hybrid --help`` reads them); dask, numpy and h5py are imported where used.
"""

from .fit import fit_power_law, fit_summary
from .names import point_name
from .points import local_cluster, run_points
from .spec import Sweep, load_sweep, run_sweep, summarize_sweep
from .summary import point_summary

__all__ = ["run_points", "local_cluster", "point_summary", "point_name", "Sweep", "load_sweep", "run_sweep",
           "summarize_sweep", "fit_power_law", "fit_summary"]
