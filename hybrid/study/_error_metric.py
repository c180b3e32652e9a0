"""The cases and the error metric of ``hybrid study coupled-error``.

The points are cuts of the wear demo (``cases/wear_demo.toml``) with the node spacing of
the matrix grains and of the FEM base, ``[run] dt_safety`` and (for the sample scatter)
``[run] seed`` changed.  The debris keep the demo's spacing: their contours are drawn with
one vertex per node spacing of perimeter, so changing it would change the sample, and they
are rigid (their spacing is their shape, not a discretisation of a field).

The error of a wear level h(t) (h_w or h_d, µm) against the reference is measured on the
reference's frame times in ``[t0, t1]`` (both runs are interpolated linearly there):

    e_rms = sqrt(mean_t (h(t) - h_ref(t))^2) / h_m,   e_max = max_t |h(t) - h_ref(t)| / h_m

with h_m the thickness of the matrix (the voronoi-matrix generator's ``y`` range, 4 µm in
the demo), a fixed depth scale that does not vanish when h_w stays near 0.  numpy and h5py
are imported inside the functions.
"""

import os

__all__ = ["DEMO_PATH", "demo_case", "matrix_thickness", "levels", "level_error",
           "pairwise_scatter"]

#: the repository's wear demo
DEMO_PATH = os.path.join(os.path.dirname(__file__), "..", "..", "cases", "wear_demo.toml")


def demo_case(spacing, dt_safety, duration, seed=None, path=DEMO_PATH):
    """The wear demo's tables with the matrix and base spacing, dt_safety and duration set.

    Parameters
    ----------
    spacing : float, µm
        Node spacing of the matrix grains (the ``voronoi-matrix`` generator) and of the FEM
        base.
    dt_safety : float
        Fraction of the estimated critical step.
    duration : float, µs
        The cut: the run stops here.
    seed : int, optional
        Another sample (matrix and debris); default the demo's.
    path : str
        The demo case file.

    Returns
    -------
    dict
        Case tables for :func:`hybrid.load_case`.
    """
    import tomllib

    with open(path, "rb") as f:
        t = tomllib.load(f)
    t["run"]["dt_safety"] = float(dt_safety)
    t["run"]["duration"] = float(duration)
    if seed is not None:
        t["run"]["seed"] = int(seed)
    gens = [g for g in t["generators"] if g["kind"] == "voronoi-matrix"]
    bases = [b for b in t["bodies"] if b["model"] == "fem"]
    if len(gens) != 1 or len(bases) != 1:
        raise ValueError(f"{path}: expected one voronoi-matrix generator and one fem base")
    gens[0]["node_spacing"] = float(spacing)
    bases[0]["node_spacing"] = float(spacing)
    t["output"] = {"fields": ["damage"]}
    return t


def matrix_thickness(tables):
    """h_m (µm): the ``y`` range of the case's voronoi-matrix generator."""
    g = next(g for g in tables["generators"] if g["kind"] == "voronoi-matrix")
    return float(g["y"][1] - g["y"][0])


def levels(path):
    """``(t, h_w, h_d)`` of a result file: (F,) float arrays, µs and µm."""
    import h5py

    with h5py.File(path, "r") as f:
        return f["time"][:], f["wear/h_w"][:], f["wear/h_d"][:]


def level_error(t, h, t_ref, h_ref, window, scale):
    """RMS and max difference of a level against the reference's, over a time window.

    Parameters
    ----------
    t, h : (F,) float, µs and µm
        The run's frame times and level.
    t_ref, h_ref : (G,) float
        The reference's.
    window : (float, float), µs
        ``[t0, t1]``: the reference's frame times inside it are the common times; a run
        that does not reach ``t1`` is compared up to its last frame only if it covers the
        window (else NaN).
    scale : float, µm
        The normalising depth h_m.

    Returns
    -------
    (e_rms, e_max) : float, dimensionless
    """
    import numpy as np

    t0, t1 = window
    tc = t_ref[(t_ref >= t0 - 1e-12) & (t_ref <= t1 + 1e-12)]
    if len(tc) == 0 or len(t) == 0 or t[-1] < tc[-1] - 1e-9 or t[0] > tc[0] + 1e-9:
        return float("nan"), float("nan")
    d = np.interp(tc, t, h) - np.interp(tc, t_ref, h_ref)
    return float(np.sqrt(np.mean(d * d)) / scale), float(np.max(np.abs(d)) / scale)


def pairwise_scatter(curves, window, scale):
    """The sample scatter: :func:`level_error` between every pair of runs of other seeds.

    Parameters
    ----------
    curves : list of (t, h)
        One level per seed.
    window, scale
        As for :func:`level_error` (the first of each pair is the reference).

    Returns
    -------
    (F,) float: ``e_rms`` of every pair (an empty array for fewer than two curves)
    """
    import numpy as np

    out = []
    for i in range(len(curves)):
        for j in range(i + 1, len(curves)):
            out.append(level_error(curves[j][0], curves[j][1], curves[i][0], curves[i][1],
                                   window, scale)[0])
    return np.array(out, dtype=float)
