"""``kind = "voronoi-matrix"``: a polycrystal of Voronoi grains, periodic in x.

The matrix fills ``x`` (the period) times ``y = [y_surface, y_top]``. Seeds are spread over a
box that reaches a few grain sizes below ``y_surface``; they are moved until the histogram
of cell areas matches the target size distribution; the tessellation is cut flat at
``y_top`` (mirror seeds: the top cells meet the base along one straight line). Of the cells
that reach below the surface, a cell is kept whole when its centroid (or seed, ``keep``) is
at or above ``y_surface``, and dropped otherwise, so the bottom of the matrix is made of whole
cells and carries their roughness. Finally tiny edges and acute corners are cleaned on the
shared vertex graph (:mod:`hybrid.generate.clean`), both sides of every edge together.
"""

import math

import numpy as np

from hybrid.case.check import get_int, get_interval, get_real
from hybrid.generate import sizes as _sizes
from hybrid.generate._common import (
    MAX_ITERATIONS,
    box_x,
    check_box,
    check_grain_nodes,
    body_table,
    common,
    generated,
)
from hybrid.generate.clean import clean_cells
from hybrid.generate.tessellation import Box, relax_to_areas, tessellate
from hybrid.geometry import polygon_area

__all__ = ["validate", "generate", "expand", "DEFAULT_CV", "DEFAULT_SIZE"]

#: coefficient of variation of the grain diameters when the case gives none (the paper gives
#: no spread for its lognormal; see docs/physics.md (section 7.4))
DEFAULT_CV = 0.2
DEFAULT_SIZE = {"distribution": "lognormal", "mean": 2.3, "cv": DEFAULT_CV}
#: cleaning defaults: corners sharper than this are cut (degrees), edges shorter than this
#: fraction of the mean grain size are collapsed
DEFAULT_MIN_ANGLE_DEG = 30.0
DEFAULT_MIN_EDGE_FRACTION = 0.1
#: a cell crossing the surface line is kept whole if this fraction of its area lies above it
DEFAULT_KEEP_FRACTION = 0.25


KEYS = ("x", "y", "size", "keep_fraction", "min_angle_deg", "min_edge", "size_tolerance",
        "max_iterations", "depth_margin")


def validate(table, where):
    """Check a voronoi-matrix table and fill its defaults (see docs/generators.md).

    ``where`` (a :class:`hybrid.case.check.Where`) is the table's place, ``generators[i]``.
    """
    w, t = where, table
    out = common(w, t, KEYS, "meshfree")
    out["x"] = get_interval(w, t, "x", None)
    out["y"] = get_interval(w, t, "y")
    out["size"] = _sizes.normalize_size(t.get("size", DEFAULT_SIZE), w.sub("size"), DEFAULT_CV)
    mean_d = _sizes.mean_size(out["size"])
    height = out["y"][1] - out["y"][0]
    if not height >= mean_d:
        w.fail("the matrix must be at least one mean grain size thick", "y", t["y"])
    out["keep_fraction"] = get_real(w, t, "keep_fraction", DEFAULT_KEEP_FRACTION, gt=0.0, le=1.0)
    out["min_angle_deg"] = get_real(w, t, "min_angle_deg", DEFAULT_MIN_ANGLE_DEG, ge=0.0, lt=90.0)
    out["min_edge"] = get_real(w, t, "min_edge", DEFAULT_MIN_EDGE_FRACTION * mean_d, ge=0.0)
    if out["min_edge"] >= 0.5 * mean_d:
        w.fail("must be below half the mean grain size", "min_edge", out["min_edge"])
    out["size_tolerance"] = get_real(w, t, "size_tolerance", 0.1, gt=0.0, le=1.0)
    out["max_iterations"] = get_int(w, t, "max_iterations", 300, lo=0, hi=MAX_ITERATIONS)
    out["depth_margin"] = get_real(w, t, "depth_margin", 3.0, ge=1.0)
    check_grain_nodes(w, t, out, float(_sizes.quantile(out["size"], 0.999)))
    if out["x"] is not None:
        length = out["x"][1] - out["x"][0]
        check_box(w, out, length, mean_d, _area(out, length))
    return out


