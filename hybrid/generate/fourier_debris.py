"""``kind = "fourier-debris"``: a layer of angular grains shaped by Fourier descriptors.

Each contour is ``r(theta) = D0 [1 + sum_n D_n cos(n theta - delta_n)]`` with ``D1 = 0``,
``D2`` (elongation), ``D3`` (irregularity), ``D_n = D3 (n/3)^a`` for ``n = 4..7``, ``D8``
(roughness) and ``D_n = D8 (n/8)^b`` for ``n = 9..n_max``; the phases ``delta_n`` are uniform
random. The layer ``x`` times ``y = [y_low, y_high]`` is tessellated into Voronoi cells whose
areas follow the target grain areas divided by the solid fraction (walls at both ``y`` ends,
periodic in x); each grain, randomly oriented, is placed in its cell and scaled to
its target size, or shrunk until it fits inside the (convex) cell (the centre is the one that
leaves the grain most room, found by a small linear programme), so grains never overlap
and never cross the layer's walls at t = 0.
"""

import math

import numpy as np
from scipy.optimize import linprog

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
from hybrid.generate.tessellation import Box, relax_to_areas, tessellate
from hybrid.geometry import polygon_area, polygon_centroid

__all__ = ["validate", "spectrum", "unit_contour", "generate", "expand", "DEFAULT_SIZE"]

DEFAULT_SIZE = {"distribution": "lognormal", "median": 10.0, "cv": 0.3}
#: most points of a contour (``vertices``), as for a disc's ``sides``
MAX_VERTICES = 100_000


KEYS = ("x", "y", "size", "solid_fraction", "D2", "D3", "D8", "a", "b", "n_max", "vertices",
        "orientation", "fit_margin", "size_tolerance", "max_iterations")


def validate(table, where):
    """Check a fourier-debris table and fill its defaults (see docs/generators.md).

    ``where`` (a :class:`hybrid.case.check.Where`) is the table's place, ``generators[i]``.
    """
    w, t = where, table
    out = common(w, t, KEYS, "rigid")
    out["x"] = get_interval(w, t, "x", None)
    out["y"] = get_interval(w, t, "y")
    out["size"] = _sizes.normalize_size(t.get("size", DEFAULT_SIZE), w.sub("size"), 0.3)
    out["solid_fraction"] = get_real(w, t, "solid_fraction", 0.45, gt=0.0, le=0.85)
    out["D2"] = get_real(w, t, "D2", 0.15, ge=0.0)
    out["D3"] = get_real(w, t, "D3", 0.08, ge=0.0)
    out["D8"] = get_real(w, t, "D8", 0.04, ge=0.0)
    out["a"] = get_real(w, t, "a", -2.0, le=0.0)
    out["b"] = get_real(w, t, "b", -2.0, le=0.0)
    out["n_max"] = get_int(w, t, "n_max", 40, lo=8, hi=512)
    if t.get("vertices", "auto") == "auto":
        out["vertices"] = "auto"
    else:
        out["vertices"] = get_int(w, t, "vertices", lo=2 * out["n_max"] + 1, hi=MAX_VERTICES)
    if t.get("orientation", "random") == "random":
        out["orientation"] = "random"
    else:
        out["orientation"] = get_real(w, t, "orientation")
    out["fit_margin"] = get_real(w, t, "fit_margin", 0.02, ge=0.0, lt=0.5)
    out["size_tolerance"] = get_real(w, t, "size_tolerance", 0.1, gt=0.0, le=1.0)
    out["max_iterations"] = get_int(w, t, "max_iterations", 300, lo=0, hi=MAX_ITERATIONS)
    total = float(np.sum(spectrum(out)[2:]))
    if total >= 1.0:
        w.fail(f"the Fourier amplitudes add up to {total:.3f} >= 1: contours could cross "
               "their centre (lower D2, D3, D8 or make a, b more negative)", "D2", out["D2"])
    mean_d = _sizes.mean_size(out["size"])
    if not out["y"][1] - out["y"][0] >= mean_d:
        w.fail(f"the layer must be at least one mean grain size ({mean_d:.3g} µm) thick", "y",
               t["y"])
    check_grain_nodes(w, t, out, float(_sizes.quantile(out["size"], 0.999)))
    if out["x"] is not None:
        length = out["x"][1] - out["x"][0]
        check_box(w, out, length, mean_d, _area(out, length))
    return out


def _area(table, length):
    """µm^2: the area the grains fill (the layer times the solid fraction)."""
    with np.errstate(all="ignore"):
        return np.float64(length) * (table["y"][1] - table["y"][0]) * table["solid_fraction"]


def spectrum(table):
    """Relative amplitudes ``D_n`` for ``n = 0..n_max`` (``D_0 = 1``, ``D_1 = 0``)."""
    n_max = table["n_max"]
    n = np.arange(n_max + 1, dtype=float)
    d = np.zeros(n_max + 1)
    d[0] = 1.0
    d[2] = table["D2"]
    d[3] = table["D3"]
    d[4:8] = table["D3"] * (n[4:8] / 3.0) ** table["a"]
    d[8] = table["D8"]
    d[9:] = table["D8"] * (n[9:] / 8.0) ** table["b"]
    return d


