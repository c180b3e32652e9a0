"""The piecewise-linear ``[[t, a, b], ...]`` load tables, evaluated in Python.

Used at set-up and by the components whose loads are stepped in Python (the rigid bodies'
velocity and force tables, the scaling probe's sliding speed). The step kernels of the FEM
and meshfree components evaluate their flattened tables with
:func:`hybrid.kernels.tables.table_value` (the value ``v_k + s (t - t_k)``, where this module
forms ``(1 - w) v_k + w v_k+1``: the two are not the same bits, each kind keeps its own).
"""

import numpy as np

__all__ = ["eval_table", "table_arrays"]


def table_arrays(rows):
    """``[[t, a, b], ...]`` rows as arrays ``(t (n,), values (n, 2))``; "free" (None) is NaN.

    Convert once at set-up and pass the tuple to :func:`eval_table` in the step.
    """
    tt = np.array([r[0] for r in rows], float)
    vals = np.array([[np.nan if c is None else c for c in r[1:]] for r in rows], float)
    return tt, vals


def eval_table(rows, t):
    """Piecewise-linear value of a ``[[t, a, b], ...]`` table at time ``t``.

    ``rows`` may be the table itself or, faster, the ``(t, values)`` of :func:`table_arrays`.
    Components given as ``None`` ("free") return NaN.  Constant beyond the ends.

    Returns
    -------
    value : (2,) float
    slope : (2,) float, per µs
    """
    if isinstance(rows, tuple):
        tt, vals = rows
    else:
        tt, vals = table_arrays(rows)
    if len(tt) == 1 or t <= tt[0]:
        return vals[0].copy(), np.zeros(2)
    if t >= tt[-1]:
        return vals[-1].copy(), np.zeros(2)
    k = int(np.searchsorted(tt, t, side="right")) - 1
    w = (t - tt[k]) / (tt[k + 1] - tt[k])
    slope = (vals[k + 1] - vals[k]) / (tt[k + 1] - tt[k])
    return (1 - w) * vals[k] + w * vals[k + 1], slope
