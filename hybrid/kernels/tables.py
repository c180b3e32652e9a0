"""The piecewise-linear load tables of the step kernels (FEM and meshfree imposed velocities).

Tables are stored flat: table ``k`` is the rows ``a = ptr[k]`` to ``b = ptr[k + 1]`` (``b - a``
at least 1) of the times ``tab_t`` (µs, increasing) and values ``tab_v`` (m/s). Between two
rows the value is linear, ``v_k + s (t - t_k)`` with ``s = (v_k+1 - v_k) / (t_k+1 - t_k)``,
at a row time it is that row's value, and it is constant beyond the ends. The Python
evaluator of set-up and of the rigid bodies' tables is :func:`hybrid.tables.eval_table`.
"""

from numba import njit

__all__ = ["table_value", "table_integral"]


@njit(cache=True)
def table_value(tab_t, tab_v, a, b, t):
    """Value and slope (per µs) at time ``t`` (µs) of the table of rows ``a`` to ``b``.

    Returns ``(v, s)``: the value (m/s) and the slope of the segment ``[t_k, t_k+1)`` holding
    ``t``; at and before the first row time, and at and beyond the last one, the end value
    and slope 0.
    """
    if t <= tab_t[a]:
        return tab_v[a], 0.0
    for k in range(a, b - 1):
        if t < tab_t[k + 1]:
            s = (tab_v[k + 1] - tab_v[k]) / (tab_t[k + 1] - tab_t[k])
            return tab_v[k] + s * (t - tab_t[k]), s
    return tab_v[b - 1], 0.0


@njit(cache=True)
def table_integral(tab_t, tab_v, a, b, t0, t1):
    """Exact integral (µm) of the table of rows ``a`` to ``b`` from ``t0`` to ``t1`` (µs)."""
    total = 0.0
    ta = t0
    # walk the breakpoints inside (t0, t1)
    for k in range(a, b):
        tk = tab_t[k]
        if tk > ta and tk < t1:
            va = table_value(tab_t, tab_v, a, b, ta)[0]
            vk = table_value(tab_t, tab_v, a, b, tk)[0]
            total += 0.5 * (va + vk) * (tk - ta)
            ta = tk
    va = table_value(tab_t, tab_v, a, b, ta)[0]
    vb = table_value(tab_t, tab_v, a, b, t1)[0]
    return total + 0.5 * (va + vb) * (t1 - ta)