def unit_contour(d, phases, m):
    """Radii of a contour of mean radius 1 at ``theta_k = 2 pi k / m``.

    Parameters
    ----------
    d : (n_max + 1,) float, relative amplitudes (:func:`spectrum`)
    phases : (n_max + 1,) float, rad
    m : int, number of points

    Returns
    -------
    theta : (m,) float, rad
    r : (m,) float, dimensionless
    """
    theta = 2.0 * np.pi * np.arange(m) / m
    n = np.arange(2, len(d))
    r = 1.0 + np.cos(np.outer(theta, n) - phases[2:]) @ d[2:]
    return theta, r


def _fit(cell, q):
    """Largest scale s and centre c with ``c + s q`` inside the convex CCW polygon ``cell``.

    A linear programme in ``(c_x, c_y, s)``: maximise s subject to ``n_e . (c + s q_k) <= n_e . p_e``
    for every edge e (outward normal n_e, a point p_e) and contour point k. Returns ``(s, c)``.
    """
    e = np.roll(cell, -1, axis=0) - cell
    ln = np.hypot(e[:, 0], e[:, 1])
    ok = ln > 1e-9 * max(1.0, float(np.max(ln)))
    nrm = np.column_stack([e[ok, 1], -e[ok, 0]]) / ln[ok, None]  # outward for a CCW polygon
    rhs = np.einsum("ij,ij->i", nrm, cell[ok])
    dq = q @ nrm.T  # (m, n_edges)
    a_ub = np.column_stack([np.tile(nrm, (len(q), 1)), dq.ravel()])
    b_ub = np.tile(rhs, len(q))
    res = linprog([0.0, 0.0, -1.0], A_ub=a_ub, b_ub=b_ub, bounds=[(None, None)] * 2 + [(0, None)],
                  method="highs")
    if res.status != 0:
        return 0.0, polygon_centroid(cell)
    return float(res.x[2]), res.x[:2]


def generate(table, run, rng):
    """Build the debris grains.

    Returns
    -------
    polygons : list of (m, 2) float arrays, µm, counter-clockwise
    info : dict
        ``histogram_error``, ``iterations``, ``target_sizes`` (µm), ``shrunk`` (grains made
        smaller than their target to fit their cell), ``solid_fraction`` (achieved), ``cells``.
    """
    x0, length, periodic = box_x(table, run)
    check_box(generated(table), table, length, _sizes.mean_size(table["size"]),
              _area(table, length))
    box = Box(x0, length, table["y"][0], table["y"][1], periodic)
    spec, phi = table["size"], table["solid_fraction"]
    n = max(1, int(round(box.area * phi / (0.25 * math.pi * _sizes.mean_size(spec, 2)))))
    d = _sizes.stratified_sizes(spec, n, rng)
    a_grain = 0.25 * math.pi * d * d
    target = a_grain * box.area / a_grain.sum()
    seeds = np.column_stack([rng.uniform(x0, x0 + length, n), rng.uniform(box.y_lo, box.y_hi, n)])
    d99 = float(np.max(d))
    band = min(length, 3.0 / math.sqrt(phi) * d99) if box.periodic else 3.0 / math.sqrt(phi) * d99
    seeds, rinfo = relax_to_areas(seeds, target, box, band, tol=table["size_tolerance"],
                                  max_iter=table["max_iterations"])
    vertices, cells = tessellate(seeds, box, band)
    polys_cell = [vertices[r[:, 0]] + np.column_stack([r[:, 1] * length, np.zeros(len(r))]) for r in cells]
    cell_area = np.array([polygon_area(p) for p in polys_cell])
    # the k-th largest grain goes to the k-th largest cell
    d_cell = np.empty(n)
    d_cell[np.argsort(cell_area)] = np.sort(d)
    dn = spectrum(table)
    out, shrunk = [], 0
    for i, cell in enumerate(polys_cell):
        m = table["vertices"]
        if m == "auto":
            m = int(np.clip(math.ceil(math.pi * d_cell[i] / table["node_spacing"]), 24, 4 * table["n_max"]))
        phases = rng.uniform(0.0, 2.0 * np.pi, len(dn))
        # a fixed orientation modulo 2 pi (exact): cos(theta + 1e308) would lose theta
        psi = (rng.uniform(0.0, 2.0 * np.pi) if table["orientation"] == "random"
               else math.fmod(table["orientation"], 2.0 * np.pi))
        theta, r = unit_contour(dn, phases, m)
        q = np.column_stack([r * np.cos(theta + psi), r * np.sin(theta + psi)])
        s_target = math.sqrt(0.25 * math.pi * d_cell[i] ** 2 / polygon_area(q))
        s_fit, c = _fit(cell, q)
        s_fit *= 1.0 - table["fit_margin"]
        if s_fit < s_target:
            shrunk += 1
        out.append(c + min(s_target, s_fit) * q)
    info = {"target_sizes": np.sort(d), "shrunk": shrunk, "cells": polys_cell,
            "solid_fraction": float(sum(polygon_area(p) for p in out) / box.area), **rinfo}
    return out, info


def expand(table, run, rng):
    """The grains as normalized body dicts (see :func:`hybrid.generate.expand`)."""
    polys, _ = generate(table, run, rng)
    return [body_table(table, i, p) for i, p in enumerate(polys)]