def _area(table, length):
    """µm^2: the box the seeds fill (the matrix and its margin below the surface)."""
    d99 = float(_sizes.quantile(table["size"], 0.99))
    with np.errstate(all="ignore"):
        return np.float64(length) * (table["y"][1] - table["y"][0] + table["depth_margin"] * d99)


def generate(table, run, rng):
    """Build the matrix grains.

    Parameters
    ----------
    table : dict
        A normalized voronoi-matrix table (:func:`validate`).
    run : dict
        ``periodic_x`` (µm or None).
    rng : numpy.random.Generator

    Returns
    -------
    polygons : list of (k, 2) float arrays, µm, counter-clockwise, one per grain
    info : dict
        ``raw`` (the kept cells before cleaning), ``histogram_error``, ``iterations``,
        ``collapsed``, ``cut``, ``n_cells`` (all cells of the tessellation), ``cell_areas``.
    """
    x0, L, periodic = box_x(table, run)
    check_box(generated(table), table, L, _sizes.mean_size(table["size"]), _area(table, L))
    spec = table["size"]
    y_s, y_top = table["y"]
    d99 = float(_sizes.quantile(spec, 0.99))
    margin = table["depth_margin"] * d99
    box = Box(x0, L, y_s - margin, y_top, periodic)
    mean_area = 0.25 * math.pi * _sizes.mean_size(spec, 2)
    n = max(4, int(round(box.area / mean_area)))
    d = _sizes.stratified_sizes(spec, n, rng)
    target = 0.25 * math.pi * d * d
    target *= box.area / target.sum()
    seeds = np.column_stack([rng.uniform(x0, x0 + L, n), rng.uniform(box.y_lo, box.y_hi, n)])
    band = min(L, 3.0 * d99) if periodic else 3.0 * d99
    seeds, rinfo = relax_to_areas(seeds, target, box, band, tol=table["size_tolerance"],
                                  max_iter=table["max_iterations"],
                                  group_of=lambda c: (c[:, 1] < y_s).astype(np.int64))
    vertices, cells = tessellate(seeds, box, band)
    tol = 1e-9 * max(L, y_top - box.y_lo)
    pinned = (np.abs(vertices[:, 1] - y_top) < tol).astype(int)
    if not periodic:
        pinned += (np.abs(vertices[:, 0] - x0) < tol) + (np.abs(vertices[:, 0] - x0 - L) < tol)
    areas, raw = [], {}
    for i, rows in enumerate(cells):
        p = vertices[rows[:, 0]] + np.column_stack([rows[:, 1] * L, np.zeros(len(rows))])
        areas.append(polygon_area(p))
        if p[:, 1].min() >= y_s or (p[:, 1].max() > y_s and _fraction_above(p, y_s) >= table["keep_fraction"]):
            raw[i] = p
    keep = {i: cells[i] for i in raw}
    polys, cinfo = clean_cells(vertices, keep, L if periodic else None, table["min_edge"],
                               math.radians(table["min_angle_deg"]), pinned)
    order = sorted(polys)
    info = {"raw": [raw[i] for i in order], "n_cells": n, "cell_areas": np.array(areas),
            "target_areas": target, **rinfo, **cinfo}
    return [polys[i] for i in order], info


def _fraction_above(p, y0):
    """Fraction of the area of polygon ``p`` (CCW) that lies above the line ``y = y0``."""
    a, b = p, np.roll(p, -1, axis=0)
    out = []
    for k in range(len(p)):
        ina, inb = a[k, 1] >= y0, b[k, 1] >= y0
        if ina:
            out.append(a[k])
        if ina != inb:
            t = (y0 - a[k, 1]) / (b[k, 1] - a[k, 1])
            out.append(a[k] + t * (b[k] - a[k]))
    if len(out) < 3:
        return 0.0
    return polygon_area(np.array(out)) / polygon_area(p)


def expand(table, run, rng):
    """The grains as normalized body dicts (see :func:`hybrid.generate.expand`)."""
    polys, _ = generate(table, run, rng)
    return [body_table(table, i, p) for i, p in enumerate(polys)]
